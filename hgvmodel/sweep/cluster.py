"""The Dask cluster a sweep runs on: an in-process ``LocalCluster`` (one single-threaded worker
process per core, started and closed here) or an existing scheduler by address.

The local cluster's workers ignore SIGINT (:func:`ignore_interrupts`, a worker plugin, so a
restarted worker too): a Ctrl-C reaches the whole process group, and the client decides what
stops (it closes the cluster when the run ends, however it ends)."""

from __future__ import annotations

import logging
from contextlib import contextmanager

from hgvmodel.errors import InputError
from hgvmodel.validation import require_int

#: How long to wait for a scheduler to answer before giving up [s]: with the imports and the
#: sweep's validation before it, ``hgv sweep`` reports an unreachable one within ~7 s.
CONNECT_TIMEOUT_S = 3.0
MAX_LOCAL_WORKERS = 256


def default_workers() -> int:
    """One worker per core this process may use (:func:`~hgvmodel.study.parallel.usable_cpus`)."""
    from hgvmodel.study.parallel import usable_cpus

    return usable_cpus()


def check_cluster_arguments(scheduler, workers: int | None) -> None:
    """``workers`` is a count for the local cluster, not given with ``scheduler``."""
    if scheduler is not None and workers is not None:
        raise InputError(
            "--workers sets the size of the local cluster; with --scheduler the "
            "scheduler's own workers run the sweep (give one or the other)"
        )
    if workers is not None:
        require_int("--workers", workers, 1, MAX_LOCAL_WORKERS)


@contextmanager
def dask_client(scheduler=None, workers: int | None = None):
    """A ``distributed.Client``: on ``scheduler`` (an address, or a ``Client`` that stays
    open), else on a new ``LocalCluster`` of ``workers`` processes (default: one per core)
    with one thread each, closed on exit. An unreachable scheduler is an
    :class:`~hgvmodel.errors.InputError` after :data:`CONNECT_TIMEOUT_S`; one without workers
    is not (an adaptive cluster adds them when tasks arrive): its tasks wait."""
    from distributed import Client

    if isinstance(scheduler, Client):
        yield scheduler
        return
    check_cluster_arguments(scheduler, workers)
    if scheduler is not None:
        client = _connect(str(scheduler))
        try:
            yield client
        finally:
            client.close()
        return
    yield from _local(default_workers() if workers is None else workers)


def _connect(address: str):
    from distributed import Client

    try:
        return Client(address, timeout=CONNECT_TIMEOUT_S)
    except Exception as error:  # noqa: BLE001 -- whatever answers there is not a scheduler
        # (seen: a refused port times out; a non-Dask service answering with garbage makes
        # distributed try to allocate exabytes, a MemoryError)
        raise InputError(
            f"--scheduler {address!r}: no Dask scheduler answered within "
            f"{CONNECT_TIMEOUT_S:g} s ({type(error).__name__}: {error})"
        ) from None


def ignore_interrupts():
    """A worker plugin that makes its worker process ignore SIGINT."""
    from distributed import WorkerPlugin

    class IgnoreInterrupts(WorkerPlugin):
        name = "hgv-ignore-sigint"

        def setup(self, worker) -> None:
            import signal

            try:
                signal.signal(signal.SIGINT, signal.SIG_IGN)
            except ValueError:  # not the worker's main thread: leave it
                pass

    return IgnoreInterrupts()


def _local(count: int):
    from distributed import Client, LocalCluster

    cluster = LocalCluster(
        n_workers=count,
        threads_per_worker=1,
        processes=True,
        dashboard_address="127.0.0.1:0",  # its HTTP server on a free local port, not 8787
        silence_logs=logging.ERROR,
    )
    try:
        client = Client(cluster)
        try:
            register = getattr(client, "register_plugin", None) or client.register_worker_plugin
            register(ignore_interrupts())
            yield client
        finally:
            client.close()
    finally:
        cluster.close()
