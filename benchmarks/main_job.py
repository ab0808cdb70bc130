"""Item 8: the thesis main job as a whole process, analyses included, on the default local
cluster and pinned to one CPU (the serial reference: with one usable CPU every task runs in
the study's own process, ``hgvmodel.execution.usable_cpus``), with the two runs' results
compared."""

from __future__ import annotations

import math
import sys
from pathlib import Path

from processes import hgv_command, manifest_timings, require_success, run_process
from report import Report
from thesis_timings import best_process

#: Columns that describe the run, not its result (left out of the comparison).
TIMING_COLUMNS = ("wall_time_s", "resumed")
#: Runs this process with its CPU affinity set to one CPU, then becomes ``argv[1:]``.
PIN_TO_ONE_CPU = (
    "import os, sys; os.sched_setaffinity(0, {min(os.sched_getaffinity(0))}); "
    "os.execvp(sys.argv[1], sys.argv[1:])"
)


def item_main_job(report: Report, tmp: Path) -> None:
    """8. ``hgv study thesis --fresh`` (best of ``THESIS_RUNS``) against its 20 s target, and
    the same on one CPU: its time, and how far its summary and lowest limits are from it."""
    import pandas as pd

    command = hgv_command() + ["study", "thesis", "--fresh"]
    run, out = best_process(command, tmp / "main_job", "hgv study thesis --fresh")
    timings = manifest_timings(out)
    parts = ", ".join(f"{name[:-2]} {value:.1f} s" for name, value in timings.items())
    report.check(
        "8",
        "thesis main job, whole process with analyses, tables, figures and report "
        f"(`hgv study thesis --fresh`, best of 2; CPU {run['cpu_s']:.1f} s; {parts})",
        run["total_s"],
        20.0,
        ".1f",
        " s",
    )
    serial_out = tmp / "main_job_serial"
    serial = run_process([sys.executable, "-c", PIN_TO_ONE_CPU, *command, "--out", str(serial_out)])
    require_success(serial, "hgv study thesis --fresh on one CPU")
    report.add(
        "8",
        "the same pinned to one CPU (the serial executor: no cluster)",
        f"{serial['total_s']:.1f} s (CPU {serial['cpu_s']:.1f} s): "
        f"{serial['total_s'] / run['total_s']:.2f}× the two-core run",
    )
    summary = _worst_relative_difference(
        pd.read_csv(out / "summary.csv"), pd.read_csv(serial_out / "summary.csv")
    )
    report.check(
        "8",
        "two-core vs serial run: worst relative difference over every numeric summary "
        f"column except {', '.join(TIMING_COLUMNS)}",
        summary,
        1e-9,
        ".1e",
        "",
    )
    tables = sorted(path.name for path in (out / "tables").glob("*.csv"))
    worst_table = max(
        (
            _worst_relative_difference(
                pd.read_csv(out / "tables" / name), pd.read_csv(serial_out / "tables" / name)
            )
            if (serial_out / "tables" / name).exists()
            else math.inf
            for name in tables
        ),
        default=math.inf,
    )
    report.check(
        "8",
        f"two-core vs serial run: worst relative difference over the analyses' {len(tables)} "
        "tables (tables/*.csv: limit search, min-max, cold starts, Tables 8-9), every numeric "
        "column except wall_time_s",
        worst_table,
        1e-9,
        ".1e",
        "",
    )
    limits = _worst_relative_difference(
        pd.read_csv(out / "tables" / "lowest_limits.csv"),
        pd.read_csv(serial_out / "tables" / "lowest_limits.csv"),
        columns=("heat_limit_kW_m2",),
    )
    report.check(
        "8",
        "two-core vs serial run: lowest limits (tables/lowest_limits.csv), worst relative "
        "difference",
        limits,
        1e-3,
        ".1e",
        "",
    )


def _worst_relative_difference(ours, theirs, columns: tuple[str, ...] | None = None) -> float:
    """The largest ``|a - b| / |a|`` over the numeric columns both tables have (NaN in both
    counts as equal); ``inf`` if the tables' shapes or non-numeric columns differ."""
    import numpy as np

    if ours.shape != theirs.shape or list(ours.columns) != list(theirs.columns):
        return math.inf
    worst = 0.0
    for column in columns or ours.columns:
        if column in TIMING_COLUMNS:
            continue
        a, b = ours[column], theirs[column]
        if a.dtype.kind not in "fiub":
            if not a.fillna("").astype(str).equals(b.fillna("").astype(str)):
                return math.inf
            continue
        x, y = a.to_numpy(float), b.to_numpy(float)
        same = (x == y) | (np.isnan(x) & np.isnan(y))
        with np.errstate(divide="ignore", invalid="ignore"):
            relative = np.abs(x - y) / np.maximum(np.abs(x), np.finfo(float).tiny)
        worst = max(worst, float(np.max(np.where(same, 0.0, relative), initial=0.0)))
    return worst
