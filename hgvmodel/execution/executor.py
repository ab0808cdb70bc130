"""Where the tasks of a study or a sweep run: one interface, two implementations.

A task is a function and its arguments, plain picklable data; an argument may be the
:class:`Handle` of an earlier task (or of a value given by :meth:`Executor.share`), which the
task receives as that task's result. :meth:`Executor.completed` hands back each task's
:class:`Completion` as it finishes. Two executors do this:

* :class:`SerialExecutor` runs every task in this process, in the order submitted, when its
  completion is asked for (tests, debugging, ``--workers 1``, the Python API without a
  cluster);
* :class:`DaskExecutor` submits them to a Dask ``distributed`` client: a local cluster or a
  scheduler given by address (:mod:`~hgvmodel.execution.cluster`). The client (this process)
  keeps every result; a worker needs no disk shared with it.

The same task gives the same result on both: it receives the same arguments and runs the same
code. What a task *publishes* while it runs (:func:`publish`: a stored record, a progress
line) reaches the caller's ``on_publish`` as it happens, on Dask too: each item is sent on a
Dask event topic of the run as it is published, and again with the task's result, so that
one lost on the way is handed on when the task completes (each item once, in order). The
warnings a Dask task raises are raised again here when its completion is handed back. A task
that raises gives a completion with the error, after what it published; the tasks that take
its result fail with the same error.

Interrupts (under :func:`hgvmodel.interrupts.handle_signals`): serially a task runs in this
process, where its own deferred regions (a continuation step, a sweep point) decide. On Dask,
a wait for tasks that store their results as they go (``completed(...,
finish_running=...)``) is a :func:`~hgvmodel.interrupts.deferred` region: a first SIGINT or
SIGTERM cancels the tasks no worker has started and asks the running ones to stop after the
piece of work in flight (:func:`stop_requested`, which they check between pieces); they end
early with what they did, are handed back, and then
:class:`~hgvmodel.errors.Interrupted` is raised.
"""

from __future__ import annotations

import queue
import threading
import uuid
import warnings
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager, nullcontext
from contextvars import ContextVar
from dataclasses import dataclass

from hgvmodel import interrupts
from hgvmodel.execution.connection import client_lost, lost, quiet_task_failures, talking
from hgvmodel.execution.transport import Pickled, TaskOutput, argument_value, unique_warnings

#: Where :func:`publish` sends an item in the running task (None: outside any task).
_SINK: ContextVar[Callable[[object], None] | None] = ContextVar("hgv_task_sink", default=None)
#: The executor of the study or sweep running in this process (:func:`current`).
_CURRENT: ContextVar[Executor | None] = ContextVar("hgv_executor", default=None)

#: How often the Dask executor looks for signals while it waits [s] (a finished task or a
#: published item wakes it at once).
POLL_S = 0.02


#: Where :func:`stop_requested` looks in the running task (None: nothing asks it to stop).
_STOP: ContextVar[Callable[[], bool] | None] = ContextVar("hgv_task_stop", default=None)


def stop_requested() -> bool:
    """Inside a task: whether the run asks it to stop after its piece of work in flight (a
    first interrupt on Dask; serially the interrupt handling of this process decides)."""
    check = _STOP.get()
    return check is not None and check()


def publish(item: object) -> None:
    """Send ``item`` (picklable) from the running task to its caller's ``on_publish``; outside
    a task, nothing."""
    sink = _SINK.get()
    if sink is not None:
        sink(item)


@dataclass(frozen=True)
class Progress:
    """A progress line published by a task (:func:`say`)."""

    line: str


def say(line: str) -> None:
    """Publish a progress line; a progress callback for code that runs inside a task."""
    publish(Progress(line))


def active() -> Executor | None:
    """The executor of the study or sweep running in this process (see :func:`using`), or
    None."""
    return _CURRENT.get()


def current() -> Executor:
    """The executor of the study or sweep running in this process (see :func:`using`), else
    a new :class:`SerialExecutor`: analyses and studies ask it where to run their tasks."""
    executor = _CURRENT.get()
    return executor if executor is not None else SerialExecutor()


@contextmanager
def using(executor: Executor) -> Iterator[Executor]:
    """Make ``executor`` what :func:`current` returns inside the block."""
    token = _CURRENT.set(executor)
    try:
        yield executor
    finally:
        _CURRENT.reset(token)


@dataclass(eq=False)
class Handle:
    """A submitted task (or a shared value): its key, and what the executor tracks."""

    key: str
    name: str  # the key the caller gave (without the run's token)
    function: Callable | None = None
    args: tuple = ()
    on_publish: Callable[[object], None] | None = None
    priority: int = 0
    future: object = None  # the Dask future
    done: bool = False
    value: object = None
    error: BaseException | None = None


@dataclass(frozen=True)
class Completion:
    """A finished task: its value, or the error it raised (``cancelled``: it never ran)."""

    handle: Handle
    value: object = None
    error: BaseException | None = None
    cancelled: bool = False

    @property
    def ok(self) -> bool:
        return self.error is None and not self.cancelled


class TaskCancelled(Exception):
    """A task that a first interrupt cancelled before any worker started it."""


class Executor(ABC):
    """Runs tasks (module docstring). ``workers``: how many tasks may run at once."""

    workers: int = 1

    def __init__(self) -> None:
        self._token = uuid.uuid4().hex[:8]

    def _handle(self, name: str, function=None, args=(), on_publish=None) -> Handle:
        return Handle(f"hgv-{name}-{self._token}", name, function, args, on_publish)

    @abstractmethod
    def submit(
        self,
        function: Callable,
        *args,
        key: str,
        on_publish: Callable[[object], None] | None = None,
        priority: int = 0,
    ) -> Handle:
        """Submit ``function(*args)`` (handles among ``args`` given as their results).
        ``priority``: of the tasks waiting for a worker, those of higher priority start
        first (equal ones in submission order); the serial executor runs every task in
        submission order."""

    @abstractmethod
    def share(self, value: object, *, key: str) -> Handle:
        """``value`` as a handle that many tasks take (shipped once to each worker)."""

    @abstractmethod
    def completed(
        self, handles: Iterable[Handle], *, finish_running: str | None = None
    ) -> Iterator[Completion]:
        """Each of ``handles``' completions as its task finishes (serially: in submission
        order). Warnings of a Dask task are raised again here. ``finish_running``: what the
        tasks store as they go ("the step in flight": a study's steps, a sweep's points),
        for the note a first interrupt prints; it then lets the running tasks end their
        piece in flight (module docstring). Without it an interrupt stops the wait at once
        and the tasks not finished are cancelled."""

    def map(self, function: Callable, items: list, *, key: str) -> list:
        """``[function(item) for item in items]`` as tasks; the first error is raised."""
        handles = [self.submit(function, item, key=f"{key}-{i}") for i, item in enumerate(items)]
        return self.values(handles)

    def values(self, handles: list[Handle]) -> list:
        """The values of ``handles``, in order; the first error is raised (the tasks not
        finished yet are cancelled first)."""
        results = {}
        for completion in self.completed(handles):
            if not completion.ok:
                self.cancel(handles)
                raise completion.error or TaskCancelled(completion.handle.name)
            results[completion.handle.key] = completion.value
        return [results[handle.key] for handle in handles]

    def prepare_workers(self, function: Callable, *args) -> None:  # noqa: B027
        """Run ``function(*args)`` once on every worker (e.g. imports and a first small solve
        before the tasks arrive); serially nothing (this process runs the tasks as they
        come)."""

    def cancel(self, handles: Iterable[Handle]) -> None:  # noqa: B027 -- serially nothing runs
        """Cancel those of ``handles`` that have not run."""

    def close(self) -> None:  # noqa: B027 -- nothing to close serially
        """Release what the executor holds (the local cluster is closed by its owner)."""

    def describe(self) -> dict:
        """``{"executor": ..., "scheduler": ..., "workers": ...}`` for a manifest."""
        return {"executor": "serial", "scheduler": None, "workers": 1}


class SerialExecutor(Executor):
    """Every task in this process, in submission order, when its completion is asked for."""

    workers = 1

    def __init__(self) -> None:
        super().__init__()
        self._pending: list[Handle] = []

    def submit(self, function, *args, key, on_publish=None, priority=0) -> Handle:
        handle = self._handle(key, function, args, on_publish)
        self._pending.append(handle)
        return handle

    def share(self, value, *, key) -> Handle:
        handle = self._handle(key)
        handle.done, handle.value = True, value
        return handle

    def completed(self, handles, *, finish_running=None):
        for handle in list(handles):
            if not handle.done:
                self._run_through(handle)
            cancelled = isinstance(handle.error, TaskCancelled)
            yield Completion(handle, handle.value, None if cancelled else handle.error, cancelled)

    def _run_through(self, target: Handle) -> None:
        """Run the pending tasks in submission order up to ``target``."""
        while self._pending and not target.done:
            run_here(self._pending.pop(0))

    def cancel(self, handles) -> None:
        for handle in handles:
            if not handle.done and handle in self._pending:
                self._pending.remove(handle)
                handle.done, handle.error = True, TaskCancelled(handle.name)


def run_here(handle: Handle) -> None:
    """Run ``handle``'s task in this process (its inputs done): what it publishes goes to its
    ``on_publish`` at once; an error is kept as its result, an interrupt propagates. A
    signal noted by a deferred region of this process is its stop request
    (:func:`stop_requested`), as the run's stop event is on a worker."""
    failed = next((a.error for a in handle.args if isinstance(a, Handle) and a.error), None)
    if failed is None:
        token = _SINK.set(handle.on_publish or _drop)
        stop_token = _STOP.set(interrupts.requested)
        try:
            handle.value = handle.function(*(_value_of(a) for a in handle.args))
        except Exception as error:  # noqa: BLE001 -- handed back as the task's failure
            handle.error = error
        finally:
            _STOP.reset(stop_token)
            _SINK.reset(token)
    else:
        handle.error = failed
    handle.done = True


def _drop(item: object) -> None:
    return None


def _value_of(argument):
    if isinstance(argument, Handle):
        if not argument.done:
            raise RuntimeError(f"task {argument.name} used before it ran")
        return argument.value
    return argument


class DaskExecutor(Executor):
    """Tasks on a ``distributed.Client`` (:func:`~hgvmodel.execution.cluster.dask_client`).

    What the run's tasks publish travels on a Dask event topic of its own, received on the
    client's thread and handed on in the waiting thread; its stop request is a
    ``distributed.Event``.

    ``pool=True`` (the local cluster hgv starts, of ``workers`` single-threaded workers)
    drives the cluster as a pool: a task is sent when its inputs are finished and a worker
    is free, the highest ``priority`` first, then in submission order, while this process
    waits in :meth:`completed` (Dask's scheduler places a task whose inputs are not finished
    on a worker at once, whose queue it then waits in). Otherwise (a scheduler of the
    user's, which may add workers as tasks arrive) every task is sent when submitted.

    Given ``starting`` (a :class:`concurrent.futures.Future` of the client of a local
    cluster being started in the background) instead of ``client``, the tasks whose inputs
    are ready run here, one after the other in submission order, until the cluster is up
    (this process has the stack imported, the cluster's workers are still importing it):
    the first steps of a study do not wait for the workers. From then on every task goes to
    the cluster, the results computed here sent along as its inputs. A task run here is run
    as the serial executor runs it, inside the wait's deferred region: a first signal is its
    stop request, as the run's stop event is on a worker. While it runs, the tasks that can
    start are sent when the cluster comes up and whenever a worker finishes (:meth:`_wake`)."""

    def __init__(self, client=None, *, starting=None, workers: int = 1, pool=False) -> None:
        super().__init__()
        self.topic = f"hgv-progress-{self._token}"
        self._received: queue.SimpleQueue = queue.SimpleQueue()
        #: set when a sent task finishes or an item arrives: the waiting thread looks at once
        self._news = threading.Event()
        self._handles: dict[str, Handle] = {}
        self._handed: dict[str, set[int]] = {}  # task key -> numbers of the items handed on
        self._queued: list[Handle] = []  # submitted, not sent (nor run here) yet
        self._running: list[Handle] = []  # sent to the pool, not finished
        self._sent: dict[str, object] = {}  # key of a result made here -> its future
        self._client, self._starting, self._planned = None, starting, workers
        self._pool = pool
        self._description: dict | None = None
        self._lock = threading.RLock()  # held to change the queue or send tasks
        self._here = False  # a task is running here
        if client is not None:
            self._attach(client)
        if starting is not None:
            starting.add_done_callback(lambda _: self._wake())

    def _attach(self, client) -> None:
        self._client = client
        self._description = {"executor": "dask", "scheduler": client.scheduler.address}
        with self._talking():
            client.subscribe_topic(self.topic, self._receive)
            register = getattr(client, "register_plugin", None)  # hgv reports its failures
            (register or client.register_worker_plugin)(quiet_task_failures(self._token))
        self._description["workers"] = self.workers

    def _talking(self):
        """A call to the scheduler (a lost one: :class:`~hgvmodel.errors.SchedulerLostError`)."""
        return talking(self._client, (self._description or {}).get("scheduler"))

    @property
    def client(self):
        """The ``distributed.Client`` (waits for a local cluster that is starting)."""
        if self._client is None:
            self._attach(self._starting.result())
        return self._client

    def _ready(self) -> bool:
        return self._client is not None or self._starting is None or self._starting.done()

    @property
    def workers(self) -> int:
        if self._client is None or self._pool:
            return self._planned
        return max(1, len(self._client.scheduler_info().get("workers", {})))

    def submit(self, function, *args, key, on_publish=None, priority=0) -> Handle:
        handle = self._handle(key, function, args, on_publish)
        handle.priority = priority
        with self._lock:
            self._handles[handle.key] = handle
            self._queued.append(handle)
            if self._ready():
                self._dispatch()
        return handle

    def _wake(self) -> None:
        """A sent task finished, or the cluster is up (Dask's callback thread, the starting
        thread): while a task runs here (and no signal asked the run to stop), send what can
        start now. A failure is left for the waiting thread, which sends them again."""
        self._news.set()
        if not self._here or not self._ready() or interrupts.requested():
            return
        try:
            self._dispatch()
        except Exception:  # noqa: BLE001, S110 -- raised again where the run waits
            pass

    def _dispatch(self) -> None:
        """Send the queued tasks the cluster may start now (class docstring)."""
        with self._lock:
            self._dispatch_queued()

    def _dispatch_queued(self) -> None:
        if not self._queued:
            return
        if not self._pool:
            for handle in list(self._queued):
                self._send(handle)
                self._queued.remove(handle)
            return
        for handle in [h for h in self._queued if any(map(_cancelled, _handles_in(h.args)))]:
            self._queued.remove(handle)  # as Dask cancels the tasks that take a cancelled one
            handle.done, handle.error = True, TaskCancelled(handle.name)
        self._running = [h for h in self._running if not h.future.done()]
        free = self.workers - len(self._running)
        if free <= 0:
            return
        startable = [h for h in self._queued if all(map(_finished, _handles_in(h.args)))]
        for handle in sorted(startable, key=lambda h: -h.priority)[:free]:
            self._send(handle)  # (one that fails to be sent stays queued)
            self._queued.remove(handle)
            self._running.append(handle)

    def _receive(self, event) -> None:
        self._received.put(event)
        self._news.set()

    def _send(self, handle: Handle) -> None:
        arguments = [self._future_of(a) if isinstance(a, Handle) else a for a in handle.args]
        channel = (self.topic, f"{self.topic}-stop")
        with self._talking():
            handle.future = self.client.submit(
                run_on_worker,
                handle.function,
                channel,
                *arguments,
                key=handle.key,
                pure=False,
                priority=handle.priority,
            )
        handle.future.add_done_callback(lambda _: self._wake())

    def _future_of(self, handle: Handle):
        """The future of ``handle``'s result: its task's, or (a result made here) one that
        holds the value, made once."""
        if handle.future is not None:
            return handle.future
        if handle.key not in self._sent:
            value = handle.value
            if handle.function is not None:  # a task's result, as a worker would send it
                value = TaskOutput(value=handle.value, error=handle.error)
            # on every worker: the tasks that take it are not all sent to one of them
            self._sent[handle.key] = self._broadcast(value)
        return self._sent[handle.key]

    def _broadcast(self, value):
        """A future of ``value``, scattered to every worker as one :class:`Pickled` block
        (one future, whatever ``value`` is: ``scatter`` would split a list or a tuple into
        one future per item)."""
        with self._talking():
            return self.client.scatter([Pickled.of(value)], broadcast=True, hash=False)[0]

    def share(self, value, *, key) -> Handle:
        handle = self._handle(key)
        if self._ready() and self._pool:
            # on every worker of the pool now: none has to fetch it from a worker whose
            # task holds the interpreter (which delays the transfer by up to a second)
            handle.future = self._broadcast(value)
        elif self._ready():
            # a task that returns the value, not scattered data: if the worker holding it
            # dies, the scheduler computes it again from the task, which it keeps
            with self._talking():
                handle.future = self.client.submit(_shared, value, key=handle.key, pure=False)
        else:
            handle.done, handle.value = True, value
        return handle

    def completed(self, handles, *, finish_running=None):
        handles = list(handles)
        pending: list[Handle] = []
        # the tasks run here while the cluster starts are inside the region too: a first
        # signal lets each end its piece in flight, as on the workers
        region = interrupts.deferred(finish_running) if finish_running else nullcontext()
        try:
            with region:
                yielded: set[str] = set()
                for handle in self._run_while_starting():
                    if handle in handles:
                        yielded.add(handle.key)
                        yield self._completion_here(handle)
                for handle in handles:
                    if handle.done and handle.future is None and handle.key not in yielded:
                        yielded.add(handle.key)  # it ran here
                        yield self._completion_here(handle)
                pending = [h for h in handles if h.key not in yielded]
                yield from self._wait(pending)
        finally:  # an interrupt or an error here or in the caller: the rest is not wanted
            if pending:
                self.cancel(pending)

    def _run_while_starting(self) -> Iterator[Handle]:
        """Run here the waiting tasks whose inputs are ready, until the cluster is up (or a
        signal asks the run to stop)."""
        while self._queued and not self._ready() and not interrupts.requested():
            with self._lock:
                ready = [h for h in self._queued if all(a.done for a in _handles_in(h.args))]
                if not ready or self._ready():
                    return
                handle = ready[0]
                self._queued.remove(handle)
                self._here = True
            try:
                run_here(handle)
            finally:
                self._here = False
            yield handle

    @staticmethod
    def _completion_here(handle: Handle) -> Completion:
        cancelled = isinstance(handle.error, TaskCancelled)
        return Completion(handle, handle.value, None if cancelled else handle.error, cancelled)

    def _wait(self, pending: list[Handle]) -> Iterator[Completion]:
        stopping = False
        while pending:
            if client_lost(self._client):  # what arrived is handed on; the rest is lost
                self._hand_on_received()
                raise lost(self._description["scheduler"])
            if interrupts.requested() and not stopping:
                stopping = True
                yield from self._stop_waiting(pending)
                continue
            if not stopping:
                self._dispatch()
            self._hand_on_received()
            finished = [h for h in pending if _finished(h)]
            for handle in finished:
                pending.remove(handle)
                if handle.future is None:  # cancelled before it was sent
                    yield self._completion_here(handle)
                else:
                    yield self._completion(handle)
            if not finished:  # until a task finishes or an item arrives (or a signal)
                self._news.wait(POLL_S)
                self._news.clear()
        self._hand_on_received()

    def _stop_waiting(self, pending: list[Handle]) -> Iterator[Completion]:
        """A first signal: the tasks of ``pending`` no worker runs are cancelled (handed back
        as such), the running ones asked to stop after their piece in flight."""
        up = self._client is not None
        with self._talking():
            running = executing_keys(self.client) if up else set()
        waiting = [h for h in pending if h.future is None or h.key not in running]
        self.cancel(waiting)
        if up:
            self._ask_to_stop()
        for handle in waiting:
            pending.remove(handle)
            yield Completion(handle, cancelled=True)

    def _hand_on_received(self) -> None:
        """Hand the items received on the topic so far to their tasks' ``on_publish``."""
        import cloudpickle

        while True:
            try:
                _, (key, number, data) = self._received.get_nowait()
            except queue.Empty:
                return
            self._hand_on(key, number, lambda data=data: cloudpickle.loads(data))

    def _hand_on(self, key: str, number: int, item: Callable[[], object]) -> None:
        """Item ``number`` of task ``key`` to its ``on_publish``, unless handed on already."""
        handed = self._handed.setdefault(key, set())
        handle = self._handles.get(key)
        if number in handed or handle is None:
            return
        handed.add(number)
        if handle.on_publish is not None:
            handle.on_publish(item())

    def _ask_to_stop(self) -> None:
        from distributed import Event

        Event(f"{self.topic}-stop", client=self.client).set()

    def _completion(self, handle: Handle) -> Completion:
        future = handle.future
        if future.status != "finished":
            if future.status == "cancelled" and client_lost(self._client):
                raise lost(self._description["scheduler"])  # the closing client cancelled it
            error = future.exception() if future.status == "error" else None
            return Completion(handle, error=error, cancelled=error is None)
        with self._talking():
            output = future.result()
        if isinstance(output, Pickled):
            output = output.load()
        if not isinstance(output, TaskOutput):  # a shared value
            return Completion(handle, output)
        self._hand_on_received()
        for number, item in enumerate(output.published):  # those the topic has not brought
            self._hand_on(handle.key, number, lambda item=item: item)
        for message, category, filename, lineno in output.warnings:
            warnings.warn_explicit(message, category, filename, lineno)
        return Completion(handle, output.value, output.error)

    def prepare_workers(self, function, *args) -> None:
        with self._talking():
            self.client.run(function, *args)

    def cancel(self, handles) -> None:
        with self._lock:
            for handle in handles:
                if handle in self._queued:
                    self._queued.remove(handle)
                    handle.done, handle.error = True, TaskCancelled(handle.name)
        futures = [h.future for h in handles if h.future is not None and not h.future.done()]
        if futures and not client_lost(self._client):  # a lost scheduler has none to cancel
            self.client.cancel(futures)

    def close(self) -> None:
        if self._client is None:
            return
        if client_lost(self._client):
            return
        try:
            self._client.unsubscribe_topic(self.topic)
            unregister = getattr(self._client, "unregister_worker_plugin", None)
            if unregister is not None:
                unregister(f"hgv-quiet-{self._token}")
        except Exception:  # noqa: BLE001 -- the client may be closing already
            pass

    def describe(self) -> dict:
        if self._description is None:
            if self._starting is None or not self._starting.done():
                return {"executor": "dask", "scheduler": None, "workers": self._planned}
            self.client  # noqa: B018 -- attaches the started client
        return dict(self._description)


def _shared(value):
    return value


def _handles_in(args: tuple) -> list[Handle]:
    return [argument for argument in args if isinstance(argument, Handle)]


def _cancelled(handle: Handle) -> bool:
    return handle.future is None and isinstance(handle.error, TaskCancelled)


def _finished(handle: Handle) -> bool:
    """Whether ``handle``'s task has ended (here or on the cluster)."""
    return handle.done or (handle.future is not None and handle.future.done())


def run_on_worker(function: Callable, channel: tuple[str, str], *args) -> TaskOutput:
    """On a Dask worker: ``function(*args)`` with the :class:`TaskOutput` of earlier tasks
    among ``args`` given as their values (their error raised again: a task whose input failed
    fails with the same error), what it publishes and its warnings recorded. ``channel``:
    the run's topic (each item published is sent there at once, numbered) and the name of
    its stop event (:func:`stop_requested`)."""
    import cloudpickle
    from distributed import Event, get_worker

    output = TaskOutput()
    worker = get_worker()
    key = str(worker.get_current_task())
    topic, stop = channel

    def sink(item: object) -> None:
        worker.log_event(topic, (key, len(output.published), cloudpickle.dumps(item)))
        output.published.append(item)

    token = _SINK.set(sink)
    stop_token = _STOP.set(Event(stop).is_set)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                output.value = function(*(argument_value(a) for a in args))
            except Exception as error:  # noqa: BLE001 -- sent back with what was published
                output.error = error
        output.warnings = [
            (str(w.message), w.category, w.filename, w.lineno) for w in unique_warnings(caught)
        ]
    finally:
        _STOP.reset(stop_token)
        _SINK.reset(token)
    return output


def _executing(dask_worker) -> list[str]:
    return [str(task.key) for task in dask_worker.state.executing]


def executing_keys(client) -> set[str]:
    """Keys of the tasks the workers are executing now (not those queued on them)."""
    try:
        return {key for keys in client.run(_executing).values() for key in keys}
    except Exception:  # noqa: BLE001 -- an older distributed: what the scheduler assigned
        return {str(key) for keys in client.processing().values() for key in keys}
