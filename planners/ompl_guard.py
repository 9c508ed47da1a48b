"""The process guard: run a call in a short-lived worker process that cannot stall or
kill the caller.

Every OMPL call runs in a worker forked from a clean, pre-warmed "zygote" process. The
worker arms a ``SIGALRM`` timer at the guard timeout (the default action kills it even
when it is stuck in C++ holding the GIL, which is how ``PRMstar.solve`` deadlocks), the
parent waits on the zygote's report with a timeout, and a killed or crashed worker
becomes an outcome with a reason (:class:`GuardOutcome`) instead of a stalled or dead
run. Forking per call also gives each plan a fresh OMPL random number generator, so
``ou.RNG.setSeed`` (which works only once per process) seeds every call.
"""

from __future__ import annotations

import atexit
import contextlib
import importlib
import os
import pickle
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import Any

from scoutplan.errors import PlanningError

__all__ = ["GUARD_MODES", "GuardOutcome", "OMPLWorkerError", "run_guarded"]

GUARD_MODES = ("subprocess", "inline")

# Seconds the parent waits beyond the worker's own SIGALRM deadline before it kills the
# worker itself and restarts the zygote (covers a worker that blocks SIGALRM).
_GUARD_GRACE = 5.0
# Seconds allowed for the zygote to fork a worker and say so.
_FORK_TIMEOUT = 30.0
# Zygote start-up (python + numpy + numba cache load + ompl import) is ~0.5 s here.
_ZYGOTE_START_TIMEOUT = 120.0


class OMPLWorkerError(RuntimeError):
    """The OMPL stage raised a Python exception (a bug, not a hang or crash), or the
    worker process could not start.

    Not a :class:`~scoutplan.ScoutplanError`: it is never the user's input, so the CLI
    reports it as an internal error (exit 1), not as bad input (exit 2).

    The message carries the worker's traceback. Hangs and crashes do not raise: they
    return NOT_FOUND with ``info["guard"]`` set to ``"timeout"`` or ``"crash"``.
    """


@dataclass(frozen=True)
class GuardOutcome:
    """What a guarded call produced.

    Attributes
    ----------
    status : {"ok", "error", "timeout", "crash"}
        "ok": ``value`` holds the return value; "error": the callee raised (``detail``
        has the traceback); "timeout": killed at the guard timeout; "crash": the worker
        died (signal or exit code in ``detail``).
    value : Any
    detail : str
    log : str
        What OMPL printed (stdout/stderr of the worker), at most 4 kB.
    seconds : float
        Wall time of the call as seen by the caller, including the fork.
    """

    status: str
    value: Any = None
    detail: str = ""
    log: str = ""
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        """True if the callee returned normally."""
        return self.status == "ok"


def _resolve_target(target: str) -> Any:
    module, _, attr = target.partition(":")
    return getattr(importlib.import_module(module), attr)


def _zygote_main(fd: int, workdir: str) -> None:  # pragma: no cover - zygote process
    """Serve jobs: fork a worker per job, report its pid and its exit status.

    Only the zygote writes to the socket (workers write their results to files), so
    messages never interleave and a worker killed mid-write cannot corrupt the stream.
    The zygote exits when the parent's end of the socket closes (also when the parent is
    killed), removing the parent's scratch directory.
    """
    conn = Connection(fd)
    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def leave() -> None:
        # Every way out removes the parent's scratch directory: the parent may have
        # been killed (SIGTERM, SIGKILL) without running its own clean-up.
        shutil.rmtree(workdir, ignore_errors=True)
        os._exit(0)

    # A SIGTERM to the zygote itself (e.g. to a whole process tree) cleans up too.
    signal.signal(signal.SIGTERM, lambda *_: leave())
    try:
        _serve(conn, fd, leave)
    finally:  # any exception (e.g. a parent gone before "ready") cleans up too
        leave()


def _serve(conn: Connection, fd: int, leave: Any) -> None:  # pragma: no cover - zygote
    """The zygote's work: warm up, say ready, then fork a worker per job."""
    # Pre-load what every worker needs so that a fork starts warm.
    from .ompl_kernels import warm_kernels
    from .ompl_problem import ompl_modules

    ompl_modules()
    warm_kernels()
    for name in ("scoutplan.planners.ompl_rrtstar", "scoutplan.planners.ompl_prmstar"):
        with contextlib.suppress(Exception):
            importlib.import_module(name)
    conn.send(("ready", os.getpid()))
    while True:
        try:
            target, args, result_path, timeout = conn.recv()
        except (EOFError, OSError):
            leave()
        pid = os.fork()
        if pid == 0:
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
            _worker(fd, target, args, result_path, timeout)
        try:
            conn.send(("forked", pid))
        except OSError:
            os.kill(pid, signal.SIGKILL)
            leave()
        # Wait for the worker, but notice a parent that went away meanwhile (its end of
        # the socket closes): then kill the worker and leave, instead of letting it run
        # to its guard timeout with nobody to read its result.
        status = _wait_worker(conn, pid)
        if status is None:
            leave()
        try:
            conn.send(("exit", pid, status))
        except OSError:
            leave()


def _wait_worker(conn: Connection, pid: int) -> int | None:  # pragma: no cover - zygote
    """The worker's wait status, or None (worker killed) if the parent's end of the
    socket closed first. Waits on a pidfd and the socket at once where Linux has pidfds,
    else polls the socket every 50 ms."""
    import select

    try:
        pidfd = os.pidfd_open(pid)
    except (AttributeError, OSError):
        pidfd = -1
    try:
        while True:
            done, status = os.waitpid(pid, os.WNOHANG)
            if done:
                return status
            if pidfd >= 0:
                ready, _, _ = select.select([conn.fileno(), pidfd], [], [])
                parent_gone = conn.fileno() in ready
            else:
                parent_gone = conn.poll(0.05)
            if parent_gone:
                # The parent sends nothing while a job runs: readable means closed.
                with contextlib.suppress(OSError):
                    os.kill(pid, signal.SIGKILL)
                with contextlib.suppress(OSError):
                    os.waitpid(pid, 0)
                return None
    finally:
        if pidfd >= 0:
            os.close(pidfd)


def _worker(
    fd: int, target: str, args: tuple[Any, ...], result_path: str, timeout: float
) -> None:  # pragma: no cover - runs in a forked worker
    code = 0
    try:
        os.close(fd)
        signal.signal(signal.SIGALRM, signal.SIG_DFL)  # default action: terminate
        signal.setitimer(signal.ITIMER_REAL, max(timeout, 1e-3))
        log_fd = os.open(result_path + ".log", os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
        os.dup2(log_fd, 1)
        os.dup2(log_fd, 2)
        try:
            value: tuple[str, Any] = ("ok", _resolve_target(target)(*args))
        except BaseException:  # noqa: BLE001 - everything goes back to the parent
            value = ("error", traceback.format_exc())
        tmp = result_path + ".tmp"
        with open(tmp, "wb") as f:
            try:
                pickle.dump(value, f, protocol=pickle.HIGHEST_PROTOCOL)
            except Exception:  # noqa: BLE001 - e.g. an unpicklable return value
                f.seek(0)
                f.truncate()
                pickle.dump(("error", traceback.format_exc()), f)
        os.replace(tmp, result_path)
    except BaseException:  # noqa: BLE001
        code = 70
    finally:
        os._exit(code)


def _recv_within(conn: Connection, seconds: float) -> Any:
    """Receive one message, or raise TimeoutError after ``seconds``."""
    if not conn.poll(seconds):
        raise TimeoutError
    return conn.recv()


def _scratch_root() -> str | None:
    """Where the workers' result files go: ``$SCOUTPLAN_OMPL_SCRATCH`` if set, else
    /dev/shm (memory) where it exists, else the system's temporary folder."""
    env = os.environ.get("SCOUTPLAN_OMPL_SCRATCH")
    if env:
        return env
    return "/dev/shm" if os.path.isdir("/dev/shm") else None


class _Zygote:
    """The parent's handle on one zygote process (see :func:`_zygote_main`)."""

    def __init__(self) -> None:
        self.owner = os.getpid()
        self.dir = tempfile.mkdtemp(prefix="scoutplan-ompl-", dir=_scratch_root())
        ours, theirs = socket.socketpair()
        env = dict(os.environ)
        paths = [p if p else os.getcwd() for p in sys.path]
        env["PYTHONPATH"] = os.pathsep.join(dict.fromkeys(paths))
        code = (f"import scoutplan.planners.ompl_guard as g; "
                f"g._zygote_main({theirs.fileno()}, {self.dir!r})")
        try:
            self.proc = subprocess.Popen(
                [sys.executable, "-c", code],
                pass_fds=(theirs.fileno(),),
                stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL,
                env=env,
                start_new_session=True,  # terminal Ctrl-C goes to the parent only
            )
        finally:
            theirs.close()
        self.conn = Connection(ours.detach())
        self.jobs = 0
        try:
            msg = _recv_within(self.conn, _ZYGOTE_START_TIMEOUT)
        except (TimeoutError, EOFError, OSError) as e:
            self.close()
            raise OMPLWorkerError(f"the OMPL worker process did not start ({e!r})") from None
        if msg[0] != "ready":
            self.close()
            raise OMPLWorkerError(f"the OMPL worker process sent {msg!r} instead of ready")

    def alive(self) -> bool:
        return self.owner == os.getpid() and self.proc.poll() is None

    def close(self) -> None:
        if self.owner == os.getpid():
            with contextlib.suppress(Exception):
                self.conn.close()
            with contextlib.suppress(Exception):
                self.proc.kill()
                self.proc.wait(5)
        shutil.rmtree(self.dir, ignore_errors=True)

    def _abandon(self, pid: int) -> None:
        """Kill a worker whose answer will not come, and drop this zygote with it."""
        with contextlib.suppress(OSError):
            os.kill(pid, signal.SIGKILL)
        self.close()
        _drop_zygote(self)

    def run(self, target: str, args: tuple[Any, ...], timeout: float) -> GuardOutcome:
        t0 = time.perf_counter()
        self.jobs += 1
        result_path = os.path.join(self.dir, f"job{self.jobs}")
        try:
            self.conn.send((target, args, result_path, timeout))
            msg = _recv_within(self.conn, _FORK_TIMEOUT)
        except (TimeoutError, EOFError, OSError) as e:
            raise _ZygoteBroken(repr(e)) from None
        if msg[0] != "forked":
            raise _ZygoteBroken(f"unexpected message {msg!r}")
        pid = msg[1]
        try:
            msg = _recv_within(self.conn, timeout + _GUARD_GRACE)
        except TimeoutError:
            # The worker outlived its own SIGALRM deadline: kill it ourselves and drop the
            # zygote (its stream may be in any state).
            self._abandon(pid)
            return GuardOutcome(
                "timeout",
                detail=f"killed after {timeout + _GUARD_GRACE:.3g} s",
                log=_read_log(result_path),
                seconds=time.perf_counter() - t0,
            )
        except (EOFError, OSError) as e:
            self._abandon(pid)
            return GuardOutcome(
                "crash",
                detail=f"the OMPL worker process died ({e!r})",
                seconds=time.perf_counter() - t0,
            )
        except BaseException:
            # KeyboardInterrupt and friends: do not leave the worker running.
            self._abandon(pid)
            raise
        status = msg[2]
        log = _read_log(result_path)
        seconds = time.perf_counter() - t0
        if os.WIFSIGNALED(status):
            sig = os.WTERMSIG(status)
            _cleanup(result_path)
            if sig == signal.SIGALRM:
                return GuardOutcome(
                    "timeout",
                    detail=f"stopped at the guard timeout of {timeout:.3g} s",
                    log=log,
                    seconds=seconds,
                )
            return GuardOutcome(
                "crash",
                detail=f"the OMPL worker was killed by {signal.Signals(sig).name}",
                log=log,
                seconds=seconds,
            )
        code = os.WEXITSTATUS(status)
        try:
            with open(result_path, "rb") as f:
                kind, value = pickle.load(f)
        except (OSError, EOFError, pickle.UnpicklingError) as e:
            return GuardOutcome(
                "crash",
                detail=f"the OMPL worker exited with code {code} and no result "
                f"({e.__class__.__name__})",
                log=log,
                seconds=seconds,
            )
        finally:
            _cleanup(result_path)
        if kind == "error":
            return GuardOutcome("error", detail=value, log=log, seconds=seconds)
        return GuardOutcome("ok", value=value, log=log, seconds=seconds)


class _ZygoteBroken(Exception):
    pass


def _read_log(result_path: str) -> str:
    try:
        with open(result_path + ".log", "rb") as f:
            text = f.read(4096).decode("utf-8", "replace")
    except OSError:
        return ""
    return text.strip()


def _cleanup(result_path: str) -> None:
    for suffix in ("", ".tmp", ".log"):
        with contextlib.suppress(OSError):
            os.unlink(result_path + suffix)


_zygote: _Zygote | None = None
_zygote_lock = threading.Lock()


def _drop_zygote(z: _Zygote) -> None:
    global _zygote
    if _zygote is z:
        _zygote = None


def _get_zygote() -> _Zygote:
    global _zygote
    if _zygote is not None and not _zygote.alive():
        if _zygote.owner == os.getpid():
            _zygote.close()
        else:
            # Inherited through fork(): drop our copy of the parent's socket (closing a
            # copy does not disturb the parent) and start a zygote of our own.
            with contextlib.suppress(Exception):
                _zygote.conn.close()
        _zygote = None
    if _zygote is None:
        _zygote = _Zygote()
    return _zygote


@atexit.register
def _shutdown_zygote() -> None:
    global _zygote
    if _zygote is not None and _zygote.owner == os.getpid():
        _zygote.close()
    _zygote = None


def run_guarded(
    target: str, args: tuple[Any, ...], timeout: float, mode: str = "subprocess"
) -> GuardOutcome:
    """Run ``target(*args)`` so that a hang or crash cannot stall or kill the caller.

    Parameters
    ----------
    target : str
        ``"module:function"``, importable in a fresh interpreter.
    args : tuple
        Picklable arguments (sent to the worker once; not copied again by the fork).
    timeout : float
        Seconds. The worker is terminated by ``SIGALRM`` at this deadline; the caller
        returns at most a few seconds later whatever the worker does.
    mode : {"subprocess", "inline"}
        "inline" calls the function in this process (no protection).

    Returns
    -------
    GuardOutcome
        The return value, or why there is none. Calls are serialised (one worker at a
        time per process).

    Examples
    --------
    >>> run_guarded("time:sleep", (60,), timeout=0.5).status  # doctest: +SKIP
    'timeout'
    """
    if mode == "inline":
        t0 = time.perf_counter()
        try:
            value = _resolve_target(target)(*args)
        except Exception:  # noqa: BLE001
            return GuardOutcome(
                "error", detail=traceback.format_exc(), seconds=time.perf_counter() - t0
            )
        return GuardOutcome("ok", value=value, seconds=time.perf_counter() - t0)
    if mode != "subprocess":
        raise PlanningError(f"guard must be one of {GUARD_MODES}, got {mode!r}")
    with _zygote_lock:
        for attempt in (0, 1):
            z = _get_zygote()
            try:
                return z.run(target, args, timeout)
            except _ZygoteBroken as e:
                # The zygote itself failed before forking (it should not): start a fresh
                # one and try once more.
                z.close()
                _drop_zygote(z)
                if attempt:
                    return GuardOutcome("crash", detail=f"OMPL worker unavailable: {e}")
            except BaseException:
                # Interrupted mid-protocol (e.g. KeyboardInterrupt): the stream may hold
                # unread messages, so this zygote cannot be trusted with the next job.
                z.close()
                _drop_zygote(z)
                raise
    raise AssertionError("unreachable")  # pragma: no cover

