"""Why some scouts end the proof sooner: the cells that still undercut the optimum.

Runs one episode per method on a scene (saved as JSON with arrays; by default
path-aware, proof-aware and the lawnmower; ``--reuse`` takes the saved ones instead),
then, from the saved results only, draws for
each the explored ground and the threat set (unexplored cells whose bound through them,
start- and goal-rooted cost-to-go on the c_min optimistic map, is below the optimum) at
two moments: the method's own tau* (the optimum found), and the moment the first of them
ends its proof. Everything red must still be explored or have its bound raised before
the proof ends.

    python experiments/plot_proof.py --scene "mars:3" --seed 0 --out results/proof
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

import scoutplan as sp
from scoutplan.core.knowledge import PartialMap
from scoutplan.pictures.plotting import explored_mask
from scoutplan.scout.proof import BoundFields, threat_set

HERE = Path(__file__).resolve().parent
METHODS = ("path_aware", "proof_aware", "lawnmower")


def threat_at(run: dict, scene: sp.Scene, t: float) -> tuple[np.ndarray, np.ndarray]:
    """Explored mask and threat set (UB = the optimum) at scout time ``t``."""
    early = {**run, "frames": [f for f in run["frames"] if f[0] <= t + 1e-9]}
    seen = explored_mask(early, scene.grid)
    p = PartialMap(scene.grid)
    p.explored[...] = seen  # a view for the fields only (never planned on)
    p.log.append(np.flatnonzero(seen))
    g = scene.grid
    fields = BoundFields(g.cell_of(*scene.start), g.cell_of(*scene.goal), block=1)
    b = fields.bound(p, float(run["config"]["c_min"]))
    return seen, threat_set(b, seen, float(run["optimal_cost"]))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default="mars:3")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--maps-dir", default=str(HERE.parent.parent / "shared" / "data"
                                              / "scouting-ipp-maps"))
    ap.add_argument("--out", default="results/proof")
    ap.add_argument("--methods", nargs="+", default=list(METHODS))
    ap.add_argument("--reuse", action="store_true",
                    help="draw from the episodes already saved in --out instead of running "
                         "them again (they may come from older code)")
    a = ap.parse_args(argv)
    unknown = sorted(set(a.methods) - set(sp.list_methods()))
    if unknown:
        print(f"error: unknown method {unknown[0]!r} (known: {', '.join(sp.list_methods())})",
              file=sys.stderr)
        return 2
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    scene = sp.load_scene(a.scene, maps_dir=a.maps_dir)
    runs = {}
    for m in a.methods:
        path = out / f"episode_{m}.json"
        if not (a.reuse and path.is_file()):
            res = sp.scout(scene, method=m, seed=a.seed)
            path.write_text(json.dumps(res.to_dict()))
        runs[m] = json.loads(path.read_text())

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    g = scene.grid
    x0, y0, x1, y1 = g.bounds
    # Two moments: each method's tau* (the optimum found), and a time common to all: the
    # first tau_inf (one scout has proved the optimum; how much is left for the others).
    t_end = min(float(r["tau_term"]) for r in runs.values())
    n = len(a.methods)
    fig, axes = plt.subplots(2, n, figsize=(6 * n, 9.4), constrained_layout=True,
                             squeeze=False)
    lines = []
    for col, m in enumerate(a.methods):
        run = runs[m]
        t_opt = float(run["tau_opt"])
        for row, (t, what) in enumerate([(t_opt, "τ*"), (t_end, "the first τ∞")]):
            ax = axes[row, col]
            seen, threat = threat_at(run, scene, t)
            img = np.full(g.shape + (3,), 0.35)
            img[seen] = 0.85
            img[seen & ~g.traversable] = 0.55
            img[threat] = (0.85, 0.15, 0.15)
            ax.imshow(img, origin="lower", extent=(x0, x1, y0, y1), interpolation="nearest")
            sp_ = np.asarray(run["scout_path"])
            k = sp_[:, 0] <= t
            ax.plot(sp_[k, 1], sp_[k, 2], color="tab:blue", lw=1.0, label="scout so far")
            fp = np.asarray(run["follower_path"])
            ax.plot(fp[:, 0], fp[:, 1], color="gold", lw=1.5, label="optimal path")
            share = float(threat.mean())
            ax.set_title(f"{m} at {what} (t = {t:.0f} s): {100 * share:.0f} % of the map "
                         f"still undercuts the optimum\nτ* = {t_opt:.0f} s, τ∞ = "
                         f"{run['tau_term']:.0f} s, coverage at τ∞ "
                         f"{100 * run['coverage']:.0f} %", fontsize=9)
            ax.set_xticks([])
            ax.set_yticks([])
            lines.append(f"{m}: t={t:.1f} s ({what}) threat={share:.3f} tau*={t_opt:.1f} s "
                         f"tau_inf={run['tau_term']:.1f} s coverage={run['coverage']:.3f}")
    axes[0, 0].legend(loc="lower right", fontsize=7)
    fig.suptitle(f"{a.scene}, seed {a.seed}: grey = unexplored, light = explored, "
                 "red = unexplored and still able to hide a path cheaper than the optimum "
                 "(the proof ends when no red is left)", fontsize=9)
    fig.savefig(out / "threat.png", dpi=110)
    (out / "threat.txt").write_text(
        f"# python experiments/plot_proof.py {' '.join(argv or sys.argv[1:])}\n"
        + "\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
