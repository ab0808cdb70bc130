"""What a study's tasks do where they run (this process or a Dask worker): plain data in and
out, no Pyomo model across a process boundary.

:func:`run_segment` runs one segment of steps (:mod:`~hgvmodel.study.plan`) with a
continuation manager of its own, seeded by the outcome of its seed step (from the segment
task that holds it); its step store is a :class:`~hgvmodel.continuation.store.DocumentStore`
holding the stored documents the caller sent, so a stored step whose key matches is loaded,
and each new document is published for the caller to write. :func:`finish_outcome` is the
post-processing of a step: a solved step's re-propagation check and its trajectory table
(and its files, when the run writes tables). A segment that seeds others publishes each
step's outcome as it is recorded, and the caller has each post-processed by a task of its
own meanwhile; :func:`run_finished_segment` runs a segment that seeds no other and
post-processes its steps (:func:`finish_steps`) in the same task.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from hgvmodel import __version__
from hgvmodel.analysis.results import phase_vehicles, trajectory_frame
from hgvmodel.analysis.verification import Verification, problem_extra_states, verify
from hgvmodel.continuation import ContinuationManager, Step, StepKind, StepOutcome
from hgvmodel.continuation.store import DocumentStore
from hgvmodel.errors import KeyMismatchError
from hgvmodel.execution import publish, say, stop_requested
from hgvmodel.fingerprint import fingerprint, registered_plugins
from hgvmodel.solver import SolverOptions
from hgvmodel.storage import trajectory_files


@dataclass(frozen=True)
class SegmentTask:
    """A segment's steps, the name of the step seeding its first one (None: none), the
    study's solver options, every step's index in the study, and, with a store, the caller's
    steps folder (named in messages only) and the stored documents of the segment's steps."""

    steps: tuple[Step, ...]
    seed: str | None
    solver: SolverOptions
    positions: dict[str, int]
    folder: Path | None = None
    documents: dict[str, str] | None = None
    #: :func:`environment_key` where the study runs (None: unchecked)
    environment: str | None = None


@dataclass
class SegmentResult:
    """A segment's outcomes (without their models) and store keys, by step name; ``seed``:
    the outcome that seeded it, if any (its key in ``keys``)."""

    outcomes: dict[str, StepOutcome]
    keys: dict[str, str | None]

    def seed_for(self, name: str) -> tuple[StepOutcome, str | None]:
        return self.outcomes[name], self.keys[name]


def run_segment(
    task: SegmentTask, parent: SegmentResult | None, publish_steps: bool = False
) -> SegmentResult:
    """Run ``task``'s steps in order, the first seeded by ``parent``'s outcome of
    ``task.seed``; progress lines are published (:func:`hgvmodel.execution.say`), and with
    ``publish_steps`` each step's outcome (without its model) as it is recorded, so that
    the caller can have it post-processed while the segment goes on."""
    if task.environment is not None and task.environment != environment_key():
        raise KeyMismatchError(
            "this worker computes other store keys than the study's process: run the same "
            "hgvmodel version and the same plugin packages (whose sources the keys hash) "
            "on the client and every worker"
        )
    store = None
    if task.folder is not None:
        store = DocumentStore(task.folder, task.documents or {}, positions=task.positions)
    manager = ContinuationManager(
        solver=task.solver, progress=say, store=store, positions=task.positions
    )
    if task.seed is not None:
        seed, key = parent.seed_for(task.seed)
        manager.outcomes.append(seed)
        manager.keys[seed.name] = key
    after_step = _publish_outcome if publish_steps else None
    # an interrupted run: the steps so far
    manager.run(list(task.steps), after_step=after_step, stop=stop_requested)
    names = [step.name for step in task.steps]
    return SegmentResult(
        outcomes={o.name: replace(o, model=None) for o in manager.outcomes if o.name in names},
        keys={name: manager.keys[name] for name in names if name in manager.keys},
    )


def _publish_outcome(outcome: StepOutcome) -> None:
    publish(replace(outcome, model=None))


def run_finished_segment(
    task: SegmentTask, parent: SegmentResult | None, encode: bool, criterion: str = "global"
) -> tuple[SegmentResult, dict[str, Finished]]:
    """:func:`run_segment`, then :func:`finish_steps` of its steps in the same task: for a
    segment that seeds no other, whose outcomes no other task waits for. (A separate task
    would wait for whichever worker holds the segment's outcomes, or fetch them from it
    while its task holds the interpreter.)"""
    segment = run_segment(task, parent)
    return segment, finish_steps(segment, encode, criterion)


def environment_key() -> str:
    """What every store key depends on besides the step itself: the hgvmodel version and
    every registered plugin's code (a fingerprint, the same in every process of one
    installation)."""
    return fingerprint({"version": __version__, "plugins": registered_plugins()})


#: ``(verification or None, trajectory table or None, its files or None)``; the files:
#: :func:`~hgvmodel.storage.trajectory_files`.
Finished = tuple


def finish_steps(
    segment: SegmentResult, encode: bool, criterion: str = "global"
) -> dict[str, Finished]:
    """``{step: (verification, table, files)}`` of a segment's steps; the files only with
    ``encode`` (the run writes its tables); ``criterion`` decides ``verified``."""
    return {
        name: finish_outcome(outcome, encode, criterion)
        for name, outcome in segment.outcomes.items()
    }


def finish_outcome(outcome: StepOutcome, encode: bool, criterion: str = "global") -> Finished:
    """One step's post-processing (:data:`Finished`)."""
    frame = step_frame(outcome)
    files = trajectory_files(frame) if encode and frame is not None else None
    return verify_step(outcome, criterion), frame, files


def verify_step(outcome: StepOutcome, criterion: str = "global") -> Verification | None:
    """The re-propagation check of a solved step with a trajectory, else None;
    ``criterion`` decides ``verified`` (:data:`hgvmodel.analysis.verification.CRITERIA`)."""
    if not has_verification(outcome):
        return None
    return verify(
        outcome.trajectory,
        phase_vehicles(outcome),
        outcome.planet,
        extra_states=problem_extra_states(outcome.problem),
        criterion=criterion,
    )


def has_verification(outcome: StepOutcome) -> bool:
    """Whether :func:`verify_step` checks ``outcome``: a solved step with a trajectory."""
    return outcome.trajectory is not None and outcome.kind == StepKind.SOLVE


def step_frame(outcome: StepOutcome):
    """The step's trajectory table (None without a trajectory)."""
    if outcome.trajectory is None:
        return None
    return trajectory_frame(outcome.trajectory, phase_vehicles(outcome), outcome.planet)
