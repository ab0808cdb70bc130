"""A study's files: step tables, the analyses' tables (with the key that vouches for them),
figures, the report and the manifest, each written atomically."""

from __future__ import annotations

import json
import platform
import sys
import time
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import TYPE_CHECKING

from hgvmodel.continuation.store import StepStore, folder_name
from hgvmodel.storage import atomic_write_csv, atomic_write_json
from hgvmodel.study.definition import StudyResult
from hgvmodel.study.parallel import fork_pool

if TYPE_CHECKING:
    import pandas as pd


def write_steps(result: StudyResult, store: StepStore) -> None:
    """Every step's trajectory table, beside its stored solution."""
    for outcome in result.outcomes:
        if outcome.name in result.frames:
            folder = store.step_folder(outcome.index, outcome.name)
            atomic_write_csv(folder / "trajectory.csv", result.frames[outcome.name])


def store_analyses(out: Path, key: str, tables: dict[str, pd.DataFrame]) -> None:
    """The analyses' tables, then (last, so it vouches for them) their key."""
    for name, table in tables.items():
        atomic_write_csv(out / "tables" / f"{name}.csv", table)
    atomic_write_json(out / "tables" / "analyses.json", {"key": key, "tables": sorted(tables)})


def load_analyses(out: Path, key: str) -> dict[str, pd.DataFrame] | None:
    """Tables of an earlier run of the same analyses on the same steps, if intact."""
    import pandas as pd

    try:
        record = json.loads((out / "tables" / "analyses.json").read_text())
        if record["key"] != key:
            return None
        return {name: pd.read_csv(out / "tables" / f"{name}.csv") for name in record["tables"]}
    except (OSError, ValueError, KeyError, pd.errors.ParserError):
        return None


def write_products(result: StudyResult, out: Path, *, figures: bool) -> None:
    """The figures and the report (the analyses' tables are on disk already: written with
    their key by :func:`store_analyses`, or the ones it loaded).

    With more than one CPU (and ``fork``), the verification figures are drawn in a child
    process while this one draws the study's figures and report; a failure in either is
    raised here.
    """
    started = time.perf_counter()
    if figures:  # loaded once here, not in every forked worker
        import matplotlib.backends.backend_agg  # noqa: F401
        import matplotlib.figure  # noqa: F401
    jobs = verification_figure_jobs(result, out / "figures" / "verification") if figures else []
    pool = fork_pool(workers=1) if len(jobs) > 1 else None
    try:
        pending = pool.submit(draw_verification_figures, jobs) if pool else None
        if pending is None and jobs:
            draw_verification_figures(jobs)
        if figures and result.study.figures is not None:
            result.study.figures(result, out / "figures")
        if result.study.report is not None:
            result.study.report(result, out)
        if pending is not None:
            pending.result()
    finally:
        if pool is not None:
            pool.shutdown()
    result.timings["figures_and_report_s"] = time.perf_counter() - started


def verification_figure_jobs(result: StudyResult, folder: Path) -> list[tuple]:
    """``(trajectory, propagated, path, title)`` for each step chosen for a verification
    figure (every solved step unless the study names some)."""
    jobs = []
    chosen = result.study.verification_figures
    for outcome in result.outcomes:
        check = result.verifications.get(outcome.name)
        if check is not None and (chosen is None or outcome.name in chosen):
            path = folder / f"{folder_name(outcome.index, outcome.name)}.png"
            jobs.append(
                (
                    outcome.trajectory,
                    check.propagated,
                    path,
                    f"{outcome.name}: collocation vs DOP853",
                )
            )
    return jobs


def draw_verification_figures(jobs: list[tuple]) -> list[Path]:
    """One figure per job: collocation nodes over the re-propagated states."""
    from hgvmodel.analysis.plotting import plot_verification

    return [
        plot_verification(trajectory, propagated, path, title=title)
        for trajectory, propagated, path, title in jobs
    ]


def _versions() -> dict[str, str]:
    versions = {"python": sys.version.split()[0], "platform": platform.platform()}
    for package in (
        "hgvmodel",
        "pyomo",
        "numpy",
        "scipy",
        "pandas",
        "matplotlib",
        "cyipopt-wheels",
        "cyipopt",
        "casadi",  # its IPOPT and MUMPS, where cyipopt was built against them
    ):
        try:
            versions[package] = version(package)
        except PackageNotFoundError:
            continue
    return versions


def manifest(
    result: StudyResult, steps: str | None, figures: bool, max_solve_seconds: float | None = None
) -> dict:
    study = result.study
    return {
        "study": study.name,
        "description": study.description,
        "steps_selected": steps or "all",
        "figures": figures,
        "max_solve_seconds": max_solve_seconds,
        "configuration": study.configuration,
        "solver_options": study.solver.ipopt_options(warm=False),
        "steps": [
            {
                "index": outcome.index,
                "number": outcome.number,
                "name": outcome.name,
                "seed": outcome.seed,
                "status": outcome.status_text,
                "model": outcome.model_origin,
                "resumed": outcome.resumed,
                "attempts": outcome.attempts,
                "iterations": outcome.solve.iterations if outcome.solve else 0,
                "wall_time_s": outcome.wall_time_s,
                "problem": repr(outcome.problem) if outcome.problem else None,
            }
            for outcome in result.outcomes
        ],
        "versions": _versions(),
        "timings_s": result.timings,
        "succeeded": result.succeeded,
    }


def merged_summary(path: Path, summary: pd.DataFrame, positions: dict[str, int]) -> pd.DataFrame:
    """``summary`` (a partial run's, e.g. ``--steps 0-1``) merged into the summary stored at
    ``path``: its rows replace the stored rows of the same steps, the other stored rows of
    the study's steps are kept, in the study's order. A missing or unreadable stored summary
    leaves ``summary`` as it is."""
    import pandas as pd

    try:
        stored = pd.read_csv(path)
    except (OSError, ValueError):
        return summary
    if "name" not in stored or "name" not in summary:
        return summary
    kept = stored[~stored["name"].isin(summary["name"]) & stored["name"].isin(positions)]
    merged = pd.concat([kept, summary], ignore_index=True)
    order = merged["name"].map(positions).to_numpy().argsort(kind="stable")
    return merged.iloc[order].reset_index(drop=True)
