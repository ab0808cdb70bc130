"""Use the machine's second core for independent post-processing (re-propagation checks,
figures) through a process pool forked from the running process.

Forking copies the loaded modules, so workers start in milliseconds and need nothing
re-imported; where ``fork`` does not exist (Windows, macOS' default) or there is one CPU,
:func:`fork_pool` returns ``None`` and callers run the work in-process.

While a pool's last tasks run and a worker has nothing left to do, the process that waits for
them does the work it was given for such moments (:func:`while_waiting`: e.g. importing what
it needs next), on the core that would otherwise idle.

The workers ignore SIGINT and take SIGTERM's default (:func:`hgvmodel.interrupts.in_child`):
a Ctrl-C reaches the whole process group, and the parent decides. When the parent's work
with a pool ends in an exception -- an interrupt, a failed task -- it stops the workers at
once (:func:`abandon`) instead of waiting for their tasks, so no worker outlives the run;
a run killed outright (SIGKILL) takes its workers with it on Linux (the kernel's
parent-death signal), instead of leaving them waiting for tasks that never come.
"""

from __future__ import annotations

import gc
import multiprocessing
import os
import signal
import sys
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from contextlib import contextmanager, suppress

from hgvmodel.interrupts import in_child

#: The work this process may do while it waits for a pool (:func:`while_waiting`).
_WAITING_WORK: list[Callable[[], object]] = []


def usable_cpus() -> int:
    """The CPUs this process may run on: its affinity mask where the system has one (``taskset
    -c 0 hgv ...`` or a batch system's CPU set gives 1 on a bigger machine), else the CPU
    count."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return os.cpu_count() or 1


def can_fork() -> bool:
    """Whether work can be spread over forked processes here (``fork`` exists, 2+ usable
    CPUs)."""
    return usable_cpus() >= 2 and "fork" in multiprocessing.get_all_start_methods()


def fork_pool(
    workers: int = 2, preload: Callable[[], object] | None = None
) -> ProcessPoolExecutor | None:
    """A pool of up to ``workers`` forked processes (at most the usable CPUs), or None.

    ``preload`` (e.g. the imports of the tasks to come) runs in each worker as it starts, and
    the workers start at once, not at the first task: it then runs beside the caller's own
    work instead of after it."""
    count = min(workers, usable_cpus())
    if count < 1 or not can_fork():
        return None
    pool = ProcessPoolExecutor(
        max_workers=count,
        mp_context=multiprocessing.get_context("fork"),
        initializer=_start_worker,
        initargs=(preload, os.getpid()),
    )
    if preload is not None:
        pool.submit(int)  # a forked pool starts all of its workers with its first task
    return pool


def _start_worker(preload: Callable[[], object] | None, parent: int) -> None:
    _die_with(parent)
    # the garbage collector leaves the forked heap alone: its full collections in a worker
    # scanned every object inherited from this process (~0.1-0.2 s each, measured in the
    # thesis' workers) and wrote to their pages, which fork shares until written
    gc.freeze()
    in_child()
    _WAITING_WORK.clear()  # the waiting work is the forking process' own
    if preload is not None:
        preload()


def _die_with(parent: int) -> None:
    """On Linux, have the kernel kill this worker when ``parent``, which forked it, dies: a
    run ended by SIGKILL (no clean-up possible) left its idle workers blocked on their task
    queue for ever, each holding its share of the run's memory. Elsewhere nothing."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    set_parent_death_signal = 1  # PR_SET_PDEATHSIG, <linux/prctl.h>
    ctypes.CDLL(None).prctl(set_parent_death_signal, signal.SIGKILL)
    if os.getppid() != parent:  # it died before the request
        os._exit(1)


def abandon(pool: ProcessPoolExecutor) -> None:
    """Stop ``pool``'s workers now (SIGKILL): its pending tasks are cancelled, its running
    ones lost. For a pool whose results are no longer wanted (the caller is raising)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.kill()
    for process in processes:
        process.join(timeout=10)


@contextmanager
def while_waiting(*work: Callable[[], object]) -> Iterator[None]:
    """Inside the block, a :func:`map_in_pool` that has fewer unfinished tasks than workers
    (a core with nothing to do) runs ``work`` in this process, in order, one piece at a time
    while its last tasks run; what is left when they end waits for the block's next pool.
    Work is for later, never needed by the block (e.g. importing what comes after it), so
    what no pool ran is dropped when the block ends, and work that fails is dropped too: the
    code that needs it meets the same failure where it belongs."""
    _WAITING_WORK.extend(work)
    try:
        yield
    finally:
        for item in work:
            if item in _WAITING_WORK:
                _WAITING_WORK.remove(item)


def map_in_pool(function, items: list, workers: int = 2) -> list:
    """``[function(item) for item in items]``, spread over forked workers when there is
    more than one item and more than one CPU; exceptions propagate (the workers are
    stopped first). Waiting for the last tasks, this process does the work of
    :func:`while_waiting`, if any."""
    pool = fork_pool(workers) if len(items) > 1 else None
    if pool is None:
        return [function(item) for item in items]
    try:
        if _WAITING_WORK:
            futures = [pool.submit(function, item) for item in items]
            _wait_working(futures, min(workers, usable_cpus()))
            results = [future.result() for future in futures]
        else:
            chunks = max(1, len(items) // (4 * workers))
            results = list(pool.map(function, items, chunksize=chunks))
    except BaseException:
        abandon(pool)
        raise
    pool.shutdown()
    return results


def _wait_working(futures: list, workers: int) -> None:
    """Wait for ``futures`` (a failed one raises at once); while fewer than ``workers`` are
    unfinished, do the waiting work here, a piece at a time, until none is left or every
    task has ended."""
    pending = set(futures)
    while pending and _WAITING_WORK:
        if len(pending) < workers:  # a core is free: one piece of work, then look again
            with suppress(Exception):  # for later: see while_waiting
                _WAITING_WORK.pop(0)()
            done = {future for future in pending if future.done()}
            pending -= done
        else:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
        for future in done:
            future.result()
