"""Post-processing spread over forked workers gives exactly the in-process results."""

from __future__ import annotations

import os
import sys

import pytest

from hgvmodel.study import parallel


def _square_and_pid(value):
    return value * value, os.getpid()


def _fail_on_three(value):
    if value == 3:
        raise ValueError("three")
    return value


def test_map_in_pool_keeps_order_and_values():
    items = list(range(20))
    results = parallel.map_in_pool(_square_and_pid, items)
    assert [square for square, _ in results] == [value * value for value in items]
    if parallel.fork_pool() is not None:  # the work really left this process
        assert {pid for _, pid in results} != {os.getpid()}


def test_map_in_pool_raises_the_workers_exception():
    with pytest.raises(ValueError, match="three"):
        parallel.map_in_pool(_fail_on_three, [1, 2, 3, 4])


def test_one_cpu_means_in_process(monkeypatch):
    monkeypatch.setattr(parallel, "usable_cpus", lambda: 1)
    assert parallel.fork_pool() is None
    results = parallel.map_in_pool(_square_and_pid, [1, 2, 3])
    assert results == [(1, os.getpid()), (4, os.getpid()), (9, os.getpid())]


@pytest.mark.skipif(not hasattr(os, "sched_setaffinity"), reason="no CPU affinity here")
def test_a_process_pinned_to_one_cpu_forks_no_workers():
    """``taskset -c 0 hgv ...`` (or a batch system's CPU set) is a one-CPU machine to it."""
    import subprocess
    import sys

    script = (
        "import os\n"
        "os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})\n"
        "from hgvmodel.study import parallel\n"
        "print(parallel.usable_cpus(), parallel.can_fork(), parallel.fork_pool())\n"
    )
    output = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=True
    ).stdout.split()
    assert output == ["1", "False", "None"]


_PRELOADED: list[int] = []


def _preload_into(folder: str):
    def preload():
        _PRELOADED.append(os.getpid())
        with open(os.path.join(folder, f"{os.getpid()}.started"), "w"):
            pass

    return preload


def _preloaded_pid(_):
    return list(_PRELOADED)


def test_a_preloaded_pool_starts_its_workers_at_once_and_preloads_each(tmp_path):
    """``preload`` runs in every worker before its first task, and the workers start when the
    pool is made (not at the first task), so the preload overlaps the caller's own work."""
    import time

    pool = parallel.fork_pool(workers=2, preload=_preload_into(str(tmp_path)))
    if pool is None:
        pytest.skip("this machine cannot fork two workers")
    try:
        deadline = time.monotonic() + 30
        while len(list(tmp_path.glob("*.started"))) < 2 and time.monotonic() < deadline:
            time.sleep(0.01)
        started = {int(path.stem) for path in tmp_path.glob("*.started")}
        assert len(started) == 2 and os.getpid() not in started  # before any task of ours
        seen = [pool.submit(_preloaded_pid, i).result() for i in range(6)]
    finally:
        pool.shutdown()
    assert all(len(pids) == 1 and pids[0] in started for pids in seen)
    assert _PRELOADED == []  # the caller's process preloaded nothing


def _sleep_then_mark(arguments):
    import time

    folder, index, seconds = arguments
    time.sleep(seconds)
    with open(os.path.join(folder, f"{index}.done"), "w"):
        pass
    return index


def test_the_waiting_work_runs_here_once_a_worker_is_free(tmp_path):
    """Inside ``while_waiting``, the pool's caller does the work while the last task runs
    (not before a worker is free, not after the tasks), once; outside the block it does not."""
    if parallel.fork_pool() is None:
        pytest.skip("this machine cannot fork two workers")
    folder = str(tmp_path)
    items = [(folder, 0, 0.0), (folder, 1, 0.3), (folder, 2, 1.5), (folder, 3, 0.0)]
    calls = []

    def work():
        calls.append((os.getpid(), sorted(path.stem for path in tmp_path.glob("*.done"))))

    with parallel.while_waiting(work):
        assert parallel.map_in_pool(_sleep_then_mark, items) == [0, 1, 2, 3]
        parallel.map_in_pool(_sleep_then_mark, [(folder, 4, 0.0), (folder, 5, 0.0)])
    assert len(calls) == 1
    pid, done = calls[0]
    assert pid == os.getpid()
    assert "2" not in done and {"0", "1", "3"} <= set(done)  # the long task still running
    parallel.map_in_pool(_sleep_then_mark, items)
    assert len(calls) == 1  # dropped with the block


def test_failing_or_unrun_waiting_work_changes_nothing(tmp_path, monkeypatch):
    """Work that raises is dropped (the pool's results are returned); work no pool ran is
    dropped when the block ends; without a pool nothing runs it."""

    def broken():
        raise ImportError("no such module")

    items = [(str(tmp_path), index, 0.0) for index in range(3)]
    with parallel.while_waiting(broken):
        assert parallel.map_in_pool(_sleep_then_mark, items) == [0, 1, 2]
    calls = []
    monkeypatch.setattr(parallel, "usable_cpus", lambda: 1)
    with parallel.while_waiting(lambda: calls.append(1)):
        assert parallel.map_in_pool(_sleep_then_mark, items) == [0, 1, 2]
    assert calls == [] and parallel._WAITING_WORK == []


def test_the_waiting_work_runs_a_piece_at_a_time_while_tasks_remain(tmp_path):
    """A piece of waiting work starts only while a task still runs: what is left when the
    pool's tasks have ended waits for the block's next pool."""
    import time

    if parallel.fork_pool() is None:
        pytest.skip("this machine cannot fork two workers")
    folder, calls = str(tmp_path), []

    def first():
        calls.append("first")
        deadline = time.monotonic() + 30
        while not (tmp_path / "1.done").exists() and time.monotonic() < deadline:
            time.sleep(0.01)
        time.sleep(0.5)  # the long task has ended, its result is back

    with parallel.while_waiting(first, lambda: calls.append("second")):
        results = parallel.map_in_pool(_sleep_then_mark, [(folder, 0, 0.0), (folder, 1, 1.0)])
        assert results == [0, 1] and calls == ["first"]
        parallel.map_in_pool(_sleep_then_mark, [(folder, 2, 0.0), (folder, 3, 1.0)])
        assert calls == ["first", "second"]


def _frozen_objects(_):
    import gc

    return gc.get_freeze_count()


def test_forked_workers_keep_the_collector_off_the_inherited_heap():
    """A worker's garbage collector skips the objects it inherited (gc.freeze): its full
    collections would scan them all and write to the pages fork shares; this process's
    collector is left as it was."""
    import gc

    if parallel.fork_pool() is None:
        pytest.skip("this machine cannot fork two workers")
    before = gc.get_freeze_count()
    counts = parallel.map_in_pool(_frozen_objects, [0, 1, 2])
    assert all(count > max(before, 10_000) for count in counts)
    assert gc.get_freeze_count() == before


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the parent-death signal")
def test_a_run_killed_outright_takes_its_workers_with_it(tmp_path):
    """SIGKILL leaves a process no clean-up: its forked workers, idle on their task queue,
    would wait for ever; the kernel kills them with it."""
    import signal
    import subprocess
    import time

    if not parallel.can_fork():
        pytest.skip("this machine cannot fork two workers")
    script = (
        "import os, sys, time\n"
        "from hgvmodel.study import parallel\n"
        "pool = parallel.fork_pool(workers=2, preload=int)\n"
        "pids = set()\n"
        "while len(pids) < 2:\n"
        "    pids = {f.result() for f in [pool.submit(os.getpid) for _ in range(8)]}\n"
        "print(*pids, flush=True)\n"
        "time.sleep(60)\n"
    )
    run = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        workers = [int(pid) for pid in run.stdout.readline().split()]
        assert len(workers) == 2 and all(_alive(pid) for pid in workers)
    finally:
        run.send_signal(signal.SIGKILL)
        run.wait()
    deadline = time.monotonic() + 10
    while any(_alive(pid) for pid in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_alive(pid) for pid in workers)


def _alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie, killed but not yet reaped by init, does not)."""
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False
