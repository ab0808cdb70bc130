"""What sending a shared value to the workers as one block of bytes is worth, side by side:

    python benchmarks/scatter.py [--rounds N]

The thesis study's Steps 0-7 are run once in this process (no figures, serial), and their
:class:`~hgvmodel.study.definition.StudyResult` (what the figure and report tasks take) is
sent to every worker of a local cluster of two single-threaded workers, then taken by one
task on each, in interleaved rounds, two ways:

- **the object**: ``client.scatter([result], broadcast=True)``, Dask serializing the
  object graph itself, each worker deserializing it as it arrives;
- **one block of bytes** (:class:`hgvmodel.execution.transport.Pickled`, what the executor
  sends): ``cloudpickle.dumps`` here, scattered as bytes, unpickled by the task.

Printed: the pickled size, the median wall time of each way (the scatter, and the scatter
with its two tasks done) and the ratio. A script of its own (not an item of ``run.py``):
its answer is a ratio measured side by side. Its numbers are in ``benchmarks/results.md``
("Shared values").
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path


def _steps(result) -> int:
    return len(result.outcomes)


def _steps_pickled(block) -> int:
    return len(block.load().outcomes)


def _round(client, result, how: str) -> tuple[float, float]:
    """``(scatter s, scatter and a task on each worker s)`` of one way."""
    from hgvmodel.execution.transport import Pickled

    workers = list(client.scheduler_info()["workers"])
    started = time.perf_counter()
    if how == "object":
        future = client.scatter([result], broadcast=True, hash=False)[0]
        function = _steps
    else:
        future = client.scatter([Pickled.of(result)], broadcast=True, hash=False)[0]
        function = _steps_pickled
    scattered = time.perf_counter() - started
    tasks = [
        client.submit(function, future, workers=[w], pure=False, allow_other_workers=False)
        for w in workers
    ]
    counts = client.gather(tasks)
    if counts != [len(result.outcomes)] * len(workers):
        raise RuntimeError(f"{how}: the tasks saw {counts} steps")
    return scattered, time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7, help="interleaved rounds")
    arguments = parser.parse_args()

    from hgvmodel import registry
    from hgvmodel.execution.cluster import dask_client
    from hgvmodel.execution.transport import Pickled
    from hgvmodel.study import run_study
    from hgvmodel.study.runner import WORKER_MODULES

    study = registry.studies.get("thesis")()
    with tempfile.TemporaryDirectory() as folder:
        result = run_study(
            study, Path(folder), steps="0-7", figures=False, workers=1, progress=None
        )
    size = len(Pickled.of(result).data)
    times: dict[str, list[tuple[float, float]]] = {"object": [], "bytes": []}
    with dask_client(workers=2, preload=WORKER_MODULES) as client:
        _round(client, result, "bytes")  # the workers' first task: not timed
        for number in range(arguments.rounds):
            order = ("object", "bytes") if number % 2 == 0 else ("bytes", "object")
            for how in order:
                times[how].append(_round(client, result, how))
    print(f"thesis Steps 0-7 result ({len(result.outcomes)} steps): {size / 1e6:.2f} MB pickled")
    print(f"{arguments.rounds} interleaved rounds, 2 workers, medians")
    print("| sent as | scatter | scatter + a task on each worker |")
    print("|---|---|---|")
    medians = {}
    for how, rounds in times.items():
        scatter = statistics.median(r[0] for r in rounds)
        total = statistics.median(r[1] for r in rounds)
        medians[how] = total
        print(f"| {how} | {scatter * 1e3:.0f} ms | {total * 1e3:.0f} ms |")
    print(f"ratio bytes / object (scatter + tasks): {medians['bytes'] / medians['object']:.2f}x")


if __name__ == "__main__":
    main()
