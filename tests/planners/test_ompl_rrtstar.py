"""OMPL RRT*, and the machinery it shares with PRM* (planners/ompl_base.py and its modules).

Budgets are iteration counts (fast and deterministic); no test asserts on wall time. The
benchmark figures (2% on OMPL's disc demo, 1.10x grid A* on map_112 in 10 s) are printed
by experiments/bench_ompl.py, not asserted here.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import scoutplan as sp
from scoutplan.maps.grid import _BORDER_EPS, _path_cost_cells
from scoutplan.planners import ompl_base
from scoutplan.planners.ompl_base import run_guarded, segment_cost, shortcut_path
from scoutplan.planners.ompl_rrtstar import OMPLRRTStar, RRTStarOptions
from scoutplan.planners.seeds import call_seed

REPO = Path(__file__).resolve().parents[2]


def _map(h: int = 40, w: int = 40, r: float = 0.5):
    i, j = np.mgrid[0:h, 0:w]
    cost = 1.0 + (1 + np.sin(i / 4.0) * np.cos(j / 6.0))
    trav = np.ones((h, w), dtype=bool)
    trav[5:h, w // 2] = False
    m = sp.GridMap(cost, trav, resolution=r, origin=(1.0, -2.0))
    return m, m.cell_center(h - 3, 2), (m.origin[0] + (w - 2.3) * r, m.origin[1] + 3.7 * r)


def _disc(side: float, r: float):
    n = int(round(side / r))
    c = (np.arange(n) + 0.5) * r
    x, y = np.meshgrid(c, c)
    trav = np.hypot(x - side / 2, y - side / 2) > side / 4
    m = sp.GridMap(np.ones((n, n)), trav, resolution=r)
    start, goal = (r / 2, r / 2), (side - r / 2, side - r / 2)
    d = math.dist(start, (side / 2, side / 2))
    R = side / 4
    optimum = 2 * math.sqrt(d * d - R * R) + R * (math.pi - 2 * math.acos(R / d))
    return m, start, goal, optimum


def _bounded(fn, seconds: float = 120.0):
    """Run ``fn`` in a thread; fail (instead of hanging the suite) if it never returns."""
    out: dict = {}

    def run():
        out["value"] = fn()

    t = threading.Thread(target=run, daemon=True)
    t.start()
    t.join(seconds)
    assert not t.is_alive(), f"call did not return within {seconds} s"
    return out["value"]


# -- options ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "bad",
    [
        {"time_limit": 0},
        {"time_limit": -1.0},
        {"time_limit": math.nan},
        {"time_limit": True},
        {"iterations": 0},
        {"iterations": 2.5},
        {"seed": -1},
        {"seed": 2**32},
        {"seed": "3"},
        {"range": 0.0},
        {"goal_bias": 1.5},
        {"goal_bias": -0.1},
        {"rewire_factor": 0},
        {"use_k_nearest": 1},
        {"informed": "yes"},
        {"simplify": None},
        {"guard": "thread"},
        {"guard_timeout": 0},
    ],
)
def test_bad_options_raise_planning_error(bad):
    with pytest.raises(sp.PlanningError):
        sp.make_follower("ompl_rrtstar", **bad)


def test_unknown_option_raises_planning_error():
    with pytest.raises(sp.PlanningError, match="rewire"):
        sp.make_follower("ompl_rrtstar", rewire=1.0)


def test_budget_defaults_are_iteration_counts():
    o = RRTStarOptions()
    assert o.time_limit is None and o.iterations == RRTStarOptions.default_iterations == 4000
    assert (o.persist, o.reuse) == (7, True)
    o = RRTStarOptions(iterations=10)
    assert o.time_limit is None and o.effective_guard_timeout == 600.0
    timed = RRTStarOptions(time_limit=2.0)
    assert timed.iterations is None and timed.effective_guard_timeout == 34.0
    f = sp.make_follower("ompl_rrtstar")
    assert isinstance(f, OMPLRRTStar) and f.reproducible
    assert not sp.make_follower("ompl_rrtstar", time_limit=2.0).reproducible
    assert not sp.make_follower("ompl_rrtstar", iterations=5, time_limit=2.0).reproducible


# -- planning ---------------------------------------------------------------------------
def test_path_ends_exactly_and_cost_is_what_ompl_optimised():
    from reference import grid_line_integral  # tests/: not importable in the children

    m, start, goal = _map()
    r = sp.make_follower("ompl_rrtstar", iterations=3000, seed=1, simplify=False).plan(
        m, start, goal
    )
    assert r.found
    assert tuple(r.path[0]) == start and tuple(r.path[-1]) == goal
    assert r.cost == pytest.approx(grid_line_integral(m, r.path), rel=1e-12)
    # OMPL summed our motion costs along its path; the base class integrated the polyline.
    assert r.cost == pytest.approx(r.info["ompl_cost"], rel=1e-9)
    assert r.info["iterations"] == 3000
    assert r.info["first_solution_time"] is not None
    ts = [t for t, _ in r.info["trace"]]
    costs = [c for _, c in r.info["trace"]]
    assert ts == sorted(ts) and costs == sorted(costs, reverse=True)


def test_simplification_only_lowers_the_cost():
    m, start, goal = _map()
    raw = sp.make_follower("ompl_rrtstar", iterations=2000, seed=2, simplify=False)
    simp = sp.make_follower("ompl_rrtstar", iterations=2000, seed=2, simplify=True)
    a, b = raw.plan(m, start, goal), simp.plan(m, start, goal)
    assert a.info["ompl_cost"] == b.info["ompl_cost"]  # same OMPL run
    assert b.cost <= a.cost
    assert tuple(b.path[0]) == start and tuple(b.path[-1]) == goal


def test_same_seed_same_sequence_in_any_order_within_a_process():
    m, start, goal = _map()
    f3 = sp.make_follower("ompl_rrtstar", iterations=1500, seed=3)
    f4 = sp.make_follower("ompl_rrtstar", iterations=1500, seed=4)
    a, b, c = f3.plan(m, start, goal), f4.plan(m, start, goal), f3.plan(m, start, goal)
    again = sp.make_follower("ompl_rrtstar", iterations=1500, seed=3)
    a2, c2 = again.plan(m, start, goal), again.plan(m, start, goal)
    assert np.array_equal(a.path, a2.path) and np.array_equal(c.path, c2.path)
    assert not np.array_equal(a.path, b.path)


def test_each_call_of_an_instance_draws_another_seed():
    """Issue 11: re-plans of one follower must not repeat the same samples."""
    m, start, goal = _map()
    f = sp.make_follower("ompl_rrtstar", iterations=800, seed=3)
    seeds = [f.plan(m, start, goal).info["seed"] for _ in range(4)]
    assert seeds[0] == 3 and len(set(seeds)) == 4
    assert seeds == [call_seed(3, k) for k in range(4)]


def test_seed_none_reports_a_seed_that_replays_the_plan():
    m, start, goal = _map()
    a = sp.make_follower("ompl_rrtstar", iterations=1500).plan(m, start, goal)
    b = sp.make_follower("ompl_rrtstar", iterations=1500, seed=a.info["seed"]).plan(m, start, goal)
    assert np.array_equal(a.path, b.path)


_CHILD = """
import json, numpy as np, scoutplan as sp
import tests.planners.test_ompl_rrtstar as t
m, s, g = t._map()
r = sp.make_follower("ompl_rrtstar", iterations=1500, seed=5).plan(m, s, g)
print(json.dumps({"cost": r.cost, "path": r.path.tolist()}))
"""


def test_same_seed_same_path_in_a_fresh_process_and_quiet_output():
    m, start, goal = _map()
    here = sp.make_follower("ompl_rrtstar", iterations=1500, seed=5).plan(m, start, goal)
    p = subprocess.run(
        [sys.executable, "-c", _CHILD], cwd=REPO, capture_output=True, text=True, timeout=300
    )
    assert p.returncode == 0, p.stderr
    there = json.loads(p.stdout)
    assert there["cost"] == here.cost and there["path"] == here.path.tolist()
    # No OMPL log lines and no nanobind leak report reach the user.
    assert p.stderr == ""


def test_walled_off_goal_is_not_found_without_spending_the_budget():
    m, start, goal = _map()
    trav = m.traversable.copy()
    trav[:, m.shape[1] // 2] = False
    r = sp.make_follower("ompl_rrtstar", iterations=500, seed=0).plan(
        m.replace(traversable=trav), start, goal
    )
    assert not r.found and "not connected" in r.info["reason"] and r.info["iterations"] == 0


def test_without_a_path_the_tree_grows_for_persist_more_rounds():
    # A one-cell gap at the far end of the wall: connected, but 40 iterations per round
    # do not find the way round (seeded, so the same every time).
    m, start, goal = _map()
    for persist in (0, 2):
        f = sp.make_follower("ompl_rrtstar", iterations=40, persist=persist, seed=0)
        r = f.plan(m, start, goal)
        assert not r.found and "no path" in r.info["reason"]
        assert r.info["iterations"] == 40 * (1 + persist)


def test_an_earlier_answer_competes_and_the_cost_never_rises_on_one_map():
    m, start, goal = _map()
    f = sp.make_follower("ompl_rrtstar", iterations=1500, seed=2)
    costs = []
    for _ in range(4):
        r = f.plan(m, start, goal)
        assert r.found and r.info["source"] in ("ompl", "last")
        costs.append(r.cost)
    assert costs == sorted(costs, reverse=True)
    # Without reuse each call stands alone (and call 0 is the same plan either way).
    g = sp.make_follower("ompl_rrtstar", iterations=1500, seed=2, reuse=False)
    alone = [g.plan(m, start, goal) for _ in range(4)]
    assert alone[0].cost == costs[0]
    assert all(a.info["source"] == "ompl" and a.info["last_cost"] is None for a in alone)


def test_disc_demo_small_and_loose():
    m, start, goal, optimum = _disc(50.0, 0.5)
    r = sp.make_follower("ompl_rrtstar", iterations=4000, seed=0).plan(m, start, goal)
    assert r.found and r.cost <= 1.03 * optimum


# The options' documented defaults, written out here (not read from RRTStarOptions) so that
# a changed default is seen. OMPL's own defaults differ in use_k_nearest (True).
_RRTSTAR_DEFAULTS = {"informed": False, "use_k_nearest": False, "goal_bias": 0.05,
                     "rewire_factor": 1.1, "delay_collision_checking": True, "range": None}


class _RecordingGeometric:
    """``ompl.geometric`` with the RRT* classes wrapped to keep every planner they build,
    so that a test can read the settings back from the OMPL object itself."""

    def __init__(self, og):
        self._og, self.made = og, []

    def __getattr__(self, name):
        attr = getattr(self._og, name)
        if name not in ("RRTstar", "InformedRRTstar"):
            return attr

        def build(*args):
            planner = attr(*args)
            self.made.append(planner)
            return planner

        return build


@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"informed": True},
        {"use_k_nearest": True, "goal_bias": 0.3},
        {"range": 3.0, "goal_bias": 0.2, "rewire_factor": 2.0},
        {"delay_collision_checking": False, "rewire_factor": 1.5},
    ],
)
def test_planner_settings_reach_ompl(kw, monkeypatch):
    from reference import grid_line_integral  # tests/: not importable in the children

    from scoutplan.planners import ompl_rrtstar

    m, start, goal = _map()
    r = sp.make_follower("ompl_rrtstar", iterations=1500, seed=0, **kw).plan(m, start, goal)
    assert r.found and r.cost == pytest.approx(grid_line_integral(m, r.path), rel=1e-12)
    # Read every setting back from the OMPL planner through OMPL's own getters: the job
    # runs in this process (guard="inline") with the planner classes recorded.
    ob, og, ou = ompl_rrtstar.ompl_modules()
    rec = _RecordingGeometric(og)
    monkeypatch.setattr(ompl_rrtstar, "ompl_modules", lambda: (ob, rec, ou))
    inline = sp.make_follower("ompl_rrtstar", iterations=200, persist=0, seed=0, guard="inline",
                              **kw)
    assert inline.plan(m, start, goal).info["iterations"] == 200
    assert len(rec.made) == 1
    planner, want = rec.made[0], {**_RRTSTAR_DEFAULTS, **kw}
    assert planner.getName() == ("InformedRRTstar" if want["informed"] else "RRTstar")
    assert planner.getInformedSampling() is want["informed"]
    assert planner.getKNearest() is want["use_k_nearest"]
    assert planner.getGoalBias() == want["goal_bias"]
    assert planner.getRewireFactor() == want["rewire_factor"]
    assert planner.getDelayCC() is want["delay_collision_checking"]
    h, w = m.shape
    # range None: OMPL's default, 20% of the diagonal of the state space (the map). The
    # states are in cell units (issue 30), so OMPL's range is in cells: metres / r.
    default_range = 0.2 * math.hypot(h * m.resolution, w * m.resolution)
    assert planner.getRange() * m.resolution == pytest.approx(want["range"] or default_range,
                                                              rel=1e-12)
    assert r.info["range"] == pytest.approx(want["range"] or default_range, rel=1e-12)


def test_inline_guard_plans_in_process():
    from reference import grid_line_integral  # tests/: not importable in the children

    m, start, goal = _map()
    r = sp.make_follower("ompl_rrtstar", iterations=800, seed=0, guard="inline").plan(
        m, start, goal
    )
    assert r.found and r.cost == pytest.approx(grid_line_integral(m, r.path), rel=1e-12)


# -- the guard --------------------------------------------------------------------------
def test_a_stalled_plan_returns_not_found_at_the_guard_timeout():
    m, start, goal = _map()
    f = sp.make_follower("ompl_rrtstar", time_limit=600.0, guard_timeout=0.5, seed=0)
    r = _bounded(lambda: f.plan(m, start, goal))
    assert not r.found and r.info["guard"] == "timeout"
    assert "timeout" in r.info["reason"]
    assert not f.reproducible
    # An iteration budget cut short by the guard: the record says it is not reproducible.
    cut = sp.make_follower("ompl_rrtstar", iterations=10**9, guard_timeout=0.5, seed=0)
    assert cut.reproducible
    r = _bounded(lambda: cut.plan(m, start, goal))
    assert r.info["guard"] == "timeout" and not cut.reproducible
    # The next call gets a working worker again.
    ok = sp.make_follower("ompl_rrtstar", iterations=300, persist=0, seed=0).plan(
        m, start, goal)
    assert ok.info["iterations"] == 300


def test_guard_outcomes():
    assert run_guarded("math:sqrt", (4.0,), 10.0).value == 2.0
    hang = _bounded(lambda: run_guarded("time:sleep", (600,), 0.3))
    assert hang.status == "timeout" and hang.value is None
    crash = _bounded(lambda: run_guarded("os:abort", (), 10.0))
    assert crash.status == "crash" and "SIGABRT" in crash.detail
    err = run_guarded("math:sqrt", ("four",), 10.0)
    assert err.status == "error" and "TypeError" in err.detail
    assert run_guarded("math:sqrt", (9.0,), 10.0).value == 3.0  # still serving


def test_a_python_error_in_the_ompl_stage_is_a_typed_error(monkeypatch):
    m, start, goal = _map()
    f = sp.make_follower("ompl_rrtstar", iterations=10, seed=0)
    monkeypatch.setattr(
        ompl_base,
        "run_guarded",
        lambda *a, **k: ompl_base.GuardOutcome("error", detail="Traceback: boom"),
    )
    with pytest.raises(ompl_base.OMPLWorkerError, match="boom"):
        f.plan(m, start, goal)


# -- shared kernels ---------------------------------------------------------------------
_coord = st.one_of(
    st.floats(-2.0, 14.0, allow_nan=False),
    st.integers(-2, 14).map(float),
    st.integers(-4, 28).map(lambda k: k / 2.0),
)


@settings(max_examples=400, deadline=None)
@given(u0=_coord, v0=_coord, u1=_coord, v1=_coord, seed=st.integers(0, 9))
def test_segment_cost_equals_an_independent_line_integral(u0, v0, u1, v1, seed):
    from reference import line_integral  # tests/: not importable in the children

    # The reference (tests/reference.py) is a plain NumPy re-implementation of the
    # documented rule, sharing no code with the numba kernel. Coordinates snap to half
    # cells half of the time, so grid lines, borders and corners are hit often.
    rng = np.random.default_rng(seed)
    cost = rng.uniform(0.5, 5.0, (12, 12))
    cost[rng.random((12, 12)) < 0.1] = np.inf
    a = segment_cost(cost, u0, v0, u1, v1, _BORDER_EPS)
    b = line_integral(cost, np.isfinite(cost), 1.0, (0.0, 0.0),
                      np.array([[u0, v0], [u1, v1]]))
    assert (math.isinf(a) and math.isinf(b)) or a == pytest.approx(b, rel=1e-12, abs=1e-12)
    # The numba path_cost kernel is the same integral over a polyline.
    c = _path_cost_cells(cost, np.array([[u0, v0], [u1, v1]]), _BORDER_EPS)
    assert a == c or (math.isinf(a) and math.isinf(c))


def test_segment_cost_by_hand():
    # 2x2 cells of cost 1 (row 0) and 3 (row 1); u = column, v = row, in cells.
    cost = np.array([[1.0, 1.0], [3.0, 3.0]])
    assert segment_cost(cost, 0.0, 0.5, 2.0, 0.5, _BORDER_EPS) == pytest.approx(2.0)
    assert segment_cost(cost, 0.5, 0.0, 0.5, 2.0, _BORDER_EPS) == pytest.approx(1.0 + 3.0)
    # Along the border between the rows: the mean of both sides.
    assert segment_cost(cost, 0.0, 1.0, 2.0, 1.0, _BORDER_EPS) == pytest.approx(2 * 2.0)
    # The diagonal: half its length (sqrt 2) in each row.
    assert segment_cost(cost, 0.0, 0.0, 2.0, 2.0, _BORDER_EPS) == pytest.approx(
        math.sqrt(2) * 1.0 + math.sqrt(2) * 3.0)
    blocked = cost.copy()
    blocked[1, 1] = np.inf
    assert segment_cost(blocked, 0.5, 0.5, 1.5, 1.5, _BORDER_EPS) == math.inf


def test_shortcut_never_raises_the_cost_and_keeps_the_ends():
    m, start, goal = _map()
    rng = np.random.default_rng(0)
    r = sp.make_follower("grid_astar").plan(m, m.cell_center(37, 2), m.cell_center(2, 37))
    for _ in range(5):
        jitter = r.path + rng.normal(0, 0.05, r.path.shape)
        jitter[0], jitter[-1] = r.path[0], r.path[-1]
        before = sp.path_cost(m, jitter)
        if not math.isfinite(before):
            continue
        out = shortcut_path(m, jitter)
        assert sp.path_cost(m, out) <= before
        assert np.array_equal(out[0], jitter[0]) and np.array_equal(out[-1], jitter[-1])
