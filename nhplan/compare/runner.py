"""Run every (problem, planner, metric, seed) in its own process, locally or on Dask.

:func:`run_one` is the unit both executors share: it starts one process for one run (forked
from a fork server that has imported nhplan, OMPL, FCL and the compiled kernels once), waits for
its record, and turns faults into records: a process that dies without one (a segfault inside
OMPL) gives status ``crash``, one that overruns its time limit by :data:`KILL_AFTER` seconds is
killed and gives ``timeout``.  The local executor runs ``workers`` of these at once from a thread
pool; the Dask executor submits the same calls to a ``dask.distributed`` cluster, so identical
seeds give identical records on both.  Records are written atomically by the caller as runs
finish (:func:`run_specs`), so Ctrl-C loses at most the runs in flight.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import signal
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from multiprocessing.connection import Connection
from multiprocessing.connection import wait as mp_wait
from pathlib import Path
from typing import Any

from nhplan.compare.records import RunSpec, load_record, record_path, save_record
from nhplan.errors import InputError

__all__ = ["KILL_AFTER", "Progress", "reset", "run_one", "run_specs", "stop_all"]

#: Seconds past its time limit after which a run's process is killed (status ``timeout``).
KILL_AFTER = 20.0

#: Seconds a run's process may take to start (the fork server's first start imports everything).
STARTUP = 120.0

Target = Callable[[RunSpec], dict[str, Any]]
#: ``progress(done, total, failures, record)`` after every finished run.
Progress = Callable[[int, int, int, dict[str, Any]], None]

_ctx_lock = threading.Lock()
_ACTIVE: set[Any] = set()
_STOP = threading.Event()


def _context() -> Any:
    ctx = mp.get_context("forkserver")
    with _ctx_lock:
        ctx.set_forkserver_preload(["nhplan.compare._preload"])
        if threading.current_thread() is threading.main_thread():
            _start_fork_server()
    return ctx


def _start_fork_server() -> None:
    """Start the fork server (if it is not running) with SIGINT ignored; main thread only.

    A terminal's Ctrl-C reaches the whole process group.  A fork server that inherits SIGINT
    ignored never installs Python's KeyboardInterrupt handler (Python installs it only over
    the default action), so Ctrl-C while it imports its preload prints nothing; once running,
    the fork server ignores SIGINT anyway, and so does every run (:func:`_child`).  Blocking
    the signal instead does not work: the interpreter starts with an empty signal mask.
    """
    from multiprocessing import forkserver

    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        forkserver.ensure_running()
    finally:
        signal.signal(signal.SIGINT, old)


def _stop_fork_server() -> None:
    """Kill the fork server (a later run starts a new one).

    It ignores SIGINT, and while it is still importing its preload it does not notice that
    the comparison has gone: left alone it would outlive an interrupted comparison by the
    seconds its imports take.  Runs forked from it die with it (``PR_SET_PDEATHSIG``).
    """
    from multiprocessing import forkserver

    # ``_forkserver_pid`` is the stdlib's own record of the server it started (CPython 3.8+)
    pid = getattr(forkserver._forkserver, "_forkserver_pid", None)
    if pid is None:
        return
    with contextlib.suppress(OSError):
        os.kill(pid, signal.SIGKILL)


def _child(target: Target, spec: RunSpec, conn: Connection) -> None:  # pragma: no cover
    import ctypes
    import sys

    if sys.platform.startswith("linux"):  # die with the fork server, i.e. with the comparison
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None).prctl(1, signal.SIGKILL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the comparison handles Ctrl-C
    conn.send(("start", None))
    conn.send(("done", target(spec)))
    conn.close()


def run_one(spec: RunSpec, target: Target | None = None,
            kill_after: float = KILL_AFTER) -> dict[str, Any] | None:
    """Run ``spec`` in a fresh process and return its record.

    Parameters
    ----------
    spec
        The run.
    target
        The function run in the process (default :func:`nhplan.compare.worker.measure`); a
        module-level function so the process can import it.
    kill_after
        Seconds past ``spec.time_limit`` after which the process is killed.

    Returns
    -------
    dict or None
        The record (status ``crash`` or ``timeout`` when the process died or was killed);
        ``None`` when the comparison is being stopped (Ctrl-C), so no record is written.

    Examples
    --------
    >>> rec = run_one(RunSpec("maps/open_field.yaml", 0, "rrtconnect", "reeds_shepp", 0, 1.0))
    >>> rec["status"], rec["feasible"]
    ('exact', True)
    """
    if target is None:
        from nhplan.compare.worker import measure as target
    if mp.current_process().daemon:  # a Dask worker process: its runs are our children
        mp.current_process()._config["daemon"] = False  # type: ignore[attr-defined]
    ctx = _context()
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(target, spec, child), name=f"nhplan-{spec.label}")
    t0 = time.perf_counter()
    try:
        proc.start()  # the fork server was started by the main thread (_context, run_specs)
    except (EOFError, OSError):
        if _STOP.is_set():  # the fork server was killed by stop_all while it started
            child.close()
            parent.close()
            return None
        raise
    child.close()
    _ACTIVE.add(proc)
    record: dict[str, Any] | None = None
    started: float | None = None
    status, message = "crash", ""
    try:
        # The clock starts when the run's process does (a fork server starting up, or a busy
        # machine, must not count as the run overrunning); it may take STARTUP s to start.
        deadline = t0 + STARTUP
        while record is None:
            left = deadline - time.perf_counter()
            if left <= 0:
                proc.kill()
                status = "timeout"
                message = f"the run overran its time limit by {kill_after:g} s and was killed"
                break
            ready = mp_wait([parent, proc.sentinel], timeout=min(left, 0.5))
            if _STOP.is_set():
                break
            if parent in ready or parent.poll():
                try:
                    kind, payload = parent.recv()
                except (EOFError, OSError):
                    break
                if kind == "start":
                    started = time.perf_counter() - t0
                    deadline = time.perf_counter() + spec.time_limit + kill_after
                else:
                    record = payload
            elif proc.sentinel in ready:
                break
    finally:
        proc.join(timeout=5)
        if proc.is_alive():
            proc.kill()
            proc.join()
        _ACTIVE.discard(proc)
        parent.close()
    if _STOP.is_set():
        return None
    if record is not None:
        record["process_start_time"] = started
        return record
    if status == "crash":
        code = proc.exitcode
        if code is not None and code < 0:
            message = f"the run's process died of {signal.Signals(-code).name}"
        else:
            message = f"the run's process died (exit code {code})"
    from nhplan.compare.worker import empty_record

    out = empty_record(spec)
    out.update(status=status, error=message, wall_time=time.perf_counter() - t0)
    return out


def stop_all() -> None:
    """Kill every run process this process started and make waiting runs return ``None``.

    Examples
    --------
    >>> stop_all(); reset()
    """
    _STOP.set()
    for proc in list(_ACTIVE):
        with contextlib.suppress(OSError, ValueError):
            proc.kill()
    _stop_fork_server()


def reset() -> None:
    """Allow runs again after :func:`stop_all`.

    Examples
    --------
    >>> reset()
    """
    _STOP.clear()


def _is_failure(rec: dict[str, Any]) -> bool:
    return rec.get("status") in {"error", "crash"}


def run_specs(
    specs: Sequence[RunSpec],
    out_dir: str | Path,
    *,
    workers: int = 1,
    executor: str = "local",
    scheduler: str | None = None,
    kill_after: float = KILL_AFTER,
    target: Target | None = None,
    progress: Progress | None = None,
) -> list[dict[str, Any]]:
    """Run every spec without a record under ``out_dir`` and return all records, in order.

    Parameters
    ----------
    specs
        The runs; those with a whole record in ``out_dir/runs`` are skipped (resume).
    out_dir
        The comparison's folder.
    workers
        Runs at once (local executor), or threads per Dask worker for a new ``LocalCluster``.
    executor
        ``"local"`` or ``"dask"`` (needs ``nhplan[distributed]``).
    scheduler
        A Dask scheduler address; ``None`` starts a ``LocalCluster`` on this machine.
    kill_after
        Seconds past a run's time limit before its process is killed.
    target
        The function each run's process calls (tests replace it).
    progress
        Called after each finished run with ``(done, total, failures, record)``.

    Returns
    -------
    list of dict
        One record per spec, in the order of ``specs``.

    Examples
    --------
    >>> import tempfile
    >>> spec = RunSpec("maps/open_field.yaml", 0, "hybrid-astar", "reeds_shepp", 0, 1.0)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     [r["status"] for r in run_specs([spec], d)]
    ['exact']
    """
    if workers < 1:
        raise InputError(f"must be at least 1, got {workers}", field="workers")
    records: dict[int, dict[str, Any]] = {}
    todo: list[int] = []
    for i, spec in enumerate(specs):
        rec = load_record(record_path(out_dir, spec))
        if rec is not None and rec.get("key") == spec.key:
            records[i] = rec
        else:
            todo.append(i)
    total = len(specs)
    failures = sum(1 for r in records.values() if _is_failure(r))
    done = len(records)

    def finished(i: int, rec: dict[str, Any] | None) -> None:
        nonlocal done, failures
        if rec is None:
            return
        save_record(out_dir, specs[i], rec)
        records[i] = load_record(record_path(out_dir, specs[i])) or rec
        done += 1
        failures += _is_failure(rec)
        if progress is not None:
            progress(done, total, failures, rec)

    if progress is not None and done:
        progress(done, total, failures, {})
    reset()
    if todo and (executor == "local" or scheduler is None):
        _context()  # from the main thread: the fork server starts with SIGINT ignored
    try:
        if executor == "local":
            _run_local(specs, todo, workers, kill_after, target, finished)
        elif executor == "dask":
            _run_dask(specs, todo, workers, scheduler, kill_after, target, finished)
        else:
            raise InputError(f"must be 'local' or 'dask', got {executor!r}", field="executor")
    except BaseException:
        stop_all()
        raise
    return [records[i] for i in range(total)]


def _run_local(specs: Sequence[RunSpec], todo: list[int], workers: int, kill_after: float,
               target: Target | None, finished: Callable[[int, Any], None]) -> None:
    if not todo:
        return
    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="nhplan-run")
    futures: dict[Future[Any], int] = {}
    try:
        for i in todo:
            futures[pool.submit(run_one, specs[i], target, kill_after)] = i
        pending = set(futures)
        while pending:
            ready, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            for fut in sorted(ready, key=lambda f: futures[f]):
                finished(futures[fut], fut.result())
    finally:
        if _STOP.is_set() or any(not f.done() for f in futures):
            stop_all()
        pool.shutdown(wait=True, cancel_futures=True)


def _run_dask(specs: Sequence[RunSpec], todo: list[int], workers: int, scheduler: str | None,
              kill_after: float, target: Target | None,
              finished: Callable[[int, Any], None]) -> None:
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise InputError("the dask executor needs the extra: pip install 'nhplan[distributed]'",
                         field="executor") from None
    if not todo:
        return
    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=1, threads_per_worker=workers, processes=False,
                               dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        futs = {client.submit(run_one, specs[i], target, kill_after, pure=False,
                              key=f"nhplan-{specs[i].key}"): i for i in todo}
        for fut in as_completed(list(futs)):
            finished(futs[fut], fut.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
