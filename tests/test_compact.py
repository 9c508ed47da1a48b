"""Compact result records: path snapshots (delta-encoded, collinear points dropped) and
the thinned history, checked against the full per-frame records they stand for."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import scoutplan as sp
from scoutplan.core.compact import (
    COVERAGE_STEP,
    decode_path_snapshots,
    encode_path_snapshots,
    simplify_path,
    thin_history,
)
from scoutplan.maps.grid import path_cost
from scoutplan.scout.sensor import Camera


def _on_polyline(points: np.ndarray, poly: np.ndarray) -> bool:
    """Every point lies on some segment of ``poly`` (within 1e-9)."""
    if len(poly) == 1:
        return bool(np.allclose(points, poly[0]))
    a, b = poly[:-1], poly[1:]
    for p in points:
        ab = b - a
        t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum((ab**2).sum(1), 1e-300), 0, 1)
        d = np.hypot(*(a + ab * t[:, None] - p).T)
        if d.min() > 1e-9:
            return False
    return True


# Lattice paths (like grid A*'s) with long straight runs, in half-metre steps.
lattice_paths = st.lists(
    st.tuples(st.sampled_from([(1, 0), (0, 1), (1, 1), (-1, 1), (1, -1), (0, -1)]),
              st.integers(1, 6)),
    min_size=0, max_size=12,
).map(lambda steps: np.cumsum(
    np.array([[0.25, 0.25]] + [[dx * 0.5, dy * 0.5] for (dx, dy), n in steps for _ in range(n)]),
    axis=0))


@settings(max_examples=200, deadline=None)
@given(lattice_paths)
def test_simplify_keeps_the_polyline(path):
    s = simplify_path(path)
    assert np.array_equal(s[0], path[0]) and np.array_equal(s[-1], path[-1])
    assert _on_polyline(path, s)  # every dropped point lies on the simplified line
    assert all(any(np.array_equal(q, p) for p in path) for q in s)  # nothing new
    # no interior point of the result is collinear-forward with its neighbours
    assert len(simplify_path(s)) == len(s)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 1000, allow_nan=False), lattice_paths), max_size=8),
       st.booleans())
def test_snapshot_encoding_round_trips(snaps, share):
    snaps = sorted(snaps, key=lambda s: s[0])
    if share and len(snaps) >= 2:  # consecutive paths sharing a head and a tail
        base = snaps[0][1]
        snaps = [(t, np.vstack([base[:2], p + 7.0, base[-2:]])) for t, p in snaps]
    enc = encode_path_snapshots(snaps)
    dec = decode_path_snapshots(enc)
    assert len(dec) == len(snaps)
    for (t, p), (t2, q) in zip(snaps, dec, strict=True):
        assert t2 == t
        assert np.array_equal(q, np.round(simplify_path(p), 3))


def test_bad_snapshot_is_an_error():
    with pytest.raises(ValueError, match="head 3"):
        decode_path_snapshots([{"t": 0.0, "head": 3, "tail": 0, "path": []}])


def _at(hist, t, key):
    """Right-continuous step reading of ``key`` at time t."""
    v = None
    for e in hist:
        if e["t"] <= t:
            v = e[key]
    return v


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 0.02), st.sampled_from([None, 30.0, 25.0, 20.0]),
                          st.booleans()), min_size=1, max_size=60))
def test_thin_history_reads_the_same(steps):
    hist, cov, mode = [], 0.0, "c_max"
    for k, (dc, ub, switch) in enumerate(steps):
        cov = min(cov + dc, 1.0)
        if switch:
            mode = "c_min"
        hist.append({"t": 0.5 * k, "coverage": cov, "ub": ub,
                     "lb": 10.0 if mode == "c_min" else None, "mode": mode})
    thin = thin_history(hist)
    assert thin[0] == hist[0] and thin[-1] == hist[-1]
    for e in hist:
        for key in ("ub", "lb", "mode"):
            assert _at(thin, e["t"], key) == e[key]
        assert 0 <= e["coverage"] - _at(thin, e["t"], "coverage") < COVERAGE_STEP


@pytest.fixture(scope="module", params=["frame", "auto"])
def episode(request):
    """One episode re-planning at every changing frame, and one with the default, which
    holds witnesses (its recorded optimistic cost is the one of the last re-plan)."""
    scene = sp.load_scene("mars:4?size=160x120")
    return scene, sp.scout(scene, seed=0, replan=request.param)


def test_snapshots_follow_the_episode(episode):
    scene, res = episode
    rec = res.to_dict()
    snaps = {k: decode_path_snapshots(v) for k, v in rec["path_snapshots"].items()}
    opt, feas = snaps["optimistic"], snaps["feasible"]
    assert opt[0][0] == 0.0 and len(opt) >= 2
    for s in (opt, feas):
        assert all(a[0] <= b[0] for a, b in zip(s, s[1:], strict=False))
    # the last snapshots are the final paths
    assert np.array_equal(opt[-1][1], np.round(simplify_path(res.optimistic_path), 3))
    assert np.array_equal(feas[-1][1], np.round(simplify_path(res.follower_path), 3))
    hist = rec["history"]
    # the feasible path in force at every update costs the recorded upper bound
    for e in hist:
        live = [p for t, p in feas if t <= e["t"]]
        if e["ub"] is None:
            assert not live or len(live[-1]) == 0
        else:
            assert math.isclose(path_cost(scene.grid, live[-1]), e["ub"], rel_tol=1e-9)
    # The optimistic cost recorded at the updates, against the path in force costed on the
    # optimistic map rebuilt here from the frames and the camera. Re-planning at every
    # frame, every update records the cost on the map of the moment. Holding (the default),
    # an update records the cost of the last re-plan, and a re-plan shows as a change of
    # it: there it is the cost of the path then in force on the map of that update (or of
    # the previous one, for a re-plan when the scout planned its segment, before this
    # frame), in c_max mode as in c_min mode; in c_min mode every held update also bounds
    # the cost of the path on the map of now from below.
    grid, cam = scene.grid, Camera(**rec["config"]["camera"])
    explored = np.zeros(grid.shape, dtype=bool)
    frames = iter(rec["frames"])
    frame = next(frames, None)
    held = rec["config"]["replan"] != "frame"
    prev_view = None
    exact = {"c_max": 0, "c_min": 0}  # updates whose cost equals one computed here
    for k, e in enumerate(hist):
        while frame is not None and frame[0] <= e["t"]:
            i0, i1, j0, j1 = cam.window(frame[1], frame[2], grid.origin, grid.resolution,
                                        grid.shape)
            explored[i0:i1, j0:j1] = True
            frame = next(frames, None)
        c = rec["config"]["c_min" if e["mode"] == "c_min" else "c_max"]
        view = sp.GridMap(np.where(explored, grid.cost, c), np.where(explored, grid.traversable,
                                                                      True),
                          resolution=grid.resolution, origin=grid.origin)
        if e["optimistic_cost"] is not None:
            live = [p for t, p in opt if t <= e["t"]][-1]
            now = path_cost(view, live)
            if not held:
                assert math.isclose(now, e["optimistic_cost"], rel_tol=1e-9), (e["t"], now)
                exact[e["mode"]] += 1
            elif k == 0 or e["optimistic_cost"] != hist[k - 1]["optimistic_cost"]:
                costs = [now] + ([path_cost(prev_view, live)] if prev_view is not None else [])
                assert any(math.isclose(x, e["optimistic_cost"], rel_tol=1e-9) for x in costs), (
                    e["t"], e["mode"], e["optimistic_cost"], costs)
                exact[e["mode"]] += 1
            if held and e["mode"] == "c_min":  # planned earlier, and costs only rise since
                assert e["optimistic_cost"] <= now * (1 + 1e-9)
        prev_view = view
    if held:  # here 4 re-plans in c_max mode and 2 in c_min mode, each costed exactly
        assert exact["c_max"] >= 3 and exact["c_min"] >= 1
    else:  # every update
        assert sum(exact.values()) == sum(e["optimistic_cost"] is not None for e in hist)
        assert exact["c_max"] > len(opt) / 2 and exact["c_min"] >= 1


def test_records_without_arrays_are_thin(episode):
    _, res = episode
    full, thin = res.to_dict(arrays=True), res.to_dict(arrays=False)
    assert full["arrays"] is True and thin["arrays"] is False
    assert "path_snapshots" not in thin and "frames" not in thin
    assert len(thin["history"]) < len(full["history"])
    assert thin["history"] == thin_history(full["history"])
