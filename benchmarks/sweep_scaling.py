"""Item 7: a 64-point sweep on 1 and on 2 Dask workers.

The sweep: Betts' shuttle (maximum crossrange, ``SWEEP_ELEMENTS`` x 3), 64 independent points
(vehicle mass on a grid), each solved cold from the default guess in its own task. Each
worker count gets its own ``LocalCluster`` of single-threaded worker processes, started and
warmed up (solver stack imported, one tiny solve) before the clock starts: the figures are
the sweep itself, :func:`hgvmodel.sweep.run_sweep` with a store (every point written).

- speed-up = wall time on 1 worker / wall time on 2 workers (target >= 1.7x);
- per-task overhead = (wall time on 1 worker - the sum of the time spent inside the tasks)
  / points: scheduling, (de)serialization, transfers and the client's writing, whatever the
  one worker does not spend solving; against the median solve (model + IPOPT, the step's own
  wall time) and against the median task (solve + re-propagation + tables). Target <= 5 %.
"""

from __future__ import annotations

import statistics

from report import Report
from timing import Stopwatch

SWEEP_POINTS = 64
SWEEP_ELEMENTS = 20
WORKER_COUNTS = (1, 2)


def _sweep():
    from hgvmodel_studies import shuttle

    from hgvmodel.sweep import Sweep, grid

    return Sweep(
        name="benchmark",
        base=shuttle.problem("unconstrained", SWEEP_ELEMENTS),
        parameters=(grid("vehicle.mass_kg", 8.8e4, 9.6e4, SWEEP_POINTS),),
        start="cold",
    )


def measure(workers: int, out) -> dict:
    """One timed sweep on a fresh ``LocalCluster`` of ``workers`` processes."""
    import logging

    from distributed import Client, LocalCluster

    from hgvmodel.sweep import run_sweep
    from hgvmodel.sweep.tasks import warm_up

    sweep = _sweep()
    with (
        LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            dashboard_address="127.0.0.1:0",
            silence_logs=logging.ERROR,
        ) as cluster,
        Client(cluster) as client,
    ):
        client.run(warm_up, sweep.base)
        clock = Stopwatch()
        result = run_sweep(sweep, out, scheduler=client, progress=None)
        wall, cpu = clock.wall(), clock.cpu()
    if not result.succeeded:
        raise RuntimeError(f"benchmark sweep on {workers} workers failed: {result.failed}")
    tasks = list(result.task_seconds.values())
    return {
        "total_s": wall,
        "client_cpu_s": cpu,
        "points_s": result.timings["points_s"],
        "task_sum_s": sum(tasks),
        "task_cpu_sum_s": sum(result.task_cpu_seconds.values()),
        "median_task_s": statistics.median(tasks),
        "median_solve_s": statistics.median(result.solve_seconds.values()),
        "iterations": int(result.table["iterations"].sum()),
    }


def item_sweep(report: Report, repeats: int, tmp) -> None:
    """7. 64 independent points on 1 and on 2 workers: speed-up and per-task overhead."""
    runs: dict[int, list[dict]] = {count: [] for count in WORKER_COUNTS}
    for round_number in range(repeats):  # interleaved: 1, 2, 1, 2, ...
        for count in WORKER_COUNTS:
            runs[count].append(measure(count, tmp / f"sweep-{count}-{round_number}"))
    one = min(runs[1], key=lambda run: run["total_s"])
    two = min(runs[2], key=lambda run: run["total_s"])
    report.check(
        "7",
        f"sweep of {SWEEP_POINTS} independent shuttle points ({SWEEP_ELEMENTS}×3, cold): "
        f"speed-up 2 workers vs 1 ({one['total_s']:.1f} s → {two['total_s']:.1f} s)",
        one["total_s"] / two["total_s"],
        1.7,
        ".2f",
        "×",
        higher_is_better=True,
    )
    overhead = (one["total_s"] - one["task_sum_s"]) / SWEEP_POINTS
    report.check(
        "7",
        f"per-task overhead on 1 worker ({overhead * 1e3:.1f} ms per point) / median solve "
        f"({one['median_solve_s']:.3f} s, model + IPOPT)",
        100.0 * overhead / one["median_solve_s"],
        5.0,
        ".1f",
        " %",
    )
    report.add(
        "7",
        "the same overhead / median task (solve + re-propagation + tables, "
        f"{one['median_task_s']:.3f} s)",
        f"{100.0 * overhead / one['median_task_s']:.1f} %",
    )
    report.add(
        "7",
        "workers busy on 2 workers (time inside tasks / wall), and the CPU share a task got "
        "(its process' CPU time / its wall time) on 1 and 2 workers",
        f"{two['task_sum_s'] / two['total_s']:.2f}; "
        f"{one['task_cpu_sum_s'] / one['task_sum_s']:.0%}, "
        f"{two['task_cpu_sum_s'] / two['task_sum_s']:.0%}",
    )
    share_one = one["task_cpu_sum_s"] / one["task_sum_s"]
    share_two = two["task_cpu_sum_s"] / two["task_sum_s"]
    report.add(
        "7",
        "speed-up estimated for cores the sweep has to itself: the walls scaled by the CPU "
        "share its tasks got (an estimate, not a measurement)",
        f"{one['total_s'] * share_one / (two['total_s'] * share_two):.2f}×",
    )
    report.detail(
        "Item 7: sweep runs (wall and client CPU [s]; task sum = time inside the tasks)",
        [
            "workers",
            "wall",
            "client CPU",
            "task sum",
            "task CPU sum",
            "median task",
            "median solve",
            "iterations",
        ],
        [
            [
                count,
                f"{run['total_s']:.2f}",
                f"{run['client_cpu_s']:.2f}",
                f"{run['task_sum_s']:.2f}",
                f"{run['task_cpu_sum_s']:.2f}",
                f"{run['median_task_s']:.3f}",
                f"{run['median_solve_s']:.3f}",
                run["iterations"],
            ]
            for count in WORKER_COUNTS
            for run in runs[count]
        ],
    )
