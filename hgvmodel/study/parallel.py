"""Use the machine's second core for independent post-processing (re-propagation checks,
figures) through a process pool forked from the running process.

Forking copies the loaded modules, so workers start in milliseconds and need nothing
re-imported; where ``fork`` does not exist (Windows, macOS' default) or there is one CPU,
:func:`fork_pool` returns ``None`` and callers run the work in-process.
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor


def can_fork() -> bool:
    """Whether work can be spread over forked processes here (``fork`` exists, 2+ CPUs)."""
    return (os.cpu_count() or 1) >= 2 and "fork" in multiprocessing.get_all_start_methods()


def fork_pool(workers: int = 2) -> ProcessPoolExecutor | None:
    """A pool of up to ``workers`` forked processes (at most the CPU count), or None."""
    count = min(workers, os.cpu_count() or 1)
    if count < 1 or not can_fork():
        return None
    return ProcessPoolExecutor(max_workers=count, mp_context=multiprocessing.get_context("fork"))


def map_in_pool(function, items: list, workers: int = 2) -> list:
    """``[function(item) for item in items]``, spread over forked workers when there is
    more than one item and more than one CPU; exceptions propagate."""
    pool = fork_pool(workers) if len(items) > 1 else None
    if pool is None:
        return [function(item) for item in items]
    with pool:
        return list(pool.map(function, items, chunksize=max(1, len(items) // (4 * workers))))
