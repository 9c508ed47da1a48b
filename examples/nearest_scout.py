"""Your own scout in 30 lines: fly to the nearest unseen cell of the rover's optimistic path.

Run it without installing anything (the folder of this file on PYTHONPATH):

    PYTHONPATH=examples scoutplan run --method nearest_scout:NearestOnPath --out run.json
"""

import numpy as np

import scoutplan as sp


class NearestOnPath(sp.ScoutPolicy):
    """Fly to the nearest unexplored cell of the optimistic path, else of the whole map."""

    def __init__(self, lead: float = 10.0):
        self.lead = lead  # metres to fly past the cell, so that it ends up mid-footprint

    def next_target(self, state):
        todo = _unseen_on(state.optimistic_path, state)
        if len(todo) == 0:  # the path is seen: look at any unseen cell
            i, j = np.nonzero(~state.explored)
            todo = np.column_stack(state.cell_to_world(i, j))
        pose = np.asarray(state.pose)
        d = np.hypot(*(todo - pose).T)
        p = todo[np.argmin(d)]
        p = p + (p - pose) / max(d.min(), 1e-9) * self.lead
        xmin, ymin, xmax, ymax = state.extent
        return float(np.clip(p[0], xmin, xmax)), float(np.clip(p[1], ymin, ymax))


def _unseen_on(path, state):
    """The points of ``path`` whose cells are not explored yet ((0, 2) if none)."""
    if path is None:
        return np.empty((0, 2))
    seen = [state.explored[state.world_to_cell(x, y)] for x, y in path]
    return path[~np.asarray(seen, dtype=bool)]
