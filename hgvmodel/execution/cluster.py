"""The executor a run gets: serial, a local Dask cluster, or a Dask scheduler by address.

:func:`executor_for` is what ``run_study`` and ``run_sweep`` (and so ``hgv study`` and ``hgv
sweep``) call: ``scheduler`` (an address, or a ``distributed.Client`` that stays open) runs
the tasks on that cluster's workers; else ``workers=1`` runs them in this process
(:class:`~.executor.SerialExecutor`) and ``workers=N`` on a ``LocalCluster`` of ``N``
single-threaded worker processes, started here and closed when the run ends, however it
ends. The local cluster's workers ignore SIGINT and SIGTERM (a worker plugin, so a restarted
worker too): a Ctrl-C reaches the whole process group, and the client decides what stops.

A local cluster's workers are forked from one process that imported the modelling and solver
stack once (multiprocessing's *forkserver*, its preload list extended with the modules the
run names), instead of each worker importing it again (on a machine with few cores those
imports compete with the first tasks); ``distributed`` is told so through its documented
``distributed.worker.multiprocessing-method`` setting, and
:func:`distributed.utils.get_mp_context` is called first so that its own preload list is
in place before ours extends it. ``HGV_WORKER_PRELOAD=0`` (or a ``distributed`` outside
:data:`PRELOAD_DISTRIBUTED`) starts the workers as ``distributed`` does by default
(*spawn*, each importing what its tasks need); the results are the same either way.
"""

from __future__ import annotations

import logging
import numbers
import os
import threading
import warnings
from collections.abc import Iterator
from concurrent.futures import Future
from contextlib import ExitStack, contextmanager

from hgvmodel.errors import InputError
from hgvmodel.execution.connection import quiet_client
from hgvmodel.execution.executor import DaskExecutor, Executor, SerialExecutor, using
from hgvmodel.validation import require_int

#: How long to wait for a scheduler to answer before giving up [s].
CONNECT_TIMEOUT_S = 3.0
#: Most local worker processes per CPU (``os.cpu_count()``): :func:`max_local_workers`.
WORKERS_PER_CPU = 4
#: The ``distributed`` versions whose worker start-up :func:`_start_method` and
#: :func:`start_worker_forkserver` were written for (``get_mp_context``, the
#: multiprocessing-method setting, the nannies' ``pre-spawn-environ``), inclusive.
PRELOAD_DISTRIBUTED = ("2024.1.0", "2026.11.0")


def usable_cpus() -> int:
    """The CPUs this process may run on: its affinity mask where the system has one (``taskset
    -c 0 hgv ...`` or a batch system's CPU set gives 1 on a bigger machine), else the CPU
    count."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return os.cpu_count() or 1


def max_local_workers() -> int:
    """The largest ``--workers``: :data:`WORKERS_PER_CPU` per CPU of this machine. Each local
    worker is a process of its own holding the modelling stack (some 200 MB), and no more of
    them compute at once than there are cores: hundreds would only exhaust the memory."""
    return WORKERS_PER_CPU * (os.cpu_count() or 1)


def local_cluster_size(scheduler, workers: int | None) -> int | None:
    """The number of workers of the local cluster that :func:`executor_for` with these
    arguments starts; None when it starts none (a scheduler's workers, or serial). Checks
    the arguments first (:func:`check_cluster_arguments`)."""
    check_cluster_arguments(scheduler, workers)
    count = usable_cpus() if workers is None else workers
    return count if scheduler is None and count > 1 else None


def check_cluster_arguments(scheduler, workers: int | None) -> None:
    """``workers`` is a count for the local cluster, not given with ``scheduler``."""
    if scheduler is not None and workers is not None:
        raise InputError(
            "--workers sets the size of the local cluster; with --scheduler the "
            "scheduler's own workers run the tasks (give one or the other)"
        )
    if isinstance(scheduler, str) and not scheduler.strip():
        raise InputError("--scheduler must be an address like tcp://host:8786, got ''")
    if workers is not None:
        if isinstance(workers, numbers.Integral) and workers > max_local_workers():
            raise InputError(
                f"--workers = {workers} is outside the allowed range [1, {max_local_workers()}]: "
                f"at most {WORKERS_PER_CPU} worker processes per CPU ({os.cpu_count() or 1} "
                "here); each is a process holding the modelling stack, and no more than one "
                "per core computes at a time (more machines: --scheduler)"
            )
        require_int("--workers", workers, 1, max_local_workers())


@contextmanager
def executor_for(
    scheduler=None, workers: int | None = None, *, preload: tuple[str, ...] = ()
) -> Iterator[Executor]:
    """The executor of a run (module docstring), also :func:`~.executor.current` inside the
    block. ``workers=None`` without a scheduler: one worker per usable CPU (serial on one).
    ``preload``: modules a local cluster's workers import before they start."""
    count = local_cluster_size(scheduler, workers)
    if scheduler is None and count is None:
        with using(SerialExecutor()) as executor:
            yield executor
        return
    with ExitStack() as stack:
        if count is not None:  # started in the background; the first tasks run here meanwhile
            start_worker_forkserver(preload)  # (running already, if the caller started it)
            starting = stack.enter_context(_starting_cluster(count, preload))
            executor = DaskExecutor(starting=starting, workers=count, pool=True)
        else:
            executor = DaskExecutor(stack.enter_context(dask_client(scheduler)))
        stack.callback(executor.close)
        stack.enter_context(using(executor))
        yield executor


@contextmanager
def _starting_cluster(count: int, preload: tuple[str, ...]) -> Iterator[Future]:
    """A :class:`~concurrent.futures.Future` of the client of a local cluster started in a
    background thread; on exit the cluster is closed (once it is up). A cluster that failed
    to start is an error where its client is asked for, and a warning if it never was."""
    stack = ExitStack()
    future: Future = Future()

    def start() -> None:
        try:
            future.set_result(stack.enter_context(_local(count, preload)))
        except BaseException as error:  # noqa: BLE001 -- handed to whoever asks for it
            future.set_exception(error)

    thread = threading.Thread(target=start, name="hgv-local-cluster", daemon=True)
    thread.start()
    try:
        yield future
    finally:
        thread.join()
        stack.close()
    error = future.exception()
    if error is not None:
        warnings.warn(
            f"the local Dask cluster did not start ({type(error).__name__}: {error}); "
            "the run's tasks ran in this process",
            RuntimeWarning,
            stacklevel=3,
        )


@contextmanager
def dask_client(scheduler=None, workers: int | None = None, *, preload: tuple[str, ...] = ()):
    """A ``distributed.Client``: on ``scheduler`` (an address, or a ``Client`` that stays
    open), else on a new ``LocalCluster`` of ``workers`` processes (default: one per core)
    with one thread each, closed on exit. An unreachable scheduler is an
    :class:`~hgvmodel.errors.InputError` after :data:`CONNECT_TIMEOUT_S`; one without workers
    is not (an adaptive cluster adds them when tasks arrive): its tasks wait."""
    from distributed import Client

    if isinstance(scheduler, Client):
        with quiet_client():
            yield scheduler
        return
    if scheduler is not None:
        client = _connect(str(scheduler))
        with quiet_client():  # a lost scheduler is one line of hgv's, not Dask's tracebacks
            try:
                yield client
            finally:
                client.close()
        return
    with _local(usable_cpus() if workers is None else workers, preload) as client:
        yield client


def _connect(address: str):
    from distributed import Client

    try:
        _probe(address)
        return Client(address, timeout=CONNECT_TIMEOUT_S)
    except Exception as error:  # noqa: BLE001 -- whatever answers there is not a scheduler
        # (a refused port times out; a non-Dask service answering with garbage makes
        # distributed try to allocate exabytes, a MemoryError)
        cause = f"{type(error).__name__}: {error}"
        if isinstance(error, TimeoutError) and not str(error):
            cause = "something accepted the connection but did not answer Dask's handshake"
        raise InputError(
            f"--scheduler {address!r}: no Dask scheduler answered within "
            f"{CONNECT_TIMEOUT_S:g} s ({cause}); is a Dask scheduler listening there?"
        ) from None


def _probe(address: str) -> None:
    """Open a connection to ``address`` and exchange Dask's handshake, all within
    :data:`CONNECT_TIMEOUT_S`: ``distributed.Client`` bounds the connection's opening only,
    and waits for ever for the handshake of a service that accepts it without speaking
    Dask's protocol (an HTTP server, say). Raises what failed (:class:`TimeoutError` for
    silence). Run in a thread of its own, so that a running event loop (a notebook's) is no
    obstacle."""
    import asyncio
    from concurrent.futures import ThreadPoolExecutor

    from distributed.comm import connect
    from distributed.security import Security

    arguments = Security().get_connection_args("client")

    async def handshake() -> None:
        comm = await asyncio.wait_for(
            connect(address, timeout=CONNECT_TIMEOUT_S, **arguments), CONNECT_TIMEOUT_S
        )
        await comm.close()

    with ThreadPoolExecutor(1, thread_name_prefix="hgv-probe") as pool:
        pool.submit(asyncio.run, handshake()).result()


def ignore_interrupts():
    """A worker plugin that makes its worker process ignore SIGINT and SIGTERM: a Ctrl-C, or
    a batch system's SIGTERM, reaches the whole process group, and the run lets the step in
    flight finish on its worker before it closes the cluster (a worker whose run died exits
    by itself: ``distributed`` ties it to its nanny, in the run's process)."""
    from distributed import WorkerPlugin

    class IgnoreInterrupts(WorkerPlugin):
        name = "hgv-ignore-interrupts"

        def setup(self, worker) -> None:
            import signal

            try:
                signal.signal(signal.SIGINT, signal.SIG_IGN)
                signal.signal(signal.SIGTERM, signal.SIG_IGN)
            except ValueError:  # not the worker's main thread: leave it
                pass

    return IgnoreInterrupts()


def preload_enabled() -> tuple[bool, str]:
    """Whether local workers are forked from a preloaded process, and why (not). Asks the
    installed package's metadata, without importing ``distributed``."""
    if os.environ.get("HGV_WORKER_PRELOAD", "1") == "0":
        return False, "HGV_WORKER_PRELOAD=0"
    from importlib.metadata import PackageNotFoundError, version

    try:
        installed = version("distributed")
    except PackageNotFoundError:
        return False, "distributed is not installed"
    low, high = PRELOAD_DISTRIBUTED
    if not _version_within(installed, low, high):
        return False, f"distributed {installed} is outside {low}..{high}"
    return True, f"forkserver (distributed {installed})"


def _version_within(version: str, low: str, high: str) -> bool:
    def parts(text: str) -> tuple[int, ...]:
        numbers = []
        for piece in text.split(".")[:3]:
            digits = "".join(c for c in piece if c.isdigit())
            numbers.append(int(digits or 0))
        return tuple(numbers)

    return parts(low) <= parts(version) <= parts(high)


def start_worker_forkserver(preload: tuple[str, ...]) -> bool:
    """Start, now, the process that a local cluster's workers will be forked from (when
    :func:`preload_enabled`): it imports ``preload`` and the stack while this process goes
    on (building the study, running its first steps), instead of from when the cluster's
    first nanny asks for a worker. Its environment is this process's with
    :data:`WORKER_ENVIRONMENT`, which the nannies would give it; a cluster started later in
    this process forks its workers from it (multiprocessing keeps one forkserver per
    process). Returns whether it was started (or was running already)."""
    enabled, _ = preload_enabled()
    if not enabled or not preload:
        return False
    import multiprocessing
    import multiprocessing.forkserver

    multiprocessing.get_context("forkserver").set_forkserver_preload(_preload_list(preload))
    saved = {name: os.environ.get(name) for name in WORKER_ENVIRONMENT}
    os.environ.update(WORKER_ENVIRONMENT)
    try:
        multiprocessing.forkserver.ensure_running()
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value
    return True


def _preload_list(preload: tuple[str, ...]) -> list[str]:
    return ["hgvmodel.execution.forkserver", "distributed", *preload]


@contextmanager
def _start_method(preload: tuple[str, ...]) -> Iterator[None]:
    """Inside, ``distributed`` starts worker processes from a forkserver that imported
    ``preload`` (when :func:`preload_enabled`), else as it does by default."""
    enabled, _ = preload_enabled()
    if not enabled or not preload:
        yield
        return
    import dask
    import distributed.utils

    if not hasattr(distributed.utils, "get_mp_context"):
        yield
        return
    with dask.config.set({"distributed.worker.multiprocessing-method": "forkserver"}):
        context = distributed.utils.get_mp_context()  # sets distributed's own preload list
        context.set_forkserver_preload(_preload_list(preload))
        yield


#: The environment variables a local cluster's worker processes get beyond this process's
#: own: one thread for each numerical library (every worker is single-threaded), as
#: ``distributed``'s own default ``pre-spawn-environ`` has it. Given to the nannies
#: (:data:`LOCAL_SETTINGS`) and to a forkserver started ahead of them
#: (:func:`start_worker_forkserver`).
WORKER_ENVIRONMENT = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


#: ``distributed`` settings of the local cluster (``benchmarks/worker_environment.py``
#: measures them; its numbers are in ``benchmarks/results.md``):
#:
#: - no statistical profiling of the tasks (its thread samples every worker's stacks every
#:   10 ms, for a dashboard nobody looks at here);
#: - the workers' threading settings (:data:`WORKER_ENVIRONMENT`);
#: - glibc's heap trimming left as glibc has it: the nanny's default ``MALLOC_TRIM_THRESHOLD_``
#:   of 64 KiB hands memory back to the system at nearly every large ``free``, and MUMPS frees
#:   and takes back its workspaces at every IPOPT iteration, so every solve pays system time
#:   for it;
#: - the event loops' health checks (``tick``, 20 ms) and resource sampling (system monitor,
#:   500 ms; memory monitor, 100 ms) at 1 s, 5 s and 1 s, which takes most of the CPU an idle
#:   cluster uses. Memory limits are still enforced.
#:
#: A cluster the user starts (``--scheduler``) keeps its own settings.
LOCAL_SETTINGS = {
    "distributed.worker.profile.enabled": False,
    **{f"distributed.nanny.pre-spawn-environ.{k}": v for k, v in WORKER_ENVIRONMENT.items()},
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
}


@contextmanager
def _local(count: int, preload: tuple[str, ...]):
    import dask
    from distributed import Client, LocalCluster

    with dask.config.set(LOCAL_SETTINGS), _start_method(preload):
        cluster = LocalCluster(
            n_workers=count,
            threads_per_worker=1,
            processes=True,
            dashboard_address="127.0.0.1:0",  # its HTTP server on a free local port, not 8787
            silence_logs=logging.CRITICAL,  # hgv reports what fails, in one line
        )
        try:
            client = Client(cluster)
            try:
                register = getattr(client, "register_plugin", None)
                (register or client.register_worker_plugin)(ignore_interrupts())
                yield client
            finally:
                client.close()
        finally:
            cluster.close()
