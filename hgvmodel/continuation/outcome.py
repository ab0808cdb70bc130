"""What a continuation step produced: :class:`StepOutcome`, and the enums that label it."""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass, field

from hgvmodel.physics.planet import Planet
from hgvmodel.physics.vehicle import Vehicle
from hgvmodel.problem import GlideProblem
from hgvmodel.solver import SolveResult, SolveStatus
from hgvmodel.trajectory import Trajectory


class StepKind(enum.StrEnum):
    """What a step did."""

    PROPAGATE = "propagate"
    SOLVE = "solve"
    SKIPPED = "skipped"  # its seed had no usable solution


class StepStatus(enum.StrEnum):
    """The status of a step that did not solve (a solve step's status is its
    :class:`~hgvmodel.solver.SolveStatus`)."""

    PROPAGATED = "propagated"
    SKIPPED = "skipped"


def parse_status(text: str) -> SolveStatus | StepStatus:
    """The status named ``text`` (as stored)."""
    try:
        return SolveStatus(text)
    except ValueError:
        return StepStatus(text)


class ModelOrigin(enum.StrEnum):
    """Where a solve step's Pyomo model came from (see
    :class:`~hgvmodel.continuation.model_pool.ModelPool`)."""

    BUILT = "built"  # transcribed anew
    CLONED = "cloned"  # a copy of the seed's solved model
    RECYCLED = "recycled"  # a spent model given the seed's solved model's state: what the
    # clone would be, without the deep copy
    REUSED = "reused"  # the seed's solved model itself (the last step the seed seeds)
    REINITIALIZED = "reinitialized"  # a copy of an earlier model of the same structure,
    # initialized from the seed's trajectory


@dataclass(kw_only=True)
class StepOutcome:
    """What a step produced. ``trajectory`` is set only for a usable result; ``model`` (the
    solved Pyomo model) is ``None`` for a failed or stored step, for one whose model the
    last step it seeds took over (see :class:`~hgvmodel.continuation.ContinuationManager`)
    and for one whose model was released to be recycled
    (:meth:`~hgvmodel.continuation.model_pool.ModelPool.release_outcome`).

    Copy with :func:`dataclasses.replace`.
    """

    index: int  # position in the manager's outcomes
    number: int  # the study's own step number (for tables)
    name: str
    kind: StepKind
    status: SolveStatus | StepStatus
    wall_time_s: float
    trajectory: Trajectory | None
    vehicle: Vehicle
    planet: Planet
    problem: GlideProblem | None = None
    solve: SolveResult | None = None
    model: object | None = None
    model_origin: ModelOrigin | None = None
    description: str = ""
    message: str = ""  # why a step was skipped
    seed: str = ""
    labels: Mapping[str, str] = field(default_factory=dict)
    attempts: list[dict] = field(default_factory=list)
    resumed: bool = False
    refinement: object | None = None  # pandas DataFrame of refinement passes, if refined
    refinement_status: str = ""

    @property
    def converged(self) -> bool:
        return self.kind == StepKind.PROPAGATE or (self.solve is not None and self.solve.converged)

    @property
    def usable(self) -> bool:
        return self.trajectory is not None

    @property
    def status_text(self) -> str:
        """The status as the summary shows it (with the reason of a skip)."""
        return f"{self.status}: {self.message}" if self.message else str(self.status)

    def __repr__(self) -> str:  # trajectory, model and multipliers: summarized, not dumped
        parts = [f"step {self.number} '{self.name}'", f"{self.kind}: {self.status_text}"]
        if self.solve is not None:
            parts.append(f"{self.solve.iterations} iterations")
        parts.append(f"{self.wall_time_s:.3g} s")
        if self.trajectory is not None:
            parts.append(f"{len(self.trajectory.time)} nodes")
        if self.model_origin is not None:
            parts.append(f"model {self.model_origin}")
        if self.seed:
            parts.append(f"seed '{self.seed}'")
        if self.resumed:
            parts.append("resumed")
        return f"StepOutcome({', '.join(parts)})"
