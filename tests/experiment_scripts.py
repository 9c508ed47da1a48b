"""Load a script of experiments/ (not a package) as a module, for the tests of its
printout."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

REPO = Path(__file__).resolve().parents[1]


def load_script(name: str, folder: str = "experiments", as_name: str | None = None
                ) -> ModuleType:
    """``folder/name.py`` of the repository, executed as module ``as_name or name``."""
    spec = importlib.util.spec_from_file_location(as_name or name, REPO / folder / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod
