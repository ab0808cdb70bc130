"""The thesis study's figures and report: CPU per figure, and the products stage as run.

    python benchmarks/figures.py OUT [--rounds N]

OUT is the output folder of an earlier ``hgv study thesis --out OUT``: every step and analysis
is loaded from it (nothing is solved; a missing or stale folder is computed first). Prints
(the median of ``--rounds`` rounds, default 3):

* each figure's CPU time drawn in this process, one at a time (``time.process_time``), and
  the report's draft;
* ``write_products`` as ``hgv study thesis`` runs it (the report's draft and every figure as
  tasks of a local cluster of one worker per core, :mod:`hgvmodel.study.products`; the
  cluster started before the timing): wall time and the CPU time of this process.

A script of its own (not an item of ``run.py``): wall times on the shared 2-core machine vary
by up to 2x, so compare two versions by running this script for each, interleaved.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import time
from pathlib import Path


def _cpu() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF)
    return own.ru_utime + own.ru_stime


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="an earlier `hgv study thesis --out` folder")
    parser.add_argument("--rounds", type=int, default=3)
    arguments = parser.parse_args()
    from hgvmodel_studies import thesis

    from hgvmodel.study import products, run_study

    out = arguments.out
    result = run_study(thesis.study(), out, figures=False, progress=None)
    import matplotlib.backends.backend_agg  # noqa: F401 (as write_products does, before timing)
    import matplotlib.figure  # noqa: F401

    from hgvmodel.execution import executor_for

    cpu: dict[str, list[float]] = {}
    stages: list[tuple[float, float]] = []
    with executor_for() as executor:
        for _ in range(arguments.rounds):
            for product in products.product_list(result, out, figures=True):
                started = time.process_time()
                products.draw_product(result, product)
                name = f"{product.kind} {product.name}"
                cpu.setdefault(name, []).append(time.process_time() - started)
            started, own = time.perf_counter(), _cpu()
            products.write_products(result, out, figures=True, executor=executor)
            stages.append((time.perf_counter() - started, _cpu() - own))
    print(f"CPU per figure, in-process, one at a time (median of {arguments.rounds}):")
    for name, values in cpu.items():
        print(f"  {statistics.median(values):6.3f} s  {name}")
    print(f"  {sum(statistics.median(v) for v in cpu.values()):6.3f} s  in all")
    wall, own = (statistics.median(column) for column in zip(*stages, strict=True))
    print(
        f"write_products: wall {wall:.2f} s, CPU {own:.2f} s in this process "
        f"({executor.describe()['workers']} workers; median of {arguments.rounds})"
    )


if __name__ == "__main__":
    main()
