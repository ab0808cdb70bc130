"""A study's figures and report, drawn as tasks of the run's executor.

The tasks, the longest first: the study's ``figures`` function (one task, when the study
has no figure plan), the draft of a :class:`~hgvmodel.study.definition.TwoPartReport`, then
the study's :data:`~hgvmodel.study.definition.FigurePlan` in parts, two per worker (entry
``i`` in part ``i % parts``: the plan's long entries, usually its first, spread over them),
each part asking the study for its plan once. The
verification figures (one task per step, taking only that step's trajectories) need no
analysis: a study submits each as soon as its step is checked, at a priority below every
other task (:func:`submit_verification_figure`). Each task draws into a
scratch folder of its own where it runs and returns the files it wrote; this process writes
them under ``OUT`` (atomically), so a worker needs no disk shared with it. Then, in this
process, what needs every figure on disk: the report's ``finish`` (or a plain ``report``,
called whole).

A plan entry that raises ``KeyError`` or ``ValueError`` is a figure that cannot be drawn from
what is there: skipped with a warning naming it. Any other exception is raised here (the
tasks not started are cancelled first).
"""

from __future__ import annotations

import tempfile
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path

from hgvmodel.continuation.store import folder_name
from hgvmodel.execution import Executor, Handle, SerialExecutor
from hgvmodel.storage import atomic_write_bytes
from hgvmodel.study.definition import FigurePlan, StudyResult, TwoPartReport
from hgvmodel.study.tasks import has_verification

#: Kinds of task: what it draws.
FIGURES, PLAN, DRAFT, VERIFICATION = "figures", "plan", "draft", "verification"


@dataclass(frozen=True)
class Product:
    """One drawing task: its kind, its name, and for a part of the figure plan its entries'
    ``(position in the plan, name)``."""

    kind: str
    name: str
    entries: tuple[tuple[int, str], ...] = ()


#: Parts of the figure plan per worker: enough that a worker finishing early takes another,
#: few enough that the study's plan is made only a few times.
PLAN_PARTS_PER_WORKER = 2


def write_products(
    result: StudyResult,
    out: Path,
    *,
    figures: bool,
    executor: Executor | None = None,
    verification: dict[str, Handle] | None = None,
) -> None:
    """The figures (with ``figures``) and the report (the analyses' tables are on disk
    already: written with their key by :func:`~hgvmodel.study.outputs.store_analyses`, or
    the ones it loaded); ``result.timings["figures_and_report_s"]`` records the time.
    ``verification``: the verification figures' tasks submitted earlier
    (:func:`submit_verification`); those not among them are submitted here."""
    started = time.perf_counter()
    executor = executor or SerialExecutor()
    study = result.study
    products = product_list(result, out, figures=figures, workers=executor.workers)
    done = executor.values(_submitted(result, products, executor, dict(verification or {})))
    drafts, skipped = [], []
    for product, (value, files, passed) in zip(products, done, strict=True):
        for relative, data in files.items():
            atomic_write_bytes(out / relative, data)
        skipped += passed
        if product.kind == DRAFT:
            drafts.append(value)
    for _, name, why in sorted(skipped):  # in the plan's order
        warnings.warn(f"{study.name} report: figure {name} skipped: {why}", stacklevel=2)
    if isinstance(study.report, TwoPartReport):
        study.report.finish(drafts[0], out)
    elif study.report is not None:
        study.report(result, out)
    result.timings["figures_and_report_s"] = time.perf_counter() - started


def _submitted(
    result: StudyResult, products: list[Product], executor: Executor, verification: dict
) -> list[Handle]:
    """A task per product (the verification figures' from ``verification`` where there)."""
    handles, shared = [], None
    for i, product in enumerate(products):
        if product.kind == VERIFICATION:
            if product.name not in verification:
                verification.update(submit_verification(result, executor, verification))
            handles.append(verification[product.name])
            continue
        if shared is None:
            shared = executor.share(result, key=f"{result.study.name}-result")
        key = f"{result.study.name}-{i}-{product.kind}"
        handles.append(executor.submit(draw_product, shared, product, key=key))
    return handles


def submit_verification(
    result: StudyResult, executor: Executor, submitted: dict[str, Handle] | None = None
) -> dict[str, Handle]:
    """``{step: task}`` of the verification figures of every step that has one, those in
    ``submitted`` (made as the steps were checked: :func:`submit_verification_figure`) taken
    as they are."""
    handles = dict(submitted or {})
    for outcome in result.outcomes:
        if outcome.name in handles or outcome.name not in result.verifications:
            continue
        check = (result.verifications[outcome.name], None, None)
        handle = submit_verification_figure(result.study, outcome, check, executor)
        if handle is not None:
            handles[outcome.name] = handle
    return handles


def submit_verification_figure(
    study, outcome, post_processing, executor: Executor
) -> Handle | None:
    """The task of ``outcome``'s verification figure, submitted now below every other task
    in priority: it takes a worker only when no other task is waiting for one, so a study
    submits each as soon as its step is checked, and the figures fill the moments a worker
    would otherwise wait (for the next steps, or for the analyses). ``post_processing``:
    the step's ``(verification, table, files)``, or the task that makes them (the figure
    then waits for it; a step without a verification has no figure). None when ``study``
    names other steps for its figures, or the step has no verification. The task takes
    only the step's trajectory and its post-processing."""
    title = _verification_title(study, outcome)
    if title is None or not has_verification(outcome):
        return None
    if isinstance(post_processing, tuple):  # the figure reads the check, not the tables
        if post_processing[0] is None:
            return None
        post_processing = (post_processing[0], None, None)
    relative = f"figures/verification/{folder_name(outcome.index, outcome.name)}.png"
    return executor.submit(
        draw_verification_files,
        outcome.trajectory,
        post_processing,
        relative,
        title,
        key=f"{study.name}-verification-{outcome.index}",
        priority=LOW_PRIORITY,
    )


#: The priority of the verification figures' tasks (the others' is 0; higher runs first).
LOW_PRIORITY = -10


def draw_verification_files(trajectory, post_processing: tuple, relative: str, title: str):
    """Where the task runs: one verification figure (none without a verification), as
    :func:`draw_product` returns it; ``post_processing``: the step's ``(verification, table,
    files)``, of which only the verification is read."""
    check = post_processing[0]

    def draw(folder: Path):
        if check is not None:
            draw_verification(trajectory, check.propagated, folder / relative, title)
        return None, []

    return _drawn(draw)


def load_matplotlib() -> None:
    """Import what the figures are drawn with (matplotlib's figure on the Agg canvas)."""
    import matplotlib.backends.backend_agg  # noqa: F401
    import matplotlib.figure  # noqa: F401


def product_list(
    result: StudyResult, out: Path, *, figures: bool, workers: int = 1
) -> list[Product]:
    """The drawing tasks of :func:`write_products` on ``workers`` workers, the longest first
    (module docstring)."""
    study = result.study
    products: list[Product] = []
    if figures and study.figures is not None:
        products.append(Product(FIGURES, "figures"))
    if isinstance(study.report, TwoPartReport):
        products.append(Product(DRAFT, "report"))
    if not figures:
        return products
    for outcome in result.outcomes:
        if outcome.name in result.verifications and _verification_title(study, outcome):
            products.append(Product(VERIFICATION, outcome.name))
    if study.figure_plan is not None:
        entries = [
            (i, name) for i, (name, _) in enumerate(study.figure_plan(result, out / "figures"))
        ]
        parts = min(len(entries), PLAN_PARTS_PER_WORKER * max(1, workers))
        for part in range(parts):
            name = f"figure plan, part {part + 1} of {parts}"
            products.append(Product(PLAN, name, tuple(entries[part::parts])))
    return products


def draw_product(result: StudyResult, product: Product) -> tuple[object, dict, list]:
    """Where the task runs: ``(value, {path relative to OUT: bytes} of the files written,
    [(position, name, why) of each plan entry skipped]`` of ``product``, drawn into a
    scratch folder."""
    value, files, skipped = _drawn(partial(_draw, result, product))
    return (None if product.kind != DRAFT else value), files, skipped


def _drawn(draw: Callable[[Path], tuple[object, list]]) -> tuple[object, dict, list]:
    """``draw(folder)`` into a scratch folder: ``(its value, {path: bytes}, skipped)``."""
    with tempfile.TemporaryDirectory(prefix="hgv-products-") as scratch:
        folder = Path(scratch)
        value, skipped = draw(folder)
        files = {
            path.relative_to(folder).as_posix(): path.read_bytes()
            for path in sorted(folder.rglob("*"))
            if path.is_file()
        }
    return value, files, skipped


def _draw(result: StudyResult, product: Product, out: Path) -> tuple[object, list]:
    study = result.study
    if product.kind == FIGURES:
        return study.figures(result, out / "figures"), []
    if product.kind == DRAFT:
        return study.report.draft(result, out), []
    (out / "figures").mkdir(parents=True, exist_ok=True)
    plan = study.figure_plan(result, out / "figures")
    skipped = []
    for position, expected in product.entries:
        name, draw = plan[position]
        if name != expected:
            raise RuntimeError(
                f"figure plan entry {position} is {name!r} here, not "
                f"{expected!r}: the study's figure_plan must be deterministic"
            )
        try:
            draw()
        except (KeyError, ValueError) as error:
            skipped.append((position, name, str(error)))
    return None, skipped


def draw_figure_plan(plan: FigurePlan, what: str) -> list[Path]:
    """Draw every figure of ``plan`` in this process; return the files written. An entry
    that raises ``KeyError`` or ``ValueError`` is skipped with a warning ``"{what}: figure
    {name} skipped: {error}"``."""
    paths: list[Path] = []
    for name, draw in plan:
        try:
            written = draw()
        except (KeyError, ValueError) as error:
            warnings.warn(f"{what}: figure {name} skipped: {error}", stacklevel=2)
            continue
        if written is not None:
            paths.extend(written if isinstance(written, list) else [Path(written)])
    return paths


def _verification_title(study, outcome) -> str | None:
    """The title of ``outcome``'s verification figure, or None when ``study`` names other
    steps for them."""
    chosen = study.verification_figures
    if chosen is not None and outcome.name not in chosen:
        return None
    return f"{outcome.name}: collocation vs DOP853"


def draw_verification(trajectory, propagated, path: Path, title: str) -> Path:
    """One verification figure: collocation nodes over the re-propagated states."""
    from hgvmodel.analysis.plotting import plot_verification

    return plot_verification(trajectory, propagated, path, title=title)
