"""Post-processing spread over forked workers gives exactly the in-process results."""

from __future__ import annotations

import os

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
