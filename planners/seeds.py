"""Per-call seeds of the sampling followers.

A follower built with ``seed=s`` plans its ``k``-th call with ``call_seed(s, k)``: call 0
uses ``s`` itself (so a single plan is replayed by its seed), later calls a seed drawn
from ``(s, k)`` by NumPy's ``SeedSequence``. Each re-plan of an episode so draws other
samples (a miss is not repeated sample for sample), and one seed still gives one
sequence of plans in any process.
"""

from __future__ import annotations

import numpy as np

from .ompl_options import MAX_SEED

__all__ = ["MAX_SEED", "call_seed"]


def call_seed(seed: int, k: int) -> int:
    """The seed of call ``k`` (0-based) of a follower seeded with ``seed``."""
    if k == 0:
        return int(seed)
    state = np.random.SeedSequence([int(seed), int(k)]).generate_state(1, np.uint32)[0]
    return int(state) % (MAX_SEED + 1)
