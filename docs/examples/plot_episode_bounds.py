"""
An episode and its bounds
=========================

One scouting episode: the scout flies over unknown terrain, and at every camera frame
the follower plans on two maps built from what has been seen:

* the **optimistic** map (unknown cells at the lowest possible cost ``c_min``; at the
  start ``c_max``): its path cost is a **lower bound** (LB) on the true optimum;
* the **feasible** map (unknown cells blocked): its path cost is an **upper bound** (UB),
  a path the rover can drive now.

The episode ends with a verdict: **OPTIMAL** when the optimistic path lies entirely in
explored space (then LB = UB: no unseen cell can hold a cheaper path), or
**INFEASIBLE** when start and goal are disconnected even on the optimistic map.
"""

# %%
import json
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import scoutplan as sp

TERRAIN = plt.get_cmap("RdYlGn_r").with_extremes(bad="#1b1b1b")  # obstacles dark

scene = sp.load_scene("mars:1?size=96x72&resolution=2")
res = sp.scout(scene, method="path_aware", follower="grid_astar", seed=0)
print(res.status.name, f"tau_first {res.tau_first} s, tau_opt {res.tau_opt} s, "
      f"tau_term {res.tau_term} s, coverage {res.coverage:.0%}")
print("follower cost", res.follower_cost, "== optimum", res.optimal_cost)

# %%
# ``res.history`` has one entry per update of the follower side: scout time ``t``,
# ``coverage``, ``ub``, ``lb`` and ``mode``. UB is infinite until the first feasible path
# (``tau_first``); it reaches the optimum at ``tau_opt``; LB meets it at ``tau_term``.
t = np.array([h["t"] for h in res.history])
ub = np.array([h["ub"] for h in res.history], dtype=float)
lb = np.array([h["lb"] for h in res.history], dtype=float)

grid = scene.grid
xmin, ymin, xmax, ymax = grid.bounds
fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2), width_ratios=(1.2, 1))
a.imshow(np.where(grid.traversable, grid.cost, np.nan), origin="lower",
         extent=(xmin, xmax, ymin, ymax), cmap=TERRAIN, interpolation="nearest")
a.plot(res.scout_path[:, 1], res.scout_path[:, 2], color="#1f5fbf", lw=1, label="scout")
a.plot(*res.optimistic_path.T, color="#d633d6", ls="--", lw=1.5, label="optimistic")
a.plot(*res.follower_path.T, color="black", lw=2, label="feasible (final)")
a.set(xlabel="x [m]", ylabel="y [m]", title=f"{res.status.name} at {res.tau_term} s")
a.legend(loc="upper left", fontsize=8)

b.step(t, ub, where="post", color="black", label="UB (feasible path)")
b.step(t, lb, where="post", color="#d633d6", label="LB (optimistic path)")
for name, v, ls in (("τ1", res.tau_first, ":"), ("τ*", res.tau_opt, "--"),
                    ("τ∞", res.tau_term, "-")):
    b.axvline(v, color="grey", ls=ls, lw=1)
    b.annotate(name, (v, 1.0), xycoords=("data", "axes fraction"), ha="center",
               va="bottom")
finite = ub[np.isfinite(ub)]
b.set_ylim(0.9 * lb[lb > 0].min(), 1.1 * finite.max())
b.set(xlabel="scout time [s]", ylabel="path cost")
b.legend(loc="lower right", fontsize=8)
plt.show()

# %%
# Save and plot from Python: ``res.save`` writes the JSON record ``scoutplan run --out``
# writes (infinite costs as ``"inf"``, never-reached times as ``null``), ``res.plot`` the
# picture of ``scoutplan run --plot``; ``scoutplan plot``, ``animate`` and ``export``
# read the file.
folder = Path(tempfile.mkdtemp())
saved = res.save(folder / "episode.json")
res.plot(folder / "episode.png")
record = json.loads(saved.read_text())
print({k: record[k] for k in ("scene", "method", "follower", "status", "tau_first",
                              "tau_opt", "tau_term", "reproducible")})
