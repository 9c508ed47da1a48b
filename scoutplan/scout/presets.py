"""Named sets of scout options: ``preset=paper`` runs the scout as the paper describes it.

A preset is a mapping of flat scout options (the names :func:`scoutplan.make_config`
takes). Every preset sets the same keys, so that a preset given on top of other options
(a method's ``preset`` over a sweep's ``scout_options``) replaces all of them:

- ``default``: our defaults. Straight flights to the best node (``route="direct"``) with a
  reveal penalty of 2, and path-aware's 40 m horizon. These are choices of this toolkit,
  measured in ``results/README.md``; the paper does not describe them.
- ``paper``: the planner the paper describes. Schmid et al.'s tree route (fly to the root
  child of best subtree value), eq. 7 as written (every unexplored optimistic-path cell in
  view counts 1: ``horizon=inf``) and no reveal penalty.

Options the paper fixes and our defaults already follow (v_max 10 m/s, a 40 m footprint,
2 Hz frames, uniform sampling over the map, the authors' tree ranges) are not part of
either preset.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping
from typing import Any

from scoutplan.errors import PlanningError
from scoutplan.scout.gains import GainConfig
from scoutplan.scout.tree import TreeConfig

__all__ = ["PRESETS", "apply_preset", "layer_options", "list_presets"]

PRESETS: dict[str, dict[str, Any]] = {
    "default": {
        "route": TreeConfig.route,
        "reveal_penalty": TreeConfig.reveal_penalty,
        "horizon": GainConfig.horizon,
    },
    "paper": {"route": "tree", "reveal_penalty": 0.0, "horizon": math.inf},
}


def list_presets() -> list[str]:
    """Names of the presets, sorted."""
    return sorted(PRESETS)


def _preset(name: Any) -> dict[str, Any]:
    if not isinstance(name, str) or name not in PRESETS:
        close = difflib.get_close_matches(str(name), list(PRESETS), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise PlanningError(f"unknown preset {name!r}{hint} (choices: "
                            f"{', '.join(list_presets())})")
    return PRESETS[name]


def apply_preset(options: Mapping[str, Any]) -> tuple[str, dict[str, Any]]:
    """Expand the ``preset`` key of flat scout options.

    Returns
    -------
    (str, dict)
        The preset's name (``"default"`` when none is given) and the options: the
        preset's values, overridden by every other option given.

    Raises
    ------
    PlanningError
        For an unknown preset, naming the choices.
    """
    opts = dict(options)
    name = opts.pop("preset", "default")
    return name, {**_preset(name), **opts}


def layer_options(layers: Iterable[Mapping[str, Any]]) -> dict[str, Any]:
    """Flat scout options from layers, least specific first (a sweep's ``scout_options``,
    then a method's options).

    Within a layer, explicit options override the layer's preset; a later layer's preset
    replaces every preset key of the layers before it, and its explicit options override
    that. The result holds the final values and the last preset's name under ``preset``
    (so :func:`scoutplan.make_config` of it gives exactly these values).
    """
    out: dict[str, Any] = {}
    for layer in layers:
        if "preset" in layer:
            name, expanded = apply_preset(layer)
            out.update(expanded)
            out["preset"] = name
        else:
            out.update(layer)
    return out
