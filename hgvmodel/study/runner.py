"""Run a study and write its outputs.

Output layout of ``run_study(study, out)``::

    OUT/summary.csv                       one row per step
    OUT/tables/<name>.csv                 tables of the study's analyses (whole study only;
                                          reused while the steps and analyses are unchanged)
    OUT/steps/<NN>_<name>/trajectory.csv  one table per step (display units)
    OUT/steps/<NN>_<name>/solution.json   the stored step (for resuming)
    OUT/figures/*.png                     figures (unless figures=False)
    OUT/figures/verification/*.png        collocation vs re-propagation, per solved step
    OUT/manifest.json                     configuration, package versions, timings and
                                          the SHA-256 of every table written
"""

from __future__ import annotations

import gc
import time
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING

from hgvmodel import __version__
from hgvmodel.analysis.results import phase_vehicles, summary_row, trajectory_frame
from hgvmodel.analysis.verification import Verification, verify
from hgvmodel.continuation import ContinuationManager, Solve, Step, StepKind, StepOutcome
from hgvmodel.continuation.store import StepStore
from hgvmodel.errors import (
    FingerprintError,
    UnresumableStepWarning,
    UnverifiedSolutionWarning,
)
from hgvmodel.fingerprint import fingerprint, registered_plugins
from hgvmodel.solver import SolverOptions
from hgvmodel.storage import atomic_write_json, checksum, csv_bytes
from hgvmodel.study.branches import run_steps, runs_chains
from hgvmodel.study.definition import Study, StudyResult, select_steps
from hgvmodel.study.lock import FolderLock
from hgvmodel.study.outputs import (
    load_analyses,
    load_pandas,
    manifest,
    merged_summary,
    recorded_checksum,
    store_analyses,
    write_steps,
    write_table,
)
from hgvmodel.study.parallel import while_waiting
from hgvmodel.study.products import (
    draw_verification,
    load_matplotlib,
    verification_figure_jobs,
    verification_target,
    write_products,
)
from hgvmodel.study.side_worker import SideWorker
from hgvmodel.validation import (
    require_bool,
    require_callable,
    require_instance,
    require_optional_text,
    require_positive,
)

if TYPE_CHECKING:
    pass


def run_study(
    study: Study,
    out: Path | None = None,
    *,
    steps: str | None = None,
    figures: bool = True,
    progress: Callable[[str], None] | None = print,
    fresh: bool = False,
    max_solve_seconds: float | None = None,
) -> StudyResult:
    """Run ``study`` (optionally only up to ``steps``) and write its outputs under ``out``.

    With ``out``, every finished step is stored as it finishes (``OUT/steps/*/solution.json``)
    and a rerun resumes: stored steps whose configuration is unchanged are loaded, not solved
    again; ``fresh=True`` recomputes everything. The step tables and the summary are written
    before the analyses, figures and report run, so a fault in those loses no solved step.
    ``max_solve_seconds`` is each step's wall-clock budget, its retries included (recorded
    in the manifest). A converged step whose re-propagation error exceeds the tolerance
    (:data:`~hgvmodel.analysis.verification.VERIFY_TOLERANCE`) is ``verified=False`` in the
    summary and :attr:`StudyResult.unverified`, with an
    :class:`~hgvmodel.errors.UnverifiedSolutionWarning`. One run writes into ``out`` at a
    time (:class:`~.lock.FolderLock`): a second fails at once with an
    :class:`~hgvmodel.errors.InputError`, as does an ``out`` where no folder can be written
    (a file, ``/proc``, a read-only file system, ``""``).
    """
    started = time.perf_counter()
    _check_arguments(study, steps, figures, progress, fresh)
    solver, selected = _with_solve_cap(study, select_steps(study.steps, steps), max_solve_seconds)
    run = (study, steps, figures, progress, fresh, max_solve_seconds, solver, selected, started)
    if out is None:
        return _run(None, *run)
    with FolderLock(out) as lock:
        return _run(lock.folder, *run)


def _solve_steps(
    manager: ContinuationManager, study: Study, selected, out: Path | None, figures: bool
) -> tuple[StudyResult, dict[str, bytes], set[Path], float]:
    """Run and post-process the steps: ``(result, {name: trajectory CSV} encoded already,
    verification figures written, time.perf_counter() when the steps were solved)``."""
    steps = list(selected)
    finish = partial(_finish_outcome, encode=out is not None)  # CSVs only to be written
    side = _side_worker(study, steps, finish, out / "figures" if figures and out else None)
    drawn: set[Path] = set()
    try:
        # independent chains on both cores, each step post-processed where it ran (the steps
        # solved here on the side worker, as they are recorded); pandas (for the tables of
        # the steps the workers return) is imported as the last chain runs
        with while_waiting(load_pandas):
            outcomes, finished = run_steps(
                manager, steps, finish=finish, ahead=side.submit if side else None
            )
        solved = time.perf_counter()
        if side is not None:
            ahead, drawn = side.collect()
            finished = {**finished, **ahead}
        result, encoded = _post_process(study, outcomes, finished, side.pool if side else None)
    except BaseException:  # an interrupt, a failed step or check: stop the workers now
        if side is not None:
            side.abandon()
        raise
    if side is not None:
        side.close()
    return result, encoded, drawn, solved


def _check_arguments(study, steps, figures, progress, fresh) -> None:
    require_instance("run_study study", study, Study)
    require_optional_text("run_study steps", steps)
    require_bool("run_study figures", figures)
    require_bool("run_study fresh", fresh)
    require_callable("run_study progress", progress)


def _run(
    out, study, steps, figures, progress, fresh, max_solve_seconds, solver, selected, started
) -> StudyResult:
    positions = {step.name: position for position, step in enumerate(study.steps)}
    store = StepStore(out / "steps", fresh=fresh, positions=positions) if out else None
    manager = ContinuationManager(solver=solver, progress=progress, store=store)
    result, encoded, drawn, solved = _solve_steps(manager, study, selected, out, figures)
    result.timings.update(solve_s=solved - started, post_processing_s=time.perf_counter() - solved)
    _report_unverified(result, progress)
    checksums: dict[str, str] = {}
    if out is not None:
        checksums.update(write_steps(result, store, encoded))
        summary = result.summary
        if steps is not None:  # a partial run: the other steps' rows stay
            stored = recorded_checksum(out, "summary.csv")
            summary = merged_summary(out / "summary.csv", summary, positions, stored)
        checksums["summary.csv"] = write_table(out / "summary.csv", summary)
        atomic_write_json(
            out / "manifest.json", manifest(result, steps, figures, max_solve_seconds, checksums)
        )
    with _settled_heap():
        if steps is None and study.analyses:  # analyses need the whole study
            analysed = time.perf_counter()
            keys = [manager.keys.get(step.name, "") for step in selected]
            # as an analysis' last task runs: matplotlib imported, verification figures drawn
            with while_waiting(*(_early_drawing(result, out, drawn) if figures and out else [])):
                _run_analyses(result, out, keys, fresh=fresh, progress=progress)
            result.timings["analyses_s"] = time.perf_counter() - analysed
            if out is not None:
                checksums.update(_table_checksums(out, result.tables))
        if out is not None:
            write_products(result, out, figures=figures, drawn=frozenset(drawn))
    result.timings["total_s"] = time.perf_counter() - started
    if out is not None:
        atomic_write_json(
            out / "manifest.json", manifest(result, steps, figures, max_solve_seconds, checksums)
        )
    return result


@contextmanager
def _settled_heap() -> Iterator[None]:
    """Inside, the garbage collector skips what is alive on entry (``gc.freeze``; unfrozen
    on exit, so that it is collected as usual afterwards): once the steps are solved, this
    process's full collections during the analyses and figures scanned every object of the
    imported libraries and the results again (0.09-0.11 s each, measured in the thesis
    study), on the run's critical path."""
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()


def _table_checksums(out: Path, tables: dict) -> dict[str, str]:
    """``{tables/<name>.csv: SHA-256}`` of the analysis tables on disk (written or loaded
    and verified by this run)."""
    paths = {f"tables/{name}.csv": out / "tables" / f"{name}.csv" for name in tables}
    return {name: checksum(path.read_bytes()) for name, path in paths.items() if path.exists()}


def _with_solve_cap(
    study: Study, selected: tuple[Step, ...], max_solve_seconds: float | None
) -> tuple[SolverOptions, tuple[Step, ...]]:
    """The study's solver options and steps, each IPOPT solve capped at ``max_solve_seconds``."""
    if max_solve_seconds is None:
        return study.solver, selected
    require_positive("max_solve_seconds", max_solve_seconds, "s")
    cap = float(max_solve_seconds)
    capped = tuple(  # steps with their own IPOPT settings get the cap too
        replace(step, solver=replace(step.solver, max_wall_time_s=cap))
        if getattr(step, "solver", None) is not None
        else step
        for step in selected
    )
    return replace(study.solver, max_wall_time_s=cap), capped


def _side_worker(
    study: Study, steps: list[Step], finish, figures: Path | None
) -> SideWorker | None:
    """The :class:`~.side_worker.SideWorker` of the solve steps that run in this process
    (started before them, so that it loads what it needs while they solve), drawing their
    verification figures into ``figures / "verification"`` (None: no figures); None when
    nothing is solved or the machine cannot fork."""
    if not any(isinstance(step, Solve) for step in steps):
        return None
    # steps post-processed ahead: the trunk's before the chains, a serial run's but the last
    ahead = runs_chains(steps) or len(steps) > 1
    target = None
    if figures is not None:
        target = partial(verification_target, study, folder=figures / "verification")
    side = SideWorker(finish, target, ahead=ahead)
    return side if side.running else None


def _early_drawing(result: StudyResult, out: Path, drawn: set[Path]) -> list[Callable]:
    """Waiting work (:func:`~.parallel.while_waiting`) for the analyses: import matplotlib,
    then draw the verification figures not yet in ``drawn``, one task each (adding it)."""
    jobs = verification_figure_jobs(result, out / "figures" / "verification", frozenset(drawn))
    return [load_matplotlib, *(partial(_draw_early, job, drawn) for job in jobs)]


def _draw_early(job: tuple, drawn: set[Path]) -> None:
    drawn.add(draw_verification(*job))


def _post_process(
    study: Study, outcomes: list[StepOutcome], finished: dict[str, tuple], pool
) -> tuple[StudyResult, dict[str, bytes]]:
    """Verify every solved step and tabulate every step: ``finished`` holds what the chains'
    workers and the side worker did already (:func:`_finish_outcome` by name), the rest is
    done here, its checks on ``pool`` (if not None). Also ``{name: trajectory table as
    CSV}`` of the tables the workers encoded already."""
    left = [o for o in outcomes if o.name not in finished]
    finished = {**finished, **_finish_here(left, pool)}
    import pandas as pd

    verifications, frames, encoded, rows = {}, {}, {}, []
    for outcome in outcomes:
        check, frame, table = finished[outcome.name]
        if check is not None:
            verifications[outcome.name] = check
        if frame is not None:
            frames[outcome.name] = frame
        if table is not None:
            encoded[outcome.name] = table
        row = summary_row(outcome, frame, check)
        if study.summary_columns is not None:
            row.update(study.summary_columns(outcome))
        rows.append(row)
    result = StudyResult(study, outcomes, frames, verifications, pd.DataFrame(rows), {})
    return result, encoded


def _finish_here(outcomes: list[StepOutcome], pool) -> dict[str, tuple]:
    """``{name: (verification, frame, None)}`` of steps that ran in this process: the
    re-propagation checks on ``pool``'s workers while this process builds the trajectory
    tables (with one solved step too: its check and its table, with their imports -- SciPy
    there, pandas here -- take both cores); all here without a pool."""
    checks = {o.name: arguments for o in outcomes if (arguments := _verification_arguments(o))}
    if pool is None or not checks:
        return {o.name: _finish_outcome(o, encode=False) for o in outcomes}
    pending = {name: pool.submit(_verify_step, arguments) for name, arguments in checks.items()}
    frames = {o.name: _frame(o) for o in outcomes}
    done = {name: future.result() for name, future in pending.items()}
    return {o.name: (done.get(o.name), frames[o.name], None) for o in outcomes}


def _verification_arguments(outcome: StepOutcome) -> tuple | None:
    """What the re-propagation check of a solved step with a trajectory needs (picklable:
    no model), or None for a step that gets no check."""
    if outcome.trajectory is None or outcome.kind != StepKind.SOLVE:
        return None
    return outcome.trajectory, phase_vehicles(outcome), outcome.planet


def _verify_step(arguments) -> Verification:
    trajectory, vehicles, planet = arguments
    return verify(trajectory, vehicles, planet)


def _finish_outcome(outcome: StepOutcome, encode: bool = True) -> tuple:
    """A step's post-processing: ``(verification or None, trajectory table or None, the
    table as CSV or None)``. A chain's worker (:func:`~.branches.run_steps`) encodes the
    table where it builds it when the run writes its tables (``encode``): the CSV formatting
    of every step's table, 0.2-0.4 s for the thesis' 28, then runs on both cores instead of
    in this process alone."""
    arguments = _verification_arguments(outcome)
    frame = _frame(outcome)
    table = csv_bytes(frame) if encode and frame is not None else None
    return (_verify_step(arguments) if arguments else None), frame, table


def _frame(outcome: StepOutcome):
    """The step's trajectory table (None without a trajectory)."""
    if outcome.trajectory is None:
        return None
    return trajectory_frame(outcome.trajectory, phase_vehicles(outcome), outcome.planet)


def _run_analyses(
    result: StudyResult,
    out: Path | None,
    step_keys: list[str],
    *,
    fresh: bool,
    progress: Callable[[str], None] | None,
) -> None:
    """The study's analyses, or their stored tables when the steps, the analyses' code and
    every registered plugin are the same as when they were stored (:func:`analyses_key`)."""
    analyses = result.study.analyses
    key = analyses_key(analyses, step_keys)
    if key is None and out is not None and progress is not None:
        progress("analyses: not cached (a step or an analysis is not resumable, see warnings)")
    cached = load_analyses(out, key) if out is not None and not fresh and key else None
    if cached is not None:
        result.tables.update(cached)
        if progress is not None:
            progress(f"analyses: loaded {sorted(cached)} from {out / 'tables'}")
        return
    for analysis in analyses:
        if progress is not None:
            progress(f"analysis: {getattr(analysis, '__name__', analysis)}")
        result.tables.update(analysis(result))
    if out is not None and key is not None:
        store_analyses(out, key, result.tables)


def analyses_key(analyses, step_keys: list[str | None]) -> str | None:
    """The key of a study's analyses' tables: the analyses (their code, as fingerprinted
    functions), the keys of the steps they read and every registered plugin (an analysis may
    solve with any of them, and the tables hold every heating model's heat rate); ``None``
    if a step is not resumable or an analysis cannot be fingerprinted (then the analyses run
    every time and are not stored)."""
    if any(key is None for key in step_keys):
        return None
    try:
        return fingerprint(
            {
                "version": __version__,
                "analyses": list(analyses),
                "steps": list(step_keys),
                "plugins": registered_plugins(),
            }
        )
    except FingerprintError as error:
        warnings.warn(
            f"the study's analyses are not resumable ({error}); they run on every run",
            UnresumableStepWarning,
            stacklevel=3,
        )
        return None


def unverified_text(result: StudyResult) -> str:
    """``"name (error 5.1e-02)"`` for each unverified step, comma-separated."""
    return ", ".join(
        f"{name} (error {result.verifications[name].max_state_error:.2g})"
        for name in result.unverified
    )


def _report_unverified(result: StudyResult, progress: Callable[[str], None] | None) -> None:
    """An :class:`UnverifiedSolutionWarning` (and a progress line) naming every solved step
    that does not re-propagate within the tolerance."""
    if result.verified:
        return
    tolerance = result.verifications[result.unverified[0]].tolerance
    message = (
        f"{len(result.unverified)} converged step(s) do not re-propagate within the tolerance "
        f"{tolerance:.2g} (column 'verified' of the summary): {unverified_text(result)}"
    )
    if progress is not None:
        progress(f"warning: {message}")
    warnings.warn(message, UnverifiedSolutionWarning, stacklevel=4)  # run_study's caller
