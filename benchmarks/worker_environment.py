"""What the local cluster's settings (``LOCAL_SETTINGS`` in ``hgvmodel.execution.cluster``)
are worth, measured side by side:

    python benchmarks/worker_environment.py [--rounds N] [--idle-seconds S]

1. **Heap trimming.** ``distributed``'s nanny starts its workers with
   ``MALLOC_TRIM_THRESHOLD_=65536``. The Shuttle 100 × 3 from the straight line (85 IPOPT
   iterations) is solved three times in a fresh process, with and without that variable,
   the two kinds of process interleaved for ``--rounds`` rounds; the second and third solves
   of each process are timed (the first pays for the lazy imports). Printed: median wall
   and CPU time per solve, the system time of the processes, and the ratio.
2. **Event-loop and monitor intervals.** A local cluster of two single-threaded workers, idle
   for ``--idle-seconds``, once with ``distributed``'s defaults and once with hgv's settings:
   CPU seconds taken by this process (scheduler, nannies, client) and by each worker.

A script of its own (not an item of ``run.py``): its answers are ratios measured side by
side. Its numbers are in ``benchmarks/results.md`` ("Local cluster settings").
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

SOLVES = """
import json, time
from hgvmodel_studies.shuttle import problem
from hgvmodel.first_guess import straight_line_guess
from hgvmodel.solver import SolverOptions, solve
from hgvmodel.transcription import build_model
case = problem("unconstrained", 100)
times = []
for _ in range(3):
    model = build_model(case, straight_line_guess(case))
    wall, cpu = time.perf_counter(), time.process_time()
    result = solve(model, SolverOptions())
    times.append((time.perf_counter() - wall, time.process_time() - cpu, result.iterations))
print(json.dumps(times[1:]))
"""

TRIM = {"MALLOC_TRIM_THRESHOLD_": "65536"}


def _solves(extra_env: dict[str, str]) -> tuple[list, float]:
    """Timed solves of one fresh process, and its system CPU time."""
    env = {k: v for k, v in os.environ.items() if k != "MALLOC_TRIM_THRESHOLD_"}
    before = os.times()
    done = subprocess.run(
        [sys.executable, "-c", SOLVES],
        env={**env, **extra_env},
        capture_output=True,
        text=True,
        check=True,
    )
    after = os.times()
    return json.loads(done.stdout.strip().splitlines()[-1]), after.children_system - (
        before.children_system
    )


def heap_trimming(rounds: int) -> None:
    runs: dict[str, list] = {"glibc's own": [], "nanny's 64 KiB": []}
    system: dict[str, list] = {name: [] for name in runs}
    for _ in range(rounds):
        for name, extra in (("glibc's own", {}), ("nanny's 64 KiB", TRIM)):
            solves, sys_s = _solves(extra)
            runs[name] += solves
            system[name].append(sys_s)
    print(f"1. Shuttle 100x3 solves (85 iterations), {rounds} interleaved rounds")
    print("| heap trimming | wall per solve | CPU per solve | system time per process |")
    print("|---|---|---|---|")
    medians = {}
    for name, solves in runs.items():
        wall = statistics.median(s[0] for s in solves)
        cpu = statistics.median(s[1] for s in solves)
        medians[name] = wall
        sys_s = statistics.median(system[name])
        print(f"| {name} | {wall:.3f} s | {cpu:.3f} s | {sys_s:.2f} s |")
    ratio = medians["nanny's 64 KiB"] / medians["glibc's own"]
    print(f"ratio (64 KiB / glibc's own), median wall per solve: {ratio:.2f}x\n")


def _cpu_s(pid: int) -> float:
    with open(f"/proc/{pid}/stat") as stat:
        fields = stat.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _idle_cpu(settings: dict, seconds: float) -> tuple[float, list[float]]:
    import logging

    import dask
    from distributed import Client, LocalCluster

    with dask.config.set(settings):
        with (
            LocalCluster(
                n_workers=2,
                threads_per_worker=1,
                processes=True,
                dashboard_address="127.0.0.1:0",
                silence_logs=logging.CRITICAL,
            ) as cluster,
            Client(cluster) as client,
        ):
            pids = list(client.run(os.getpid).values())
            time.sleep(2.0)  # past the start-up
            before = [_cpu_s(os.getpid())] + [_cpu_s(p) for p in pids]
            time.sleep(seconds)
            after = [_cpu_s(os.getpid())] + [_cpu_s(p) for p in pids]
    used = [b - a for a, b in zip(before, after, strict=True)]
    return used[0], used[1:]


def idle_cluster(seconds: float) -> None:
    from hgvmodel.execution.cluster import LOCAL_SETTINGS

    print(f"2. An idle local cluster of 2 workers, {seconds:.0f} s")
    print("| settings | this process (scheduler, nannies, client) | each worker |")
    print("|---|---|---|")
    for name, settings in (
        ("distributed's defaults", {}),
        ("hgv's LOCAL_SETTINGS", LOCAL_SETTINGS),
    ):
        own, workers = _idle_cpu(settings, seconds)
        shown = ", ".join(f"{w:.2f} s" for w in workers)
        print(f"| {name} | {own:.2f} s | {shown} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=4, help="interleaved rounds of item 1")
    parser.add_argument("--idle-seconds", type=float, default=10.0, help="item 2's duration")
    arguments = parser.parse_args()
    heap_trimming(arguments.rounds)
    idle_cluster(arguments.idle_seconds)


if __name__ == "__main__":
    main()
