"""Test-only task functions for ``scoutplan.runs.workers`` that misbehave on purpose; light
(no numpy) so that a worker starts fast. Importable as ``misbehaving_tasks`` with
``tests/plugins`` on the path."""

from __future__ import annotations

import os
import signal
import tempfile
import time
from pathlib import Path
from typing import Any


def act(task: tuple[str, Any]) -> Any:
    """Do what ``task = (what, arg)`` says: double, fail, hang, crash, exit, pid,
    unpicklable."""
    what, arg = task
    if what == "double":
        return 2 * arg
    if what == "fail":
        raise ValueError(f"bad task {arg!r}")
    if what == "hang":  # arg: (mark file, ignore SIGTERM)
        fd, path = tempfile.mkstemp(prefix="misbehaving-")
        os.close(fd)
        Path(arg[0]).write_text(path)
        if arg[1]:
            signal.signal(signal.SIGTERM, signal.SIG_IGN)
        while True:
            time.sleep(0.05)
    if what == "crash":
        os.kill(os.getpid(), signal.SIGSEGV)
    if what == "exit":
        os._exit(3)
    if what == "pid":
        return os.getpid()
    if what == "unpicklable":
        return lambda: arg
    raise AssertionError(what)


def broken_init() -> None:
    raise ImportError("the init of this worker cannot import its kernels")
