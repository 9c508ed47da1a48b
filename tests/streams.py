"""Hypothesis strategies shared by the tests of the incremental structures."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from scoutplan.maps.grid import GridMap


@st.composite
def reveal_episodes(draw):
    """A true 0.5 m map (start and goal corners traversable), a sequence of reveal
    windows ``(i0, i1, j0, j1)`` as the scout's views see them, and per window a flag
    (``hold``) that tests may use to keep the last map instead."""
    rng = np.random.default_rng(draw(st.integers(0, 2**31 - 1)))
    h, w = draw(st.integers(3, 24)), draw(st.integers(3, 24))
    cost = np.round(rng.uniform(1.0, 4.0, (h, w)), 1)
    trav = rng.random((h, w)) > draw(st.sampled_from([0.0, 0.2]))
    trav[0, 0] = trav[h - 1, w - 1] = True
    windows = []
    for _ in range(draw(st.integers(1, 10))):
        i0, j0 = int(rng.integers(0, h)), int(rng.integers(0, w))
        windows.append((i0, min(i0 + int(rng.integers(1, 6)), h),
                        j0, min(j0 + int(rng.integers(1, 6)), w)))
    hold = [bool(b) for b in rng.random(len(windows)) < 0.5]
    return GridMap(cost, trav, resolution=0.5), windows, hold
