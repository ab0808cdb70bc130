"""The executors (hgvmodel.execution): the serial one and the Dask one (sending each task
when submitted, or as a pool) give the same values, hand on what a task publishes once and in
order, raise a Dask task's warnings again here, fail the tasks that take a failed task's result
with its error; a shared value reaches every task whole; a pool starts the waiting tasks by
priority; a local cluster that is starting lets the tasks run here meanwhile, and the rest on
its workers, which start what was submitted while a task runs here without waiting for it."""

from __future__ import annotations

import os
import time
import warnings

import pytest

from hgvmodel.execution import DaskExecutor, SerialExecutor, publish
from hgvmodel.execution.cluster import dask_client, executor_for


def _square(x: int) -> tuple[int, int]:
    for part in range(3):
        publish((x, part))
    return x * x, os.getpid()


def _add(a: tuple, b: int) -> int:
    return a[0] + b


def _warn(x: int) -> int:
    warnings.warn(f"careful with {x}", UserWarning, stacklevel=1)
    return x


def _fail(x: int) -> int:
    raise ValueError(f"no {x}")


def _graph(executor, received: list) -> list:
    first = executor.submit(_square, 3, key="square", on_publish=received.append)
    second = executor.submit(_add, first, 10, key="add")
    failed = executor.submit(_fail, 1, key="fail")
    after = executor.submit(_add, failed, 1, key="after")
    completions = {c.handle.name: c for c in executor.completed([first, second, failed, after])}
    return [
        completions["square"].value[0],
        completions["add"].value,
        str(completions["fail"].error),
        str(completions["after"].error),
    ]


@pytest.fixture(scope="module")
def client():
    with dask_client(None, 2) as started:
        yield started


def test_serial_and_dask_give_the_same_values_and_hand_on_what_was_published(client):
    serial, dask = [], []
    expected = [9, 19, "no 1", "no 1"]  # a task taking a failed result fails with its error
    assert _graph(SerialExecutor(), serial) == expected
    assert _graph(DaskExecutor(client), dask) == expected
    assert serial == dask == [(3, 0), (3, 1), (3, 2)]  # each item once, in order


def test_a_dask_task_s_warnings_are_raised_here(client):
    executor = DaskExecutor(client)
    with pytest.warns(UserWarning, match="careful with 4"):
        assert executor.map(_warn, [4], key="warn") == [4]


def test_values_raise_the_first_error(client):
    for executor in (SerialExecutor(), DaskExecutor(client)):
        with pytest.raises(ValueError, match="no 2"):
            executor.values([executor.submit(_fail, 2, key="f")])


def _echo(value: object, number: int) -> tuple[object, int]:
    return value, number


def test_a_shared_value_reaches_every_task_whole_and_equal(client):
    value = ([1.5, 2], {"a": (3, "x")})  # a tuple: scatter would split it if sent bare
    for executor in (SerialExecutor(), DaskExecutor(client, workers=2, pool=True)):
        shared = executor.share(value, key="value")
        handles = [executor.submit(_echo, shared, n, key=f"echo{n}") for n in range(4)]
        assert executor.values(handles) == [(value, n) for n in range(4)]
        assert executor.values([shared]) == [value]


def _slow_square(x: int) -> tuple[int, int]:
    time.sleep(0.3)
    return _square(x)


def test_a_starting_local_cluster_runs_the_first_tasks_here_and_the_rest_on_its_workers():
    with executor_for(workers=2) as executor:
        handles = [executor.submit(_slow_square, x, key=f"s{x}") for x in range(40)]
        values = executor.values(handles)
        assert executor.describe()["workers"] == 2
    assert [value for value, _ in values] == [x * x for x in range(40)]
    pids = [pid for _, pid in values]
    assert pids[0] == os.getpid()  # the cluster was still starting
    assert len(set(pids) - {os.getpid()}) == 2  # then both of its workers took tasks


def _until_file(path: str, seconds: float) -> bool:
    """Publishes, then waits up to ``seconds`` for ``path`` to exist: whether it did."""
    publish("waiting")
    deadline = time.time() + seconds
    while time.time() < deadline:
        if os.path.exists(path):
            return True
        time.sleep(0.05)
    return False


def _touch(path: str) -> int:
    with open(path, "w"):
        pass
    return os.getpid()


def test_while_a_task_runs_here_the_workers_start_what_it_had_submitted(tmp_path):
    flag = str(tmp_path / "touched")
    with executor_for(workers=2) as executor:
        submitted = []

        def submit_touch(_item) -> None:  # while the task here runs: the cluster is starting
            submitted.append(executor.submit(_touch, flag, key="touch"))

        here = executor.submit(_until_file, flag, 60.0, key="here", on_publish=submit_touch)
        assert executor.values([here]) == [True]  # a worker touched it while the task waited
        assert executor.values(submitted)[0] != os.getpid()


def _started_at(label: str, seconds: float) -> tuple[str, float]:
    started = time.time()
    time.sleep(seconds)
    return label, started


def test_a_pool_starts_the_waiting_tasks_by_priority_then_in_submission_order(client):
    executor = DaskExecutor(client, workers=2, pool=True)
    blockers = [executor.submit(_started_at, f"b{i}", 0.5, key=f"b{i}") for i in range(2)]
    waiting = [  # p5b runs longest: the slot p5a frees goes to p0 (above low), p0's to low
        executor.submit(_started_at, label, seconds, key=label, priority=priority)
        for label, seconds, priority in [
            ("p0", 0.05, 0),
            ("p5a", 0.05, 5),
            ("low", 0.05, -1),
            ("p5b", 0.5, 5),
        ]
    ]
    assert sum(h.future is not None for h in blockers + waiting) == 2  # one per worker
    started = dict(executor.values(blockers + waiting))
    order = sorted(["p0", "p5a", "low", "p5b"], key=started.get)
    assert set(order[:2]) == {"p5a", "p5b"} and order[2:] == ["p0", "low"]
    assert started["low"] < started["p5b"] + 0.5  # in p0's slot, not after p5b
    assert min(started[label] for label in order) > max(started["b0"], started["b1"])


def test_a_pool_gives_the_same_values_and_cancels_what_it_has_not_sent(client):
    received = []
    assert _graph(DaskExecutor(client, workers=2, pool=True), received) == [9, 19, "no 1", "no 1"]
    assert received == [(3, 0), (3, 1), (3, 2)]
    executor = DaskExecutor(client, workers=1, pool=True)
    running = executor.submit(_started_at, "running", 0.3, key="running")
    queued = executor.submit(_started_at, "queued", 0.0, key="queued")
    after = executor.submit(_add, (1,), 1, key="independent")
    taking = executor.submit(_started_at, queued, 0.0, key="taking")
    executor.cancel([queued])
    completions = {c.handle.name: c for c in executor.completed([running, queued, after, taking])}
    assert completions["running"].ok and completions["independent"].value == 2
    assert completions["queued"].cancelled and completions["taking"].cancelled


def _pieces(count: int) -> list[int]:
    """Pieces of work; a SIGINT arrives during the second; stops when asked to."""
    import signal

    from hgvmodel.execution import stop_requested

    done = []
    for piece in range(count):
        if piece == 1:
            os.kill(os.getpid(), signal.SIGINT)
        done.append(piece)
        if stop_requested():
            break
    return done


def test_a_signal_while_a_task_runs_here_lets_it_end_its_piece_then_the_run_stops():
    """While the local cluster starts, the tasks run here inside the same deferred region as
    the wait for the workers: a first signal lets the running task end its piece in flight
    (it is asked to stop, as a worker's task is), the others are cancelled, and then
    Interrupted is raised."""
    from concurrent.futures import Future

    from hgvmodel.errors import Interrupted
    from hgvmodel.interrupts import handle_signals

    executor = DaskExecutor(starting=Future(), workers=2, pool=True)  # never comes up
    seen = []
    with handle_signals():
        first = executor.submit(_pieces, 5, key="first")
        second = executor.submit(_pieces, 5, key="second")
        with pytest.raises(Interrupted):
            for completion in executor.completed([first, second], finish_running="a piece"):
                seen.append((completion.handle.name, completion.value, completion.cancelled))
    assert seen == [("first", [0, 1], False), ("second", None, True)]
