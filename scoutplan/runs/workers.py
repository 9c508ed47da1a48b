"""Worker processes that run one task at a time under a wall-time bound.

A sweep hands its runs to :class:`WorkerProcess` children: each is a fresh interpreter
(``subprocess``, not ``multiprocessing``, so that it can be started from inside a
daemonic Dask worker too) in its own session, with a private temporary folder as its
``TMPDIR``. A task that overruns its time bound gets its child's whole process group
stopped (``SIGTERM``, then ``SIGKILL`` after a grace period); a child that dies (a
signal, ``os._exit``) is reported as a crash. Either way the child's temporary folder
is removed and the next task goes to a fresh child, so one hanging or crashing run
costs at most its time bound and never the rest of the sweep.

Two ways to use it:

- :class:`BoundedPool` (the local sweep): ``n`` children driven by this process;
  :meth:`BoundedPool.map_unordered` yields one :class:`TaskOutcome` per task.
- :func:`run_bounded` (inside a Dask task): one child per calling thread, kept warm
  between tasks and replaced after a timeout or crash.

The task function is named as ``"module:function"``; it must be importable in a fresh
interpreter (installed, or on ``PYTHONPATH``: the child inherits this process's
``sys.path``), take one picklable argument and return a picklable value. POSIX only.
"""

from __future__ import annotations

import atexit
import contextlib
import importlib
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from typing import Any

__all__ = ["BoundedPool", "TaskOutcome", "WorkerProcess", "WorkerStartError", "run_bounded"]

GRACE_S = 3.0
"""Seconds between ``SIGTERM`` and ``SIGKILL`` when a task overruns its bound."""

START_TIMEOUT_S = 900.0
"""Seconds a child may take to import and warm up (numba compiles on a fresh clone)."""

_LOG_TAIL = 8000  # characters of a dead child's stderr kept in the outcome's detail
_PREFIX = "scoutplan-worker-"


class WorkerStartError(RuntimeError):
    """A worker process could not start (its task module does not import, ...).

    Not a per-task failure: every task would fail the same way, so the caller stops.
    """


@dataclass(frozen=True)
class TaskOutcome:
    """What became of one task.

    Attributes
    ----------
    task : Any
        The task as submitted.
    status : {"ok", "error", "timeout", "crash"}
        "ok": ``value`` is the return value. "error": the function raised (``error``
        is ``"Type: message"``, ``detail`` the traceback). "timeout": stopped at the
        time bound. "crash": the worker process died (``error`` names the signal or
        exit code, ``detail`` ends with its last stderr output).
    value : Any
    error : str
        One line; empty when ok.
    detail : str
    seconds : float
        Wall seconds from hand-over to outcome.
    """

    task: Any
    status: str
    value: Any = None
    error: str = ""
    detail: str = ""
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        """True if the function returned."""
        return self.status == "ok"


def _one_line(text: Any) -> str:
    return " ".join(str(text).split())


def _describe_exit(code: int | None) -> str:
    if code is None:
        return "is gone"
    if code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        return f"was killed by {name}"
    return f"exited with code {code}"


# -- the parent's side ----------------------------------------------------------------
class WorkerProcess:
    """One child interpreter serving tasks of ``target`` one at a time.

    Parameters
    ----------
    target : str
        ``"module:function"`` run on each task.
    init : str, optional
        ``"module:function"`` called once (no arguments) before the child reports ready,
        e.g. to compile kernels, so that a task's time bound does not pay for it.
    """

    def __init__(self, target: str, init: str | None = None) -> None:
        if os.name != "posix":
            raise WorkerStartError("bounded worker processes need a POSIX system")
        self.owner = os.getpid()
        self.tmpdir = tempfile.mkdtemp(prefix=_PREFIX)
        self.log_path = os.path.join(self.tmpdir, "stderr.log")
        ours, theirs = socket.socketpair()
        env = dict(os.environ)
        env["TMPDIR"] = self.tmpdir  # what tempfile in the child uses: removed with it
        paths = [p if p else os.getcwd() for p in sys.path]
        env["PYTHONPATH"] = os.pathsep.join(dict.fromkeys(paths))
        # Load this file by path, not through the package: a child of light tasks then
        # starts without importing numpy and numba (a second, not several under load).
        code = ("import importlib.util as u, sys; "
                f"s = u.spec_from_file_location('_scoutplan_worker', {__file__!r}); "
                "m = sys.modules[s.name] = u.module_from_spec(s); s.loader.exec_module(m); "
                f"m._serve({theirs.fileno()}, {target!r}, {init!r})")
        try:
            with open(self.log_path, "wb") as log:
                self.proc = subprocess.Popen(
                    [sys.executable, "-c", code], pass_fds=(theirs.fileno(),),
                    stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=log,
                    env=env, start_new_session=True)  # Ctrl-C reaches the parent only
        except BaseException:
            ours.close()
            shutil.rmtree(self.tmpdir, ignore_errors=True)
            raise
        finally:
            theirs.close()
        self.conn = Connection(ours.detach())
        self.ready = False
        self.task: Any = None
        self.sent_at = 0.0
        self.deadline = time.monotonic() + START_TIMEOUT_S  # of the start-up until ready
        self.closed = False

    # -- state --------------------------------------------------------------------
    @property
    def busy(self) -> bool:
        """A task is in flight."""
        return self.task is not None

    def log_tail(self) -> str:
        """The end of the child's stderr (what Python prints when it crashes)."""
        try:
            with open(self.log_path, "rb") as f:
                f.seek(0, os.SEEK_END)
                f.seek(max(f.tell() - _LOG_TAIL, 0))
                return f.read().decode("utf-8", "replace").strip()
        except OSError:
            return ""

    # -- protocol -----------------------------------------------------------------
    def wait_ready(self) -> None:
        """Block until the child reports ready.

        Raises
        ------
        WorkerStartError
            If it dies or stays silent for :data:`START_TIMEOUT_S`.
        """
        while not self.ready:
            if not self.conn.poll(max(self.deadline - time.monotonic(), 0.0)):
                self.fail_start("did not start")
            self.receive()

    def send(self, task: Any, timeout: float | None) -> None:
        """Hand ``task`` over; ``timeout`` seconds from now it counts as overrun."""
        assert self.ready and not self.busy
        self.task = task
        self.sent_at = time.monotonic()
        self.deadline = self.sent_at + timeout if timeout is not None else float("inf")
        try:
            self.conn.send(("task", task))
        except OSError:
            pass  # a dead child: receive() reports the crash

    def receive(self) -> TaskOutcome | None:
        """Read one message; the outcome of the task in flight, if that is what came.

        Raises
        ------
        WorkerStartError
            If the child dies before it is ready.
        """
        try:
            msg = self.conn.recv()
        except (EOFError, OSError):
            if not self.ready:
                self.fail_start("exited during start-up")
            return self.crashed()
        if msg[0] == "ready":
            self.ready = True
            self.deadline = float("inf")
            return None
        task, self.task = self.task, None
        seconds = time.monotonic() - self.sent_at
        if msg[0] == "ok":
            return TaskOutcome(task, "ok", value=msg[1], seconds=seconds)
        return TaskOutcome(task, "error", error=msg[1], detail=msg[2], seconds=seconds)

    def crashed(self) -> TaskOutcome:
        """The outcome of a task whose child died; closes this worker."""
        task, self.task = self.task, None
        seconds = time.monotonic() - self.sent_at
        try:
            code = self.proc.wait(timeout=GRACE_S)
        except subprocess.TimeoutExpired:
            code = None
        tail = self.log_tail()
        self.kill()
        what = f"the worker process {_describe_exit(code)}"
        lines = tail.splitlines()
        # faulthandler's headline says more than its list of extension modules.
        fatal = [ln for ln in lines if ln.startswith("Fatal Python error")]
        last = fatal[-1] if fatal else (lines[-1] if lines else "")
        return TaskOutcome(task, "crash", error=what + (f" ({_one_line(last)})" if last else ""),
                           detail=f"{what}; its stderr ended with:\n{tail}" if tail else what,
                           seconds=seconds)

    def overrun(self) -> TaskOutcome:
        """Stop the task in flight at its time bound; closes this worker."""
        task, self.task = self.task, None
        seconds = time.monotonic() - self.sent_at
        bound = self.deadline - self.sent_at
        how = self.kill()
        what = f"stopped after the run time limit of {bound:g} s ({how})"
        return TaskOutcome(task, "timeout", error=what, detail=what + "\n" + self.log_tail(),
                           seconds=seconds)

    def fail_start(self, what: str) -> None:
        tail = self.log_tail()
        self.kill()
        last = _one_line(tail.splitlines()[-1]) if tail else "no output"
        raise WorkerStartError(f"the worker process {what}: {last}")

    # -- ending -------------------------------------------------------------------
    def kill(self) -> str:
        """Stop the child's process group (TERM, then KILL) and remove its temp folder.

        Returns how it ended ("terminated" or "killed").
        """
        if self.closed:
            return "gone"
        self.closed = True
        how = "terminated"
        if self.owner == os.getpid():
            with contextlib.suppress(OSError):
                os.killpg(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(timeout=GRACE_S)
            except subprocess.TimeoutExpired:
                how = "killed"
            # Also whatever the child started in its group and left behind.
            with contextlib.suppress(OSError):
                os.killpg(self.proc.pid, signal.SIGKILL)
            with contextlib.suppress(subprocess.TimeoutExpired):
                self.proc.wait(timeout=GRACE_S)
        with contextlib.suppress(OSError):
            self.conn.close()
        shutil.rmtree(self.tmpdir, ignore_errors=True)
        return how

    def close(self) -> None:
        """Ask an idle child to exit; kill it if it does not."""
        if self.closed:
            return
        if self.owner == os.getpid() and not self.busy:
            with contextlib.suppress(OSError):
                self.conn.send(("stop",))
            with contextlib.suppress(subprocess.TimeoutExpired):
                self.proc.wait(timeout=GRACE_S)
        self.kill()


class BoundedPool:
    """``workers`` child processes running tasks of ``target``, each within ``timeout``.

    Parameters
    ----------
    target, init : str
        See :class:`WorkerProcess`.
    workers : int
        Children at a time (at most one per pending task).
    timeout : float, optional
        Wall seconds per task; None: no bound (a crash is still caught).

    Examples
    --------
    >>> pool = BoundedPool("math:sqrt", workers=1, timeout=5)  # doctest: +SKIP
    >>> [o.value for o in pool.map_unordered([4.0])]  # doctest: +SKIP
    [2.0]
    """

    def __init__(self, target: str, *, workers: int, timeout: float | None,
                 init: str | None = None) -> None:
        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers!r}")
        if timeout is not None and not timeout > 0:
            raise ValueError(f"timeout must be > 0 seconds, got {timeout!r}")
        self.target, self.init = target, init
        self.workers, self.timeout = workers, timeout

    def map_unordered(self, tasks: Iterable[Any]) -> Iterator[TaskOutcome]:
        """One outcome per task, in completion order.

        Closing the iterator early (or an exception, Ctrl-C) stops every child.

        Raises
        ------
        WorkerStartError
            If a child cannot start.
        """
        pending = deque(tasks)
        live: list[WorkerProcess] = []
        try:
            while pending or any(w.busy for w in live):
                live = [w for w in live if not w.closed]
                busy = sum(w.busy for w in live)
                while len(live) < min(self.workers, len(pending) + busy):
                    live.append(WorkerProcess(self.target, self.init))
                for w in live:
                    if w.ready and not w.busy and pending:
                        w.send(pending.popleft(), self.timeout)
                yield from self._step(live)
        finally:
            for w in live:
                w.close()

    def _step(self, live: list[WorkerProcess]) -> Iterator[TaskOutcome]:
        """Wait for the next message or deadline and turn it into outcomes."""
        waiting = [w for w in live if not w.closed and (w.busy or not w.ready)]
        if not waiting:
            return
        now = time.monotonic()
        soonest = min(w.deadline for w in waiting)
        pause = None if soonest == float("inf") else max(soonest - now, 0.0)
        by_conn = {w.conn: w for w in waiting}
        # Messages first: a task that finished just before its deadline counts as done.
        for conn in wait(list(by_conn), timeout=pause):
            out = by_conn[conn].receive()
            if out is not None:
                yield out
        now = time.monotonic()
        for w in waiting:
            if w.closed or w.deadline > now:
                continue
            if not w.ready:
                w.fail_start(f"did not start within {START_TIMEOUT_S:g} s")
            elif w.busy:
                yield w.overrun()


# -- one child per thread (inside a Dask task) -----------------------------------------
_local = threading.local()
_all: list[WorkerProcess] = []
_all_lock = threading.Lock()


def run_bounded(target: str, task: Any, timeout: float | None,
                init: str | None = None) -> TaskOutcome:
    """Run ``target(task)`` in this thread's worker process within ``timeout`` seconds.

    The child stays up for the next call from the same thread (warm caches) and is
    replaced after a timeout or crash. Meant for a Dask task: the Dask worker thread
    stays free of the run, so a hang cannot take the Dask worker with it.

    Raises
    ------
    WorkerStartError
        If the child cannot start.
    """
    w: WorkerProcess | None = getattr(_local, "worker", None)
    key = (target, init)
    if w is None or w.closed or w.owner != os.getpid() or getattr(_local, "key", None) != key:
        if w is not None:
            w.close()
        w = WorkerProcess(target, init)
        _local.worker, _local.key = w, key
        with _all_lock:
            _all.append(w)
        w.wait_ready()
    w.send(task, timeout)
    while True:
        pause = None if w.deadline == float("inf") else max(w.deadline - time.monotonic(), 0.0)
        if w.conn.poll(pause):
            out = w.receive()
            if out is not None:
                break
        else:
            out = w.overrun()
            break
    if w.closed:
        _local.worker = None
    return out


def _close_all() -> None:
    with _all_lock:
        for w in _all:
            if w.owner == os.getpid():
                w.close()
        _all.clear()


atexit.register(_close_all)


# -- the child's side -------------------------------------------------------------------
def _resolve(name: str) -> Callable[..., Any]:
    module, _, attr = name.partition(":")
    return getattr(importlib.import_module(module), attr)


def _watch_parent(parent: int) -> None:  # pragma: no cover - runs in the child
    """Exit when the parent is gone (killed without a chance to stop its children)."""
    while True:
        time.sleep(1.0)
        if os.getppid() != parent:
            os._exit(1)


def _terminate(signum: int, frame: Any) -> None:  # pragma: no cover - runs in the child
    # Unwind through the task's finally blocks and atexit handlers (temp files, the OMPL
    # guard's worker), then exit.
    raise SystemExit(128 + signum)


def _serve(fd: int, target: str, init: str | None) -> None:  # pragma: no cover - child
    """The child's loop: report ready, then run each task and send its outcome."""
    import faulthandler

    faulthandler.enable()  # a segfault leaves the Python stack in the log
    conn = Connection(fd)
    threading.Thread(target=_watch_parent, args=(os.getppid(),), daemon=True).start()
    signal.signal(signal.SIGTERM, _terminate)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides
    func = _resolve(target)
    if init:
        _resolve(init)()
    conn.send(("ready",))
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg[0] != "task":
            return
        try:
            out: tuple[Any, ...] = ("ok", func(msg[1]))
        except Exception as e:  # noqa: BLE001 - reported to the parent as the task's error
            out = ("error", f"{type(e).__name__}: {_one_line(e)}", traceback.format_exc())
        try:
            conn.send(out)
        except Exception as e:  # noqa: BLE001 - e.g. an unpicklable return value
            conn.send(("error", f"{type(e).__name__}: {_one_line(e)}", traceback.format_exc()))
