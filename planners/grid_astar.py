"""Grid A*: the exact 8-connected optimum between cell centres."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Mapping
from concurrent.futures import Future, ThreadPoolExecutor, wait
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np

from scoutplan._arrays import sorted_unique
from scoutplan.errors import PlanningError
from scoutplan.followers import Capabilities, FollowerPlanner
from scoutplan.maps.grid import GridMap, Lineage, differing_cells, path_cost

from ._field_repair import flood_with_state, repair_field_in
from ._grid_search import (
    NO_FIELD,
    astar,
    decreased_cells,
    dominates,
    flood_from,
    new_repair_workspace,
    new_workspace_py,
    padded_cost_to_go,
    padded_cost_to_go_in,
    repair_decrease,
    support_flat,
    update_padded,
    walk_parents,
)
from ._lpa import lpa_change, lpa_rekey, lpa_reset, lpa_search, new_lpa_state
from ._resume import (
    divergence,
    fill_padded,
    new_resume_state,
    pops,
    resume_clear,
    resume_path,
    resume_restore,
    resume_search,
    resume_start,
)

__all__ = ["GridAStar", "GridAStarOptions"]

_Key = tuple[tuple[int, int], float]  # (cell, resolution)
_Base = tuple[np.ndarray, Lineage | None]  # a remembered map: (cost, lineage)


def _base(grid: GridMap) -> _Base:
    return grid.cost, grid.lineage


def _dominates(grid: GridMap, base: _Base) -> bool:
    """True if ``grid``'s costs are >= ``base``'s on every cell, looking only at the
    cells where the lineages say they can differ when they relate the two maps."""
    old, cost = base[0], grid.cost
    if old.shape != cost.shape:
        return False
    if old is cost:
        return True
    cells = differing_cells(grid.lineage, base[1])
    if cells is None:
        return bool(dominates(cost, old))
    return bool((cost.reshape(-1)[cells] >= old.reshape(-1)[cells]).all())


def _floods_plainly(base: _Base) -> bool:
    """True for a hinted map whose field is a plain flood, never a repair: one that is
    not a pure view of its lineage (the scout's c_max hints lower a moving window)."""
    return base[1] is None or bool(base[1].extra.size)


# One worker thread per process computes the hints' fields (the kernels release the
# GIL), in the order of the hints: see GridAStar.hint_lower_bound. Same inputs, same
# kernels: the same fields.
_pool: tuple[int, ThreadPoolExecutor] | None = None


def _background() -> ThreadPoolExecutor:
    global _pool
    if _pool is None or _pool[0] != os.getpid():  # a forked child has no worker thread
        _pool = (os.getpid(), ThreadPoolExecutor(1, thread_name_prefix="grid-astar-hint"))
    return _pool[1]


@dataclass(frozen=True)
class GridAStarOptions:
    """Options of :class:`GridAStar`.

    Attributes
    ----------
    corner_cutting : bool
        Allow a diagonal step past a blocked orthogonal neighbour. Default False: a
        diagonal needs both orthogonal neighbours traversable (the MovingAI rule).
    incremental : bool
        Answer a stream of related maps (the scout's optimistic maps) with Lifelong
        Planning A*, which repairs the last search where the map changed instead of
        searching again. Every cost is exact; among several equal-cost optimal paths it
        may return another one than a fresh A*, so episodes can differ. Default False: a
        fresh A* per query, the episodes of before. Measured slower than A* on the
        scout's full episodes so far (a change near the search's root, e.g. when the
        scout reaches the goal area, costs a whole new search): for experiments.
    resume : bool
        Default True: a query with the same start, goal and heuristic as the last A*
        search continues that search from the first point where the changed cells can
        make a difference (see ``planners/_resume.py``) instead of starting over. The
        answer is a fresh A*'s to the last bit, path included; False searches afresh
        every time (for comparison).
    background : bool
        Default True: compute a hinted map's field in a worker thread from the moment
        of the hint (see :meth:`GridAStar.hint_lower_bound`), the same field. It uses
        the second core: 1.12-1.17x less wall time per map_112 episode, 1.02-1.09x on
        procedural 640 x 480 to 2560 x 1920 scenes, at up to 9 % more CPU time (the two
        threads share the memory bandwidth; issue 13, stop 14: results/scale/background.txt
        in git history at 806b091). False where every core is busy anyway, as in a
        sweep with one worker per core.
    """

    corner_cutting: bool = False
    incremental: bool = False
    resume: bool = True
    background: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.corner_cutting, bool):
            raise PlanningError(
                f"corner_cutting must be True or False, got {self.corner_cutting!r}"
            )
        if not isinstance(self.incremental, bool):
            raise PlanningError(
                f"incremental must be True or False, got {self.incremental!r}"
            )
        if not isinstance(self.resume, bool):
            raise PlanningError(f"resume must be True or False, got {self.resume!r}")
        if not isinstance(self.background, bool):
            raise PlanningError(f"background must be True or False, got {self.background!r}")


class GridAStar(FollowerPlanner):
    """A* over the 8-connected grid of cell centres (Hart, Nilsson, Raphael 1968).

    Edge a->b costs ``r * d * (C[a] + C[b]) / 2``, ``d`` in {1, sqrt(2)}; the heuristic is
    the octile distance times the map's smallest cost, admissible and consistent, so the
    first expansion of the goal is optimal. Complete: NOT_FOUND means the goal cell is
    unreachable on the 8-connected graph.

    Parameters
    ----------
    corner_cutting : bool
        See :class:`GridAStarOptions`.
    incremental : bool
        See :class:`GridAStarOptions`.
    resume : bool
        See :class:`GridAStarOptions`.
    background : bool
        See :class:`GridAStarOptions`.
    """

    name = "grid_astar"
    options_class = GridAStarOptions
    capabilities = Capabilities(
        optimal=True, complete=True, deterministic=True, reuses_work=True
    )
    _MAX_FIELDS = 2

    def __init__(self, corner_cutting: bool = False, incremental: bool = False,
                 resume: bool = True, background: bool = True) -> None:
        self.options = GridAStarOptions(corner_cutting=corner_cutting,
                                        incremental=incremental, resume=resume,
                                        background=background)
        # Cached work is keyed by (cell, resolution): distances scale with the resolution,
        # so equal cost arrays at another resolution must not share them.
        # Maps are remembered as (cost array, its map's lineage): the lineage, when two
        # maps share one, names the few cells a comparison has to look at.
        # Cost-to-goal fields from hint_lower_bound: (base, (goal cell, r), field, job),
        # the field flat on the padded index astar reads: a Future while the job that
        # computes it runs in the background, None (LPA* planners) until a query needs
        # it; the job, until the field is known.
        self._fields: list[tuple[_Base, _Key, np.ndarray | Future | None,
                                 Callable[[], np.ndarray] | None]] = []
        # The last repairable hint's field, its shortest-path tree and the flood's
        # interleaved layout of its map and field (planners/_field_repair.py): (base,
        # key, field, tree, layout), the source of the next repair, which brings the
        # tree and the layout forward in place. Only the hint jobs touch it, one at a
        # time, in the order of the hints.
        self._tree_source: tuple[_Base, _Key, np.ndarray, np.ndarray, np.ndarray] | None = None
        self._pending: Future | None = None  # the last job submitted
        self._flood_scratch = np.empty(0)  # see _layout_buffer
        # A start-rooted shortest-path tree kept exact across decrease-only changes:
        # (base, (start cell, r), dist, parent).
        self._tree: tuple[_Base, _Key, np.ndarray, np.ndarray] | None = None
        # The cells whose cost fell in the tree's last repair ((K, 2), None after a
        # flood), and the last path answered from the tree: (the tree's dist array, goal
        # cell and the map's origin, the path's flat cells, their distances then, the
        # world path, its cost).
        # A repair that lowered none of those distances and changed none of those cells
        # left the path and its cost as they were (see _tree_answer).
        self._tree_changed: np.ndarray | None = None
        self._last_tree_path: tuple | None = None
        # The cells of that path, flat, as a mask over the map (set by
        # _remember_tree_path): "does a changed cell lie on it" per frame, in
        # O(changed cells) instead of a sort of both arrays.
        self._on_tree_path = np.zeros(0, dtype=bool)
        self._known: tuple[np.ndarray, float] | None = None  # see _known_cost
        # The last few query maps, to notice a decrease-only stream.
        self._recent: list[tuple[_Base, _Key]] = []
        # A* buffers for one grid shape (the padded border must match the shape): the
        # state of a resumable search (planners/_resume.py), which keeps the last search.
        self._workspace: tuple[tuple[int, int], tuple[np.ndarray, ...]] | None = None
        # What the kept search answered: (start, goal, r, h_cost), its heuristic field
        # (the same object for a resume), its cost.
        self._searched: tuple | None = None
        self._changed: np.ndarray | None = None  # see _refresh_padded
        # The map whose costs the workspace's padded cost holds: the next query related
        # to it by lineage updates only the cells where the two can differ.
        self._padded_of: _Base | None = None
        # A map and its exact number of open (finite-cost) cells, see _mostly_open.
        self._open_count: tuple[_Base, int] | None = None
        # Tree repair buffers, likewise.
        self._repair_ws: tuple[tuple[int, int], tuple[np.ndarray, ...]] | None = None
        # One LPA* instance (incremental option): (state, (start, goal, r, shape, lineage
        # kind), its heuristic field, the map it last answered). It serves one stream of
        # related maps across hints: a new hint brings a new heuristic and a re-keying.
        self._lpa: tuple | None = None
        # The start-rooted field of one hinted map: (its cost array, (start, r), field).
        self._start_of: tuple | None = None
        # The LPA* direction decided for a hinted map: (its cost array, backward?).
        self._direction: tuple | None = None
        #: How many hint fields were repaired from the last one instead of flooded.
        self.field_repairs = 0
        #: Seconds the hint fields took to compute (in the worker thread, or in the
        #: query that needed one), and seconds queries spent waiting for a field that
        #: was still being computed in the worker thread: with ``background``, the
        #: share of the fields' work that the frames did not hide.
        self.hint_field_s = 0.0
        self.hint_wait_s = 0.0

    def hint_lower_bound(self, grid: GridMap, goal: tuple[float, float]) -> None:
        """Compute the exact cost-to-goal on ``grid`` and keep it as an A* heuristic.

        Any later query map whose costs are elementwise >= ``grid``'s (checked on every
        query, so a wrong hint costs time, never optimality) then searches with a
        heuristic that is exact on ``grid``: far fewer expansions than the octile one
        when costs vary. The scout hints the map with every unknown cell at c_min, which
        bounds all its later optimistic and feasible maps from below.

        The field is computed by a whole-map flood or, when ``grid`` differs from the
        last hinted map only where cells were revealed (the scout's c_min hints), by
        repairing the last field where the revealed cells can change it
        (``planners/_field_repair.py``): the same field to the last bit. That starts
        now, in a worker thread (the kernels release the GIL), and a query that needs
        the field waits for it: the scout hints before a flight segment and re-plans
        some frames later, so the work runs beside the frames' on the other core. (With
        ``background=False``, or ``incremental``, whose LPA* queries need no field, it
        waits for a query that does.)
        """
        gi, gj = grid.free_cell_of(*goal, "goal")
        base, key = _base(grid), ((gi, gj), grid.resolution)
        # The jobs run in the order of the hints (one worker thread; or, without it,
        # when a query first needs the field), so each c_min repair starts from the
        # tree the one before it left (``_tree_source``).
        job = partial(self._field_of, base, key)
        field = None
        if self.options.background and not self.options.incremental:
            field = self._pending = _background().submit(job)
        self._fields.insert(0, (base, key, field, job))
        del self._fields[self._MAX_FIELDS :]

    def __getstate__(self) -> dict[str, Any]:
        # A copy (the scout deep-copies a given instance, sweeps pickle them) holds the
        # fields, not futures; once the last job is done (they run in order), none of
        # this planner's is running.
        if self._pending is not None:
            wait([self._pending])
        fields = [(b, k, f.result(), None) if isinstance(f, Future) else (b, k, f, j)
                  for b, k, f, j in self._fields]
        state = self.__dict__.copy()
        state["_fields"], state["_pending"] = fields, None
        state["_flood_scratch"] = np.empty(0)  # a working buffer, no state
        return state

    def _heuristic(self, grid: GridMap, goal_cell: tuple[int, int]) -> np.ndarray:
        for k, (base, cell, field, job) in enumerate(self._fields):
            if cell == (goal_cell, grid.resolution) and _dominates(grid, base):
                if field is None:
                    field = job()
                elif isinstance(field, Future):
                    t0 = time.perf_counter()
                    field = field.result()
                    self.hint_wait_s += time.perf_counter() - t0
                else:
                    return field
                self._fields[k] = (base, cell, field, None)
                return field
        return NO_FIELD

    # Repair a field only while it touches at most this fraction of the cells (a pure
    # speed knob: a repair and a flood give the same field). Measured on the scout's
    # c_min hints with the in-place repair (procedural 1280 x 960 scenes, seeds 2 and 3;
    # experiments/dev/bench_field_repair.py, results/scale/field_repair.txt), a repair
    # costs about 0.07 + 1.31 p floods when a fraction p of the field changes, so it
    # pays up to p = 0.71 (0.66 on seeds 0 and 1, held out:
    # results/scale/field_repair_heldout.txt). The cap counts the cells that lose their
    # distance, at least those that change, so it errs towards flooding; one that gives
    # up does so within its first pass over the lost cells. (0.4 was fitted to the
    # copying repair.)
    _MAX_REPAIR = 0.7

    def _field_of(self, base: _Base, key: _Key) -> np.ndarray:
        """The exact cost-to-goal field of the hinted map ``base``.

        Only maps that are pure views of their lineage (no ``extra`` cells: the scout's
        c_min hints, which change only where cells were revealed) are repaired
        (:meth:`_repaired_or_flooded`). The c_max hints lower a window that moves with
        every segment, which changes most of the field (measured: often above half of
        it), so they are flooded as before, without the cost of recording a tree.
        """
        t0 = time.perf_counter()
        (gi, gj), r = key
        if _floods_plainly(base):
            field = padded_cost_to_go_in(self._layout_buffer(base[0].shape), base[0], gi,
                                         gj, self.options.corner_cutting, r)
        else:
            field = self._repaired_or_flooded(base, key)
        self.hint_field_s += time.perf_counter() - t0  # one job at a time: one writer
        return field

    def _repaired_or_flooded(self, base: _Base, key: _Key) -> np.ndarray:
        """The field of the pure-view map ``base``: repaired from the last such field
        where the lineages name the few cells the two maps differ on and little of the
        field changes, else a fresh flood. Either way the field is the flood's bit for
        bit (see planners/_field_repair.py). Its tree is kept for the next one."""
        (gi, gj), r = key
        cost = base[0]
        cc = self.options.corner_cutting
        w = cost.shape[1]
        goal = (gi + 1) * (w + 2) + gj + 1  # on the padded index
        source, self._tree_source = self._tree_source, None  # a repair consumes its tree
        # A flood below writes its layout over the old one (that array is the source's
        # alone: no field is a view of it), or, the first time, into the plain floods'
        # buffer, which it takes over: once the scout proves with c_min hints it makes
        # no more c_max ones, and one whole-map buffer less is held.
        if source is not None:
            scratch = source[4]
        else:
            scratch, self._flood_scratch = self._flood_scratch, np.empty(0)
        if source is not None and source[1] == key and source[0][0].shape == cost.shape:
            (old, lineage), _, _, otree, layout = source
            cells = differing_cells(base[1], lineage)
            if cells is not None:
                flat_now, flat_then = cost.reshape(-1), old.reshape(-1)
                # Repeats are harmless to the repair (a cell is checked twice), and
                # removing them would cost more than the repair saves on small changes.
                cells = cells[flat_now[cells] != flat_then[cells]]
                i, j = np.divmod(cells, w)
                padded = (i + 1) * (w + 2) + j + 1
                if not (padded.size and goal in padded):  # the goal's cost changed: flood
                    # The old tree and layout are brought forward in place (the old
                    # field, which queries may still read, stays).
                    field = repair_field_in(layout, cost, otree, padded, goal, cc, r,
                                            int(self._MAX_REPAIR * cost.size))
                    if field.size:
                        self.field_repairs += 1
                        self._tree_source = (base, key, field, otree, layout)
                        return field
        field, tree, layout = flood_with_state(cost, gi, gj, cc, r, scratch)
        if field.size:
            self._tree_source = (base, key, field, tree, layout)
            return field
        return padded_cost_to_go(cost, gi, gj, cc, r)

    def _layout_buffer(self, shape: tuple[int, int]) -> np.ndarray:
        """The plain floods' working layout for maps of ``shape``, kept between hints
        (only the hint jobs use it, one at a time): a new whole-map array per flood
        costs its page faults every time."""
        n2 = 2 * (shape[0] + 2) * (shape[1] + 2)
        if self._flood_scratch.size != n2:
            self._flood_scratch = np.empty(0)  # free the old one first
            self._flood_scratch = np.empty(n2)
        return self._flood_scratch

    _MAX_CHANGED = 0.1  # a "small change": at most this fraction of cells fell

    def _decrease_only(self, base: _Base, grid: GridMap) -> np.ndarray | None:
        """Cells (K, 2), in row-major order, where ``grid``'s cost is below ``base``'s
        if no cell rose and few fell, else None.

        A large decrease (e.g. a map whose unknown cells are free, after one where they
        were blocked) improves almost every cell: a goal-directed A* is cheaper then."""
        old, cost = base[0], grid.cost
        if old.shape != cost.shape:
            return None
        limit = int(self._MAX_CHANGED * cost.size)
        if old is cost:
            return np.empty((0, 2), np.int64)
        cells = differing_cells(grid.lineage, base[1])
        if cells is None:  # unrelated maps: compare every cell
            changed = decreased_cells(old, cost, limit)
            return changed if changed.shape[1] == 2 else None
        now, before = cost.reshape(-1)[cells], old.reshape(-1)[cells]
        if (now > before).any():
            return None
        fell = sorted_unique(cells[now < before])  # sorted: a whole-map scan's order
        if fell.size > limit:
            return None
        return np.column_stack(np.divmod(fell, cost.shape[1]))

    _MAX_TREE_OPEN = 0.6  # build a tree only on maps with at most this fraction open

    def _from_tree(self, grid: GridMap, start_cell, goal_cell):
        """Answer from the start-rooted tree, repairing or building it when the query
        continues a decrease-only stream (the scout's feasible maps only gain cells)."""
        cost = grid.cost
        cc = self.options.corner_cutting
        key = (start_cell, grid.resolution)
        if self._tree is not None and self._tree[1] == key:
            base, _, dist, parent = self._tree
            changed = self._decrease_only(base, grid)
            if changed is not None:
                if self._repair_ws is None or self._repair_ws[0] != grid.shape:
                    self._repair_ws = (grid.shape, new_repair_workspace(*grid.shape))
                improved = repair_decrease(
                    cost, dist, parent, changed, cc, grid.resolution, self._repair_ws[1]
                )
                self._tree = (_base(grid), key, dist, parent)
                self._tree_changed = changed
                return dist, parent, {"search": "repair", "expansions": int(improved)}
        # Start a tree only where a flood is cheap: most cells blocked, as on the scout's
        # feasible maps (unknown = blocked). A decrease near the start of a mostly open
        # map improves every cell behind it, so there a fresh A* is cheaper than repair.
        earlier = [base for base, cell in self._recent if cell == key]
        if not earlier or self._mostly_open(grid):
            return None
        for base in earlier:
            if self._decrease_only(base, grid) is not None:
                dist, parent = flood_from(cost, *start_cell, cc, grid.resolution)
                self._tree = (_base(grid), key, dist, parent)
                self._tree_changed = None
                self._remember_tree_path(None)  # the old tree goes
                return dist, parent, {"search": "flood", "expansions": int(np.isfinite(dist).sum())}
        return None

    def _mostly_open(self, grid: GridMap) -> bool:
        """``mostly_open(grid.cost, _MAX_TREE_OPEN)`` from an exact count of the open
        cells, kept for the last map asked about and brought forward on the cells where
        a related map can differ (the scout asks this of every optimistic query)."""
        cost = grid.cost
        count = None
        if self._open_count is not None:
            (old, lineage), n_open = self._open_count
            if old is cost:
                count = n_open
            elif old.shape == cost.shape:
                cells = differing_cells(grid.lineage, lineage)
                if cells is not None and 4 * cells.size <= cost.size:
                    cells = sorted_unique(cells)
                    count = (n_open + int(np.isfinite(cost.reshape(-1)[cells]).sum())
                             - int(np.isfinite(old.reshape(-1)[cells]).sum()))
        if count is None:
            count = int(np.isfinite(cost).sum())
        self._open_count = (_base(grid), count)
        # count / size > fraction is exactly what mostly_open decides (it only stops
        # counting once the answer is certain).
        return count / cost.size > self._MAX_TREE_OPEN

    def support_cells(self, grid: GridMap, path: np.ndarray) -> np.ndarray:
        """The path's cells and, without corner cutting, the two cells beside every
        diagonal step: a diagonal is valid only while both are traversable."""
        cells = grid.world_to_cells(path)
        w = grid.shape[1]
        if self.options.corner_cutting:
            return sorted_unique(cells[:, 0] * w + cells[:, 1])
        return support_flat(cells, w)

    _DETOUR_MARGIN = 8  # cells of the path kept clear of the cut, and around the window
    _DETOUR_MAX_CELLS = 4096  # a larger window than this and 1/16 of the map: no repair

    def repair_path(self, grid: GridMap, path: np.ndarray) -> np.ndarray | None:
        """``path`` with its invalid stretch (the steps whose cells, or for a diagonal
        without corner cutting the two cells beside it, are blocked on ``grid``) replaced
        by the cheapest detour inside a window around it; None if there is none there.
        Valid on the 8-connected grid with this follower's corner rule, not optimal."""
        cells = grid.world_to_cells(path)
        if len(cells) < 2:
            return None
        trav = grid.traversable
        ok = trav[cells[:, 0], cells[:, 1]]
        bad = ~ok
        a, b = cells[:-1], cells[1:]
        diag = (a[:, 0] != b[:, 0]) & (a[:, 1] != b[:, 1])
        if not self.options.corner_cutting:
            side = ~(trav[a[:, 0], b[:, 1]] & trav[b[:, 0], a[:, 1]]) & diag
            bad[1:] |= side
        where = np.flatnonzero(bad)
        if where.size == 0:
            return path
        k = self._DETOUR_MARGIN
        lo, hi = max(int(where[0]) - k, 0), min(int(where[-1]) + k, len(cells) - 1)
        if not (ok[lo] and ok[hi]):
            return None
        seg = cells[lo : hi + 1]
        h, w = grid.shape
        i0, j0 = max(int(seg[:, 0].min()) - k, 0), max(int(seg[:, 1].min()) - k, 0)
        i1, j1 = min(int(seg[:, 0].max()) + k + 1, h), min(int(seg[:, 1].max()) + k + 1, w)
        if (i1 - i0) * (j1 - j0) > max(grid.cost.size // 16, self._DETOUR_MAX_CELLS):
            return None  # cuts far apart along the path: a re-plan costs less
        box = np.ascontiguousarray(grid.cost[i0:i1, j0:j1])
        finite = box[np.isfinite(box)]
        if finite.size == 0:
            return None
        total, local, _ = astar(box, int(cells[lo, 0]) - i0, int(cells[lo, 1]) - j0,
                                int(cells[hi, 0]) - i0, int(cells[hi, 1]) - j0,
                                self.options.corner_cutting, grid.resolution,
                                float(finite.min()), NO_FIELD, new_workspace_py(i1 - i0, j1 - j0))
        if not np.isfinite(total):
            return None
        local = local + (i0, j0)
        repaired = np.concatenate((cells[:lo], local, cells[hi + 1 :]))
        return grid.cells_to_world(repaired)

    def _plan(
        self, grid: GridMap, start: tuple[float, float], goal: tuple[float, float]
    ) -> tuple[np.ndarray | None, Mapping[str, Any]]:
        si, sj = grid.cell_of(*start)
        gi, gj = grid.cell_of(*goal)
        self._known = None
        tree = self._from_tree(grid, (si, sj), (gi, gj))
        self._recent.insert(0, (_base(grid), ((si, sj), grid.resolution)))
        del self._recent[3:]
        if tree is not None:
            dist, parent, info = tree
            if not np.isfinite(dist[gi, gj]):
                return None, {**info, "reason": "goal unreachable on the 8-connected grid"}
            info["graph_cost"] = float(dist[gi, gj])
            return self._tree_answer(grid, dist, parent, (si, sj), (gi, gj)), info
        if self.options.incremental:
            answer = self._lpa_plan(grid, (si, sj), (gi, gj))
            if answer is not None:
                return answer
        field = self._heuristic(grid, (gi, gj))
        # The octile heuristic needs the map's smallest cost (a whole-map pass); a field
        # does not.
        h_cost = grid.c_min if field.size == 0 else 0.0
        cost, cells, expansions, kept = self._astar(grid, (si, sj), (gi, gj), field, h_cost)
        info = {"expansions": expansions, "graph_cost": float(cost),
                "search": "astar", "heuristic": "field" if field.size else "octile",
                "resumed_pops": kept}
        if not np.isfinite(cost):
            return None, {**info, "reason": "goal unreachable on the 8-connected grid"}
        return grid.cells_to_world(cells), info

    def _tree_answer(self, grid: GridMap, dist: np.ndarray, parent: np.ndarray,
                     start_cell, goal_cell) -> np.ndarray:
        """The world path from the start-rooted tree to ``goal_cell``, and its cost for
        :meth:`_known_cost`.

        The scout asks for the feasible path at every frame that reveals a traversable
        cell, and most repairs improve cells far from the path. A repair sets a cell's
        parent only where it lowers the cell's distance, so if no cell of the last path
        got a lower distance, walking the parents gives that path again; if moreover
        none of its cells changed cost, ``path_cost`` (which reads only the costs of the
        cells a path runs through) gives its cost again. Then both are reused: the same
        bits as walking and integrating anew.
        """
        last = self._last_tree_path
        if (last is not None and last[0] is dist and last[1] == (goal_cell, grid.origin)
                and self._tree_changed is not None):
            _, _, cells, then, world, cost = last
            changed = self._tree_changed
            w = grid.shape[1]
            if (np.array_equal(dist.reshape(-1)[cells], then)
                    and not self._on_tree_path[changed[:, 0] * w + changed[:, 1]].any()):
                self._known = (world, cost)
                return world
        walked = walk_parents(parent, *start_cell, *goal_cell)
        world = grid.cells_to_world(walked)
        cells = walked[:, 0] * grid.shape[1] + walked[:, 1]
        cost = path_cost(grid, np.ascontiguousarray(world, dtype=np.float64))
        self._remember_tree_path((dist, (goal_cell, grid.origin), cells,
                                  dist.reshape(-1)[cells], world, cost))
        self._known = (world, cost)
        return world

    def _remember_tree_path(self, entry: tuple | None) -> None:
        """Make ``entry`` (or none) the last tree path (see :meth:`_tree_answer`), with
        ``_on_tree_path`` marking exactly its cells."""
        last = self._last_tree_path
        if last is not None:
            self._on_tree_path[last[2]] = False
        self._last_tree_path = entry
        if entry is not None:
            if self._on_tree_path.size != entry[0].size:
                self._on_tree_path = np.zeros(entry[0].size, dtype=bool)
            self._on_tree_path[entry[2]] = True

    def _known_cost(self, grid: GridMap, path: np.ndarray) -> float | None:
        known, self._known = self._known, None
        if known is not None and path is known[0]:
            return known[1]
        return None

    def _astar(self, grid: GridMap, start_cell, goal_cell, field: np.ndarray,
               h_cost: float) -> tuple[float, np.ndarray, int, int]:
        """A* on ``grid``; with ``resume``, continuing the kept search when it asked
        the same question (start, goal, heuristic) on a map related to this one by
        lineage. Returns (cost, path cells, expansions as a fresh A* counts them, pops
        kept from the last search)."""
        if self._workspace is None or self._workspace[0] != grid.shape:
            self._workspace = None  # free the old buffers before allocating new ones
            self._workspace = (grid.shape, new_resume_state(*grid.shape))
            self._padded_of = self._searched = None
        st = self._workspace[1]
        changed = None
        if self._refresh_padded(grid):
            fill_padded(st, grid.cost)
        else:
            changed = self._changed
        (si, sj), (gi, gj) = start_cell, goal_cell
        w = grid.shape[1]
        key = (start_cell, goal_cell, grid.resolution, h_cost)
        last = self._searched
        kept = 0
        if (self.options.resume and changed is not None and last is not None
                and last[0] == key and last[1] is field):
            k = divergence(st, changed, w)
            if k >= pops(st):  # no popped node sees a change: the same search
                total, kept = last[2], pops(st)
            else:
                kept = resume_restore(st, k)
                total = resume_search(grid.cost, gi, gj, self.options.corner_cutting,
                                      grid.resolution, h_cost, field, st)
        else:
            resume_clear(st)
            resume_start(st, si, sj, w)
            total = resume_search(grid.cost, gi, gj, self.options.corner_cutting,
                                  grid.resolution, h_cost, field, st)
        self._padded_of = _base(grid)
        self._searched = (key, field, total)
        if not np.isfinite(total):
            return np.inf, np.empty((0, 2), np.int64), pops(st), kept
        return total, resume_path(st, si, sj, gi, gj, w), pops(st), kept

    def _lpa_plan(self, grid: GridMap, start_cell, goal_cell):
        """Answer with the LPA* instance, repairing it on the cells where ``grid`` can
        differ from its last map, or starting one. None: leave this query to a fresh A*
        (no hint yet, a map of another stream, or a failed trace).

        The search is rooted at the end of the path far from where the map changes: a
        change near the root alters the distance of nearly every searched cell, one
        near the other end only those of the cells around it (D* Lite's reason to search
        from the goal). The scout's changes happen in the window of the last hint, so
        each hint decides: a window nearer the start, search backwards from the goal
        with the exact cost from the start on the hinted map as heuristic; nearer the
        goal, forwards with the hinted map's cost to the goal (A*'s field). Measured
        on the scout's maps, a repair against the wrong direction costs about a fresh
        search, one in the right direction a few percent of it. Both heuristics are
        lower bounds of the query maps that dominate the hint (checked per query, as for
        A*'s field); a new hint in the same direction re-keys the queue instead of
        starting over, a change of direction starts over.
        """
        hint = self._hint_for(grid, goal_cell)
        if hint is None:
            return None
        cc, r = self.options.corner_cutting, grid.resolution
        kind = None if grid.lineage is None else grid.lineage.kind
        lpa = self._lpa
        if (lpa is not None and lpa[1][:4] == (start_cell, goal_cell, r, grid.shape)
                and lpa[1][4] != kind and not self._mostly_open(grid)):
            # Another stream, mostly blocked: the feasible maps, which the tree and A*
            # serve well. The instance stays for its own stream; a mostly open one (the
            # c_min maps after the switch) takes it over.
            return None
        backward = self._backward(hint, start_cell, goal_cell, grid.shape[1])
        key = (start_cell, goal_cell, r, grid.shape, kind, backward)
        if backward:
            hfield = self._start_field(hint, start_cell, r)
        else:
            hfield = self._heuristic(grid, goal_cell)
        fresh = True
        if lpa is not None and lpa[1] == key:
            state, base = lpa[0], lpa[3]
            if base[0] is grid.cost:
                cells = np.empty(0, np.int64)
            else:
                cells = differing_cells(grid.lineage, base[1])
            if cells is not None and 4 * cells.size <= grid.cost.size:
                fresh = False
                if lpa[2] is not hfield:
                    lpa_rekey(state, hfield)
                lpa_change(state, grid.cost, cells, hfield, cc, r)
        if fresh:
            state = lpa[0] if lpa is not None and lpa[1][3] == grid.shape else None
            if state is None:
                self._lpa = None  # free the old buffers before allocating new ones
                state = new_lpa_state(*grid.shape)
            root, other = (goal_cell, start_cell) if backward else (start_cell, goal_cell)
            lpa_reset(state, grid.cost, *root, *other, hfield)
        total, cells, expansions, ok = lpa_search(state, hfield, grid.shape[1], cc, r)
        if not ok:
            self._lpa = None
            return None
        self._lpa = (state, key, hfield, _base(grid))
        info = {"expansions": int(expansions), "graph_cost": float(total), "search": "lpa",
                "heuristic": "start field" if backward else "field"}
        if not np.isfinite(total):
            return None, {**info, "reason": "goal unreachable on the 8-connected grid"}
        return grid.cells_to_world(cells[::-1] if backward else cells), info

    def _backward(self, hint: _Base, start_cell, goal_cell, w: int) -> bool:
        """Search from the goal (True) or from the start: from the end farther from the
        hint's window (its ``extra`` cells, the unknown cells set low), kept for hints
        without a window (the c_min map) and backwards before any window."""
        extra = np.empty(0, np.int64) if hint[1] is None else hint[1].extra
        kept = self._direction
        if kept is not None and (kept[0] is hint[0] or extra.size == 0):
            return kept[1]
        if extra.size == 0:
            backward = True
        else:
            i, j = np.divmod(extra, w)
            ci, cj = float(i.mean()), float(j.mean())
            to_start = (ci - start_cell[0]) ** 2 + (cj - start_cell[1]) ** 2
            to_goal = (ci - goal_cell[0]) ** 2 + (cj - goal_cell[1]) ** 2
            backward = to_start <= to_goal
        self._direction = (hint[0], backward)
        return backward

    def _hint_for(self, grid: GridMap, goal_cell) -> _Base | None:
        """The newest hinted map ``grid`` dominates, for this goal (as :meth:`_heuristic`)."""
        for base, cell, _, _ in self._fields:
            if cell == (goal_cell, grid.resolution) and _dominates(grid, base):
                return base
        return None

    def _start_field(self, hint: _Base, start_cell, r: float) -> np.ndarray:
        """Exact cost from ``start_cell`` on the hinted map ``hint``, kept per hint."""
        kept = self._start_of
        if kept is not None and kept[0] is hint[0] and kept[1] == (start_cell, r):
            return kept[2]
        field = padded_cost_to_go(hint[0], *start_cell, self.options.corner_cutting, r)
        self._start_of = (hint[0], (start_cell, r), field)
        return field

    def _refresh_padded(self, grid: GridMap) -> bool:
        """Bring the workspace's padded cost up to ``grid`` on the cells where it can
        differ from the last query map (kept in ``_changed`` for a resume); True if a
        whole copy is needed instead."""
        last = self._padded_of
        self._changed = None
        if last is None:
            return True
        if last[0] is grid.cost:
            self._changed = np.empty(0, np.int64)
            return False
        cells = differing_cells(grid.lineage, last[1])
        if cells is None or 4 * cells.size > grid.cost.size:
            return True
        update_padded(self._workspace[1], grid.cost, cells)
        self._changed = cells
        return False

    def __repr__(self) -> str:
        extra = ", incremental=True" if self.options.incremental else ""
        extra += "" if self.options.resume else ", resume=False"
        return f"GridAStar(corner_cutting={self.options.corner_cutting}{extra})"
