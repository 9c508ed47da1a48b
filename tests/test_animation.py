"""Episode animations and the bounds figure, from a saved result."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import scoutplan as sp
from scoutplan.errors import ScoutplanError
from scoutplan.pictures.animation import animate_episode, bounds_series, explored_at, plot_bounds
from scoutplan.runs.results_io import to_jsonable


@pytest.fixture(scope="module")
def run():
    scene = sp.load_scene("mars:4?size=160x120")
    res = sp.scout(scene, seed=0)
    # through JSON, as the CLI reads it
    record = json.loads(json.dumps(to_jsonable(res.to_dict())))
    return scene, res, record


def test_explored_area_matches_the_recorded_coverage(run):
    scene, _, record = run
    for e in record["history"][:: max(1, len(record["history"]) // 40)]:
        mask = explored_at(record, scene.grid, e["t"])
        assert mask.mean() == pytest.approx(e["coverage"], abs=1e-12)
    assert explored_at(record, scene.grid, 1e9).mean() == pytest.approx(record["coverage"])


def test_bounds_series(run):
    _, res, record = run
    s = bounds_series(record)
    assert len(s["t"]) == len(res.history)
    ub = s["ub"][np.isfinite(s["ub"])]
    assert ub.size and np.all(np.diff(ub) <= 1e-9)  # the feasible cost only improves
    lb = s["lb"][np.isfinite(s["lb"])]
    assert np.all(np.diff(lb) >= -1e-9)  # c_min optimistic cost only rises
    assert s["c_min"][-1]


def test_gif(run, tmp_path: Path):
    scene, _, record = run
    out = tmp_path / "ep.gif"
    ticks = []
    info = animate_episode(record, scene, out, stride=20, dpi=40, hold=0.5,
                           progress=lambda k, n: ticks.append((k, n)))
    n_cam = len(record["frames"])
    shown = len(range(0, n_cam, 20)) + (0 if (n_cam - 1) % 20 == 0 else 1)
    assert info.path == out and info.bytes == out.stat().st_size > 0
    # The 0.5 s hold (5 frames at 10 fps) repeats the last picture: not drawn again, not
    # counted; the progress and the result count the same frames.
    assert ticks == [(k, shown) for k in range(1, shown + 1)] and info.frames == shown
    with Image.open(out) as im:
        assert im.format == "GIF" and im.n_frames == info.frames  # the hold merges into one
        im.seek(0)
        first = np.asarray(im.convert("RGB"))
        im.seek(im.n_frames - 1)
        last = np.asarray(im.convert("RGB"))
    assert first.shape == last.shape and not np.array_equal(first, last)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ep.gif"]  # no temporary file


def test_default_stride_caps_the_frames(run, tmp_path: Path):
    scene, _, record = run
    info = animate_episode(record, scene, tmp_path / "a.gif", max_frames=8, dpi=30, hold=0)
    assert info.stride == -(-len(record["frames"]) // 8)
    assert info.frames <= 9


@pytest.mark.parametrize("change, message", [
    (lambda r: {k: v for k, v in r.items() if k != "frames"}, "has no frames"),
    (lambda r: {k: v for k, v in r.items() if k != "path_snapshots"}, "predates path"),
])
def test_records_without_arrays_are_refused(run, tmp_path: Path, change, message):
    scene, _, record = run
    with pytest.raises(ScoutplanError, match=message):
        animate_episode(change(record), scene, tmp_path / "x.gif")
    assert list(tmp_path.iterdir()) == []


def test_bad_format_and_path(run, tmp_path: Path):
    scene, _, record = run
    with pytest.raises(ScoutplanError, match="unknown animation format '.avi'"):
        animate_episode(record, scene, tmp_path / "x.avi")
    (tmp_path / "file").write_text("x")
    with pytest.raises(ScoutplanError, match="is not a folder"):
        animate_episode(record, scene, tmp_path / "file" / "x.gif", stride=1000, dpi=20)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_bounds_figure(run, tmp_path: Path):
    _, res, record = run
    out = plot_bounds(record, tmp_path / "b.png")
    with Image.open(out) as im:
        assert im.format == "PNG" and im.size[0] > 400
    thin = json.loads(json.dumps(to_jsonable(res.to_dict(arrays=False))))
    assert plot_bounds(thin, tmp_path / "thin.png").is_file()  # no arrays needed
    with pytest.raises(ScoutplanError, match="no history"):
        plot_bounds({"scene": "x"}, tmp_path / "c.png")
