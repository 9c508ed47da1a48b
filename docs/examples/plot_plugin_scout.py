"""
A plug-in scout beside path_aware
=================================

A scout *method* is a :class:`scoutplan.ScoutPolicy`: at each decision point it is given
a read-only :class:`scoutplan.ScoutState` and returns the next flight target, world
``(x, y)``. The episode flies straight there with the camera on and updates the
follower side frame by frame. The verdict stays the follower side's, so whatever a
policy does, a verdict it reaches is right; a policy only decides how soon.

This one flies to the first unseen point along the rover's optimistic path, counted
from the start: a "look ahead of the rover" scout in a dozen lines.
"""

# %%
import matplotlib.pyplot as plt
import numpy as np

import scoutplan as sp

TERRAIN = plt.get_cmap("RdYlGn_r").with_extremes(bad="#1b1b1b")  # obstacles dark


class AlongPath(sp.ScoutPolicy):
    """Fly to the first unexplored point of the optimistic path, else to any unseen cell."""

    def next_target(self, state):
        path = state.optimistic_path
        if path is not None:
            for x, y in path:
                if not state.explored[state.world_to_cell(x, y)]:
                    return float(x), float(y)
        i, j = np.nonzero(~state.explored)  # the path is seen: look anywhere unseen
        return state.cell_to_world(int(i[0]), int(j[0])) if len(i) else state.goal


# %%
# ``sp.scout`` takes a method by name, import path (``package.module:Name``) or as an
# instance. Both runs use the same scene, follower and seed.
scene = sp.load_scene("mars:1?size=96x72&resolution=2")
runs = {"path_aware": sp.scout(scene, method="path_aware", seed=0),
        "AlongPath": sp.scout(scene, method=AlongPath(), seed=0)}
for name, r in runs.items():
    print(f"{name:10s} {r.status.name}: tau_first {r.tau_first} s, tau_opt {r.tau_opt} s, "
          f"tau_term {r.tau_term} s, coverage {r.coverage:.0%}, cost {r.follower_cost:.0f}")
# both reach the same verdict and the same optimal cost: the verdict is the follower's
assert runs["AlongPath"].follower_cost == runs["path_aware"].follower_cost

# %%
# Their flights over the terrain.
grid = scene.grid
xmin, ymin, xmax, ymax = grid.bounds
fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
for ax, (name, r) in zip(axes, runs.items(), strict=True):
    ax.imshow(np.where(grid.traversable, grid.cost, np.nan), origin="lower",
              extent=(xmin, xmax, ymin, ymax), cmap=TERRAIN, interpolation="nearest")
    ax.plot(r.scout_path[:, 1], r.scout_path[:, 2], color="#1f5fbf", lw=1)
    ax.plot(*r.follower_path.T, color="black", lw=2)
    ax.set(title=f"{name}: τ∞ {r.tau_term} s, coverage {r.coverage:.0%}", xlabel="x [m]")
axes[0].set_ylabel("y [m]")
plt.show()

# %%
# From the command line, a policy in an importable module runs by its import path,
# e.g. ``PYTHONPATH=examples scoutplan run --method nearest_scout:NearestOnPath --out
# run.json`` (the repository's ``examples/nearest_scout.py``); an installed package
# registers one under the entry-point group ``scoutplan.methods``.
