"""A ``scoutplan run`` with an OMPL follower that is killed leaves no scratch folder
(issue 11: ``scoutplan-ompl-*`` stayed behind in /dev/shm after a SIGTERM)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_killed_run_leaves_no_ompl_scratch_folder(tmp_path, sig):
    scratch = tmp_path / "shm"
    scratch.mkdir()
    env = {**os.environ, "SCOUTPLAN_OMPL_SCRATCH": str(scratch)}
    # A long OMPL stage: RRT* with a 60 s time limit per call, so the kill comes while a
    # worker runs (the case that leaked).
    argv = [sys.executable, "-m", "scoutplan.cli", "run", "--scene", "mars:1?size=96x72",
            "--follower", "ompl_rrtstar", "--follower-option", "time_limit=60",
            "--out", str(tmp_path / "r.json")]
    p = subprocess.Popen(argv, cwd=REPO, env=env, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 240
        while not any(scratch.iterdir()):
            assert p.poll() is None, "the run ended before its OMPL stage started"
            assert time.monotonic() < deadline, "no OMPL scratch folder appeared"
            time.sleep(0.2)
        time.sleep(1.0)  # let the worker start its job
        p.send_signal(sig)
        p.wait(60)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    deadline = time.monotonic() + 30
    while any(scratch.iterdir()) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not any(scratch.iterdir()), list(scratch.iterdir())
    assert not (tmp_path / "r.json").exists()
