"""Test-only follower plugins that misbehave on purpose: one hangs, one crashes.

Named in sweep configs as ``misbehaving:HangingFollower``: importable as ``misbehaving``
with ``tests/plugins`` on the path (the tests put it there, and children inherit it)."""

from __future__ import annotations

import os
import signal
import tempfile
import time
from pathlib import Path
from typing import Any

from scoutplan.followers import Capabilities, FollowerPlanner


def _leave_temp_file(mark: str) -> str:
    """Create a temporary file (where ``tempfile`` puts them) and note its path."""
    fd, path = tempfile.mkstemp(prefix="misbehaving-")
    os.close(fd)
    if mark:
        Path(mark).write_text(path)
    return path


def _hang(ignore_term: bool) -> None:
    if ignore_term:  # like a C call that never returns to the interpreter
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
    while True:
        time.sleep(0.05)


class HangingFollower(FollowerPlanner):
    """Never returns from ``plan``; leaves a temporary file behind first."""

    name = "hanging"
    capabilities = Capabilities(optimal=False, complete=False, deterministic=True)

    def __init__(self, ignore_term: bool = True, mark: str = "") -> None:
        self.ignore_term = ignore_term
        self.mark = mark

    def _plan(self, grid: Any, start: Any, goal: Any) -> Any:
        _leave_temp_file(self.mark)
        _hang(self.ignore_term)


class CrashingFollower(FollowerPlanner):
    """Kills its own process with SIGSEGV in ``plan`` (a segfaulting extension)."""

    name = "crashing"
    capabilities = Capabilities(optimal=False, complete=False, deterministic=True)

    def _plan(self, grid: Any, start: Any, goal: Any) -> Any:
        os.kill(os.getpid(), signal.SIGSEGV)
        time.sleep(60)
