"""scoutplan._arrays.sorted_unique is np.unique on 1-D arrays: values, order, dtype."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from scoutplan._arrays import sorted_unique


@given(a=arrays(st.sampled_from([np.int64, np.int32, np.float64]), st.integers(0, 300),
                elements=st.integers(-20, 20)))
def test_sorted_unique_is_np_unique(a):
    got, want = sorted_unique(a), np.unique(a)
    assert got.dtype == want.dtype
    np.testing.assert_array_equal(got, want)
