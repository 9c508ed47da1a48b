"""The package layout of pyproject.toml: planners/ installs as scoutplan.planners."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def _setuptools_table() -> dict:
    tomllib = pytest.importorskip("tomllib")  # Python >= 3.11
    return tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]


def test_every_package_folder_is_listed_in_pyproject():
    # The package list is explicit (package-dir maps planners/ into scoutplan), so a new
    # subpackage that is not listed would silently be left out of wheels.
    st = _setuptools_table()
    folders = {"scoutplan": REPO / "scoutplan", "scoutplan.planners": REPO / "planners"}
    found = set()
    for name, root in folders.items():
        for init in root.rglob("__init__.py"):
            rel = init.parent.relative_to(root).parts
            found.add(".".join((name, *rel)))
    assert found == set(st["packages"])
    assert st["package-dir"]["scoutplan.planners"] == "planners"


def test_planners_import_as_scoutplan_planners():
    import scoutplan as sp
    import scoutplan.planners.grid_astar as g

    assert Path(g.__file__).resolve().parent == REPO / "planners"
    for name in ("grid_astar", "ompl_rrtstar", "ompl_prmstar"):
        assert type(sp.make_follower(name)).__module__.startswith("scoutplan.planners.")
