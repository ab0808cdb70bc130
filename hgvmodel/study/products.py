"""A study's figures and report, drawn on every core: one pool of forked workers for all.

The tasks, the longest first: the study's ``figures`` function (one task, when the study
has no figure plan), the draft of a :class:`~hgvmodel.study.definition.TwoPartReport`, the
verification figures (one task per step, but those the run drew already: the side
worker's, see :mod:`~hgvmodel.study.side_worker`, and the ones drawn while the analyses'
last task ran), then the study's
:data:`~hgvmodel.study.definition.FigurePlan`, one task per entry. They run in one pool of
forked workers, one per CPU (:func:`~hgvmodel.study.parallel.fork_pool`; in-process where
it returns ``None``), so no process waits for another until the last tasks end; then, in
this process, what needs every figure on disk: the report's ``finish`` (or a plain
``report``, called whole).

A plan entry that raises ``KeyError`` or ``ValueError`` is a figure that cannot be drawn from
what is there: skipped with a warning naming it. Any other exception, and an interrupt, stops
the workers at once (:func:`~hgvmodel.study.parallel.abandon`) and is raised here. Every file
is written atomically by the task that draws it.

Measured (the thesis study resumed, side by side with the version before this one, which drew
the verification figures in one worker while this process drew the others through a second
pool, 3 processes on 2 cores, then wrote the report alone): ``figures_and_report_s`` 0.60x
(8.7 s against 14.5 s, median of 6 interleaved rounds on the shared machine at a load of 3-4),
the whole resumed process 0.75x. ``benchmarks/figures.py`` measures it.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from concurrent.futures import as_completed
from functools import partial
from pathlib import Path

from hgvmodel.continuation.store import folder_name
from hgvmodel.study.definition import FigurePlan, StudyResult, TwoPartReport
from hgvmodel.study.parallel import abandon, fork_pool, usable_cpus

#: Kinds of task: what its result is.
FIGURES, PLAN, DRAFT = "figures", "plan", "draft"

#: ``(kind, name, work)``: ``work()`` does the task.
Task = tuple[str, str, Callable[[], object]]

#: The tasks being run, for the forked workers of :func:`run_tasks` (they inherit them).
_TASKS: list[Task] = []


def write_products(
    result: StudyResult, out: Path, *, figures: bool, drawn: frozenset[Path] = frozenset()
) -> None:
    """The figures (with ``figures``) and the report (the analyses' tables are on disk
    already: written with their key by :func:`~hgvmodel.study.outputs.store_analyses`, or
    the ones it loaded); ``result.timings["figures_and_report_s"]`` records the time.
    ``drawn``: verification figures this run has written already (not drawn again)."""
    started = time.perf_counter()
    study = result.study
    if figures:  # loaded once here, not in every forked worker
        load_matplotlib()
    tasks = product_tasks(result, out, figures=figures, drawn=drawn)
    done = run_tasks(tasks)
    _warn_skipped(f"{study.name} report", tasks, done)
    if isinstance(study.report, TwoPartReport):
        drafts = [
            value for (kind, _, _), (value, _) in zip(tasks, done, strict=True) if kind == DRAFT
        ]
        study.report.finish(drafts[0], out)
    elif study.report is not None:
        study.report(result, out)
    result.timings["figures_and_report_s"] = time.perf_counter() - started


def load_matplotlib() -> None:
    """Import what the figures are drawn with (matplotlib's figure on the Agg canvas)."""
    import matplotlib.backends.backend_agg  # noqa: F401
    import matplotlib.figure  # noqa: F401


def product_tasks(
    result: StudyResult, out: Path, *, figures: bool, drawn: frozenset[Path] = frozenset()
) -> list[Task]:
    """The tasks of :func:`write_products`, the longest first (module docstring), without
    the verification figures in ``drawn``."""
    study = result.study
    tasks: list[Task] = []
    if figures and study.figures is not None:
        tasks.append((FIGURES, "figures", partial(study.figures, result, out / "figures")))
    if isinstance(study.report, TwoPartReport):
        tasks.append((DRAFT, "report", partial(study.report.draft, result, out)))
    if not figures:
        return tasks
    for job in verification_figure_jobs(result, out / "figures" / "verification", drawn):
        tasks.append((FIGURES, job[2].name, partial(draw_verification, *job)))
    if study.figure_plan is not None:
        folder = out / "figures"
        folder.mkdir(parents=True, exist_ok=True)
        tasks.extend((PLAN, name, draw) for name, draw in study.figure_plan(result, folder))
    return tasks


def draw_figure_plan(plan: FigurePlan, what: str) -> list[Path]:
    """Draw every figure of ``plan`` on every core (as :func:`write_products` does); return
    the files written. An entry that raises ``KeyError`` or ``ValueError`` is skipped with a
    warning ``"{what}: figure {name} skipped: {error}"``."""
    tasks = [(PLAN, name, draw) for name, draw in plan]
    done = run_tasks(tasks)
    _warn_skipped(what, tasks, done)
    paths: list[Path] = []
    for written, _ in done:
        if written is not None:
            paths.extend(written if isinstance(written, list) else [Path(written)])
    return paths


def run_tasks(
    tasks: list[tuple[str, str, Callable[[], object]]],
) -> list[tuple[object, str | None]]:
    """``(result, why it was skipped)`` of each ``(kind, name, work)`` task, in order, run in
    one pool of forked workers (one per CPU) when there is more than one task. The first
    exception (or interrupt) stops the workers and is raised."""
    global _TASKS
    pool = fork_pool(workers=usable_cpus()) if len(tasks) > 1 else None
    if pool is None:
        return [_run_task(task) for task in tasks]
    _TASKS = tasks  # before the first submit: the workers are forked then
    try:
        futures = [pool.submit(_run_index, index) for index in range(len(tasks))]
        for future in as_completed(futures):
            future.result()  # the first failure raises now, not after the tasks before it
        done = [future.result() for future in futures]
    except BaseException:  # an interrupt, a failed task: stop the workers now
        abandon(pool)
        raise
    finally:
        _TASKS = []
    pool.shutdown()
    return done


def _run_index(index: int) -> tuple[object, str | None]:
    return _run_task(_TASKS[index])


def _run_task(task: Task) -> tuple[object, str | None]:
    kind, _, work = task
    if kind != PLAN:
        return work(), None
    try:
        return work(), None
    except (KeyError, ValueError) as error:
        return None, str(error)


def _warn_skipped(what: str, tasks: list, done: list) -> None:
    for (_, name, _), (_, skipped) in zip(tasks, done, strict=True):
        if skipped is not None:
            warnings.warn(f"{what}: figure {name} skipped: {skipped}", stacklevel=3)


def verification_figure_jobs(
    result: StudyResult, folder: Path, drawn: frozenset[Path] = frozenset()
) -> list[tuple]:
    """``(trajectory, propagated, path, title)`` for each step chosen for a verification
    figure (every solved step unless the study names some), except the figures in
    ``drawn``."""
    jobs = []
    for outcome in result.outcomes:
        check = result.verifications.get(outcome.name)
        if check is None:
            continue
        target = verification_target(result.study, outcome, folder)
        if target is not None and target[0] not in drawn:
            jobs.append((outcome.trajectory, check.propagated, *target))
    return jobs


def verification_target(study, outcome, folder: Path) -> tuple[Path, str] | None:
    """``(path, title)`` of ``outcome``'s verification figure in ``folder``, or None when
    ``study`` names other steps for them; drawn only for a step with a re-propagation check."""
    chosen = study.verification_figures
    if chosen is not None and outcome.name not in chosen:
        return None
    path = folder / f"{folder_name(outcome.index, outcome.name)}.png"
    return path, f"{outcome.name}: collocation vs DOP853"


def draw_verification(trajectory, propagated, path: Path, title: str) -> Path:
    """One verification figure: collocation nodes over the re-propagated states."""
    from hgvmodel.analysis.plotting import plot_verification

    return plot_verification(trajectory, propagated, path, title=title)
