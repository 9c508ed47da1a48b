"""Defaults are reproducible (issue 30): one seed gives one record, whatever the clock
does and however loaded the machine is.

Where wall time is read during an episode, and why none of it can change one:

- ``FollowerPlanner.plan``, ``FollowerSide._plan``/``_hint``, ``_Episode``: timings only
  (``planning_time``, ``timings``, ``wall_time_s``), which no decision reads.
- grid A*'s hint fields run in a worker thread, but a query that needs a field waits
  for it (``Future.result()``), the jobs run in hint order on one thread, and which
  field a query uses depends only on the maps (``_heuristic``), never on whether the job
  is done: the same fields, the same searches, at any speed. ``hint_wait_s`` is a timing.
- the sampling followers' ``time_limit`` and the OMPL guards' timeouts: opt-in; with
  them in force the follower says ``reproducible = False`` and so does the record.
- a sweep's ``run_timeout_s`` ends a run as FAILED; it never changes a finished record.

The tests run the same episode under a clock that jumps or crawls (``time.perf_counter``
and ``time.monotonic`` monkeypatched: every reader in the process sees it, the worker
thread too) and beside a CPU hog, and compare the records without their wall-clock
fields.
"""

from __future__ import annotations

import itertools
import json
import subprocess
import sys
import time

import pytest

import scoutplan as sp

_WALL = ("wall_time_s", "timings")
_SCENE = "mars:5?size=48x36&resolution=2&obstacles=0.2"


def _record(follower: str, **options) -> tuple[str, bool]:
    scene = sp.load_scene(_SCENE)
    res = sp.scout(scene, follower=follower, seed=3, **options)
    d = res.to_dict(arrays=True)
    for key in _WALL:
        d.pop(key)
    return json.dumps(d, sort_keys=True, allow_nan=True), res.reproducible


def _jumpy(real):
    """A clock that runs forward in random jumps of up to 5 s (deterministic jumps)."""
    jumps = itertools.cycle([0.0, 3.7, 0.001, 5.0, 0.2, 1e-6])
    offset = [0.0]

    def clock() -> float:
        offset[0] += next(jumps)
        return real() + offset[0]

    return clock


def _crawling(real):
    """A clock 1000 times slower than the real one: every budget looks untouched."""
    t0 = real()
    return lambda: t0 + (real() - t0) / 1000.0


@pytest.mark.parametrize("follower", ["grid_astar", "rrtstar", "ompl_rrtstar",
                                      "ompl_prmstar"])
@pytest.mark.parametrize("clock", [_jumpy, _crawling])
def test_the_clock_changes_no_record(follower, clock, monkeypatch):
    plain, reproducible = _record(follower)
    assert reproducible
    monkeypatch.setattr(time, "perf_counter", clock(time.perf_counter))
    monkeypatch.setattr(time, "monotonic", clock(time.monotonic))
    again, _ = _record(follower)
    assert again == plain


@pytest.fixture
def cpu_hog():
    """Two busy processes: both cores taken while the episode runs."""
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    yield
    for h in hogs:
        h.kill()
        h.wait()


@pytest.mark.parametrize("follower", ["grid_astar", "rrtstar", "ompl_rrtstar",
                                      "ompl_prmstar"])
def test_a_loaded_machine_changes_no_record(follower, request):
    plain, _ = _record(follower)
    request.getfixturevalue("cpu_hog")
    assert _record(follower)[0] == plain


def test_a_wall_clock_budget_is_said_in_the_record():
    _, reproducible = _record("rrtstar", follower_options={"time_limit": 0.05})
    assert reproducible is False
