"""Figures and tables from saved results only (run JSON files and result folders).

Nothing here runs an episode: :func:`plot_episode` draws one run's JSON over its scene,
:func:`plot_results` draws the paper's figures (Q_F(t)/Q_F*, coverage over scout time,
tau comparisons) and writes a markdown table like the paper's Table I.
"""

from __future__ import annotations

import math
import os
from collections import defaultdict
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

from scoutplan.runs.results_io import atomic_output

# Figures are made with matplotlib.figure.Figure, not pyplot: they render with Agg
# straight to files, leave the user's backend and pyplot state alone, and are safe to
# build from several threads.

__all__ = [
    "explored_mask",
    "group_runs",
    "plot_episode",
    "plot_results",
    "summary_table",
]

_TAUS = (("tau_first", "τ1"), ("tau_opt", "τ*"), ("tau_term", "τ∞"))
_METHOD_ORDER = ("path_aware", "cost_aware", "frontier_cost", "goal_aware", "exploration")


def _num(v: Any) -> float | None:
    """A JSON number, ``"inf"`` or null as a float (or None)."""
    if v is None:
        return None
    if isinstance(v, str):
        try:
            return float(v)
        except ValueError:
            return None
    return float(v)


def _save(fig: Any, path: str | os.PathLike[str], dpi: int = 120) -> Path:
    """Save ``fig`` atomically (see :func:`~scoutplan.runs.results_io.atomic_output`)."""
    target = Path(path)
    with atomic_output(target, keep_suffix=True) as tmp:
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight",
                    format=target.suffix[1:].lower() or "png")
    return target


# -- one episode ------------------------------------------------------------------------
def explored_mask(result: Mapping[str, Any], grid: Any) -> np.ndarray:
    """Cells seen by the scout, rebuilt from ``frames`` and ``config["footprint_m"]``.

    A cell counts as seen when its centre lies in the axis-aligned square footprint of
    some frame (the sensor's rule, see ``scoutplan.scout.sensor.Camera.window``).

    Parameters
    ----------
    result : mapping
        A run's JSON (needs ``frames`` as (t, x, y) rows; footprint default 40 m).
    grid : GridMap
        The scene's map.
    """
    h, w = grid.shape
    mask = np.zeros((h, w), dtype=bool)
    frames = np.asarray(result.get("frames") or [], dtype=np.float64).reshape(-1, 3)
    half = 0.5 * float((result.get("config") or {}).get("footprint_m", 40.0))
    ox, oy = grid.origin
    r = grid.resolution
    for _, x, y in frames:
        j0 = max(math.ceil((x - half - ox) / r - 0.5), 0)
        j1 = min(math.floor((x + half - ox) / r - 0.5) + 1, w)
        i0 = max(math.ceil((y - half - oy) / r - 0.5), 0)
        i1 = min(math.floor((y + half - oy) / r - 0.5) + 1, h)
        if i1 > i0 and j1 > j0:
            mask[i0:i1, j0:j1] = True
    return mask


def _fmt(v: Any, unit: str = "s") -> str:
    x = _num(v)
    return "–" if x is None else f"{x:.0f}{unit}"


def plot_episode(result: Mapping[str, Any], scene: Any, out_png: str | os.PathLike[str],
                 *, title: str | None = None) -> Path:
    """Draw one episode over its scene and save it as a PNG.

    Shows the follower cost (red = high, green = low; obstacles dark), the unexplored
    area shaded, the scout's flight, the final optimistic path (dashed), the final
    feasible path (solid), start (diamond) and goal (cross), and a title with status,
    the three taus and the coverage.

    Parameters
    ----------
    result : mapping
        A run's JSON (``EpisodeResult.to_dict()``), with arrays.
    scene : Scene
        The scene the run was on (``scoutplan.scenes.load_scene(result["scene"])``).
    out_png : path
        Output file; its folder is created.
    title : str, optional
        Replaces the default first title line.

    Returns
    -------
    Path
        The written file.
    """
    grid = scene.grid
    xmin, ymin, xmax, ymax = grid.bounds
    extent = (xmin, xmax, ymin, ymax)
    fig = Figure(figsize=(9, 9 * (ymax - ymin) / max(xmax - xmin, 1e-9) + 1.0))
    ax = fig.subplots()
    cost = np.where(grid.traversable, grid.cost, np.nan)
    cmap = colormaps["RdYlGn_r"].with_extremes(bad="#1b1b1b")  # obstacles dark
    finite = cost[np.isfinite(cost)]
    vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    im = ax.imshow(cost, origin="lower", extent=extent, cmap=cmap, vmin=vmin,
                   vmax=max(vmax, vmin + 1e-9), interpolation="nearest")
    seen = explored_mask(result, grid)
    haze = np.zeros((*seen.shape, 4))
    haze[~seen] = (0.55, 0.55, 0.6, 0.7)
    ax.imshow(haze, origin="lower", extent=extent, interpolation="nearest")

    def line(key: str, cols: slice, **kw: Any) -> None:
        a = np.asarray(result.get(key) or [], dtype=np.float64)
        if a.ndim == 2 and a.shape[0] >= 2:
            ax.plot(a[:, cols][:, 0], a[:, cols][:, 1], **kw)

    line("scout_path", slice(1, 3), color="#1f5fbf", lw=1.0, alpha=0.9, label="scout flight")
    line("optimistic_path", slice(0, 2), color="#d633d6", lw=1.6, ls="--",
         label="optimistic path")
    line("follower_path", slice(0, 2), color="white", lw=3.2)
    line("follower_path", slice(0, 2), color="black", lw=1.8, label="feasible path")
    # Not clipped: start and goal often sit in a corner cell.
    ax.plot(*scene.start, marker="D", ms=9, color="white", mec="black", ls="none",
            label="start", clip_on=False, zorder=5)
    ax.plot(*scene.goal, marker="X", ms=11, color="white", mec="black", ls="none",
            label="goal", clip_on=False, zorder=5)
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    cov = _num(result.get("coverage"))
    preset = (result.get("config") or {}).get("preset")
    method = str(result.get("method", "?")) + (f" (preset {preset})" if preset else "")
    head = title or (f"{result.get('scene', scene.name)} · {method} · "
                     f"{result.get('follower_id', result.get('follower', '?'))} · "
                     f"seed {result.get('seed', '?')}")
    changed = _non_defaults(result)
    if changed:
        head = f"{head}\n{changed}"
    ax.set_title(f"{head}\n{result.get('status', '?')}: τ1 {_fmt(result.get('tau_first'))}, "
                 f"τ* {_fmt(_tau(result, 'tau_opt'))}, τ∞ {_fmt(result.get('tau_term'))}, "
                 f"coverage {'–' if cov is None else f'{cov:.0%}'}"
                 + (f" (reachable free space {rc:.0%})"
                    if (rc := _num(result.get("reachable_coverage"))) is not None else ""),
                 fontsize=10)
    ax.legend(loc="upper left", fontsize=8, framealpha=0.85)
    fig.colorbar(im, ax=ax, fraction=0.035, pad=0.02, label="follower cost $C_F$")
    return _save(fig, out_png)


def _non_defaults(result: Mapping[str, Any]) -> str:
    """"follower corner_cutting=True · scout v_max=8": the options of a run that differ
    from the defaults (its ``non_default_options``), so that two runs' titles differ
    when their settings do."""
    parts = []
    for who, opts in (result.get("non_default_options") or {}).items():
        if opts:
            parts.append(f"{who} " + ", ".join(f"{k}={v}" for k, v in sorted(opts.items())))
    return " · ".join(parts)


# -- result folders ---------------------------------------------------------------------
def _follower_of(run: Mapping[str, Any]) -> str:
    return str(run.get("follower_id") or run.get("follower") or "?")


def _method_key(m: str) -> tuple[int, str]:
    return (_METHOD_ORDER.index(m) if m in _METHOD_ORDER else len(_METHOD_ORDER), m)


def group_runs(runs: Iterable[Mapping[str, Any]], by: Sequence[str]
               ) -> dict[tuple[str, ...], list[Mapping[str, Any]]]:
    """Runs grouped by the given fields (``"scene"``, ``"method"``, ``"follower"``)."""
    groups: dict[tuple[str, ...], list[Mapping[str, Any]]] = defaultdict(list)
    for r in runs:
        key = tuple(_follower_of(r) if f == "follower" else str(r.get(f)) for f in by)
        groups[key].append(r)
    return dict(groups)


def _step(ts: np.ndarray, vs: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Right-continuous step function through (ts, vs) on ``grid``; NaN before ts[0]."""
    idx = np.searchsorted(ts, grid, side="right") - 1
    out = np.full(grid.shape, np.nan)
    ok = idx >= 0
    out[ok] = vs[idx[ok]]
    return out


def _curves(run: Mapping[str, Any], grid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Q_F(t)/Q_F*, coverage(t)) of one run on a time grid, held after its end."""
    hist = run.get("history") or []
    if not hist:
        nan = np.full(grid.shape, np.nan)
        return nan, nan
    ts = np.array([float(h["t"]) for h in hist])
    cov = np.array([float(h.get("coverage") or 0.0) for h in hist])
    opt = _num(run.get("optimal_cost"))
    ub = np.array([np.nan if _num(h.get("ub")) is None else _num(h.get("ub")) for h in hist],
                  dtype=np.float64)
    ratio = ub / opt if opt is not None and math.isfinite(opt) and opt > 0 else \
        np.full(ts.shape, np.nan)
    ratio[~np.isfinite(ratio)] = np.nan
    c = _step(ts, cov, grid)
    c[np.isnan(c)] = 0.0
    return _step(ts, ratio, grid), c


def _end_time(run: Mapping[str, Any]) -> float:
    for key in ("tau_term", "sim_time_s"):
        v = _num(run.get(key))
        if v is not None and math.isfinite(v):
            return v
    hist = run.get("history") or []
    return float(hist[-1]["t"]) if hist else 0.0


def _tau(run: Mapping[str, Any], key: str) -> float | None:
    """A tau of a run; τ* only where an optimum exists (an infeasible scene has none)."""
    if key == "tau_opt":
        opt = _num(run.get("optimal_cost"))
        if opt is None or not math.isfinite(opt):
            return None
    return _num(run.get(key))


def _mean_std(values: Sequence[float | None]) -> tuple[float, float, int]:
    xs = [float(v) for v in values if v is not None and math.isfinite(float(v))]
    if not xs:
        return math.nan, math.nan, 0
    a = np.array(xs)
    return float(a.mean()), float(a.std()), len(xs)


def _cell(values: Sequence[float | None], fmt: str = "{:.0f}") -> str:
    m, s, k = _mean_std(values)
    if k == 0:
        return "N/A"
    text = f"{fmt.format(m)} ± {fmt.format(s)}"
    return text if k == len(values) else f"{text} ({k}/{len(values)})"


def summary_table(runs: Sequence[Mapping[str, Any]], title: str = "") -> str:
    """A markdown table like the paper's Table I: mean ± std per method (and follower).

    Rows: τ1, τ*, τ∞ (scout seconds), coverage and free-space coverage (%), runs with
    each status. Failed sweep runs (``status: "FAILED"``) count in the status row only.
    A metric
    reached by only some runs shows ``(k/n)``; never reached: N/A.
    """
    cols = sorted(group_runs(runs, ("method", "follower")),
                  key=lambda k: (_method_key(k[0]), k[1]))
    everything = group_runs(runs, ("method", "follower"))
    groups = {c: [r for r in rs if r.get("status") != "FAILED"] for c, rs in everything.items()}
    several = len({f for _, f in cols}) > 1
    names = [f"{m} ({f})" if several else m for m, f in cols]
    lines = [f"### {title}", ""] if title else []
    lines.append("| metric | " + " | ".join(names) + " |")
    lines.append("|---|" + "---|" * len(cols))
    for key, label in _TAUS:
        lines.append(f"| {label} [s] | " + " | ".join(
            _cell([_tau(r, key) for r in groups[c]]) for c in cols) + " |")
    for key, label in (("coverage", "coverage"), ("free_coverage", "free-space coverage")):
        if not any(key in r for r in runs):
            continue  # results written before free_coverage existed
        lines.append(f"| {label} [%] | " + " | ".join(
            _cell([None if _num(r.get(key)) is None else 100 * _num(r.get(key))
                   for r in groups[c]]) for c in cols) + " |")
    lines.append("| status | " + " | ".join(
        ", ".join(f"{s} {n}" for s, n in
                  sorted(_count(r.get("status") for r in everything[c]).items()))
        for c in cols) + " |")
    return "\n".join(lines) + "\n"


def _count(items: Iterable[Any]) -> dict[str, int]:
    out: dict[str, int] = defaultdict(int)
    for i in items:
        out[str(i)] += 1
    return dict(out)


def _line_styles(keys: Sequence[tuple[str, str]]) -> dict[tuple[str, str], dict[str, Any]]:
    methods = sorted({m for m, _ in keys}, key=_method_key)
    followers = sorted({f for _, f in keys})
    colors = colormaps["tab10"]
    dashes = ["-", "--", ":", "-."]
    return {(m, f): {"color": colors(methods.index(m) % 10),
                     "ls": dashes[followers.index(f) % len(dashes)]} for m, f in keys}


def _plot_curves(runs: Sequence[Mapping[str, Any]], fig_dir: Path) -> list[Path]:
    scenes = sorted({str(r.get("scene")) for r in runs})
    keys = sorted(group_runs(runs, ("method", "follower")),
                  key=lambda k: (_method_key(k[0]), k[1]))
    styles = _line_styles(keys)
    several = len({f for _, f in keys}) > 1
    figs = {}
    for name in ("cost_ratio", "coverage"):
        fig = Figure(figsize=(5.5 * len(scenes), 4.2))
        figs[name] = (fig, fig.subplots(1, len(scenes), squeeze=False))
    for col, scene in enumerate(scenes):
        sub = [r for r in runs if str(r.get("scene")) == scene]
        tgrid = np.linspace(0.0, max((_end_time(r) for r in sub), default=1.0) or 1.0, 500)
        per = group_runs(sub, ("method", "follower"))
        for key in keys:
            if key not in per:
                continue
            ratios, covs = zip(*(_curves(r, tgrid) for r in per[key]), strict=True)
            label = f"{key[0]} ({key[1]})" if several else key[0]
            for name, data in (("cost_ratio", np.array(ratios)), ("coverage", np.array(covs))):
                ax = figs[name][1][0, col]
                defined = np.isfinite(data).any(axis=0)
                if not defined.any():
                    continue
                with np.errstate(invalid="ignore"), _quiet():
                    mean = np.nanmean(data, axis=0)
                    std = np.nanstd(data, axis=0)
                scale = 100.0 if name == "coverage" else 1.0
                ax.plot(tgrid[defined], scale * mean[defined], label=label, **styles[key])
                ax.fill_between(tgrid[defined], scale * (mean - std)[defined],
                                scale * (mean + std)[defined], alpha=0.15,
                                color=styles[key]["color"], lw=0)
        for name, ylabel in (("cost_ratio", "$Q_F(t) / Q_F^*$"), ("coverage", "coverage [%]")):
            ax = figs[name][1][0, col]
            ax.set_title(scene, fontsize=10)
            ax.set_xlabel("scout time t [s]")
            ax.set_ylabel(ylabel)
            ax.grid(alpha=0.3)
            if name == "cost_ratio":
                ax.axhline(1.0, color="0.4", lw=0.8)
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=8)
            else:  # e.g. an infeasible scene has no Q_F*
                ax.text(0.5, 0.5, "no data (no feasible path / no optimum)",
                        transform=ax.transAxes, ha="center", va="center", color="0.4")
    return [_save(fig, fig_dir / f"{name}.png") for name, (fig, _) in figs.items()]


class _quiet:
    """Silence NumPy's 'mean of empty slice' warnings where NaN is the intended answer."""

    def __enter__(self) -> None:
        import warnings

        self._w = warnings.catch_warnings()
        self._w.__enter__()
        warnings.simplefilter("ignore", RuntimeWarning)

    def __exit__(self, *exc: Any) -> None:
        self._w.__exit__(*exc)


def _plot_taus(runs: Sequence[Mapping[str, Any]], fig_dir: Path) -> Path:
    scenes = sorted({str(r.get("scene")) for r in runs})
    panels = scenes + (["all scenes"] if len(scenes) > 1 else [])
    keys = sorted(group_runs(runs, ("method", "follower")),
                  key=lambda k: (_method_key(k[0]), k[1]))
    several = len({f for _, f in keys}) > 1
    # At most three panels a row, and a constrained layout: each panel's rotated tick
    # labels and its y label get room of their own instead of running into the
    # neighbouring panel (issue 31).
    ncols = min(len(panels), _TAU_COLUMNS)
    nrows = -(-len(panels) // ncols)
    panel_w = max(3.4, 1.1 * len(keys))
    fig = Figure(figsize=(0.5 + panel_w * ncols, 4.0 * nrows + 0.6), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for ax in axes.flat[len(panels):]:
        ax.set_visible(False)
    width = 0.27
    for col, panel in enumerate(panels):
        ax = axes.flat[col]
        sub = runs if panel == "all scenes" else [r for r in runs if str(r.get("scene")) == panel]
        per = group_runs(sub, ("method", "follower"))
        x = np.arange(len(keys))
        for k, (field, label) in enumerate(_TAUS):
            stats = [_mean_std([_tau(r, field) for r in per.get(key, [])]) for key in keys]
            means = np.array([s[0] for s in stats])
            stds = np.array([s[1] for s in stats])
            ax.bar(x + (k - 1) * width, np.nan_to_num(means), width, yerr=np.nan_to_num(stds),
                   capsize=2, label=label, color=colormaps["viridis"](k / 2.5))
            for xi, (_m, _, n) in zip(x, stats, strict=True):
                if n == 0:  # never reached: say so instead of a zero-height bar
                    ax.text(xi + (k - 1) * width, 0, "N/A", rotation=90, ha="center",
                            va="bottom", fontsize=7)
        ax.set_xticks(x)
        ax.set_xticklabels([f"{m}\n({f})" if several else m for m, f in keys], rotation=30,
                           ha="right", fontsize=8)
        ax.set_ylabel("scout time [s]")
        # A long scene spec ("mars:1?gradient=...&obstacles=...") on two lines.
        title = panel if len(panel) <= 30 else panel.replace("?", "\n?", 1)
        ax.set_title(title, fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside upper right", ncols=len(labels), fontsize=9)
    return _save(fig, fig_dir / "taus.png")


_TAU_COLUMNS = 3


def plot_results(source: str | os.PathLike[str] | Sequence[Mapping[str, Any]],
                 fig_dir: str | os.PathLike[str] | None = None) -> list[Path]:
    """Draw the paper's figures and a summary table from a result folder.

    Writes ``cost_ratio.png`` (mean ± std of Q_F(t)/Q_F* over seeds, per method, one
    panel per scene), ``coverage.png`` (coverage over scout time), ``taus.png`` (τ1, τ*,
    τ∞ per method and follower, per scene and over all scenes) and ``summary.md``
    (mean ± std tables, over all scenes like the paper's Table I, then per scene).

    Parameters
    ----------
    source : path or sequence of run dicts
        A sweep folder (``runs/*.json`` or ``runs.jsonl``) or the runs themselves.
    fig_dir : path, optional
        Output folder; default ``<source>/figures``.

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    ValueError
        If there are no runs.
    """
    from scoutplan.runs.results_io import is_failed, load_runs

    if isinstance(source, (str, os.PathLike)):
        everything: Sequence[Mapping[str, Any]] = load_runs(source, include_failed=True)
        out = Path(fig_dir) if fig_dir is not None else Path(source) / "figures"
    else:
        everything = list(source)
        if not everything:
            raise ValueError("no runs to plot")
        if fig_dir is None:
            raise ValueError("fig_dir is required when plotting runs given in memory")
        out = Path(fig_dir)
    # Failed runs measured nothing: they are left out of the figures and the metrics,
    # counted in the status rows and listed at the end of the summary.
    runs = [r for r in everything if not is_failed(r)]
    failed = [r for r in everything if is_failed(r)]
    if not runs:
        raise ValueError(f"all {len(failed)} runs failed; nothing to plot")
    written = _plot_curves(runs, out)
    written.append(_plot_taus(runs, out))
    scenes = sorted({str(r.get("scene")) for r in runs})
    parts = ["# Results summary", "",
             f"{len(runs)} runs; times are simulated scout seconds, mean ± std over runs "
             "(`(k/n)`: reached in k of n runs).", ""]
    parts.append(summary_table(everything, "All scenes" if len(scenes) > 1 else scenes[0]))
    if len(scenes) > 1:
        for s in scenes:
            parts.append(summary_table([r for r in everything if str(r.get("scene")) == s],
                                       s))
    if failed:
        parts += [f"### {len(failed)} runs failed (not in the figures or the metrics)", ""]
        parts += [f"- `{r.get('run_key', '?')}`: {r.get('failure', 'error')}, "
                  f"{r.get('error', '')}" for r in failed]
        parts.append("")
    md = out / "summary.md"
    with atomic_output(md) as tmp, open(tmp, "w", encoding="utf-8") as f:
        f.write("\n".join(parts))
    written.append(md)
    return written
