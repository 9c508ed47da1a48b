"""
A small sweep and its figures
=============================

A sweep runs every scene x method x follower x seed of a YAML config into a result
folder, one JSON record per run; re-running the same command resumes. Here: two methods
and two seeds on one tiny scene, into a temporary folder, then the figures that
``scoutplan plot DIR`` draws and the records as :func:`scoutplan.load_runs` reads them.

From the command line the same is ``scoutplan sweep tiny.yaml --out DIR --jobs 1`` with
this ``tiny.yaml``, then ``scoutplan plot DIR``:

.. code-block:: yaml

    scenes: ["mars:1?size=96x72&resolution=2"]
    methods: [path_aware, exploration]   # a list, or a mapping id -> {plugin: ..., options}
    followers:                           # required, and a mapping: instance id -> plugin
      astar: {plugin: grid_astar}
    seeds: [0, 1]
"""

# %%
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

import scoutplan as sp
from scoutplan.pictures.plotting import plot_results

# The config as a dict: the keys of a sweep YAML file (``sp.run_sweep`` takes either).
config = {
    "scenes": ["mars:1?size=96x72&resolution=2"],
    "methods": ["path_aware", "exploration"],      # a list, or a mapping id -> options
    "followers": {"astar": {"plugin": "grid_astar"}},  # required, and a mapping
    "seeds": [0, 1],
}
out = Path(tempfile.mkdtemp()) / "tiny"
summary = sp.run_sweep(config, out, jobs=1, progress=print)
print(summary.done, "runs done,", len(summary.failed), "failed")

# %%
# The records: one dict per run, with the contract's fields (see the contract page).
runs = sp.load_runs(out)
for r in sorted(runs, key=lambda r: (r["method"], r["seed"])):
    print(f"{r['method']:12s} seed {r['seed']}: {r['status']}, tau_term {r['tau_term']} s, "
          f"coverage {r['coverage']:.0%}")

# %%
# ``plot_results`` (what ``scoutplan plot`` runs) writes ``cost_ratio.png``,
# ``coverage.png``, ``taus.png`` and ``summary.md`` into ``DIR/figures``.
written = plot_results(out)
print([p.name for p in written])
fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), layout="constrained")
for ax, name in zip(axes, ("cost_ratio.png", "taus.png"), strict=True):
    ax.imshow(plt.imread(out / "figures" / name))
    ax.set_axis_off()
plt.show()
