"""Run one backend call in a forked child: seeding, a watchdog, and faults turned into values.

OMPL's global RNG can be seeded only before the first planner or sampler of a process exists,
so a backend that declares ``isolated`` runs in a child forked from the caller for every query:
the child seeds first, plans over the collision checkers it inherited (built once by the
:class:`~nhplan.Planner`), sends back plain data through a pipe and leaves through
``os._exit`` (no OMPL destructors at interpreter shutdown, so no nanobind "leaked" lines).  The
caller may import OMPL itself (the :class:`~nhplan.Planner` does, so that children do not
import it again) as long as it never builds a planner.  The child dies with its parent
(``PR_SET_PDEATHSIG``).  A child that crashes (a segfault inside OMPL) or overruns its deadline
by far is reported as an :class:`Outcome` with status ``error``/``timeout`` and a message, and
the caller keeps working.  Inside a daemonic process (which may not fork) or where ``fork`` is
unavailable the call runs inline and ``stats["isolated"]`` is False.
"""

from __future__ import annotations

import ctypes
import faulthandler
import gc
import multiprocessing as mp
import os
import pickle
import select
import signal
import sys
import time
import traceback
from collections.abc import Callable

from nhplan.errors import InputError, PlannerError
from nhplan.planning.backend import Outcome
from nhplan.trajectory import Trajectory

__all__ = ["decode", "run_isolated"]

#: Seconds a child may overrun its deadline before it is killed.
GRACE = 5.0


def _die_with_parent(parent_pid: int) -> None:
    """Ask Linux to kill this process when its parent dies (a killed CLI leaves no planner)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)


def _child(write_fd: int, work: Callable[[], Outcome], parent_pid: int) -> None:
    code = 0
    try:
        _die_with_parent(parent_pid)
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C
        faulthandler.disable()  # a crash is reported by the parent, in one line
        payload: tuple[str, object]
        try:
            payload = ("ok", work())
        except InputError as err:
            payload = ("input", (err.message, err.source, err.field, err.line))
        except BaseException as err:  # report every failure to the parent
            payload = ("error", (type(err).__name__, str(err), traceback.format_exc()))
        data = pickle.dumps(payload, protocol=pickle.HIGHEST_PROTOCOL)
        with os.fdopen(write_fd, "wb") as fh:
            fh.write(data)
    except BaseException:
        code = 1
    finally:
        os._exit(code)


def _failed(message: str) -> Outcome:
    return Outcome("error", Trajectory.empty(), 0.0, {"error": message})


def run_isolated(work: Callable[[], Outcome], deadline: float, grace: float = GRACE) -> Outcome:
    """Run ``work()`` in a forked child and return its outcome.

    Parameters
    ----------
    work
        The backend call (a closure over the problem, checkers and configuration, which the
        child inherits through the fork: nothing is pickled on the way in).
    deadline
        ``time.perf_counter()`` time by which the backend stops itself.
    grace
        Seconds past ``deadline`` after which the child is killed (default :data:`GRACE`).

    Returns
    -------
    Outcome
        The child's outcome; status ``"error"`` with ``stats["error"]`` if it died or hung.

    Raises
    ------
    InputError
        When the backend refused its input (re-raised with its field).

    Examples
    --------
    The child builds the outcome; the caller gets it back through the pipe:

    >>> import os, time
    >>> from nhplan import Trajectory
    >>> work = lambda: Outcome("exact", Trajectory.of([[0, 0, 0], [1, 0, 0]]), 0.0, {"n": 1})
    >>> out = run_isolated(work, deadline=time.perf_counter() + 5.0)
    >>> out.status, out.trajectory.length, out.stats["n"], out.stats["isolated"]
    ('exact', 1.0, 1, True)

    A child that dies is an ``error`` outcome, and the caller carries on:

    >>> out = run_isolated(lambda: os._exit(3), deadline=time.perf_counter() + 5.0)
    >>> out.status, out.stats["error"]
    ('error', 'the planning process died (exit code 3)')
    """
    if mp.current_process().daemon or not hasattr(os, "fork"):
        out = work()
        gc.collect()  # OMPL objects in reference cycles would be reported as leaked at exit
        out.stats["isolated"] = False
        return out
    t_fork = time.perf_counter()
    read_fd, write_fd = os.pipe()
    parent = os.getpid()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - runs in the child
        os.close(read_fd)
        _child(write_fd, work, parent)
    os.close(write_fd)
    chunks: list[bytes] = []
    killed = False
    try:
        while True:
            wait = deadline + grace - time.perf_counter()
            if wait <= 0:
                os.kill(pid, signal.SIGKILL)
                killed = True
                break
            ready, _, _ = select.select([read_fd], [], [], wait)
            if not ready:
                continue
            chunk = os.read(read_fd, 1 << 20)
            if not chunk:
                break
            chunks.append(chunk)
    except BaseException:  # Ctrl-C or an error here: take the child with us
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        raise
    finally:
        os.close(read_fd)
    _, status = os.waitpid(pid, 0)
    if killed:
        out = _failed(f"the planning process overran its time limit by {grace:g} s and was "
                      "killed")
        out.status = "timeout"
        return out
    result = decode(chunks, status)
    # Fork, hand-back and reaping: the cost of isolation beyond the backend's own work.
    result.stats["isolation_time"] = time.perf_counter() - t_fork - result.planning_time
    return result


def decode(chunks: list[bytes], status: int, *, raise_errors: bool = True) -> Outcome:
    """The outcome a planning child sent (``chunks`` read from its pipe; ``status`` from
    ``waitpid``): a crash is an ``error`` outcome naming the signal or exit code.

    Parameters
    ----------
    chunks, status
        What the child wrote, and how it ended.
    raise_errors
        Raise :class:`~nhplan.errors.PlannerError` for an exception inside the backend (the
        default), or return it as an ``error`` outcome (a portfolio member).

    Raises
    ------
    InputError
        The backend refused its input.

    Examples
    --------
    >>> import pickle, signal
    >>> from nhplan.trajectory import Trajectory
    >>> sent = pickle.dumps(("ok", Outcome("exact", Trajectory.empty(), 0.1)))
    >>> decode([sent], 0).status
    'exact'
    >>> decode([], signal.SIGSEGV).stats["error"]  # a wait status: killed by signal 11
    'the planning process died of SIGSEGV'
    """
    if not chunks:
        if os.WIFSIGNALED(status):
            sig = signal.Signals(os.WTERMSIG(status)).name
            return _failed(f"the planning process died of {sig}")
        return _failed(f"the planning process died (exit code {os.WEXITSTATUS(status)})")
    kind, payload = pickle.loads(b"".join(chunks))
    if kind == "input":
        message, source, field, line = payload
        raise InputError(message, source=source, field=field, line=line)
    if kind == "error":
        name, message, tb = payload
        if not raise_errors:
            return _failed(f"planning failed: {name}: {message}")
        raise PlannerError(f"planning failed: {name}: {message}\n{tb}")
    result: Outcome = payload
    result.stats["isolated"] = True
    return result
