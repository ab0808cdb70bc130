"""A sweep's base: the problem every point changes and the solution that seeds the chains.

A :class:`~hgvmodel.problem.GlideProblem` base is one step, ``base``; a
:class:`~hgvmodel.sweep.definition.StudyStep` is the named step of a registered study with
the steps it is seeded by. They run in the calling process through a
:class:`~hgvmodel.continuation.ContinuationManager` with a step store under ``OUT/base``, so a
rerun loads them instead of solving.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path

from hgvmodel import registry
from hgvmodel.continuation import ContinuationManager, Propagate, Solve, StepOutcome
from hgvmodel.continuation.store import StepStore
from hgvmodel.errors import InputError
from hgvmodel.problem import GlideProblem
from hgvmodel.solver import SolverOptions
from hgvmodel.sweep.definition import StudyStep, Sweep, with_constraints

BASE_STEP = "base"


@dataclass
class Base:
    """The resolved base: its problem (with the sweep's added path constraints), the seed of
    the chains (``None`` with ``start="cold"``), the seed's store key, the points' IPOPT
    settings and the study's extra summary columns (if any)."""

    problem: GlideProblem
    seed: StepOutcome | None
    seed_key: str
    solver: SolverOptions
    summary_columns: Callable[[StepOutcome], Mapping[str, object]] | None = None
    solved: bool = False  # whether any base step was solved (not loaded) in this run
    labels: Mapping[str, str] = field(default_factory=dict)  # the base step's, every point's
    #: what a point without a seed starts from: the base step's own ``first_guess``
    first_guess: str = "automatic"


@dataclass
class BasePlan:
    """The steps that give the base, and what is known before any of them runs."""

    steps: list
    target: str
    solver: SolverOptions
    points_solver: SolverOptions
    summary_columns: Callable | None
    static_problem: GlideProblem | None  # None if it depends on a solution (``derive``)
    labels: Mapping[str, str] = field(default_factory=dict)
    first_guess: str = "automatic"  # the base step's: what a point without a seed starts from


def plan(sweep: Sweep) -> BasePlan:
    """The base's steps (without running them); bad study names and steps are
    :class:`InputError`."""
    if isinstance(sweep.base, GlideProblem):
        solver = _points_solver(sweep.solver, SolverOptions())
        step = Solve(name=BASE_STEP, problem=sweep.base)
        return BasePlan([step], BASE_STEP, solver, solver, None, sweep.base)
    study = _study(sweep.base)
    steps = _ancestors(list(study.steps), sweep.base)
    if not isinstance(steps[-1], Solve):
        raise InputError(
            f"base.step {sweep.base.step!r} of study '{sweep.base.study}' is a propagation, "
            "not a solve step: it has no problem to vary"
        )
    points_solver = _points_solver(sweep.solver, study.solver)
    static = _static_problem(steps)
    labels = dict(getattr(steps[-1], "labels", {}))
    return BasePlan(
        steps,
        sweep.base.step,
        study.solver,
        points_solver,
        study.summary_columns,
        static,
        labels,
        steps[-1].first_guess,
    )


def _points_solver(given, default: SolverOptions) -> SolverOptions:
    """``given`` settings (a ``SolverOptions``), or ``default`` with the ``given`` fields
    (a mapping) replaced, or ``default``."""
    if given is None:
        return default
    if isinstance(given, SolverOptions):
        return given
    try:
        return replace(default, **dict(given))
    except TypeError as error:
        raise InputError(f"solver: {error}") from None


def _study(base: StudyStep):
    factory = registry.studies.get(base.study)
    try:
        return factory(**dict(base.options))
    except TypeError as error:
        raise InputError(
            f"base: study '{base.study}' does not take options {sorted(base.options)}: {error}"
        ) from None


def _ancestors(steps: list, base: StudyStep) -> list:
    """The named step and, in run order, every step it is seeded by."""
    names = [step.name for step in steps]
    if base.step not in names:
        raise InputError(f"base.step {base.step!r} is not a step of study '{base.study}': {names}")
    needed, position = set(), names.index(base.step)
    while position is not None:
        step = steps[position]
        needed.add(step.name)
        if isinstance(step, Propagate) or position == 0:
            seed = None
        else:
            seed = step.seed or names[position - 1]
        position = names.index(seed) if seed is not None else None
    return [step for step in steps if step.name in needed]


def _static_problem(steps: list) -> GlideProblem | None:
    """The last step's problem if it follows from the steps' problems and changes alone."""
    problems: dict[str, GlideProblem] = {}
    previous = None
    for step in steps:
        if isinstance(step, Solve):
            if step.derive is not None:
                return None
            if step.problem is not None:
                problems[step.name] = step.problem
            else:
                seed = problems.get(step.seed or previous)
                if seed is None:
                    return None
                problems[step.name] = seed.with_changes(**step.changes)
        previous = step.name
    return problems.get(steps[-1].name)


def resolve(sweep: Sweep, plan: BasePlan, out: Path | None, *, fresh: bool, progress) -> Base:
    """Run (or load) the base steps when their solution is needed; the resolved base."""
    needs_solution = sweep.start == "base" or plan.static_problem is None
    if not needs_solution:
        return _base(plan, with_constraints(plan.static_problem, sweep.path_constraints))
    store = StepStore(Path(out) / "base", fresh=fresh) if out is not None else None
    manager = ContinuationManager(solver=plan.solver, progress=progress, store=store)
    manager.run(list(plan.steps))
    target = manager.outcome(plan.target)
    problem = with_constraints(target.problem, sweep.path_constraints)
    solved = any(not outcome.resumed for outcome in manager.outcomes)
    if sweep.start == "cold":
        return _base(plan, problem, solved=solved)
    seed = replace(target, model=None)
    return _base(plan, problem, seed, manager.keys[plan.target], solved)


def _base(
    plan: BasePlan, problem: GlideProblem, seed=None, seed_key: str = "", solved: bool = False
) -> Base:
    """The :class:`Base` of ``plan`` with ``problem`` and, unless the points start cold,
    ``seed`` and its store key (a seeded point never uses the first guess)."""
    return Base(
        problem,
        seed,
        seed_key,
        plan.points_solver,
        plan.summary_columns,
        solved,
        plan.labels,
        plan.first_guess,
    )
