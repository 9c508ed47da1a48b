"""Small array helpers shared by the library and the planners."""

from __future__ import annotations

import numpy as np

__all__ = ["sorted_unique"]


def sorted_unique(a: np.ndarray) -> np.ndarray:
    """``np.unique(a)`` for a 1-D array, by a sort and a compare of neighbours.

    The same values in the same (ascending) order and dtype. NumPy 2's ``np.unique``
    goes through a hash table first, which on the scout's arrays of flat cell indices
    (thousands, some repeated) takes about 7x as long (200 us against 29 us for 2,400
    indices, NumPy 2.4): it was 7 % of an anytime episode's wall time.
    """
    b = np.sort(np.asarray(a).reshape(-1))
    if b.size < 2:
        return b
    keep = np.empty(b.size, dtype=bool)
    keep[0] = True
    np.not_equal(b[1:], b[:-1], out=keep[1:])
    return b[keep]
