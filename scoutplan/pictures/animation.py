"""An episode frame by frame (GIF or MP4) and its bounds over time, from a saved result.

Nothing here runs an episode: both read a run's JSON (``scoutplan run --out``, or a sweep
run file written with ``arrays: true``). The explored area of each frame is rebuilt from
the recorded camera ``frames`` and the camera settings in ``config`` (the sensor's own
window rule); the paths come from the record's ``path_snapshots``.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

from scoutplan.core.compact import decode_path_snapshots
from scoutplan.errors import ScoutplanError
from scoutplan.runs.results_io import atomic_output

__all__ = ["AnimationInfo", "animate_episode", "bounds_series", "check_request", "explored_at",
           "plot_bounds"]

FORMATS = (".gif", ".mp4")
_TAUS = (("tau_first", "τ1", "#2a9d3a"), ("tau_opt", "τ*", "#1f5fbf"),
         ("tau_term", "τ∞", "#111111"))


@dataclass(frozen=True)
class AnimationInfo:
    """What :func:`animate_episode` wrote.

    Attributes
    ----------
    path : Path
    frames : int
        Animation frames drawn, the total that ``progress`` counts to: one per shown
        camera frame. The last is then held for ``hold`` seconds (one frame of longer
        duration in a GIF, repeats of it in an MP4), which adds no frame to this count.
    stride : int
        Camera frames per animation frame.
    bytes : int
        File size.
    """

    path: Path
    frames: int
    stride: int
    bytes: int


def _num(v: Any) -> float | None:
    if v is None:
        return None
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x


def _need_arrays(record: Mapping[str, Any]) -> None:
    missing = [k for k in ("frames", "scout_path", "path_snapshots", "history")
               if not record.get(k)]
    if missing:
        how = ("it was written without arrays (scoutplan run --no-arrays, or a sweep "
               "without 'arrays: true')" if record.get("arrays") is False or
               "frames" in missing else "it predates path snapshots")
        raise ScoutplanError(f"this result has no {', '.join(missing)}: {how}; re-run the "
                             "episode with arrays to animate it")


def _frame_windows(record: Mapping[str, Any], grid: Any) -> tuple[np.ndarray, np.ndarray]:
    """Times (F,) and cell windows (F, 4) of the record's camera frames, by the sensor's
    own rule with the recorded camera settings."""
    from scoutplan.scout.sensor import Camera

    frames = np.asarray(record.get("frames") or [], dtype=np.float64).reshape(-1, 3)
    camera = Camera(**(record.get("config") or {}).get("camera", {}))
    return frames[:, 0], camera.windows(frames[:, 1:], grid.origin, grid.resolution,
                                        grid.shape)


def explored_at(record: Mapping[str, Any], grid: Any, t: float) -> np.ndarray:
    """The explored mask at scout time ``t``, rebuilt from the record's frames."""
    times, windows = _frame_windows(record, grid)
    mask = np.zeros(grid.shape, dtype=bool)
    for w in windows[times <= t + 1e-9]:
        mask[w[0]:w[1], w[2]:w[3]] = True
    return mask


def bounds_series(record: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """The history as arrays: ``t``, ``ub``, ``lb``, ``coverage`` (NaN where undefined)
    and ``c_min`` (True where the scout was in c_min mode).

    Raises
    ------
    ScoutplanError
        If the record has no history.
    """
    hist = record.get("history")
    if not isinstance(hist, list) or not hist:
        raise ScoutplanError("this result has no history to plot")

    def col(key: str) -> np.ndarray:
        return np.array([np.nan if _num(h.get(key)) is None else _num(h.get(key))
                         for h in hist], dtype=np.float64)

    return {"t": col("t"), "ub": col("ub"), "lb": col("lb"), "coverage": col("coverage"),
            "c_min": np.array([h.get("mode") == "c_min" for h in hist])}


def _draw_bounds(ax: Any, record: Mapping[str, Any], s: dict[str, np.ndarray],
                 t_end: float) -> dict[str, Any]:
    """UB, LB (steps), the optimum, and a dashed line at each reached tau."""
    t = np.append(s["t"], t_end)
    ub = np.append(s["ub"], s["ub"][-1])
    lb = np.append(s["lb"], s["lb"][-1])
    (ub_line,) = ax.step(t, ub, where="post", color="#c0392b", lw=1.8, label="UB (feasible)")
    (lb_line,) = ax.step(t, lb, where="post", color="#1f5fbf", lw=1.8, label="LB ($c_{min}$)")
    opt = _num(record.get("optimal_cost"))
    if opt is not None and math.isfinite(opt):
        ax.axhline(opt, color="0.35", lw=0.9, ls=":", label="optimum $Q_F^*$")
    # One dashed line per reached tau, labelled above the axes; equal taus share a label.
    taus: dict[str, list[Any]] = {}
    labels: dict[float, list[str]] = {}
    for key, label, color in _TAUS:
        v = _num(record.get(key))
        if key == "tau_opt" and (opt is None or not math.isfinite(opt)):
            v = None  # no optimum, no tau*
        if v is None:
            continue
        taus[key] = [ax.axvline(v, color=color, lw=1.0, ls="--")]
        if v in labels:
            labels[v].append(label)
            continue
        labels[v] = [label]
        taus[key].append(ax.text(v, 1.01, "", transform=ax.get_xaxis_transform(),
                                 ha="right" if v > 0.85 * t_end else "center", va="bottom",
                                 fontsize=8, color=color))
    for key, artists in taus.items():
        if len(artists) > 1:
            v = _num(record.get(key))
            artists[1].set_text("=".join(labels[v]) + f" {v:.0f}s")
    finite = np.concatenate([ub[np.isfinite(ub)], lb[np.isfinite(lb)]])
    if finite.size:
        lo, hi = float(finite.min()), float(finite.max())
        pad = 0.06 * max(hi - lo, 1e-9 + 0.02 * abs(hi))
        ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlim(0.0, 1.04 * max(t_end, 1e-9))  # taus at the end stay visible
    ax.set_xlabel("scout time [s]")
    ax.set_ylabel("follower cost")
    ax.grid(alpha=0.3)
    return {"ub": ub_line, "lb": lb_line, "taus": taus, "t": t, "ub_y": ub, "lb_y": lb}


def _end_time(record: Mapping[str, Any], s: dict[str, np.ndarray]) -> float:
    for key in ("tau_term", "sim_time_s"):
        v = _num(record.get(key))
        if v is not None and math.isfinite(v):
            return max(v, float(s["t"][-1]))
    return float(s["t"][-1])


def _save_atomic(target: Path, write: Callable[[str], None]) -> Path:
    """``write(tmp)`` into a temporary file beside ``target``, then rename it over."""
    with atomic_output(target, keep_suffix=True) as tmp:
        write(tmp)
    return target


def plot_bounds(record: Mapping[str, Any], out_png: str | os.PathLike[str]) -> Path:
    """Still figure of one episode's bounds over scout time: UB (the feasible path's
    cost), LB (the c_min optimistic cost), the optimum, τ1, τ*, τ∞, the c_min phase
    shaded, and coverage on a second axis. Works on records without arrays too.

    Returns
    -------
    Path
        The written PNG.
    """
    s = bounds_series(record)
    t_end = _end_time(record, s)
    fig = Figure(figsize=(7.5, 4.0))
    ax = fig.subplots()
    _draw_bounds(ax, record, s, t_end)
    if s["c_min"].any():
        t0 = float(s["t"][np.argmax(s["c_min"])])
        ax.axvspan(t0, t_end, color="#1f5fbf", alpha=0.06, label="$c_{min}$ mode")
    cov = ax.twinx()
    cov.plot(s["t"], 100 * s["coverage"], color="0.55", lw=1.0, label="coverage")
    cov.set_ylabel("coverage [%]", color="0.45")
    cov.set_ylim(0, 100)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = cov.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14),
              ncol=5, frameon=False)
    ax.set_title(f"{record.get('scene', '?')} · {record.get('method', '?')} · "
                 f"{record.get('follower_id', record.get('follower', '?'))} · seed "
                 f"{record.get('seed', '?')}: {record.get('status', '?')}", fontsize=10, pad=16)
    target = Path(out_png)
    if target.suffix.lower() != ".png":
        raise ScoutplanError(f"{target}: the bounds figure is a .png file")
    return _save_atomic(target, lambda tmp: fig.savefig(tmp, dpi=110, bbox_inches="tight"))


def check_request(record: Mapping[str, Any], out: str | os.PathLike[str]) -> None:
    """Fail fast, before any drawing: a record without arrays, an output that is a
    folder, an unknown extension, or .mp4 without ffmpeg (:class:`ScoutplanError`)."""
    _need_arrays(record)
    target = Path(out)
    if target.is_dir():
        raise ScoutplanError(f"--out {target} is a folder, not a file")
    for parent in target.parents:  # the nearest existing folder above must be one
        if parent.exists():
            if not parent.is_dir():
                raise ScoutplanError(f"cannot write {target}: {parent} is not a folder")
            break
    _writer(target.suffix.lower(), 10)


def _writer(suffix: str, fps: int) -> Any:
    from matplotlib import animation

    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        if not animation.writers.is_available("ffmpeg"):
            raise ScoutplanError("writing .mp4 needs ffmpeg on the PATH; write a .gif instead")
        return animation.FFMpegWriter(fps=fps, bitrate=1200)
    raise ScoutplanError(f"unknown animation format {suffix or '(none)'!r}: use "
                         f"{' or '.join(FORMATS)}")


def animate_episode(record: Mapping[str, Any], scene: Any, out: str | os.PathLike[str], *,
                    stride: int | None = None, max_frames: int = 60, dpi: int = 70,
                    fps: int = 10, hold: float = 2.0,
                    progress: Callable[[int, int], None] | None = None) -> AnimationInfo:
    """Write an episode as an animation: per frame the explored area, the scout and its
    track, the optimistic and feasible paths in force, and UB/LB over time with τ1, τ*,
    τ∞ marked.

    Parameters
    ----------
    record : mapping
        A run's JSON written with arrays (``frames``, ``scout_path``, ``path_snapshots``).
    scene : Scene
        The scene of the run (``scoutplan.load_scene(record["scene"])``).
    out : path
        ``.gif`` (Pillow) or ``.mp4`` (needs ffmpeg). Written to a temporary file beside
        it and renamed at the end: no partial file is ever left.
    stride : int, optional
        Camera frames per animation frame (2 Hz camera: stride 4 is 2 s per frame);
        default: the smallest stride giving at most ``max_frames`` frames.
    max_frames : int
        Frame cap used when ``stride`` is not given.
    dpi : int
        Resolution (the figure is 8 x 3.6 inches): the main knob of the file size.
    fps : int
        Frames per second of the file.
    hold : float
        Seconds the last frame is held.
    progress : callable, optional
        ``progress(frame, total)`` after each frame is drawn; ``total`` is the
        ``frames`` of the result (the hold is not drawn again, so not counted).

    Returns
    -------
    AnimationInfo

    Raises
    ------
    ScoutplanError
        A record without arrays, an unknown extension, or .mp4 without ffmpeg.
    """
    check_request(record, out)
    target = Path(out)
    for name, v in (("dpi", dpi), ("fps", fps), ("max_frames", max_frames)):
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ScoutplanError(f"{name} must be an integer >= 1, got {v!r}")
    if stride is not None and (isinstance(stride, bool) or not isinstance(stride, int)
                               or stride < 1):
        raise ScoutplanError(f"stride must be an integer >= 1, got {stride!r}")
    writer = _writer(target.suffix.lower(), fps)
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    grid = scene.grid
    frames = np.asarray(record["frames"], dtype=np.float64).reshape(-1, 3)
    track = np.asarray(record["scout_path"], dtype=np.float64).reshape(-1, 3)
    snaps = {k: decode_path_snapshots(v) for k, v in record["path_snapshots"].items()}
    s = bounds_series(record)
    t_end = _end_time(record, s)
    _, windows = _frame_windows(record, grid)

    n_cam = len(frames)
    if stride is None:
        stride = max(1, math.ceil(n_cam / max_frames))
    shown = list(range(0, n_cam, stride))
    if shown[-1] != n_cam - 1:
        shown.append(n_cam - 1)  # always end on the last camera frame
    n_hold = max(0, round(hold * fps))

    xmin, ymin, xmax, ymax = grid.bounds
    extent = (xmin, xmax, ymin, ymax)
    aspect = (ymax - ymin) / max(xmax - xmin, 1e-9)
    fig = Figure(figsize=(8.0, 3.6))
    FigureCanvasAgg(fig)  # the writers grab frames from an Agg canvas
    gs = fig.add_gridspec(1, 2, width_ratios=(min(max(1 / aspect, 0.6), 2.0), 1.15),
                          wspace=0.28, left=0.04, right=0.98, top=0.86, bottom=0.14)
    ax = fig.add_subplot(gs[0])
    bx = fig.add_subplot(gs[1])
    cost = np.where(grid.traversable, grid.cost, np.nan)
    cmap = colormaps["RdYlGn_r"].with_extremes(bad="#1b1b1b")
    finite = cost[np.isfinite(cost)]
    vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    ax.imshow(cost, origin="lower", extent=extent, cmap=cmap, vmin=vmin,
              vmax=max(vmax, vmin + 1e-9), interpolation="nearest")
    haze = np.zeros((*grid.shape, 4))
    haze[...] = (0.55, 0.55, 0.6, 0.75)
    haze_im = ax.imshow(haze, origin="lower", extent=extent, interpolation="nearest")
    (track_line,) = ax.plot([], [], color="#1f5fbf", lw=0.9, label="scout")
    (opt_line,) = ax.plot([], [], color="#d633d6", lw=1.4, ls="--", label="optimistic")
    (feas_halo,) = ax.plot([], [], color="white", lw=2.8)
    (feas_line,) = ax.plot([], [], color="black", lw=1.5, label="feasible")
    (scout_dot,) = ax.plot([], [], marker="o", ms=5, color="#1f5fbf", mec="white", ls="none")
    ax.plot(*scene.start, marker="D", ms=6, color="white", mec="black", ls="none",
            clip_on=False, zorder=5)
    ax.plot(*scene.goal, marker="X", ms=8, color="white", mec="black", ls="none",
            clip_on=False, zorder=5)
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.legend(loc="upper left", fontsize=6, framealpha=0.8, handlelength=1.5)
    b = _draw_bounds(bx, record, s, t_end)
    bx.legend(fontsize=6, loc="lower right", framealpha=0.85)
    cursor = bx.axvline(0.0, color="0.5", lw=0.8)
    for artists in b["taus"].values():
        for a in artists:
            a.set_visible(False)
    title = fig.suptitle("", fontsize=8, y=0.995)
    head = (f"{record.get('scene', scene.name)} · {record.get('method', '?')} · "
            f"{record.get('follower_id', record.get('follower', '?'))} · seed "
            f"{record.get('seed', '?')}")

    explored = np.zeros(grid.shape, dtype=bool)
    state = {"applied": 0}

    def in_force(kind: str, t: float) -> np.ndarray:
        path = np.empty((0, 2))
        for ts, p in snaps.get(kind, []):
            if ts > t:
                break
            path = p
        return path

    def draw(k: int) -> None:
        idx = shown[k]
        t = float(frames[idx, 0])
        for w in windows[state["applied"]: idx + 1]:
            explored[w[0]:w[1], w[2]:w[3]] = True
        state["applied"] = max(state["applied"], idx + 1)
        haze[..., 3] = np.where(explored, 0.0, 0.75)
        haze_im.set_data(haze)
        flown = track[track[:, 0] <= t + 1e-9]
        track_line.set_data(flown[:, 1], flown[:, 2])
        scout_dot.set_data([frames[idx, 1]], [frames[idx, 2]])
        op, fp = in_force("optimistic", t), in_force("feasible", t)
        opt_line.set_data(op[:, 0], op[:, 1])
        feas_halo.set_data(fp[:, 0], fp[:, 1])
        feas_line.set_data(fp[:, 0], fp[:, 1])
        last = k == len(shown) - 1
        now = t_end if last else t
        upto = b["t"] <= now + 1e-9
        b["ub"].set_data(b["t"][upto], b["ub_y"][upto])
        b["lb"].set_data(b["t"][upto], b["lb_y"][upto])
        cursor.set_xdata([now, now])
        for key, artists in b["taus"].items():
            for a in artists:
                a.set_visible(_num(record.get(key)) <= now + 1e-9)
        i = int(np.searchsorted(s["t"], now + 1e-9, side="right")) - 1
        mode = "c_min" if i >= 0 and s["c_min"][i] else "c_max"
        status = f" → {record.get('status')}" if last else ""
        title.set_text(f"{head}   t = {now:5.1f} s   coverage {explored.mean():4.0%}   "
                       f"mode {mode}{status}")
        if progress is not None:
            progress(k + 1, len(shown))

    def write(tmp: str) -> None:
        # The writer's own loop (not FuncAnimation.save, which draws every frame twice).
        with writer.saving(fig, tmp, dpi):
            for k in range(len(shown)):
                draw(k)
                writer.grab_frame()
            for _ in range(n_hold):  # the hold: the last picture again, not drawn again
                writer.grab_frame()

    path = _save_atomic(target, write)
    return AnimationInfo(path, len(shown), stride, path.stat().st_size)
