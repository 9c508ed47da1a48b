"""The ``default`` scene: an alias of a procedural scene that needs no external data."""

from __future__ import annotations

from typing import Any

__all__ = ["DEFAULT_SCENE", "is_default"]

DEFAULT_SCENE = "mars:0?gradient=medium&obstacles=0.2"
"""What the spec ``default`` stands for: needs no external data."""


def is_default(spec: Any) -> bool:
    """True if ``spec`` is the alias ``default`` (any case, surrounding blanks)."""
    return isinstance(spec, str) and spec.strip().lower() == "default"
