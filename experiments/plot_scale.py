"""Log-log plot of episode wall (and CPU) time against map cells from the JSON lines
``experiments/bench_scale.py`` saved.

    python experiments/plot_scale.py results/scale/auto_step.jsonl results/scale/auto_step.png
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("jsonl", help="bench_scale.py output")
    ap.add_argument("png", help="figure to write")
    a = ap.parse_args()
    path = Path(a.jsonl)
    if not path.is_file():
        print(f"plot_scale: {path} does not exist", file=sys.stderr)
        return 2
    recs = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    if not recs:
        print(f"plot_scale: {path} holds no runs", file=sys.stderr)
        return 2
    fig, ax = plt.subplots(figsize=(6, 4.5))
    styles = {"new": ("C0", "this code"), "ref": ("C3", "before (--ref)"),
              "step": ("C2", "this code, replan=step"),
              "hold": ("C1", "this code, replan=hold")}
    for code, (color, label) in styles.items():
        for budgeted in (False, True):
            # A budgeted run is the first part of its episode only: drawn hollow, so
            # that it is not read as a whole episode.
            rs = sorted((r for r in recs if r["code"] == code
                         and (r.get("budget") is not None) == budgeted),
                        key=lambda r: r["cells"])
            if not rs:
                continue
            cells = np.array([r["cells"] for r in rs])
            part = ""
            if budgeted:
                spans = sorted({format(r["budget"], "g") for r in rs})
                part = f" (first {'/'.join(spans)} s of flight)"
            ax.loglog(cells, [r["wall_s"] for r in rs], "o", color=color,
                      mfc="none" if budgeted else color, label=f"{label}: wall{part}")
            ax.loglog(cells, [r["cpu_s"] for r in rs], "x", color=color,
                      label=f"{label}: CPU{part}")
    # Guides through the smallest run of this code: time ~ cells and ~ cells^2.
    base = min((r for r in recs if r["code"] == "new"), key=lambda r: r["cells"], default=None)
    if base is not None:
        x = np.array([base["cells"], max(r["cells"] for r in recs)])
        for k, ls in ((1, ":"), (2, "--")):
            ax.loglog(x, base["wall_s"] * (x / x[0]) ** k, ls, color="grey", lw=0.8,
                      label=f"~ cells^{k}")
    ax.set_xlabel("map cells")
    ax.set_ylabel("episode time, s (shared, loaded machine)")
    ax.set_title("path_aware + grid_astar on mars:1, 0.5 m/cell")
    ax.legend(fontsize=7)
    ax.grid(True, which="both", lw=0.3)
    fig.tight_layout()
    Path(a.png).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(a.png, dpi=120)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
