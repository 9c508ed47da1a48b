"""Deliberately hanging callables for the guard tests (a module that imports in no time,
so that the worker's deadline is spent in the hang, not in imports)."""

from __future__ import annotations


def hang_holding_the_gil() -> None:
    """Stuck in C code that holds the GIL and never checks for signals, as OMPL's
    PRMstar.solve is with Python callbacks: catastrophic regex backtracking."""
    import re

    re.match(r"(a+)+$", "a" * 64 + "b")


def hang_ignoring_sigalrm() -> None:
    """A hang that blocks the worker's own SIGALRM deadline: the parent must kill it."""
    import signal
    import time

    signal.signal(signal.SIGALRM, signal.SIG_IGN)
    while True:
        time.sleep(1.0)
