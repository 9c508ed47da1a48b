"""Grid maps, world/cell coordinates and the one path-scoring function.

Convention (the ROS OccupancyGrid one): cell ``[i, j]`` covers
``x in [ox + j*r, ox + (j+1)*r)`` and ``y in [oy + i*r, oy + (i+1)*r)``, so the row index
grows with ``y``.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numba
import numpy as np

from scoutplan._arrays import sorted_unique
from scoutplan.errors import MapError, PlanningError

__all__ = ["CellLog", "GridMap", "Lineage", "differing_cells", "path_cells", "path_cost"]

# Points closer than this (in cells) to a grid line are treated as lying on it; this
# absorbs the rounding of (x - ox) / r for border-aligned paths.
_BORDER_EPS = 1e-9


def check_resolution(resolution: Any) -> float:
    """``resolution`` as a float, or :class:`MapError` if it is not a finite number > 0."""
    try:
        r = float(resolution)
    except (TypeError, ValueError):
        raise MapError(f"resolution must be a number, got {resolution!r}") from None
    if not (math.isfinite(r) and r > 0):
        raise MapError(f"resolution must be finite and > 0, got {resolution!r}")
    return r


class GridMap:
    """A 2D grid of follower costs with a traversability mask.

    Parameters
    ----------
    cost : array_like, shape (H, W)
        Follower cost per cell (cost per metre). Must be finite and > 0 on every
        traversable cell; values on non-traversable cells are ignored (stored as inf).
    traversable : array_like of bool, shape (H, W), optional
        True where the follower may drive. Default: all True.
    resolution : float
        Cell side in metres, > 0.
    origin : (float, float)
        World ``(x, y)`` of the outer corner of cell ``[0, 0]``.

    Raises
    ------
    MapError
        On wrong shapes, a non-positive resolution, or a NaN/inf/non-positive cost on a
        traversable cell. The message names the first offending cell.

    Examples
    --------
    >>> m = GridMap(np.ones((2, 3)), resolution=0.5)
    >>> m.shape, m.bounds
    ((2, 3), (0.0, 0.0, 1.5, 1.0))
    >>> m.cell_of(1.2, 0.1)
    (0, 2)
    """

    __slots__ = ("cost", "traversable", "resolution", "origin", "lineage")

    def __init__(
        self,
        cost: Any,
        traversable: Any = None,
        resolution: float = 0.5,
        origin: Sequence[float] = (0.0, 0.0),
    ) -> None:
        try:
            c = np.array(cost, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise MapError(f"cost is not a numeric array: {e}") from None
        if c.ndim != 2 or c.shape[0] < 1 or c.shape[1] < 1:
            raise MapError(f"cost must be a non-empty 2D (H, W) array, got shape {c.shape}")
        if traversable is None:
            t = np.ones(c.shape, dtype=bool)
        else:
            t = np.asarray(traversable)
            if t.shape != c.shape:
                raise MapError(
                    f"traversable has shape {t.shape} but cost has shape {c.shape}"
                )
            if t.dtype != np.bool_:
                if not np.all((t == 0) | (t == 1)):
                    raise MapError("traversable must be boolean (or 0/1)")
                t = t.astype(bool)
            else:
                t = t.copy()
        bad = t & ~(np.isfinite(c) & (c > 0))
        if bad.any():
            i, j = np.argwhere(bad)[0]
            raise MapError(
                f"cost must be finite and > 0 on traversable cells; cell [{i}, {j}] has "
                f"{float(c[i, j])!r} ({int(bad.sum())} such cells)"
            )
        r = check_resolution(resolution)
        try:
            ox, oy = (float(v) for v in origin)
        except (TypeError, ValueError):
            raise MapError(f"origin must be two numbers (x, y), got {origin!r}") from None
        if not (math.isfinite(ox) and math.isfinite(oy)):
            raise MapError(f"origin must be finite, got {origin!r}")
        c[~t] = np.inf
        c.flags.writeable = False
        t.flags.writeable = False
        self.cost: np.ndarray = c
        self.traversable: np.ndarray = t
        self.resolution: float = r
        self.origin: tuple[float, float] = (ox, oy)
        # Set only on maps the library derives from one another (see Lineage).
        self.lineage: Lineage | None = None

    @classmethod
    def _trusted(
        cls, cost: np.ndarray, traversable: np.ndarray, resolution: float,
        origin: tuple[float, float], lineage: Lineage | None = None,
    ) -> GridMap:
        """Wrap arrays the library built itself (cost already inf off ``traversable``)
        without validating or copying: the scout builds two views per update.
        ``lineage``, if given, must tell the truth (see :class:`Lineage`)."""
        m = cls.__new__(cls)
        cost.flags.writeable = False
        traversable.flags.writeable = False
        m.cost, m.traversable = cost, traversable
        m.resolution, m.origin = float(resolution), (float(origin[0]), float(origin[1]))
        m.lineage = lineage
        return m

    # -- shape and extent -------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)``: rows (along y), columns (along x)."""
        return self.cost.shape  # type: ignore[return-value]

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """World extent ``(xmin, ymin, xmax, ymax)`` in metres."""
        h, w = self.shape
        ox, oy = self.origin
        return (ox, oy, ox + w * self.resolution, oy + h * self.resolution)

    @property
    def c_min(self) -> float:
        """Smallest cost over traversable cells (inf if none is traversable)."""
        return float(self.cost.min())

    @property
    def c_max(self) -> float:
        """Largest cost over traversable cells (inf if none is traversable)."""
        finite = self.cost[self.traversable]
        return float(finite.max()) if finite.size else math.inf

    # -- coordinates ------------------------------------------------------------------
    def contains(self, x: float, y: float) -> bool:
        """True if world point ``(x, y)`` lies in the map's half-open extent."""
        xmin, ymin, xmax, ymax = self.bounds
        return xmin <= x < xmax and ymin <= y < ymax

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        """The ``(i, j)`` cell containing world point ``(x, y)``.

        Raises
        ------
        PlanningError
            If the point is not finite or lies outside the map.
        """
        if not (math.isfinite(x) and math.isfinite(y)):
            raise PlanningError(f"point ({x}, {y}) is not finite")
        if not self.contains(x, y):
            xmin, ymin, xmax, ymax = self.bounds
            raise PlanningError(
                f"point ({x:g}, {y:g}) is outside the map "
                f"[{xmin:g}, {xmax:g}) x [{ymin:g}, {ymax:g})"
            )
        h, w = self.shape
        j = min(int((x - self.origin[0]) // self.resolution), w - 1)
        i = min(int((y - self.origin[1]) // self.resolution), h - 1)
        return i, j

    def cell_center(self, i: int, j: int) -> tuple[float, float]:
        """World ``(x, y)`` of the centre of cell ``[i, j]``."""
        r = self.resolution
        return (self.origin[0] + (j + 0.5) * r, self.origin[1] + (i + 0.5) * r)

    def cells_to_world(self, cells: np.ndarray) -> np.ndarray:
        """Centres of an ``(N, 2)`` array of ``(i, j)`` cells as ``(N, 2)`` world ``(x, y)``."""
        cells = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
        r = self.resolution
        return np.column_stack(
            (self.origin[0] + (cells[:, 1] + 0.5) * r, self.origin[1] + (cells[:, 0] + 0.5) * r)
        )

    def world_to_cells(self, points: np.ndarray) -> np.ndarray:
        """``(N, 2)`` world points to ``(N, 2)`` integer ``(i, j)`` (not bounds-checked)."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        r = self.resolution
        j = np.floor((p[:, 0] - self.origin[0]) / r).astype(np.int64)
        i = np.floor((p[:, 1] - self.origin[1]) / r).astype(np.int64)
        return np.column_stack((i, j))

    def free_cell_of(self, x: float, y: float, what: str = "point") -> tuple[int, int]:
        """Like :meth:`cell_of`, but also require the cell to be traversable.

        Raises
        ------
        PlanningError
            Naming ``what`` (e.g. ``"start"``) if the point is outside or blocked.
        """
        try:
            i, j = self.cell_of(x, y)
        except PlanningError as e:
            raise PlanningError(f"{what}: {e}") from None
        if not self.traversable[i, j]:
            raise PlanningError(f"{what} ({x:g}, {y:g}) is in blocked cell [{i}, {j}]")
        return i, j

    # -- derived maps -----------------------------------------------------------------
    def replace(self, cost: Any = None, traversable: Any = None) -> GridMap:
        """A new map with the same geometry and the given cost and/or traversability."""
        return GridMap(
            self.cost if cost is None else cost,
            self.traversable if traversable is None else traversable,
            self.resolution,
            self.origin,
        )

    def same_geometry(self, other: GridMap) -> bool:
        """True if ``other`` has the same shape, resolution and origin."""
        return (
            self.shape == other.shape
            and self.resolution == other.resolution
            and self.origin == other.origin
        )

    def __repr__(self) -> str:
        h, w = self.shape
        return (
            f"GridMap({h}x{w}, resolution={self.resolution:g}, origin={self.origin}, "
            f"traversable={self.traversable.mean():.1%})"
        )


# -- lineage: which cells two derived maps can differ on ----------------------------------
class CellLog:
    """An append-only log of batches of flat cell indices (e.g. the cells each camera
    frame revealed); version ``v`` means "the first ``v`` batches"."""

    __slots__ = ("_batches",)

    def __init__(self) -> None:
        self._batches: list[np.ndarray] = []

    @property
    def version(self) -> int:
        """Number of batches so far."""
        return len(self._batches)

    def append(self, flat: np.ndarray) -> None:
        """Add one batch (flat indices ``i*W + j``)."""
        self._batches.append(np.asarray(flat, dtype=np.int64))

    def between(self, v0: int, v1: int) -> np.ndarray:
        """The cells of batches ``v0 .. v1-1`` (order and repeats as logged)."""
        lo, hi = min(v0, v1), max(v0, v1)
        if hi - lo == 1:
            return self._batches[lo]
        if hi == lo:
            return np.empty(0, np.int64)
        return np.concatenate(self._batches[lo:hi])


@dataclass(frozen=True, eq=False)
class Lineage:
    """How a library-built map relates to its siblings, so that a consumer (a follower
    that keeps work between queries) can compare two maps on the few cells where they
    can differ instead of on the whole grid.

    The promise: two maps with the same ``log`` and ``kind`` have equal cost and
    traversability on every cell outside the cells of ``log`` between their versions
    and outside either map's ``extra``.

    Attributes
    ----------
    log : CellLog
        The changes of the underlying state (e.g. revealed cells), shared by all kinds.
    kind : Hashable
        What the map is a view of, e.g. ``("optimistic", c)``: equal kinds are the same
        function of the state.
    version : int
        ``log.version`` when the map was built.
    extra : ndarray of int64
        Flat cells where the map deviates from its kind's pure view.
    """

    log: CellLog
    kind: Hashable
    version: int
    extra: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))


def differing_cells(a: Lineage | None, b: Lineage | None) -> np.ndarray | None:
    """Flat cells outside which maps with lineages ``a`` and ``b`` agree (see
    :class:`Lineage`), in no particular order and maybe repeated (sorting them would
    often cost more than the comparison they serve), or None if the lineages do not
    relate the two maps."""
    if a is None or b is None or a.log is not b.log or a.kind != b.kind:
        return None
    between = a.log.between(a.version, b.version)
    if a.extra.size == 0 and b.extra.size == 0:
        return between
    return np.concatenate((between, a.extra, b.extra))


# -- the path integral ------------------------------------------------------------------
@numba.njit(cache=True)
def _cell_cost(cost: np.ndarray, i: int, j: int) -> float:
    h, w = cost.shape
    if i < 0 or j < 0 or i >= h or j >= w:
        return -1.0  # outside: not a neighbour
    return cost[i, j]


@numba.njit(cache=True)
def _subsegment_cost(cost: np.ndarray, um: float, vm: float, eps: float) -> float:
    """Cost per cell-length at the midpoint (um, vm) of a sub-segment (in cells)."""
    ju = math.floor(um)
    iv = math.floor(vm)
    on_v_line = abs(um - round(um)) < eps  # runs along a vertical grid line
    on_h_line = abs(vm - round(vm)) < eps
    if on_v_line and on_h_line:
        # A piece centred on a grid corner is at most 2*sqrt(2)*eps long: the rounded
        # image of a path passing through the corner point, which costs nothing.
        return 0.0
    if on_v_line:
        ju = int(round(um)) - 1
    if on_h_line:
        iv = int(round(vm)) - 1
    # Candidate cells whose closure holds the sub-segment: 1 inside a cell, 2 on a border.
    total = 0.0
    n = 0
    for di in range(2 if on_h_line else 1):
        for dj in range(2 if on_v_line else 1):
            c = _cell_cost(cost, iv + di, ju + dj)
            if c < 0.0:
                continue
            total += c
            n += 1
    if n == 0:
        return math.inf
    return total / n


@numba.njit(cache=True)
def _crossings(u0: float, v0: float, u1: float, v1: float) -> np.ndarray:
    """Sorted parameters t in [0, 1] where segment (u0,v0)->(u1,v1) meets grid lines,
    with 0 and 1 included (cell units: u = column, v = row)."""
    du, dv = u1 - u0, v1 - v0
    nu = 0
    if du != 0.0:
        nu = max(int(math.floor(max(u0, u1)) - math.ceil(min(u0, u1))) + 1, 0)
    nv = 0
    if dv != 0.0:
        nv = max(int(math.floor(max(v0, v1)) - math.ceil(min(v0, v1))) + 1, 0)
    ts = np.empty(nu + nv + 2)
    ts[0] = 0.0
    k = 1
    if nu > 0:
        start = math.ceil(min(u0, u1))
        for q in range(nu):
            ts[k] = min(max((start + q - u0) / du, 0.0), 1.0)
            k += 1
    if nv > 0:
        start = math.ceil(min(v0, v1))
        for q in range(nv):
            ts[k] = min(max((start + q - v0) / dv, 0.0), 1.0)
            k += 1
    ts[k] = 1.0
    return np.sort(ts)


@numba.njit(cache=True, inline="always")
def _axis_crossings(a0: float, a1: float, da: float) -> tuple[float, int, float]:
    """First integer grid line crossed, count, and step, in increasing segment parameter."""
    if da == 0.0:
        return 0.0, 0, 1.0
    lo = math.ceil(min(a0, a1))
    n = int(math.floor(max(a0, a1)) - lo) + 1
    if n < 0:
        n = 0
    if da > 0.0:
        return lo, n, 1.0
    return lo + n - 1, n, -1.0


@numba.njit(cache=True)
def segment_cost(cost: np.ndarray, u0: float, v0: float, u1: float, v1: float, eps: float) -> float:
    """Line integral of ``cost`` along one segment given in cell units (u = col, v = row).

    The segment is cut where it crosses grid lines (the crossings along u and along v
    are merged in order, with no allocation: the OMPL followers call this per motion);
    each piece is charged :func:`_subsegment_cost` at its midpoint times its length.
    Multiply by the resolution to get cost * metres. Returns inf if any piece of
    positive length lies in a blocked cell or outside the map.
    """
    du = u1 - u0
    dv = v1 - v0
    seg_len = math.hypot(du, dv)
    if seg_len == 0.0:
        return 0.0
    su, nu, stu = _axis_crossings(u0, u1, du)
    sv, nv, stv = _axis_crossings(v0, v1, dv)
    iu = 0
    iv = 0
    ie = 0  # the two sentinels t = 0 and t = 1
    prev = 0.0
    first = True
    total = 0.0
    while True:
        # Clamped crossing parameters; clamping is monotone, so merging the clamped
        # streams gives them in sorted order.
        tu = min(max((su + stu * iu - u0) / du, 0.0), 1.0) if iu < nu else math.inf
        tv = min(max((sv + stv * iv - v0) / dv, 0.0), 1.0) if iv < nv else math.inf
        te = (0.0 if ie == 0 else 1.0) if ie < 2 else math.inf
        if tu <= tv and tu <= te:
            t = tu
            iu += 1
        elif tv <= te:
            t = tv
            iv += 1
        else:
            t = te
            ie += 1
        if t == math.inf:
            break
        if first:
            prev = t
            first = False
            continue
        ta = prev
        tb = t
        prev = t
        # Slivers of at most eps cells are rounding artefacts (see path_cost).
        if (tb - ta) * seg_len <= eps:
            continue
        tm = 0.5 * (ta + tb)
        c = _subsegment_cost(cost, u0 + tm * du, v0 + tm * dv, eps)
        if c == math.inf:
            return math.inf
        total += (tb - ta) * seg_len * c
    return total


@numba.njit(cache=True)
def _path_cost_cells(cost: np.ndarray, uv: np.ndarray, eps: float) -> float:
    """Line integral along a polyline given in continuous cell units (u=col, v=row)."""
    total = 0.0
    for s in range(uv.shape[0] - 1):
        c = segment_cost(cost, uv[s, 0], uv[s, 1], uv[s + 1, 0], uv[s + 1, 1], eps)
        if c == math.inf:
            return math.inf
        total += c
    return total


@numba.njit(cache=True)
def _polyline_cells(shape: tuple[int, int], uv: np.ndarray, eps: float) -> np.ndarray:
    """Flat indices (i*W + j) of the in-map cells a polyline runs through.

    A cell counts if a piece of positive length lies in it (or on its border); touching a
    single corner point does not count. May contain repeats."""
    h, w = shape
    out = []
    for s in range(uv.shape[0] - 1):
        u0, v0 = uv[s, 0], uv[s, 1]
        du, dv = uv[s + 1, 0] - u0, uv[s + 1, 1] - v0
        if du == 0.0 and dv == 0.0:
            continue
        tt = _crossings(u0, v0, uv[s + 1, 0], uv[s + 1, 1])
        seg_len = math.hypot(du, dv)
        for q in range(tt.size - 1):
            if (tt[q + 1] - tt[q]) * seg_len <= eps:  # sliver: see _path_cost_cells
                continue
            tm = 0.5 * (tt[q] + tt[q + 1])
            um = u0 + tm * du
            vm = v0 + tm * dv
            j0 = math.floor(um)
            i0 = math.floor(vm)
            nj = 1
            ni = 1
            if abs(um - round(um)) < eps:
                j0 = int(round(um)) - 1
                nj = 2
            if abs(vm - round(vm)) < eps:
                if nj == 2:  # centred on a corner: a corner passage (_subsegment_cost)
                    continue
                i0 = int(round(vm)) - 1
                ni = 2
            for di in range(ni):
                for dj in range(nj):
                    i = i0 + di
                    j = j0 + dj
                    if 0 <= i < h and 0 <= j < w:
                        out.append(i * w + j)
    res = np.empty(len(out), dtype=np.int64)
    for k in range(len(out)):
        res[k] = out[k]
    return res


def path_cells(grid: GridMap, path: Any) -> np.ndarray:
    """The cells a world polyline runs through, as sorted unique flat indices ``i*W + j``.

    A single vertex (or a zero-length path) gives the cell that contains it. Cells
    touched only at a corner point are not included: they do not enter ``path_cost``.
    """
    p = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    h, w = grid.shape
    r = grid.resolution
    uv = np.column_stack(((p[:, 0] - grid.origin[0]) / r, (p[:, 1] - grid.origin[1]) / r))
    flat = _polyline_cells((h, w), uv, _BORDER_EPS) if len(uv) > 1 else np.empty(0, np.int64)
    if flat.size == 0 and len(uv) > 0:
        ij = np.floor(uv[:, ::-1]).astype(np.int64)
        ok = (ij[:, 0] >= 0) & (ij[:, 0] < h) & (ij[:, 1] >= 0) & (ij[:, 1] < w)
        flat = ij[ok, 0] * w + ij[ok, 1]
    return sorted_unique(flat)


def path_cost(grid: GridMap, path: Any) -> float:
    """Exact line integral of the piecewise-constant cost along a polyline.

    The polyline is split where it crosses grid lines; each piece is charged the cost of
    the cell it runs through times its length. A piece that runs along a cell border is
    charged the mean cost of the (one or two) map cells on either side. Passing through
    a single corner or border point costs nothing extra (so a diagonal step between two
    cells that touch at a corner never sees the other two cells). This is the scoring
    function of every follower: grid A*'s edge cost ``r*d*(C[a]+C[b])/2`` is exactly this
    integral along the centre-to-centre segment.

    Floating-point tolerance: a piece within 1e-9 cells of a grid line counts as on it,
    and slivers at most 1e-9 cells long (the rounded image of a crossing through a corner
    or of a vertex on a grid line) are dropped.

    Parameters
    ----------
    grid : GridMap
    path : array_like, shape (N, 2)
        World ``(x, y)`` vertices in metres.

    Returns
    -------
    float
        Cost times metres; ``math.inf`` if any piece of positive length runs through a
        non-traversable cell or outside the map; 0.0 for fewer than two vertices.

    Raises
    ------
    PlanningError
        If ``path`` is not an (N, 2) array of finite numbers.

    Examples
    --------
    >>> m = GridMap([[1.0, 3.0]], resolution=1.0)
    >>> path_cost(m, [(0.5, 0.5), (1.5, 0.5)])   # half a cell of 1, half of 3
    2.0
    """
    p = np.asarray(path, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise PlanningError(f"path must be an (N, 2) array of (x, y), got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise PlanningError("path contains NaN or infinite coordinates")
    if p.shape[0] < 2:
        return 0.0
    r = grid.resolution
    uv = np.column_stack(((p[:, 0] - grid.origin[0]) / r, (p[:, 1] - grid.origin[1]) / r))
    return float(_path_cost_cells(grid.cost, uv, _BORDER_EPS)) * r
