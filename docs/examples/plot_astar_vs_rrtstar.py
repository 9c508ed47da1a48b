"""
A* against RRT*: two followers on one map
==========================================

A *follower* is the rover's planner: given a map of cost per cell, a start and a goal
(world metres), it returns a path and its cost. Every follower's cost is the same line
integral of the cost map along its path (:func:`scoutplan.path_cost`), so costs compare
across planners.

Grid A* (``grid_astar``) is exact on the 8-connected grid; ``rrtstar`` samples the
continuum, so its any-angle path can be a little cheaper than the grid optimum (by at
most a factor 1/1.0824), or dearer when it has few samples.
"""

# %%
# A small procedural scene, built in (no download): 96 x 72 cells of 2 m.
import matplotlib.pyplot as plt
import numpy as np

import scoutplan as sp

scene = sp.load_scene("mars:1?size=96x72&resolution=2")
grid = scene.grid
print(grid.shape, grid.resolution, scene.start, scene.goal)

# %%
# Plan with both followers on the fully known map. ``rrtstar`` takes a sample budget
# (``iterations``) and a seed, so one seed gives one path on any machine.
astar = sp.make_follower("grid_astar").plan(grid, scene.start, scene.goal)
rrt = sp.make_follower("rrtstar", iterations=3000, seed=0).plan(grid, scene.start, scene.goal)
for name, r in (("grid_astar", astar), ("rrtstar", rrt)):
    # plan() scores every path with path_cost, whatever the follower
    assert r.cost == sp.path_cost(grid, r.path)
    print(f"{name:10s} {r.status.name}: cost {r.cost:.0f}, {len(r.path)} vertices")

# %%
# Draw both paths over the cost map (obstacles dark). Row ``i`` of the grid is ``y``:
# ``origin="lower"`` puts row 0 at the bottom, as in world coordinates.
xmin, ymin, xmax, ymax = grid.bounds
cost = np.where(grid.traversable, grid.cost, np.nan)
cmap = plt.get_cmap("RdYlGn_r").with_extremes(bad="#1b1b1b")
fig, ax = plt.subplots(figsize=(7, 5.5))
im = ax.imshow(cost, origin="lower", extent=(xmin, xmax, ymin, ymax), cmap=cmap,
               interpolation="nearest")
ax.plot(*astar.path.T, color="black", lw=2, label=f"grid A*  {astar.cost:.0f}")
ax.plot(*rrt.path.T, color="#1f5fbf", lw=2, ls="--", label=f"RRT*  {rrt.cost:.0f}")
ax.plot(*scene.start, "D", color="white", mec="black", ms=8)
ax.plot(*scene.goal, "X", color="white", mec="black", ms=10)
ax.set(xlabel="x [m]", ylabel="y [m]", title="grid A* vs RRT* (3000 samples)")
ax.legend(loc="upper left")
fig.colorbar(im, ax=ax, label="follower cost $C_F$", fraction=0.035)
plt.show()
