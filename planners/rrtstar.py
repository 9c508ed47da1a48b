"""RRT* on the cost map that keeps and repairs its tree between calls (``rrtstar``).

Why not OMPL's RRT* in the loop
-------------------------------
OMPL's RRTstar (``ompl_rrtstar``) calls back into Python for every motion, which caps
it at a few thousand iterations a second here, and each call starts a fresh tree in a
fresh worker. On the authors' map_112 it did not leave the cluttered start corner within
4000 iterations in any of three seeds (issue 8's note); inside a scouting episode, where
the map changes by a few revealed cells between calls, a fresh tree per call also throws
nearly all the work away. This follower is the same algorithm (Karaman & Frazzoli 2011:
steer within ``range``, best parent among the neighbours within the shrinking RRT*
radius, rewire through the new vertex) compiled with numba, with three levers:

* **the tree is kept** between calls on maps of the same geometry and the same start;
  when cells change, only the edges over changed blocks are re-scored, subtrees cut off
  by a newly blocked edge are re-attached to their cheapest reachable neighbour, and the
  costs-to-come are recomputed from the root. One tree is kept per kind of map (a
  scout's optimistic and feasible maps differ on every unknown cell), picked by the
  fewest differing cells;
* **informed sampling** (Gammell et al. 2014) once a cost bound ``C`` is known: a path
  cheaper than ``C`` has length below ``C / c_min``, so it lies in the ellipse with the
  start and goal as foci and that major axis; samples are drawn there;
* **the last answer is a candidate**: the path returned last time, re-scored on the new
  map, competes with the tree's path, and the cheaper one (after cost-aware shortcutting)
  is returned, so an answer never gets worse while the map does not.

Seeds: call ``k`` of an instance draws its samples from ``call_seed(seed, k)``; with the
``iterations`` budget (no ``time_limit``) the ``k``-th answer of a fresh instance depends
only on the seed and the maps of calls ``0..k``, in any process.
"""

# numba's nopython mode draws from its own per-thread generator through the legacy
# np.random functions only (np.random.Generator is not supported inside kernels):
# ruff: noqa: NPY002
from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numba
import numpy as np

from scoutplan.errors import PlanningError
from scoutplan.followers import Capabilities, FollowerPlanner
from scoutplan.maps import _BORDER_EPS, GridMap, path_cost, segment_cost

from .ompl_kernels import shortcut_path
from .ompl_options import MAX_SEED
from .ompl_options import check_bool as _check_bool
from .ompl_options import check_int as _check_int
from .ompl_options import check_number as _check_number
from .seeds import call_seed

__all__ = ["RRTStar", "RRTStarTreeOptions"]

# Side, in cells, of the buckets of the nearest-neighbour grid and of the blocks used to
# find the edges over changed cells.
_BUCKET = 8
# Iterations per numba call when a time limit is checked between calls.
_CHUNK = 1000
# A raw tree path dearer than this times the last answer is not shortcut (shortcutting
# lowered raw RRT* paths by 1-8 % on map_112; it is ~45 % of a call's time).
_SHORTCUT_GAIN = 1.1
# Longest shortcut jump, in points 2 cells apart (shortcut_path's default is 32; 16 halves
# its time, the bulk of a call's time after the tree's growth).
_SHORTCUT_WINDOW = 16


@dataclass(frozen=True)
class RRTStarTreeOptions:
    """Options of :class:`RRTStar`.

    Attributes
    ----------
    iterations : int
        Samples drawn per call (>= 1). Default 1000 (the trees grow across an
        episode's calls; a one-off plan on a 640x480 map wants a few 10^4).
        Deterministic under a seed.
    time_limit : float or None
        Opt-in wall-clock cap per call, seconds (> 0); checked every 1000 samples.
        Default None. A binding time limit makes results depend on machine speed
        (``reproducible`` is False while one is set).
    persist : int
        While no path is known after ``iterations`` samples, keep sampling for up to
        ``persist`` more rounds of ``iterations`` (>= 0). Default 4.
    range : float or None
        Longest edge, metres (> 0). None: 5 % of the map's diagonal.
    goal_bias : float
        Probability in [0, 1] of sampling the goal. Default 0.05.
    rewire_factor : float
        Multiplier (> 0) of the RRT* radius over its theoretical minimum. Default 1.1.
    informed : bool
        Sample the informed ellipse once a cost bound is known. Default True.
    reuse : bool
        Keep the trees between calls (and the last answers). Default True. False plans
        every call from scratch with a fresh tree.
    trees : int
        Trees kept for the most recent kinds of map (>= 1). Default 3.
    max_vertices : int
        Capacity of a tree (>= 16); sampling stops adding vertices when full.
        Default 200000.
    simplify : bool
        Cost-aware shortcutting of the result (never increases the cost). Default True.
    seed : int or None
        0 <= seed < 2**32 - 1; None draws a fresh seed per call (reported in info).
    """

    iterations: int = 1000
    time_limit: float | None = None
    persist: int = 4
    range: float | None = None
    goal_bias: float = 0.05
    rewire_factor: float = 1.1
    informed: bool = True
    reuse: bool = True
    trees: int = 3
    max_vertices: int = 200_000
    simplify: bool = True
    seed: int | None = None

    def __post_init__(self) -> None:
        _check_int("iterations", self.iterations, low=1, none_ok=False)
        _check_number("time_limit", self.time_limit, low=0.0, low_open=True, none_ok=True)
        _check_int("persist", self.persist, low=0, none_ok=False)
        _check_number("range", self.range, low=0.0, low_open=True, none_ok=True)
        _check_number("goal_bias", self.goal_bias, low=0.0, low_open=False, none_ok=False)
        if self.goal_bias > 1.0:
            raise PlanningError(f"goal_bias must be in [0, 1], got {self.goal_bias!r}")
        _check_number("rewire_factor", self.rewire_factor, low=0.0, low_open=True,
                      none_ok=False)
        _check_bool("informed", self.informed)
        _check_bool("reuse", self.reuse)
        _check_int("trees", self.trees, low=1, none_ok=False)
        _check_int("max_vertices", self.max_vertices, low=16, none_ok=False)
        _check_bool("simplify", self.simplify)
        _check_int("seed", self.seed, low=0, high=MAX_SEED, none_ok=True)


# ======================================================================================
# Kernels (cell units: u = column, v = row; costs are cost * cells)
# ======================================================================================
@numba.njit(cache=True)
def _seed_numba(seed: int) -> None:
    """Seed numba's own generator (``np.random.seed`` from Python seeds NumPy's)."""
    np.random.seed(seed)


@numba.njit(cache=True)
def _bucket_of(u: float, v: float, nbw: int, nbh: int) -> int:
    bj = min(max(int(u // _BUCKET), 0), nbw - 1)
    bi = min(max(int(v // _BUCKET), 0), nbh - 1)
    return bi * nbw + bj


@numba.njit(cache=True)
def _nearest(uv, g, head, nxt, nbw, nbh, u, v):
    """Nearest vertex with a finite cost-to-come (ring search over the buckets)."""
    bj0 = min(max(int(u // _BUCKET), 0), nbw - 1)
    bi0 = min(max(int(v // _BUCKET), 0), nbh - 1)
    best = -1
    bd = math.inf
    rmax = max(nbw, nbh)
    for ring in range(rmax + 1):
        for bi in range(bi0 - ring, bi0 + ring + 1):
            if bi < 0 or bi >= nbh:
                continue
            edge_row = bi == bi0 - ring or bi == bi0 + ring
            step = 1 if edge_row else 2 * ring
            bj = bj0 - ring
            while bj <= bj0 + ring:
                if 0 <= bj < nbw:
                    k = head[bi * nbw + bj]
                    while k >= 0:
                        if g[k] < math.inf:
                            d = (uv[k, 0] - u) ** 2 + (uv[k, 1] - v) ** 2
                            if d < bd:
                                bd = d
                                best = k
                        k = nxt[k]
                if step == 0:
                    break
                bj += step
        if best >= 0 and math.sqrt(bd) <= ring * _BUCKET:
            break
    return best


@numba.njit(cache=True)
def _near(uv, alive, head, nxt, nbw, nbh, u, v, rad, out):
    """Alive vertices within ``rad`` of (u, v), written to ``out``; returns the count."""
    cnt = 0
    bi0 = max(int((v - rad) // _BUCKET), 0)
    bi1 = min(int((v + rad) // _BUCKET), nbh - 1)
    bj0 = max(int((u - rad) // _BUCKET), 0)
    bj1 = min(int((u + rad) // _BUCKET), nbw - 1)
    r2 = rad * rad
    for bi in range(bi0, bi1 + 1):
        for bj in range(bj0, bj1 + 1):
            k = head[bi * nbw + bj]
            while k >= 0:
                if alive[k] and (uv[k, 0] - u) ** 2 + (uv[k, 1] - v) ** 2 <= r2:
                    if cnt < out.shape[0]:
                        out[cnt] = k
                        cnt += 1
                k = nxt[k]
    return cnt


@numba.njit(cache=True)
def _seg_lb(bmin, u0, v0, u1, v1):
    """A lower bound of ``segment_cost``: length times the cheapest cell of the blocks
    covering the segment's bounding box (``bmin`` holds the block minima)."""
    nbh, nbw = bmin.shape
    b0 = min(max(int(min(v0, v1) // _BUCKET), 0), nbh - 1)
    b1 = min(max(int(max(v0, v1) // _BUCKET), 0), nbh - 1)
    a0 = min(max(int(min(u0, u1) // _BUCKET), 0), nbw - 1)
    a1 = min(max(int(max(u0, u1) // _BUCKET), 0), nbw - 1)
    m = math.inf
    for bi in range(b0, b1 + 1):
        for bj in range(a0, a1 + 1):
            if bmin[bi, bj] < m:
                m = bmin[bi, bj]
    return m * math.hypot(u1 - u0, v1 - v0)


def block_min(cost: np.ndarray) -> np.ndarray:
    """Minimum cost per _BUCKET x _BUCKET block (inf for an all-blocked block)."""
    h, w = cost.shape
    nbh, nbw = -(-h // _BUCKET), -(-w // _BUCKET)
    pad = np.full((nbh * _BUCKET, nbw * _BUCKET), np.inf)
    pad[:h, :w] = cost
    return pad.reshape(nbh, _BUCKET, nbw, _BUCKET).min(axis=(1, 3))


@numba.njit(cache=True)
def _unlink(par, fch, nsib, w):
    p = par[w]
    if p < 0:
        return
    if fch[p] == w:
        fch[p] = nsib[w]
    else:
        c = fch[p]
        while c >= 0 and nsib[c] != w:
            c = nsib[c]
        if c >= 0:
            nsib[c] = nsib[w]
    nsib[w] = -1
    par[w] = -1


@numba.njit(cache=True)
def _link(par, fch, nsib, w, p):
    par[w] = p
    nsib[w] = fch[p]
    fch[p] = w


@numba.njit(cache=True)
def _subtree_costs(g, ec, par, fch, nsib, w, stack):
    """Set g of every vertex below ``w`` to g[parent] + ec (explicit stack)."""
    top = 0
    stack[top] = w
    top += 1
    while top > 0:
        top -= 1
        x = stack[top]
        c = fch[x]
        while c >= 0:
            g[c] = g[x] + ec[c]
            stack[top] = c
            top += 1
            c = nsib[c]


@numba.njit(cache=True)
def _grow(cost, bmin, c_min, uv, par, g, ec, alive, head, nxt, fch, nsib, stack, near_buf,
          state, su, sv, gu, gv, iters, rng_, goal_bias, rewire, informed, bound, eps):
    """Draw ``iters`` samples; state = [n, best_vertex]; returns the best goal cost.

    ``bound`` is a known upper bound of the goal cost (cell units) for informed
    sampling. The RRT* radius is ``rewire * 2 sqrt(1 + 1/2) sqrt(measure / pi)
    sqrt(log n / n)`` with the measure of the sampled set (the map, or the informed
    ellipse when it is smaller), as OMPL's informed planners do. numba's generator must
    be seeded by the caller.
    """
    h, w = cost.shape
    nbh = -(-h // _BUCKET)
    nbw = -(-w // _BUCKET)
    cap = uv.shape[0]
    lb_buf = np.empty(near_buf.shape[0] + 1)
    cand_buf = np.empty(near_buf.shape[0] + 1, dtype=np.int64)
    n = state[0]
    best_v = state[1]
    best = bound
    if best_v >= 0 and g[best_v] < math.inf:
        cb = g[best_v] + segment_cost(cost, uv[best_v, 0], uv[best_v, 1], gu, gv, eps)
        best = min(best, cb)
    dfoc = math.hypot(gu - su, gv - sv)
    cu = 0.5 * (su + gu)
    cv = 0.5 * (sv + gv)
    cth = (gu - su) / dfoc if dfoc > 0 else 1.0
    sth = (gv - sv) / dfoc if dfoc > 0 else 0.0
    for _ in range(iters):
        if n >= cap:
            break
        if np.random.random() < goal_bias:
            xu, xv = gu, gv
        else:
            xu, xv = -1.0, -1.0
            use_ell = informed and best < math.inf and c_min > 0
            a = 0.5 * best / c_min if use_ell else 0.0
            b2 = a * a - 0.25 * dfoc * dfoc
            if use_ell and b2 > 0 and math.pi * a * math.sqrt(b2) < h * w:
                b = math.sqrt(b2)
                for _t in range(64):
                    rr = math.sqrt(np.random.random())
                    th = 2.0 * math.pi * np.random.random()
                    ex = a * rr * math.cos(th)
                    ey = b * rr * math.sin(th)
                    pu = cu + cth * ex - sth * ey
                    pv = cv + sth * ex + cth * ey
                    if 0.0 <= pu < w and 0.0 <= pv < h:
                        xu, xv = pu, pv
                        break
            if xu < 0.0:
                xu = np.random.random() * w
                xv = np.random.random() * h
        q = _nearest(uv, g, head, nxt, nbw, nbh, xu, xv)
        if q < 0:
            break
        du = xu - uv[q, 0]
        dv = xv - uv[q, 1]
        d = math.hypot(du, dv)
        if d == 0.0:
            continue
        if d > rng_:
            xu = uv[q, 0] + du * rng_ / d
            xv = uv[q, 1] + dv * rng_ / d
        iu = int(xu)
        iv = int(xv)
        if iu < 0 or iv < 0 or iu >= w or iv >= h or cost[iv, iu] == math.inf:
            continue
        nn = max(n, 2)
        measure = float(h * w)
        if informed and best < math.inf and c_min > 0:
            a = 0.5 * best / c_min
            b2 = a * a - 0.25 * dfoc * dfoc
            if b2 > 0:
                measure = min(measure, math.pi * a * math.sqrt(b2))
        gamma = rewire * 2.0 * math.sqrt(1.5) * math.sqrt(measure / math.pi)
        rad = min(rng_, gamma * math.sqrt(math.log(nn) / nn))
        cnt = _near(uv, alive, head, nxt, nbw, nbh, xu, xv, rad, near_buf)
        # Best parent among the nearest vertex and the neighbours, tried in the order
        # of a lower bound of their cost through them, until the bound cannot win.
        m = cnt + 1
        lbs = lb_buf[:m]
        cand = cand_buf[:m]
        for t in range(-1, cnt):
            p = q if t < 0 else near_buf[t]
            cand[t + 1] = p
            lbs[t + 1] = (g[p] + _seg_lb(bmin, uv[p, 0], uv[p, 1], xu, xv)
                          if g[p] < math.inf and (t < 0 or p != q) else math.inf)
        order = np.argsort(lbs)
        bp = -1
        bg = math.inf
        bc = math.inf
        for t in range(m):
            p = cand[order[t]]
            if lbs[order[t]] >= bg:
                break
            c = segment_cost(cost, uv[p, 0], uv[p, 1], xu, xv, eps)
            if g[p] + c < bg:
                bg = g[p] + c
                bp = p
                bc = c
        if bp < 0:
            continue
        k = n
        n += 1
        uv[k, 0] = xu
        uv[k, 1] = xv
        g[k] = bg
        ec[k] = bc
        alive[k] = True
        fch[k] = -1
        nsib[k] = -1
        _link(par, fch, nsib, k, bp)
        bk = _bucket_of(xu, xv, nbw, nbh)
        nxt[k] = head[bk]
        head[bk] = k
        # Rewire the neighbours through k.
        for t in range(cnt):
            p = near_buf[t]
            if p == bp or p == 0:
                continue
            if g[k] + _seg_lb(bmin, xu, xv, uv[p, 0], uv[p, 1]) >= g[p]:
                continue
            c = segment_cost(cost, xu, xv, uv[p, 0], uv[p, 1], eps)
            if g[k] + c < g[p]:
                _unlink(par, fch, nsib, p)
                _link(par, fch, nsib, p, k)
                ec[p] = c
                g[p] = g[k] + c
                _subtree_costs(g, ec, par, fch, nsib, p, stack)
        # Goal connection through k.
        dg = math.hypot(gu - xu, gv - xv)
        if dg <= rng_ and g[k] + c_min * dg < best:
            c = segment_cost(cost, xu, xv, gu, gv, eps)
            if g[k] + c < best:
                best = g[k] + c
                best_v = k
    state[0] = n
    state[1] = best_v
    return best


@numba.njit(cache=True)
def _best_goal_vertex(cost, uv, g, alive, head, nxt, gu, gv, rad, near_buf, eps):
    """(cost, vertex) of the cheapest goal connection within ``rad`` of the goal."""
    h, w = cost.shape
    nbh = -(-h // _BUCKET)
    nbw = -(-w // _BUCKET)
    cnt = _near(uv, alive, head, nxt, nbw, nbh, gu, gv, rad, near_buf)
    best = math.inf
    bv = -1
    for t in range(cnt):
        p = near_buf[t]
        if g[p] == math.inf:
            continue
        c = g[p] + segment_cost(cost, uv[p, 0], uv[p, 1], gu, gv, eps)
        if c < best:
            best = c
            bv = p
    return best, bv


@numba.njit(cache=True)
def _repair(cost, changed_blocks, nbw_blk, uv, par, g, ec, alive, head, nxt, fch, nsib,
            stack, near_buf, n, rad, eps):
    """Bring a tree up to date with a new cost map; returns (re-scored, cut, re-attached).

    ``changed_blocks`` marks the _BUCKET-sized blocks with a changed cell, dilated by
    one block (an edge is re-scored when the bounding box of its ends touches one).
    """
    h, w = cost.shape
    nbh = -(-h // _BUCKET)
    nbw = -(-w // _BUCKET)
    rescored = 0
    cut = 0
    # Vertices on newly blocked cells die; their children are cut off.
    for k in range(1, n):
        if alive[k]:
            iu = int(uv[k, 0])
            iv = int(uv[k, 1])
            if cost[iv, iu] == math.inf:
                alive[k] = False
    for k in range(1, n):
        if not alive[k]:
            if par[k] >= 0:
                _unlink(par, fch, nsib, k)
            c = fch[k]
            while c >= 0:
                nx = nsib[c]
                par[c] = -1
                nsib[c] = -1
                c = nx
            fch[k] = -1
            g[k] = math.inf
            continue
        p = par[k]
        if p < 0:
            continue
        b0 = min(int(min(uv[k, 1], uv[p, 1]) // _BUCKET), nbh - 1)
        b1 = min(int(max(uv[k, 1], uv[p, 1]) // _BUCKET), nbh - 1)
        a0 = min(int(min(uv[k, 0], uv[p, 0]) // _BUCKET), nbw - 1)
        a1 = min(int(max(uv[k, 0], uv[p, 0]) // _BUCKET), nbw - 1)
        touched = False
        for bi in range(b0, b1 + 1):
            for bj in range(a0, a1 + 1):
                if changed_blocks[bi * nbw_blk + bj]:
                    touched = True
        if touched:
            rescored += 1
            ec[k] = segment_cost(cost, uv[p, 0], uv[p, 1], uv[k, 0], uv[k, 1], eps)
            if ec[k] == math.inf:
                _unlink(par, fch, nsib, k)
                cut += 1
    # Costs-to-come from the root; cut-off subtrees stay at inf.
    for k in range(n):
        g[k] = math.inf
    g[0] = 0.0
    _subtree_costs(g, ec, par, fch, nsib, 0, stack)
    # Re-attach each cut-off subtree root to its cheapest reachable neighbour.
    attached = 0
    for k in range(1, n):
        if not alive[k] or par[k] >= 0:
            continue
        cnt = _near(uv, alive, head, nxt, nbw, nbh, uv[k, 0], uv[k, 1], rad, near_buf)
        bp = -1
        bg = math.inf
        bc = math.inf
        for t in range(cnt):
            p = near_buf[t]
            if p == k or g[p] == math.inf:
                continue
            c = segment_cost(cost, uv[p, 0], uv[p, 1], uv[k, 0], uv[k, 1], eps)
            if g[p] + c < bg:
                bg = g[p] + c
                bp = p
                bc = c
        if bp >= 0:
            # bp has a finite g, so it is not in k's (cut-off) subtree: no cycle.
            _link(par, fch, nsib, k, bp)
            ec[k] = bc
            g[k] = bg
            _subtree_costs(g, ec, par, fch, nsib, k, stack)
            attached += 1
    return rescored, cut, attached


def _warm() -> None:
    """Compile every kernel on a tiny map (numba caches them on disk)."""
    for writeable in (True, False):  # GridMap arrays are read-only: another signature
        t = _Tree((4, 4), (0.5, 0.5), 64)
        c = np.ones((4, 4))
        c.setflags(write=writeable)
        _seed_numba(1)
        t.grow(c, 1.0, (3.5, 3.5), 10, 1.0, 0.1, 1.1, True, math.inf)
        t.repair(c, np.zeros(16, dtype=bool), 2.0)
        _best_goal_vertex(c, t.uv, t.g, t.alive, t.head, t.nxt, 3.5, 3.5, 2.0, t.near,
                          _BORDER_EPS)


# ======================================================================================
# The tree
# ======================================================================================
class _Tree:
    """One RRT* tree rooted at the start (cell units), with its nearest-neighbour grid."""

    def __init__(self, shape: tuple[int, int], root_uv: tuple[float, float], cap: int) -> None:
        h, w = shape
        self.shape = shape
        self.nbh = -(-h // _BUCKET)
        self.nbw = -(-w // _BUCKET)
        self.uv = np.zeros((cap, 2))
        self.par = np.full(cap, -1, dtype=np.int64)
        self.g = np.full(cap, math.inf)
        self.ec = np.zeros(cap)
        self.alive = np.zeros(cap, dtype=np.bool_)
        self.head = np.full(self.nbh * self.nbw, -1, dtype=np.int64)
        self.nxt = np.full(cap, -1, dtype=np.int64)
        self.fch = np.full(cap, -1, dtype=np.int64)
        self.nsib = np.full(cap, -1, dtype=np.int64)
        self.stack = np.empty(cap, dtype=np.int64)
        self.near = np.empty(4096, dtype=np.int64)
        self.state = np.array([1, -1], dtype=np.int64)
        self.uv[0] = root_uv
        self.g[0] = 0.0
        self.alive[0] = True
        b = int(_bucket_of(root_uv[0], root_uv[1], self.nbw, self.nbh))
        self.head[b] = 0
        self.cost: np.ndarray | None = None  # the map the tree's costs are for
        self.last_path: np.ndarray | None = None  # the last answer (world)
        self.last_cost = math.inf  # its cost on the map it was returned for
        self.used = 0

    @property
    def n(self) -> int:
        return int(self.state[0])

    def grow(self, cost: np.ndarray, c_min: float, goal_uv: tuple[float, float], iters: int,
             rng_: float, goal_bias: float, rewire: float, informed: bool, bound: float,
             bmin: np.ndarray | None = None) -> float:
        bmin = block_min(cost) if bmin is None else bmin
        return float(_grow(cost, bmin, c_min, self.uv, self.par, self.g, self.ec, self.alive,
                           self.head, self.nxt, self.fch, self.nsib, self.stack, self.near,
                           self.state, self.uv[0, 0], self.uv[0, 1], goal_uv[0], goal_uv[1],
                           iters, rng_, goal_bias, rewire, informed, bound, _BORDER_EPS))

    def repair(self, cost: np.ndarray, changed_blocks: np.ndarray, rad: float
               ) -> tuple[int, int, int]:
        r = _repair(cost, changed_blocks, self.nbw, self.uv, self.par, self.g, self.ec,
                    self.alive, self.head, self.nxt, self.fch, self.nsib, self.stack,
                    self.near, self.n, rad, _BORDER_EPS)
        self.state[1] = -1  # the best goal vertex is looked up again
        return int(r[0]), int(r[1]), int(r[2])

    def path_to(self, v: int) -> np.ndarray:
        """Vertices root -> v (cell units)."""
        out = []
        while v >= 0:
            out.append(v)
            v = int(self.par[v])
        return self.uv[out[::-1]]


# ======================================================================================
# The follower
# ======================================================================================
@dataclass
class _Memory:
    start: tuple[float, float]
    goal: tuple[float, float]
    geometry: tuple[Any, ...]
    trees: list[_Tree] = field(default_factory=list)


class RRTStar(FollowerPlanner):
    """RRT* (Karaman & Frazzoli 2011) with a tree kept and repaired between calls.

    Motions are straight segments; a motion is valid iff the line integral of the cost
    along it (:func:`scoutplan.maps.segment_cost`, the function behind
    :func:`scoutplan.path_cost`) is finite, and its cost is that integral. See the module
    docstring for the reuse, the informed sampling and the seeds. Asymptotically optimal,
    not complete: NOT_FOUND means no path was found within the budget.

    Parameters
    ----------
    **options
        See :class:`RRTStarTreeOptions`.

    Notes
    -----
    ``info`` holds ``seed``, ``call`` (this instance's call count), ``tree_reused``,
    ``vertices``, ``iterations`` (samples drawn this call), ``rescored_edges``,
    ``cut_edges``, ``reattached``, ``changed_cells``, ``tree_cost`` (the tree's goal cost
    before shortcutting), ``source`` ("tree" or "last", which candidate won) and
    ``grow_time`` (s).

    An instance holds its trees and is not thread-safe: use one per thread.
    """

    name = "rrtstar"
    capabilities = Capabilities(
        optimal=False, complete=False, deterministic=False, anytime=True, reuses_work=True
    )
    options_class: ClassVar[type[RRTStarTreeOptions]] = RRTStarTreeOptions

    def __init__(self, **options: Any) -> None:
        self.options = RRTStarTreeOptions(**options)
        self._memory: _Memory | None = None
        self._calls = 0

    def clear(self) -> None:
        """Forget the trees and the last answers (the call count goes on)."""
        self._memory = None

    @property
    def reproducible(self) -> bool:
        """False while a wall-clock ``time_limit`` is set (it is checked between chunks
        of samples, so where a call stops depends on the machine); True with the
        default sample budget, the only clock reads then being ``grow_time`` in info."""
        return self.options.time_limit is None

    def _seed(self) -> int:
        k = self._calls
        self._calls += 1
        if self.options.seed is None:
            import secrets

            return secrets.randbelow(MAX_SEED + 1)
        return call_seed(self.options.seed, k)

    def _tree_for(self, grid: GridMap, start: tuple[float, float],
                  goal: tuple[float, float]) -> tuple[_Tree, bool, int]:
        """The tree to use for ``grid`` (reused or new), whether reused, changed cells."""
        o = self.options
        r = grid.resolution
        ox, oy = grid.origin
        geometry = (grid.shape, grid.resolution, grid.origin)
        mem = self._memory
        if not o.reuse or mem is None or mem.start != start or mem.goal != goal \
                or mem.geometry != geometry:
            mem = self._memory = _Memory(start, goal, geometry)
        cost = grid.cost
        best_t, best_diff = None, None
        for t in mem.trees:
            if t.cost is cost:
                best_t, best_diff = t, np.empty(0, dtype=np.int64)
                break
            diff = np.flatnonzero(t.cost.ravel() != cost.ravel())
            if best_diff is None or diff.size < best_diff.size:
                best_t, best_diff = t, diff
        for t in mem.trees:
            t.used += 1
        # A tree serves maps that differ from its own on at most 10 % of the cells; other
        # maps (another kind of view) get a tree of their own.
        if best_t is None or (best_diff.size > 0.1 * cost.size and len(mem.trees) < o.trees):
            pass
        elif best_diff.size > 0.1 * cost.size:
            mem.trees.remove(max(mem.trees, key=lambda t: t.used))
        else:
            best_t.used = 0
            return best_t, True, int(best_diff.size)
        root = ((start[0] - ox) / r, (start[1] - oy) / r)
        t = _Tree(grid.shape, root, o.max_vertices)
        mem.trees.append(t)
        return t, False, int(cost.size)

    def _plan(
        self, grid: GridMap, start: tuple[float, float], goal: tuple[float, float]
    ) -> tuple[np.ndarray | None, Mapping[str, Any]]:
        o = self.options
        seed = self._seed()
        r = grid.resolution
        ox, oy = grid.origin
        h, w = grid.shape
        cost = grid.cost
        c_min = grid.c_min
        guv = ((goal[0] - ox) / r, (goal[1] - oy) / r)
        rng_ = (o.range / r) if o.range is not None else 0.05 * math.hypot(h, w)
        gamma = o.rewire_factor * 2.0 * math.sqrt(1.5) * math.sqrt(h * w / math.pi)
        tree, reused, changed = self._tree_for(grid, start, goal)
        info: dict[str, Any] = {"seed": seed, "call": self._calls - 1, "tree_reused": reused,
                                "changed_cells": changed}
        t0 = time.perf_counter()
        rescored = cut = attached = 0
        if reused and tree.cost is not cost and changed:
            nbw, nbh = tree.nbw, tree.nbh
            cells = np.flatnonzero(tree.cost.ravel() != cost.ravel())
            ci, cj = np.divmod(cells, w)
            blk = np.zeros((nbh + 2, nbw + 2), dtype=bool)
            bi, bj = ci // _BUCKET + 1, cj // _BUCKET + 1
            for di in (-1, 0, 1):
                for dj in (-1, 0, 1):
                    blk[bi + di, bj + dj] = True
            blocks = np.ascontiguousarray(blk[1:-1, 1:-1]).ravel()
            nn = max(tree.n, 2)
            rad = min(rng_, gamma * math.sqrt(math.log(nn) / nn))
            rescored, cut, attached = tree.repair(cost, blocks, max(rad, 2.0))
        tree.cost = cost
        # Candidate from the last answer: a known bound for informed sampling.
        last = tree.last_path
        last_cost = path_cost(grid, last) if last is not None else math.inf
        bound = last_cost / r
        _seed_numba(seed)
        best = _best_goal_vertex(cost, tree.uv, tree.g, tree.alive, tree.head, tree.nxt,
                                 guv[0], guv[1], rng_, tree.near, _BORDER_EPS)
        tree.state[1] = best[1]
        drawn = 0
        bmin = block_min(cost)
        rounds = 1 + o.persist
        for rnd in range(rounds):
            left = o.iterations
            while left > 0:
                step = min(left, _CHUNK) if o.time_limit is not None else left
                tree.grow(cost, c_min, guv, step, rng_, o.goal_bias, o.rewire_factor,
                          o.informed, bound, bmin)
                drawn += step
                left -= step
                if o.time_limit is not None and time.perf_counter() - t0 >= o.time_limit:
                    break
            if tree.state[1] >= 0 or last_cost < math.inf:
                break
            if o.time_limit is not None and time.perf_counter() - t0 >= o.time_limit:
                break
            del rnd
        grow_time = time.perf_counter() - t0
        v = int(tree.state[1])
        tree_path = None
        tree_cost = math.inf
        if v >= 0 and tree.g[v] < math.inf:
            puv = np.vstack((tree.path_to(v), np.asarray(guv)[None]))
            tree_path = np.column_stack((ox + puv[:, 0] * r, oy + puv[:, 1] * r))
            tree_path[0] = start
            tree_path[-1] = goal
            if np.array_equal(tree_path[-1], tree_path[-2]):
                tree_path = tree_path[:-1]
            tree_cost = path_cost(grid, tree_path)
        info.update(vertices=tree.n, iterations=drawn, rescored_edges=rescored,
                    cut_edges=cut, reattached=attached, grow_time=grow_time,
                    tree_cost=tree_cost if math.isfinite(tree_cost) else None)
        cands = []
        if math.isfinite(tree_cost):
            cands.append(("tree", tree_path))
        if math.isfinite(last_cost):
            cands.append(("last", last))
        if not cands:
            info["reason"] = (f"no path found within the budget ({drawn} samples, "
                              f"{tree.n} vertices)")
            return None, info
        best_src, best_path, best_c = "", None, math.inf
        for src, p in cands:
            if src == "last":
                q, c = p, last_cost  # shortcut when it was returned; re-scored here
            elif tree_cost > _SHORTCUT_GAIN * last_cost:
                continue  # shortcutting the tree's path cannot catch up with the last one
            else:
                q = shortcut_path(grid, p, window=_SHORTCUT_WINDOW) if o.simplify else p
                c = path_cost(grid, q)
            if c < best_c:
                best_src, best_path, best_c = src, q, c
        if o.reuse:
            tree.last_path, tree.last_cost = best_path, best_c
        info["source"] = best_src
        return best_path, info
