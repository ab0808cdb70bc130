"""A study: a named sequence of continuation steps with its analyses, figures and report
(:class:`Study`), and what running it gives (:class:`StudyResult`). :data:`FigurePlan` and
:class:`TwoPartReport` let a study's figures and report be drawn beside each other, on every
core (:mod:`hgvmodel.study.products`)."""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from hgvmodel.analysis.verification import CRITERIA, Verification
from hgvmodel.continuation import Propagate, Solve, Step, StepOutcome
from hgvmodel.errors import InputError
from hgvmodel.solver import SolverOptions
from hgvmodel.validation import (
    require_callable,
    require_choice,
    require_instance,
    require_mapping,
    require_text,
    require_tuple,
)

if TYPE_CHECKING:
    import pandas as pd


#: A study's figures as independent drawing tasks: ``(name, draw)`` pairs, ``draw()`` writing
#: its figure(s) and returning the path, a list of paths, or ``None`` (nothing to draw).
FigurePlan = list[tuple[str, Callable[[], object]]]


@dataclass(frozen=True)
class TwoPartReport:
    """A report written in two parts, so that its costly part is drawn beside the figures:
    ``draft(result, out)`` (in a worker, while the figures are drawn; what it returns must
    pickle) and ``finish(draft, out)``, which writes the report once every figure is on disk
    (e.g. listing them). Called as ``report(result, out)``, it does both at once."""

    draft: Callable[[StudyResult, Path], object]
    finish: Callable[[object, Path], Path]

    def __post_init__(self) -> None:
        require_callable("TwoPartReport.draft", self.draft, optional=False)
        require_callable("TwoPartReport.finish", self.finish, optional=False)

    def __call__(self, result: StudyResult, out: Path) -> Path:
        return self.finish(self.draft(result, out), out)


@dataclass(frozen=True, kw_only=True)
class Study:
    """A named sequence of continuation steps with its own figures and report.

    ``figures(result, folder)`` (draws every figure) or ``figure_plan(result, folder)`` (the
    figures as a :data:`FigurePlan`, drawn by tasks of their own, a figure that cannot
    be drawn from what is there -- ``KeyError``, ``ValueError`` -- skipped with a warning),
    and ``report(result, folder)`` (or a :class:`TwoPartReport`) are optional study-specific
    writers called after the steps run; a plain ``report`` is called once every figure is
    written. ``summary_columns(outcome)`` (optional) gives extra columns of a step's row in
    ``summary.csv`` (e.g. a result in the units of the study's source), ``{column: value}``;
    it is called for every step, solved or not. ``verify_criterion`` is what decides a
    solved step's ``verified`` (:data:`hgvmodel.analysis.verification.CRITERIA`): the whole
    control re-propagated (``"global"``, the default) or each element from its own collocated
    start (``"local"``, for arcs that are dynamically unstable); the summary reports both
    errors either way.
    """

    name: str
    description: str
    steps: tuple[Step, ...]
    solver: SolverOptions = field(default_factory=SolverOptions)
    figures: Callable[[StudyResult, Path], list[Path]] | None = None
    figure_plan: Callable[[StudyResult, Path], FigurePlan] | None = None
    report: Callable[[StudyResult, Path], Path] | None = None
    analyses: tuple[Callable[[StudyResult], dict[str, pd.DataFrame]], ...] = ()
    configuration: dict = field(default_factory=dict)
    #: steps that get a collocation-vs-re-propagation figure (``None``: every solved step)
    verification_figures: tuple[str, ...] | None = None
    summary_columns: Callable[[StepOutcome], Mapping[str, object]] | None = None
    verify_criterion: str = "global"

    def __post_init__(self) -> None:
        require_text("study.name", self.name, empty=False)
        require_text("study.description", self.description)
        steps = require_tuple("study.steps", self.steps, what="a tuple (or list) of steps")
        for position, step in enumerate(steps):
            require_instance(f"study.steps[{position}]", step, (Propagate, Solve))
        object.__setattr__(self, "steps", steps)
        require_instance("study.solver", self.solver, SolverOptions)
        for name in ("figures", "figure_plan", "report", "summary_columns"):
            require_callable(f"study.{name}", getattr(self, name))
        if self.figures is not None and self.figure_plan is not None:
            raise InputError("study.figures and study.figure_plan: give one of them, not both")
        analyses = require_tuple("study.analyses", self.analyses, what="a tuple of functions")
        for position, analysis in enumerate(analyses):
            require_callable(f"study.analyses[{position}]", analysis, optional=False)
        object.__setattr__(self, "analyses", analyses)
        require_mapping("study.configuration", self.configuration)
        require_choice("study.verify_criterion", self.verify_criterion, CRITERIA)
        if self.verification_figures is not None:
            chosen = require_tuple(
                "study.verification_figures", self.verification_figures, what="a tuple of names"
            )
            for name in chosen:
                require_text("study.verification_figures item", name)
            object.__setattr__(self, "verification_figures", chosen)


@dataclass
class StudyResult:
    """What running a :class:`Study` gives: the steps' outcomes and the tables made from them.

    Attributes
    ----------
    study : Study
        The study that was run.
    outcomes : list of StepOutcome
        One per step run, in step order.
    frames : dict[str, pandas.DataFrame]
        Step name -> its trajectory table (display units, the unit in each column's name; see
        :doc:`/reference/outputs`), for every step that has a trajectory.
    verifications : dict[str, Verification]
        Step name -> the re-propagation check of its solution, for every solved step.
    summary : pandas.DataFrame
        One row per step, as in ``summary.csv`` (with the study's ``summary_columns``).
    timings : dict[str, float]
        Wall time [s] of each phase of the run, e.g. ``solve_s``, ``analyses_s``,
        ``total_s``.
    tables : dict[str, pandas.DataFrame]
        Name -> table of the study's analyses (written as ``tables/<name>.csv``).
    """

    study: Study
    outcomes: list[StepOutcome]
    frames: dict[str, pd.DataFrame]
    verifications: dict[str, Verification]
    summary: pd.DataFrame
    timings: dict[str, float]
    tables: dict[str, pd.DataFrame] = field(default_factory=dict)
    #: where the tasks ran (:meth:`hgvmodel.execution.Executor.describe`)
    executor: dict = field(default_factory=dict)

    @property
    def succeeded(self) -> bool:
        """Every step converged (or propagated)."""
        return all(outcome.converged for outcome in self.outcomes)

    @property
    def unverified(self) -> list[str]:
        """The solved steps whose re-propagation error exceeds the tolerance
        (:attr:`Verification.verified` false), in step order."""
        return [
            outcome.name
            for outcome in self.outcomes
            if outcome.name in self.verifications and not self.verifications[outcome.name].verified
        ]

    @property
    def verified(self) -> bool:
        """Every solved step re-propagates within the tolerance."""
        return not self.unverified

    def outcome(self, name: str) -> StepOutcome:
        return next(outcome for outcome in self.outcomes if outcome.name == name)

    def __repr__(self) -> str:  # tables and trajectories: counted, not dumped
        converged = sum(outcome.converged for outcome in self.outcomes)
        return (
            f"StudyResult('{self.study.name}': {len(self.outcomes)} steps, {converged} "
            f"converged, {len(self.unverified)} unverified, {len(self.tables)} tables)"
        )


def select_steps(steps: tuple[Step, ...], selection: str | None) -> tuple[Step, ...]:
    """Steps up to the last one selected by ``"A-B"`` or ``"N"`` (thesis numbering).

    Continuation needs every predecessor, so steps numbered below ``A`` run too.
    """
    if selection is None:
        return steps
    match = re.fullmatch(r"\s*(\d+)\s*(?:-\s*(\d+))?\s*", selection)
    if not match:
        raise InputError(f"--steps must look like 'N' or 'A-B' with A <= B, got {selection!r}")
    low = int(match.group(1))
    high = int(match.group(2)) if match.group(2) is not None else low
    numbers = [step.number if step.number is not None else i for i, step in enumerate(steps)]
    if low > high or high > max(numbers):
        raise InputError(
            f"--steps {selection!r}: need A <= B within the study's steps 0-{max(numbers)}"
        )
    return tuple(step for step, number in zip(steps, numbers, strict=True) if number <= high)
