"""Bounded worker processes: a hanging or crashing task is stopped and reported, the
others complete, and no child or temporary file is left behind."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from scoutplan.runs import workers
from scoutplan.runs.workers import BoundedPool, WorkerStartError, run_bounded

ACT = "misbehaving_tasks:act"


def test_hangs_and_crashes_are_stopped_and_the_rest_completes(worker_sandbox, tmp_path):
    marks = [tmp_path / "m0", tmp_path / "m1"]
    tasks = [("double", 1), ("hang", (str(marks[0]), True)), ("double", 2),
             ("crash", 0), ("hang", (str(marks[1]), False)), ("exit", 0), ("fail", 7),
             ("unpicklable", 0), ("double", 3)]
    got = {o.task: o for o in BoundedPool(ACT, workers=2, timeout=5).map_unordered(tasks)}
    assert len(got) == len(tasks)
    assert [(got["double", k].status, got["double", k].value) for k in (1, 2, 3)] == \
        [("ok", 2), ("ok", 4), ("ok", 6)]
    hung = [got["hang", (str(m), t)] for m, t in zip(marks, (True, False), strict=True)]
    # SIGTERM ignored: killed after the grace period; heeded: terminated.
    assert [o.error for o in hung] == [
        "stopped after the run time limit of 5 s (killed)",
        "stopped after the run time limit of 5 s (terminated)"]
    assert all(o.status == "timeout" for o in hung)
    crash = got["crash", 0]
    assert crash.status == "crash"
    assert crash.error.startswith("the worker process was killed by SIGSEGV")
    assert "Segmentation fault" in crash.detail  # the child's own last words (faulthandler)
    assert (got["exit", 0].status, got["exit", 0].error) == \
        ("crash", "the worker process exited with code 3")
    assert (got["fail", 7].status, got["fail", 7].error) == ("error", "ValueError: bad task 7")
    assert "Traceback" in got["fail", 7].detail
    assert got["unpicklable", 0].status == "error"
    assert "pickle" in got["unpicklable", 0].error.lower()
    for m in marks:  # each hang made a temporary file; it went with its worker
        assert m.is_file() and not Path(m.read_text()).exists()
    assert list(worker_sandbox.iterdir()) == []


def test_workers_are_reused_until_one_is_stopped(worker_sandbox):
    pids = [o.value for o in BoundedPool(ACT, workers=1, timeout=5)
            .map_unordered([("pid", k) for k in range(4)])]
    assert len(set(pids)) == 1 and pids[0] != os.getpid()


def test_a_worker_that_cannot_start_stops_the_pool(worker_sandbox):
    pool = BoundedPool(ACT, workers=1, timeout=5, init="misbehaving_tasks:broken_init")
    with pytest.raises(WorkerStartError, match="cannot import its kernels"):
        list(pool.map_unordered([("double", 1)]))
    with pytest.raises(WorkerStartError, match="No module named 'no_such_module'"):
        list(BoundedPool("no_such_module:f", workers=1, timeout=5).map_unordered([1]))
    assert list(worker_sandbox.iterdir()) == []


def test_run_bounded_keeps_one_warm_worker_per_thread(worker_sandbox, tmp_path):
    a = run_bounded(ACT, ("pid", 0), timeout=10)
    b = run_bounded(ACT, ("pid", 1), timeout=10)
    assert a.ok and a.value == b.value
    o = run_bounded(ACT, ("hang", (str(tmp_path / "m"), False)), timeout=1)
    assert (o.status, o.error) == ("timeout",
                                   "stopped after the run time limit of 1 s (terminated)")
    c = run_bounded(ACT, ("pid", 2), timeout=10)
    assert c.ok and c.value != a.value  # a fresh worker after the stop
    workers._close_all()
    assert list(worker_sandbox.iterdir()) == []


def test_bad_pool_arguments():
    with pytest.raises(ValueError, match="workers must be >= 1"):
        BoundedPool(ACT, workers=0, timeout=1)
    with pytest.raises(ValueError, match="timeout must be > 0"):
        BoundedPool(ACT, workers=1, timeout=0)
