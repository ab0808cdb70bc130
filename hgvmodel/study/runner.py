"""Run a study and write its outputs.

Output layout of ``run_study(study, out)``::

    OUT/summary.csv                       one row per step
    OUT/tables/<name>.csv                 tables of the study's analyses (whole study only;
                                          reused while the steps and analyses are unchanged)
    OUT/steps/<NN>_<name>/trajectory.*   one table per step (display units), as Parquet
                                          and as CSV
    OUT/steps/<NN>_<name>/solution.json   the stored step (for resuming)
    OUT/figures/*.png                     figures (unless figures=False)
    OUT/figures/verification/*.png        collocation vs re-propagation, per solved step
    OUT/manifest.json                     configuration, package versions, timings and
                                          the SHA-256 of every table written (a record,
                                          :mod:`hgvmodel.records`)
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from dataclasses import replace
from functools import partial
from pathlib import Path

from hgvmodel import __version__
from hgvmodel.analysis.results import summary_row
from hgvmodel.continuation import Step, StepOutcome
from hgvmodel.continuation.store import StepStore, StoredDocument
from hgvmodel.errors import (
    FingerprintError,
    UnresumableStepWarning,
    UnverifiedSolutionWarning,
)
from hgvmodel.execution import (
    DaskExecutor,
    Executor,
    Handle,
    Progress,
    TaskCancelled,
    executor_for,
)
from hgvmodel.fingerprint import fingerprint, registered_plugins
from hgvmodel.solver import SolverOptions
from hgvmodel.storage import checksum
from hgvmodel.study.definition import Study, StudyResult, select_steps
from hgvmodel.study.lock import FolderLock
from hgvmodel.study.outputs import (
    load_analyses,
    manifest,
    merged_summary,
    recorded_checksum,
    store_analyses,
    write_manifest,
    write_steps,
    write_table,
)
from hgvmodel.study.plan import Segment, segments
from hgvmodel.study.products import (
    submit_verification,
    submit_verification_figure,
    write_products,
)
from hgvmodel.study.tasks import (
    SegmentTask,
    environment_key,
    finish_outcome,
    run_finished_segment,
    run_segment,
)
from hgvmodel.validation import (
    require_bool,
    require_callable,
    require_instance,
    require_optional_text,
    require_positive,
)

#: What a local cluster's workers import before they start (the modelling and solver stack,
#: the tables and the figures: :mod:`hgvmodel.execution.cluster`).
WORKER_MODULES = ("hgvmodel.study.preload",)


def run_study(
    study: Study,
    out: Path | None = None,
    *,
    steps: str | None = None,
    figures: bool = True,
    progress: Callable[[str], None] | None = print,
    fresh: bool = False,
    max_solve_seconds: float | None = None,
    scheduler=None,
    workers: int | None = 1,
    verify_criterion: str | None = None,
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
    :class:`~hgvmodel.errors.UnverifiedSolutionWarning`; ``verify_criterion`` (``"global"``
    or ``"local"``) replaces the study's own :attr:`Study.verify_criterion` for this run.
    One run writes into ``out`` at a
    time (:class:`~.lock.FolderLock`): a second fails at once with an
    :class:`~hgvmodel.errors.InputError`, as does an ``out`` where no folder can be written
    (a file, ``/proc``, a read-only file system, ``""``).

    Where the tasks run (:mod:`hgvmodel.execution`): ``workers=1`` (the default) in this
    process; ``workers=N`` (``None``: one per usable CPU) on a local Dask cluster of ``N``
    single-threaded worker processes, started and closed here; ``scheduler`` (an address
    such as ``tcp://host:8786``, or a ``distributed.Client``) on that cluster's workers.
    The tables are the same on every executor.
    """
    started = time.perf_counter()
    _check_arguments(study, steps, figures, progress, fresh)
    if verify_criterion is not None:  # checked as the study's own field
        study = replace(study, verify_criterion=verify_criterion)
    if scheduler is not None and workers == 1:
        workers = None  # the scheduler's workers run it
    solver, selected = _with_solve_cap(study, select_steps(study.steps, steps), max_solve_seconds)
    run = (study, steps, figures, progress, fresh, max_solve_seconds, solver, selected, started)
    with executor_for(scheduler, workers, preload=WORKER_MODULES) as executor:
        if out is None:
            return _run(executor, None, *run)
        with FolderLock(out) as lock:
            return _run(executor, lock.folder, *run)


def _check_arguments(study, steps, figures, progress, fresh) -> None:
    require_instance("run_study study", study, Study)
    require_optional_text("run_study steps", steps)
    require_bool("run_study figures", figures)
    require_bool("run_study fresh", fresh)
    require_callable("run_study progress", progress)


def _run(
    executor: Executor,
    out,
    study,
    steps,
    figures,
    progress,
    fresh,
    max_solve_seconds,
    solver,
    selected,
    started,
) -> StudyResult:
    positions = {step.name: position for position, step in enumerate(study.steps)}
    store = StepStore(out / "steps", fresh=fresh, positions=positions) if out else None
    drawing = out is not None and figures
    verification: dict[str, Handle] = {}  # the verification figures' tasks

    def checked(outcome: StepOutcome, post_processing) -> None:
        handle = submit_verification_figure(study, outcome, post_processing, executor)
        if handle is not None:
            verification[outcome.name] = handle

    outcomes, keys, finished = _solve_steps(
        executor, study, selected, solver, store, positions, progress, checked if drawing else None
    )
    solved = time.perf_counter()
    result, encoded = _post_process(study, outcomes, finished)
    result.timings.update(solve_s=solved - started, post_processing_s=time.perf_counter() - solved)
    result.executor = executor.describe()
    _report_unverified(result, progress)
    checksums: dict[str, str] = {}
    if out is not None:
        checksums.update(write_steps(result, store, encoded))
        summary = result.summary
        if steps is not None:  # a partial run: the other steps' rows stay
            stored = recorded_checksum(out, "summary.csv")
            summary = merged_summary(out / "summary.csv", summary, positions, stored)
        checksums["summary.csv"] = write_table(out / "summary.csv", summary)
        write_manifest(out, manifest(result, steps, figures, max_solve_seconds), checksums)
    if drawing:  # those not drawn yet: while the analyses run, on an idle worker
        verification = submit_verification(result, executor, verification)
    if steps is None and study.analyses:  # analyses need the whole study
        analysed = time.perf_counter()
        step_keys = [keys.get(step.name, "") for step in selected]
        _run_analyses(result, out, step_keys, fresh=fresh, progress=progress)
        result.timings["analyses_s"] = time.perf_counter() - analysed
        if out is not None:
            checksums.update(_table_checksums(out, result.tables))
    if out is not None:
        write_products(result, out, figures=figures, executor=executor, verification=verification)
    result.timings["total_s"] = time.perf_counter() - started
    if out is not None:
        write_manifest(out, manifest(result, steps, figures, max_solve_seconds), checksums)
    return result


def _solve_steps(
    executor: Executor,
    study: Study,
    selected: tuple[Step, ...],
    solver: SolverOptions,
    store: StepStore | None,
    positions: dict[str, int],
    progress: Callable[[str], None] | None,
    on_checked: Callable[[StepOutcome, object], object] | None = None,
) -> tuple[list[StepOutcome], dict[str, str | None], dict[str, tuple]]:
    """Run the steps as tasks, a segment each (:mod:`~.plan`): ``(outcomes in step order,
    store keys, {step: (verification, table, files)})``. A segment that seeds others
    publishes each step's outcome as it is recorded, and each is post-processed by a task of
    its own, submitted then (its children need not wait for it, and a worker that is up
    before the segment ends takes them); any other segment post-processes its steps in its
    own task. ``on_checked(outcome, post-processing)`` is called for each step as soon as
    its post-processing is known (the value, or the task that makes it). Every document a
    segment stores is written to ``store`` as it arrives; a task that raised is raised
    here, once what it stored is written."""
    received = partial(_received, store, progress)
    finish = (store is not None, study.verify_criterion)
    checks: dict[str, Handle] = {}  # a seeding segment's step -> its post-processing

    def recorded(item: object) -> None:
        if not isinstance(item, StepOutcome):
            received(item)
            return
        key = f"{study.name}-check-{item.index}"
        checks[item.name] = executor.submit(finish_outcome, item, *finish, key=key)
        if on_checked is not None:
            on_checked(item, checks[item.name])

    tasks = _segment_tasks(executor, selected, solver, store, positions)
    jobs = _submit_segments(executor, study.name, tasks, finish, received, recorded)
    outcomes, keys, finished = {}, {}, {}

    def everything() -> list[Handle]:
        return [*jobs, *checks.values()]

    for handle, value in _values(executor, jobs, everything, study.name, "the step in flight"):
        if handle.function is run_finished_segment:
            value, checked = value
            finished.update(checked)
            if on_checked is not None:
                for name, post_processing in checked.items():
                    on_checked(value.outcomes[name], post_processing)
        outcomes.update(value.outcomes)
        keys.update(value.keys)
    names = {handle.key: name for name, handle in checks.items()}
    for handle, value in _values(
        executor, list(checks.values()), everything, study.name, "the checks in flight"
    ):
        finished[names[handle.key]] = value
    return [outcomes[step.name] for step in selected], keys, finished


def _segment_tasks(
    executor: Executor,
    selected: tuple[Step, ...],
    solver: SolverOptions,
    store: StepStore | None,
    positions: dict[str, int],
) -> list[tuple[Segment, SegmentTask]]:
    """Each segment of the plan (:func:`~.plan.segments`) with what its task is given."""
    environment = environment_key() if isinstance(executor, DaskExecutor) else None
    return [
        (
            segment,
            SegmentTask(
                steps=segment.steps,
                seed=segment.seed,
                solver=solver,
                positions=positions,
                folder=store.folder if store is not None else None,
                documents=_stored_documents(store, segment.steps),
                environment=environment,
            ),
        )
        for segment in segments(list(selected))
    ]


def _submit_segments(
    executor: Executor, name: str, tasks: list, finish: tuple, received, recorded
) -> list[Handle]:
    """A task per segment of ``tasks`` (:func:`_segment_tasks`), in plan order, keyed by the
    study's ``name``: what a segment that seeds others publishes goes to ``recorded``, what
    any other publishes to ``received``; ``finish``: how steps are post-processed."""
    seeding = {segment.parent for segment, _ in tasks}
    jobs, segment_handles = [], {}
    for segment, task in tasks:
        parent = segment_handles.get(segment.parent)
        key = f"{name}-segment-{segment.number}"
        if segment.number not in seeding:  # no task waits for its outcomes: one task
            job = executor.submit(
                run_finished_segment, task, parent, *finish, key=key, on_publish=received
            )
        else:
            job = executor.submit(run_segment, task, parent, True, key=key, on_publish=recorded)
            segment_handles[segment.number] = job
        jobs.append(job)
    return jobs


def _values(executor: Executor, handles: list, everything, name: str, in_flight: str):
    """``(handle, value)`` of each of ``handles`` as it finishes. The first that raised is
    raised, the tasks of ``everything()`` cancelled first; one cancelled without an
    interrupt is a :class:`TaskCancelled` at the end (an interrupt ends the wait with
    :class:`~hgvmodel.errors.Interrupted` once ``in_flight`` finished)."""
    count = 0
    for completion in executor.completed(handles, finish_running=in_flight):
        if completion.error is not None:
            executor.cancel(everything())
            raise completion.error
        if not completion.cancelled:
            count += 1
            yield completion.handle, completion.value
    if count < len(handles):  # cancelled without an interrupt: nothing to show for it
        raise TaskCancelled(f"study {name}: {len(handles) - count} tasks cancelled")


def _stored_documents(store: StepStore | None, steps: tuple[Step, ...]) -> dict[str, str]:
    """The stored documents of ``steps`` (unchecked: the task checks them)."""
    if store is None:
        return {}
    documents = {}
    for step in steps:
        text = store.read_document(store.positions[step.name], step.name)
        if text is not None:
            documents[step.name] = text
    return documents


def _received(store: StepStore | None, progress, item: object) -> None:
    """What a task published: a stored step's document (written now) or a progress line."""
    if isinstance(item, StoredDocument) and store is not None:
        store.save_document(item.index, item.name, item.document)
    elif isinstance(item, Progress) and progress is not None:
        progress(item.line)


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


def _post_process(
    study: Study, outcomes: list[StepOutcome], finished: dict[str, tuple]
) -> tuple[StudyResult, dict[str, bytes]]:
    """The study's result from its outcomes and their post-processing (``{step:
    (verification, table, files)}``), and ``{step: the table's files}``."""
    import pandas as pd

    verifications, frames, encoded, rows = {}, {}, {}, []
    for outcome in outcomes:
        check, frame, files = finished[outcome.name]
        if check is not None:
            verifications[outcome.name] = check
        if frame is not None:
            frames[outcome.name] = frame
        if files is not None:
            encoded[outcome.name] = files
        row = summary_row(outcome, frame, check)
        if study.summary_columns is not None:
            row.update(study.summary_columns(outcome))
        rows.append(row)
    result = StudyResult(study, outcomes, frames, verifications, pd.DataFrame(rows), {})
    return result, encoded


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
    """``"name (error 5.1e-02)"`` for each unverified step, comma-separated: the error of the
    criterion that decided (the global re-propagation's, or the largest element's)."""
    return ", ".join(
        f"{name} (error {_deciding_error(result.verifications[name]):.2g})"
        for name in result.unverified
    )


def _deciding_error(check) -> float:
    """The normalized error that decided ``check.verified``."""
    return check.max_element_error if check.criterion == "local" else check.max_state_error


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
