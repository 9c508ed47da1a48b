"""GridMap validation and coordinates; path_cost, the one scoring function."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from scoutplan.errors import MapError, PlanningError
from scoutplan.maps.grid import GridMap, path_cost

SQRT2 = math.sqrt(2.0)


# -- validation -------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("cost", "needle"),
    [
        (np.ones(4), "2D (H, W) array, got shape (4,)"),
        (np.ones((2, 2, 2)), "got shape (2, 2, 2)"),
        (np.ones((0, 3)), "non-empty"),
        ([[1.0, "a"]], "not a numeric array"),
    ],
)
def test_bad_cost_shape_or_type(cost, needle):
    with pytest.raises(MapError, match="cost") as e:
        GridMap(cost)
    assert needle in str(e.value)


def test_traversable_shape_must_match_cost():
    with pytest.raises(MapError) as e:
        GridMap(np.ones((2, 3)), np.ones((3, 2), dtype=bool))
    assert "traversable has shape (3, 2) but cost has shape (2, 3)" in str(e.value)


def test_traversable_must_be_boolean():
    with pytest.raises(MapError, match="traversable must be boolean"):
        GridMap(np.ones((2, 2)), np.array([[0, 1], [2, 1]]))
    m = GridMap(np.ones((2, 2)), np.array([[0, 1], [1, 1]]))  # 0/1 is accepted
    assert m.traversable.dtype == np.bool_ and not m.traversable[0, 0]


@pytest.mark.parametrize("bad", [np.nan, 0.0, -2.0, np.inf])
def test_bad_cost_on_traversable_cell_names_the_cell(bad):
    c = np.ones((3, 4))
    c[2, 1] = bad
    with pytest.raises(MapError) as e:
        GridMap(c)
    msg = str(e.value)
    assert "finite and > 0 on traversable cells" in msg
    assert "cell [2, 1]" in msg and repr(float(bad)) in msg and "(1 such cells)" in msg


def test_bad_cost_on_blocked_cell_is_ignored():
    c = np.array([[1.0, np.nan], [0.0, -3.0]])
    t = np.array([[True, False], [False, False]])
    m = GridMap(c, t)
    assert m.cost[0, 0] == 1.0
    assert np.all(np.isposinf(m.cost[~t]))
    assert m.c_min == 1.0 and m.c_max == 1.0


@pytest.mark.parametrize("res", [0, -0.5, np.nan, np.inf, "x", None])
def test_bad_resolution(res):
    with pytest.raises(MapError, match="resolution must be"):
        GridMap(np.ones((2, 2)), resolution=res)


@pytest.mark.parametrize("origin", [(1.0,), (1.0, 2.0, 3.0), ("a", "b"), 5, (np.nan, 0.0)])
def test_bad_origin(origin):
    with pytest.raises(MapError, match="origin must be"):
        GridMap(np.ones((2, 2)), origin=origin)


def test_errors_are_value_errors_and_maps_are_frozen_copies():
    assert issubclass(MapError, ValueError) and issubclass(PlanningError, ValueError)
    c = np.ones((2, 2))
    m = GridMap(c)
    c[0, 0] = 7.0  # the map keeps its own copy
    assert m.cost[0, 0] == 1.0
    with pytest.raises(ValueError):
        m.cost[0, 0] = 2.0
    with pytest.raises(ValueError):
        m.traversable[0, 0] = False


# -- coordinates ------------------------------------------------------------------------
@pytest.fixture
def m34() -> GridMap:
    """3 rows x 4 columns at 0.5 m, origin (1, 2): x in [1, 3), y in [2, 3.5)."""
    c = np.arange(1.0, 13.0).reshape(3, 4)
    return GridMap(c, resolution=0.5, origin=(1.0, 2.0))


def test_bounds_shape_and_extremes(m34):
    assert m34.shape == (3, 4)
    assert m34.bounds == (1.0, 2.0, 3.0, 3.5)
    assert (m34.c_min, m34.c_max) == (1.0, 12.0)


@pytest.mark.parametrize(
    ("xy", "cell"),
    [
        ((1.0, 2.0), (0, 0)),  # outer corner of cell [0, 0] is inside it
        ((1.49, 2.0), (0, 0)),
        ((1.5, 2.0), (0, 1)),  # half-open: the left edge belongs to the next cell
        ((1.0, 2.5), (1, 0)),  # rows grow with y
        ((1.1, 3.4), (2, 0)),
        ((2.99, 3.49), (2, 3)),
    ],
)
def test_cell_of(m34, xy, cell):
    assert m34.cell_of(*xy) == cell
    assert m34.contains(*xy)
    assert tuple(m34.world_to_cells(np.array([xy]))[0]) == cell


@pytest.mark.parametrize("xy", [(3.0, 2.0), (1.0, 3.5), (0.999, 2.0), (1.0, 1.99), (-5, 50)])
def test_cell_of_outside_is_a_planning_error(m34, xy):
    assert not m34.contains(*xy)
    with pytest.raises(PlanningError, match=r"outside the map \[1, 3\) x \[2, 3\.5\)"):
        m34.cell_of(*xy)


def test_cell_of_non_finite(m34):
    with pytest.raises(PlanningError, match="not finite"):
        m34.cell_of(math.nan, 2.5)


def test_cell_centres_and_round_trip(m34):
    assert m34.cell_center(2, 3) == (2.75, 3.25)
    assert m34.cell_center(0, 0) == (1.25, 2.25)
    cells = np.array([(i, j) for i in range(3) for j in range(4)])
    xy = m34.cells_to_world(cells)
    assert np.array_equal(m34.world_to_cells(xy), cells)
    assert [m34.cell_of(*p) for p in xy] == [tuple(c) for c in cells]


def test_free_cell_of_names_what_and_why():
    t = np.array([[True, False]])
    m = GridMap(np.ones((1, 2)), t, resolution=1.0)
    assert m.free_cell_of(0.5, 0.5, "start") == (0, 0)
    with pytest.raises(PlanningError, match=r"goal \(1\.5, 0\.5\) is in blocked cell \[0, 1\]"):
        m.free_cell_of(1.5, 0.5, "goal")
    with pytest.raises(PlanningError, match="^start: point .* outside the map"):
        m.free_cell_of(2.5, 0.5, "start")


def test_replace_and_same_geometry(m34):
    m2 = m34.replace(cost=np.full((3, 4), 2.0))
    assert m2.same_geometry(m34) and m2.c_min == 2.0 and m34.c_min == 1.0
    m3 = m34.replace(traversable=np.zeros((3, 4), dtype=bool))
    assert not m3.traversable.any() and math.isinf(m3.c_min)
    assert not GridMap(np.ones((3, 4)), resolution=0.5).same_geometry(m34)


# -- path_cost on hand-checked maps -----------------------------------------------------
@pytest.fixture
def m22() -> GridMap:
    """Costs 1 2 (row 0, y in [0, 1)) / 3 4 (row 1), one metre cells."""
    return GridMap([[1.0, 2.0], [3.0, 4.0]], resolution=1.0)


@pytest.mark.parametrize(
    ("path", "expected"),
    [
        ([(0.5, 0.5), (1.5, 0.5)], 0.5 * 1 + 0.5 * 2),  # axis-aligned, x
        ([(0.5, 0.5), (0.5, 1.5)], 0.5 * 1 + 0.5 * 3),  # axis-aligned, y: row 1 is y >= 1
        ([(0.5, 0.5), (1.5, 1.5)], SQRT2 / 2 * (1 + 4)),  # diagonal through the corner
        ([(1.5, 0.5), (0.5, 1.5)], SQRT2 / 2 * (2 + 3)),  # the other diagonal
        ([(0.0, 0.0), (2.0, 2.0)], SQRT2 * (1 + 4)),  # corner to corner of the map
        ([(0.25, 1.0), (1.75, 1.0)], 0.75 * (1 + 3) / 2 + 0.75 * (2 + 4) / 2),  # on a border
        ([(1.0, 0.0), (1.0, 2.0)], (1 + 2) / 2 + (3 + 4) / 2),  # on the inner vertical line
        ([(0.0, 0.0), (2.0, 0.0)], 1.0 + 2.0),  # along the outer edge y = 0
        ([(2.0, 0.0), (2.0, 2.0)], 2.0 + 4.0),  # along the outer edge x = xmax
        ([(0.0, 2.0), (0.0, 0.5)], 3.0 + 0.5 * 1.0),  # outer edge x = 0, downwards
        ([(0.5, 0.5), (0.5, 0.5), (1.5, 0.5)], 1.5),  # zero-length segment
        ([(0.5, 0.5), (1.5, 0.5), (1.5, 1.5), (0.5, 1.5)], 1.5 + 3.0 + 3.5),  # polyline
        ([(0.5, 0.5)], 0.0),  # a single vertex
        (np.empty((0, 2)), 0.0),
    ],
)
def test_path_cost_hand_checked(m22, path, expected):
    assert path_cost(m22, path) == pytest.approx(expected, rel=1e-12)


def test_path_cost_scales_with_resolution_and_origin():
    m = GridMap([[1.0, 3.0]], resolution=0.25, origin=(-10.0, 5.0))
    # Centre to centre: a quarter metre, half at cost 1 and half at cost 3.
    assert path_cost(m, [(-9.875, 5.125), (-9.625, 5.125)]) == pytest.approx(0.5)
    assert path_cost(m, [(-10.0, 5.0), (-9.5, 5.0)]) == pytest.approx(1.0)  # outer edge


def test_path_cost_blocked_and_outside():
    t = np.array([[True, False], [True, True]])
    m = GridMap([[1.0, 1.0], [1.0, 1.0]], t, resolution=1.0)
    assert path_cost(m, [(0.5, 0.5), (1.5, 0.5)]) == math.inf  # into the blocked cell
    assert path_cost(m, [(0.5, 0.5), (0.5, 1.5), (1.5, 1.5)]) == pytest.approx(2.0)
    # Diagonal past the blocked cell's corner touches it in one point only.
    assert path_cost(m, [(0.5, 0.5), (1.5, 1.5)]) == pytest.approx(SQRT2)
    # Along the border of the blocked cell: the mean of the two sides is inf.
    assert path_cost(m, [(1.0, 0.2), (1.0, 0.8)]) == math.inf
    assert path_cost(m, [(0.5, 0.5), (-0.5, 0.5)]) == math.inf  # leaves the map
    assert path_cost(m, [(3.0, 3.0), (4.0, 3.0)]) == math.inf  # wholly outside


@pytest.mark.parametrize(
    "path", [np.zeros((3, 3)), np.zeros(4), [(0.0, np.nan), (1.0, 1.0)], [(0, 0), (np.inf, 0)]]
)
def test_path_cost_bad_path(m22, path):
    with pytest.raises(PlanningError, match="path"):
        path_cost(m22, path)


# -- properties -------------------------------------------------------------------------
_STEPS = [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)]


@st.composite
def grid_maps(draw, max_side: int = 12):
    h = draw(st.integers(1, max_side))
    w = draw(st.integers(1, max_side))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    hi = draw(st.sampled_from([1.0, 2.0, 10.0, 1000.0]))
    cost = rng.uniform(0.1, 0.1 + hi, (h, w))
    if draw(st.booleans()):
        cost = np.rint(cost * 4) / 4 + 0.25  # exact ties across cells
    r = draw(st.sampled_from([1.0, 0.5, 0.1, 0.0625, 3.7]))
    ox = draw(st.floats(-100, 100, allow_nan=False))
    oy = draw(st.floats(-100, 100, allow_nan=False))
    return GridMap(cost, resolution=r, origin=(ox, oy))


@settings(max_examples=150, deadline=None)
@given(grid_maps(), st.data())
def test_centre_to_centre_step_is_the_edge_cost(m, data):
    h, w = m.shape
    i = data.draw(st.integers(0, h - 1))
    j = data.draw(st.integers(0, w - 1))
    di, dj = data.draw(st.sampled_from(_STEPS))
    if not (0 <= i + di < h and 0 <= j + dj < w):
        return
    a = m.cell_center(i, j)
    b = m.cell_center(i + di, j + dj)
    d = SQRT2 if di and dj else 1.0
    expected = m.resolution * d * (m.cost[i, j] + m.cost[i + di, j + dj]) / 2
    assert path_cost(m, [a, b]) == pytest.approx(expected, rel=1e-12)


def _random_polyline(m: GridMap, data, n_min: int = 2, n_max: int = 6) -> np.ndarray:
    xmin, ymin, xmax, ymax = m.bounds
    n = data.draw(st.integers(n_min, n_max))
    u = data.draw(st.lists(st.floats(0.001, 0.999), min_size=2 * n, max_size=2 * n))
    u = np.array(u).reshape(n, 2)
    return np.column_stack((xmin + u[:, 0] * (xmax - xmin), ymin + u[:, 1] * (ymax - ymin)))


@settings(max_examples=100, deadline=None)
@given(grid_maps(), st.data())
def test_subdividing_a_segment_keeps_the_cost(m, data):
    p = _random_polyline(m, data, 2, 4)
    k = data.draw(st.integers(0, len(p) - 2))
    ts = sorted(data.draw(st.lists(st.floats(0.0, 1.0), min_size=1, max_size=5)))
    inserted = [p[k] + t * (p[k + 1] - p[k]) for t in ts]
    q = np.vstack([p[: k + 1], inserted, p[k + 1 :]])
    assert path_cost(m, q) == pytest.approx(path_cost(m, p), rel=1e-9)


@settings(max_examples=100, deadline=None)
@given(grid_maps(), st.data())
def test_cost_is_symmetric_under_reversal(m, data):
    p = _random_polyline(m, data)
    assert path_cost(m, p[::-1]) == pytest.approx(path_cost(m, p), rel=1e-12)


@settings(max_examples=100, deadline=None)
@given(grid_maps(), st.data())
def test_cost_is_additive_over_vertices(m, data):
    p = _random_polyline(m, data, 3, 6)
    k = data.draw(st.integers(1, len(p) - 2))
    assert path_cost(m, p) == pytest.approx(
        path_cost(m, p[: k + 1]) + path_cost(m, p[k:]), rel=1e-12
    )


def _shapely_cost(m: GridMap, path: np.ndarray) -> float:
    """Independent reference: clip each segment to every cell box, sum length * cost."""
    h, w = m.shape
    r = m.resolution
    ox, oy = m.origin
    jj, ii = np.meshgrid(np.arange(w), np.arange(h))
    boxes = shapely.box(ox + jj * r, oy + ii * r, ox + (jj + 1) * r, oy + (ii + 1) * r)
    total = 0.0
    for a, b in zip(path[:-1], path[1:], strict=True):
        seg = shapely.LineString([a, b])
        lengths = shapely.length(shapely.intersection(boxes, seg))
        total += float(np.sum(lengths * m.cost))
    return total


def _off_grid_lines(m: GridMap, p: np.ndarray, tol: float = 1e-6) -> bool:
    """No vertex within ``tol`` cells of a grid line (so no segment runs along one)."""
    uv = (p - np.array(m.origin)) / m.resolution
    return bool(np.all(np.abs(uv - np.rint(uv)) > tol))


@settings(max_examples=150, deadline=None)
@given(grid_maps(max_side=10), st.data())
def test_matches_a_shapely_reference_on_random_polylines(m, data):
    p = _random_polyline(m, data)
    # Shapely would count a piece on a border in both cells; path_cost takes the mean.
    assume(_off_grid_lines(m, p))
    assert path_cost(m, p) == pytest.approx(_shapely_cost(m, p), rel=1e-9)


def test_matches_shapely_on_a_fixed_set_of_long_polylines():
    rng = np.random.default_rng(7)
    for _ in range(20):
        h, w = rng.integers(5, 40, 2)
        m = GridMap(rng.uniform(1, 50, (h, w)), resolution=float(rng.uniform(0.05, 2)))
        xmin, ymin, xmax, ymax = m.bounds
        n = int(rng.integers(2, 10))
        p = np.column_stack((rng.uniform(xmin, xmax, n), rng.uniform(ymin, ymax, n)))
        assert path_cost(m, p) == pytest.approx(_shapely_cost(m, p), rel=1e-9)


@pytest.mark.parametrize("r", [1.0, 0.1, 0.0625, 0.3])
def test_long_diagonal_through_every_corner(r):
    # Crosses 2n grid lines in n corners; each rounding must fall on the right side.
    rng = np.random.default_rng(3)
    n = 37
    m = GridMap(rng.uniform(1, 9, (n, n)), resolution=r, origin=(-1.3, 2.7))
    ox, oy = m.origin
    p = [(ox, oy), (ox + n * r, oy + n * r)]
    expected = r * SQRT2 * float(np.trace(m.cost))
    assert path_cost(m, p) == pytest.approx(expected, rel=1e-9)
    # A centre-to-centre staircase of diagonal steps gives the same sum minus the ends.
    centres = m.cells_to_world(np.column_stack((np.arange(n), np.arange(n))))
    inner = expected - r * SQRT2 / 2 * (m.cost[0, 0] + m.cost[-1, -1])
    assert path_cost(m, centres) == pytest.approx(inner, rel=1e-9)
