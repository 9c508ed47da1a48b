"""Grid A*: the exact 8-connected optimum between cell centres."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from scoutplan.errors import PlanningError
from scoutplan.followers import Capabilities, FollowerPlanner
from scoutplan.maps import GridMap, Lineage, differing_cells

from ._grid_search import (
    NO_FIELD,
    astar,
    decreased_cells,
    dominates,
    flood_from,
    new_repair_workspace,
    new_workspace,
    padded_cost_to_go,
    repair_decrease,
    update_padded,
    walk_parents,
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


@dataclass(frozen=True)
class GridAStarOptions:
    """Options of :class:`GridAStar`.

    Attributes
    ----------
    corner_cutting : bool
        Allow a diagonal step past a blocked orthogonal neighbour. Default False: a
        diagonal needs both orthogonal neighbours traversable (the MovingAI rule).
    """

    corner_cutting: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.corner_cutting, bool):
            raise PlanningError(
                f"corner_cutting must be True or False, got {self.corner_cutting!r}"
            )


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
    """

    name = "grid_astar"
    options_class = GridAStarOptions
    capabilities = Capabilities(
        optimal=True, complete=True, deterministic=True, reuses_work=True
    )
    _MAX_FIELDS = 2

    def __init__(self, corner_cutting: bool = False) -> None:
        self.options = GridAStarOptions(corner_cutting=corner_cutting)
        # Cached work is keyed by (cell, resolution): distances scale with the resolution,
        # so equal cost arrays at another resolution must not share them.
        # Maps are remembered as (cost array, its map's lineage): the lineage, when two
        # maps share one, names the few cells a comparison has to look at.
        # Cost-to-goal fields from hint_lower_bound: (base, (goal cell, r), field), the
        # field flat on the padded index astar reads.
        self._fields: list[tuple[_Base, _Key, np.ndarray]] = []
        # A start-rooted shortest-path tree kept exact across decrease-only changes:
        # (base, (start cell, r), dist, parent).
        self._tree: tuple[_Base, _Key, np.ndarray, np.ndarray] | None = None
        # The last few query maps, to notice a decrease-only stream.
        self._recent: list[tuple[_Base, _Key]] = []
        # A* buffers for one grid shape (the padded border must match the shape).
        self._workspace: tuple[tuple[int, int], tuple[np.ndarray, ...]] | None = None
        # The map whose costs the workspace's padded cost holds: the next query related
        # to it by lineage updates only the cells where the two can differ.
        self._padded_of: _Base | None = None
        # A map and its exact number of open (finite-cost) cells, see _mostly_open.
        self._open_count: tuple[_Base, int] | None = None
        # Tree repair buffers, likewise.
        self._repair_ws: tuple[tuple[int, int], tuple[np.ndarray, ...]] | None = None

    def hint_lower_bound(self, grid: GridMap, goal: tuple[float, float]) -> None:
        """Compute the exact cost-to-goal on ``grid`` and keep it as an A* heuristic.

        Any later query map whose costs are elementwise >= ``grid``'s (checked on every
        query, so a wrong hint costs time, never optimality) then searches with a
        heuristic that is exact on ``grid``: far fewer expansions than the octile one
        when costs vary. The scout hints the map with every unknown cell at c_min, which
        bounds all its later optimistic and feasible maps from below.
        """
        gi, gj = grid.free_cell_of(*goal, "goal")
        field = padded_cost_to_go(
            grid.cost, gi, gj, self.options.corner_cutting, grid.resolution
        )
        self._fields.insert(0, (_base(grid), ((gi, gj), grid.resolution), field))
        del self._fields[self._MAX_FIELDS :]

    def _heuristic(self, grid: GridMap, goal_cell: tuple[int, int]) -> np.ndarray:
        for base, cell, field in self._fields:
            if cell == (goal_cell, grid.resolution) and _dominates(grid, base):
                return field
        return NO_FIELD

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
        fell = np.unique(cells[now < before])  # sorted: a whole-map scan's order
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
                    cells = np.unique(cells)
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
        h, w = grid.shape
        flat = cells[:, 0] * w + cells[:, 1]
        if not self.options.corner_cutting and len(cells) > 1:
            a, b = cells[:-1], cells[1:]
            diag = (a[:, 0] != b[:, 0]) & (a[:, 1] != b[:, 1])
            a, b = a[diag], b[diag]
            flat = np.concatenate(
                (flat, a[:, 0] * w + b[:, 1], b[:, 0] * w + a[:, 1])
            )
        return np.unique(flat)

    def _plan(
        self, grid: GridMap, start: tuple[float, float], goal: tuple[float, float]
    ) -> tuple[np.ndarray | None, Mapping[str, Any]]:
        si, sj = grid.cell_of(*start)
        gi, gj = grid.cell_of(*goal)
        tree = self._from_tree(grid, (si, sj), (gi, gj))
        self._recent.insert(0, (_base(grid), ((si, sj), grid.resolution)))
        del self._recent[3:]
        if tree is not None:
            dist, parent, info = tree
            if not np.isfinite(dist[gi, gj]):
                return None, {**info, "reason": "goal unreachable on the 8-connected grid"}
            info["graph_cost"] = float(dist[gi, gj])
            return grid.cells_to_world(walk_parents(parent, si, sj, gi, gj)), info
        field = self._heuristic(grid, (gi, gj))
        if self._workspace is None or self._workspace[0] != grid.shape:
            self._workspace = (grid.shape, new_workspace(*grid.shape))
            self._padded_of = None
        fill = self._refresh_padded(grid)
        # The octile heuristic needs the map's smallest cost (a whole-map pass); a field
        # does not.
        h_cost = grid.c_min if field.size == 0 else 0.0
        cost, cells, expansions = astar(
            grid.cost, si, sj, gi, gj, self.options.corner_cutting, grid.resolution,
            h_cost, field, self._workspace[1], fill,
        )
        self._padded_of = _base(grid)
        info = {"expansions": int(expansions), "graph_cost": float(cost),
                "search": "astar", "heuristic": "field" if field.size else "octile"}
        if not np.isfinite(cost):
            return None, {**info, "reason": "goal unreachable on the 8-connected grid"}
        return grid.cells_to_world(cells), info

    def _refresh_padded(self, grid: GridMap) -> bool:
        """Bring the workspace's padded cost up to ``grid`` on the cells where it can
        differ from the last query map; True if a whole copy is needed instead."""
        last = self._padded_of
        if last is None:
            return True
        if last[0] is grid.cost:
            return False
        cells = differing_cells(grid.lineage, last[1])
        if cells is None or 4 * cells.size > grid.cost.size:
            return True
        update_padded(self._workspace[1], grid.cost, cells)
        return False

    def __repr__(self) -> str:
        return f"GridAStar(corner_cutting={self.options.corner_cutting})"
