"""Multi-phase problems: a trajectory in phases, each with its own duration, mesh, path
constraints and optionally vehicle, linked by continuity of the state (and optionally of the
controls), with waypoints at phase boundaries.

A :class:`MultiPhaseProblem` is plain, frozen data like a :class:`~hgvmodel.problem.
GlideProblem`, validated when created. Each :class:`Phase` becomes a GlideProblem of its own
(:meth:`MultiPhaseProblem.phase_problems`); the transcription builds one Pyomo block per phase
from it, links the blocks and adds the one objective of the whole trajectory.

Every problem is a trajectory of phases to the code that builds, reads and initializes
models: :func:`phase_view` gives a GlideProblem's one phase and a MultiPhaseProblem's phases
alike (a :class:`PhaseView`), so that there is one path for both.

Time: every phase has its own normalized time ``tau`` in [0, 1] and its own duration (the
phase's ``bounds.final_time``: free within them, fixed when they are equal); the phases follow
each other. The problem's initial conditions are the first phase's, its final ones the last
phase's.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from functools import cached_property
from types import MappingProxyType

from hgvmodel.constraints import NoFlyZone, PathConstraint
from hgvmodel.errors import InputError
from hgvmodel.physics.dynamics import STATE_NAMES
from hgvmodel.physics.planet import EARTH_THESIS, Planet
from hgvmodel.physics.vehicle import Vehicle
from hgvmodel.problem import BoundaryConditions, Bounds, GlideProblem, Mesh, ReadOnlyOptions
from hgvmodel.trajectory import PhasedTrajectory, Trajectory
from hgvmodel.validation import (
    require_bool,
    require_finite,
    require_instance,
    require_mapping,
    require_range,
    require_text,
    require_tuple,
)

#: Smallest length [m] whose square scales a waypoint's radius constraint.
WAYPOINT_MIN_SCALE_M = 50.0e3


@dataclass(frozen=True, kw_only=True)
class Waypoint:
    """A point the trajectory passes at the end of a phase.

    Parameters
    ----------
    name : str
    latitude, longitude : float
        [rad]; latitude in [-pi/2, pi/2].
    altitude_m : float, optional
        Fixed altitude there [m]; ``None``: free.
    radius_m : float
        0 (default): the ground track passes exactly over the point (the phase's final
        latitude and longitude are fixed); > 0: within this great-circle distance [m] of it
        (a constraint on the squared chord, the radius only in its bound: a continuation
        parameter -- a waypoint is "pulled in" by shrinking it).
    """

    name: str
    latitude: float
    longitude: float
    altitude_m: float | None = None
    radius_m: float = 0.0

    def __post_init__(self) -> None:
        require_text("waypoint name", self.name, empty=False)
        field_name = f"waypoint '{self.name}'"
        require_range(f"{field_name} latitude", self.latitude, -math.pi / 2, math.pi / 2, "rad")
        require_finite(f"{field_name} longitude", self.longitude)
        require_range(f"{field_name} radius_m", self.radius_m, 0.0, 2.0e7, "m")
        if self.altitude_m is not None:
            require_finite(f"{field_name} altitude_m", self.altitude_m)

    @property
    def exact(self) -> bool:
        return self.radius_m == 0.0

    def chord_m(self, planet_radius_m: float) -> float:
        """The chord [m] of the radius on the surface sphere."""
        return 2.0 * planet_radius_m * math.sin(self.radius_m / (2.0 * planet_radius_m))

    @property
    def scale(self) -> float:
        """The squared length [m^2] the radius constraint is divided by."""
        return max(self.radius_m, WAYPOINT_MIN_SCALE_M) ** 2


@dataclass(frozen=True, kw_only=True)
class Phase:
    """One phase of a :class:`MultiPhaseProblem`.

    Parameters
    ----------
    name : str
        Unique within the problem (a Python identifier: it names the phase's block).
    bounds : Bounds
        The phase's bounds; ``final_time`` bounds its *duration* [s] (equal bounds: fixed).
    initial, final : BoundaryConditions
        Fixed states at the phase's start and end (the first phase's initial and the last
        phase's final conditions are the whole problem's); the state is continuous across a
        boundary, so fix a boundary state in one of the two phases only.
    path_constraints : tuple
        As for a :class:`~hgvmodel.problem.GlideProblem`, in this phase only.
    mesh : Mesh
    vehicle : Vehicle, optional
        The phase's vehicle (or configuration); default the problem's.
    waypoint : Waypoint, optional
        A waypoint at the phase's end.
    control_smoothing : float
        As for a GlideProblem, in this phase.
    """

    name: str
    bounds: Bounds = field(default_factory=Bounds)
    initial: BoundaryConditions = field(default_factory=BoundaryConditions)
    final: BoundaryConditions = field(default_factory=BoundaryConditions)
    path_constraints: tuple[PathConstraint, ...] = ()
    mesh: Mesh = field(default_factory=Mesh)
    vehicle: Vehicle | None = None
    waypoint: Waypoint | None = None
    control_smoothing: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise InputError(f"phase name must be a name like 'glide_1', got {self.name!r}")
        where = f"phase '{self.name}'"
        for name, kind in (
            ("bounds", Bounds),
            ("initial", BoundaryConditions),
            ("final", BoundaryConditions),
            ("mesh", Mesh),
        ):
            require_instance(f"{where} {name}", getattr(self, name), kind)
        require_instance(f"{where} vehicle", self.vehicle, Vehicle, optional=True)
        require_instance(f"{where} waypoint", self.waypoint, Waypoint, optional=True)
        require_range(f"{where} control_smoothing", self.control_smoothing, 0.0, 1.0e3)
        constraints = require_tuple(
            f"{where} path_constraints",
            self.path_constraints,
            what="a tuple (or list) of path constraints",
        )
        for position, constraint in enumerate(constraints):
            if not isinstance(constraint, PathConstraint | Mapping):
                raise InputError(
                    f"{where} path_constraints[{position}] must be a path constraint or a "
                    f"{{'type': ...}} table, got {constraint!r}"
                )
        object.__setattr__(self, "path_constraints", constraints)


@dataclass(frozen=True, kw_only=True)
class MultiPhaseProblem(ReadOnlyOptions):
    """A glide trajectory in phases, with one objective.

    Parameters
    ----------
    phases : tuple of Phase
        At least one.
    vehicle : Vehicle
        The vehicle of every phase that does not name its own.
    objective : str
        An ``hgvmodel.objectives`` plugin. It sees the whole trajectory: ``initial`` is the
        first phase's start, ``final`` the last phase's end, ``final_time`` the total time,
        ``integral`` the sum over the phases.
    objective_options : mapping
    planet : Planet
    continuous_controls : bool
        Also link the controls across phase boundaries (default: the state only).
    """

    phases: tuple[Phase, ...]
    vehicle: Vehicle
    objective: str
    objective_options: Mapping[str, object] = field(default_factory=dict)
    planet: Planet = EARTH_THESIS
    continuous_controls: bool = False

    def __post_init__(self) -> None:
        phases = require_tuple("problem.phases", self.phases, what="a tuple (or list) of Phase")
        object.__setattr__(self, "phases", phases)
        if not self.phases:
            raise InputError("a multi-phase problem needs at least one phase (phases is empty)")
        for position, phase in enumerate(phases):
            require_instance(f"problem.phases[{position}]", phase, Phase)
        require_instance("problem.vehicle", self.vehicle, Vehicle)
        require_instance("problem.planet", self.planet, Planet)
        require_text("problem.objective", self.objective)
        require_mapping("problem.objective_options", self.objective_options)
        names = [phase.name for phase in self.phases]
        repeated = sorted({name for name in names if names.count(name) > 1})
        if repeated:
            raise InputError(f"phase names must be unique; repeated: {repeated}")
        object.__setattr__(
            self, "objective_options", MappingProxyType(dict(self.objective_options))
        )
        linked = require_bool("problem.continuous_controls", self.continuous_controls)
        object.__setattr__(self, "continuous_controls", linked)
        problems = self.phase_problems()  # validates every phase as a problem
        _check_links(self.phases, problems)
        _check_waypoints(self.phases, problems)

    def __deepcopy__(self, memo) -> MultiPhaseProblem:  # immutable: a model's clone shares it
        return self

    def phase_problems(self) -> tuple[GlideProblem, ...]:
        """Every phase as a :class:`~hgvmodel.problem.GlideProblem` (its objective is the
        problem's; the transcription adds it once, for the whole trajectory)."""
        return tuple(_phase_problem(self, phase) for phase in self.phases)

    # -- what the continuation and the tables ask of a problem -------------------------
    @property
    def path_constraints(self) -> tuple:
        """The constraints of the whole trajectory (none: each phase has its own)."""
        return ()

    @property
    def mesh_label(self) -> str:
        """Every phase's mesh label (see :attr:`GlideProblem.mesh_label`), joined by ``+``."""
        return "+".join(f"{p.mesh.elements}x{p.mesh.collocation_points}" for p in self.phases)

    def heat_limit(self, model: str):
        return None

    def with_changes(self, **changes) -> MultiPhaseProblem:
        """A copy with some fields replaced (validated again)."""
        return replace(self, **changes)

    def with_phase(self, name: str, **changes) -> MultiPhaseProblem:
        """A copy with fields of phase ``name`` replaced."""
        if name not in [phase.name for phase in self.phases]:
            raise InputError(f"no phase named '{name}'; phases: {[p.name for p in self.phases]}")
        phases = tuple(
            replace(phase, **changes) if phase.name == name else phase for phase in self.phases
        )
        return self.with_changes(phases=phases)

    def structure_key(self) -> tuple:
        """What fixes the model's structure (see GlideProblem.structure_key): every phase's,
        which waypoints are exact, and whether the controls are linked."""
        return (
            "multi-phase",
            tuple(problem.structure_key() for problem in self.phase_problems()),
            tuple(_waypoint_structure(phase) for phase in self.phases),
            self.continuous_controls,
        )

    def multiplier_key(self) -> tuple:
        return (
            "multi-phase",
            tuple(problem.multiplier_key() for problem in self.phase_problems()),
            tuple(_waypoint_structure(phase) for phase in self.phases),
            self.continuous_controls,
        )


def _waypoint_structure(phase: Phase) -> tuple:
    waypoint = phase.waypoint
    if waypoint is None:
        return ()
    return (
        waypoint.name,
        waypoint.exact,
        waypoint.latitude,
        waypoint.longitude,
        waypoint.altitude_m,
    )


def _phase_problem(problem: MultiPhaseProblem, phase: Phase) -> GlideProblem:
    final = phase.final
    waypoint = phase.waypoint
    if waypoint is not None:
        exact = (
            {"latitude": waypoint.latitude, "longitude": waypoint.longitude}
            if (waypoint.exact)
            else {}
        )
        if waypoint.altitude_m is not None:
            exact["altitude"] = waypoint.altitude_m
        final = replace(final, **exact)
    try:
        return GlideProblem(
            vehicle=phase.vehicle or problem.vehicle,
            objective=problem.objective,
            objective_options=problem.objective_options,
            planet=problem.planet,
            bounds=phase.bounds,
            initial=phase.initial,
            final=final,
            path_constraints=phase.path_constraints,
            mesh=phase.mesh,
            control_smoothing=phase.control_smoothing,
        )
    except InputError as error:
        raise InputError(f"phase '{phase.name}': {error}") from None


def _check_links(phases: tuple[Phase, ...], problems: tuple[GlideProblem, ...]) -> None:
    """A state fixed at a boundary must be admissible on both sides, and fixed alike."""
    for (before, end), (after, start) in zip(
        zip(phases[:-1], problems[:-1], strict=True),
        zip(phases[1:], problems[1:], strict=True),
        strict=True,
    ):
        fixed_end, fixed_start = end.final.fixed(), start.initial.fixed()
        for name in STATE_NAMES:
            for value, side in ((fixed_end.get(name), before), (fixed_start.get(name), after)):
                other = start if side is before else end
                low, high = getattr(other.bounds, name)
                if value is not None and not low <= value <= high:
                    raise InputError(
                        f"phases '{before.name}' and '{after.name}' do not link: {name} = "
                        f"{value!r} fixed at their boundary is outside the bounds "
                        f"[{low!r}, {high!r}] of the other phase"
                    )
            if name in fixed_end and name in fixed_start and fixed_end[name] != fixed_start[name]:
                raise InputError(
                    f"phases '{before.name}' and '{after.name}' do not link: {name} is fixed "
                    f"to {fixed_end[name]!r} at the end of one and {fixed_start[name]!r} at "
                    "the start of the other"
                )


def _check_waypoints(phases: tuple[Phase, ...], problems: tuple[GlideProblem, ...]) -> None:
    """No waypoint inside a no-fly zone (of any phase)."""
    zones = [c for p in problems for c in p.path_constraints if isinstance(c, NoFlyZone)]
    radius = problems[0].planet.radius_m
    for phase in phases:
        waypoint = phase.waypoint
        for zone in zones if waypoint is not None else ():
            if zone.contains_point(waypoint.latitude, waypoint.longitude, radius):
                raise InputError(
                    f"waypoint '{waypoint.name}' of phase '{phase.name}' lies inside "
                    f"no_fly_zone '{zone.zone}' (radius {zone.radius_m / 1e3:g} km)"
                )


def is_multi_phase(problem) -> bool:
    """Whether ``problem`` is a :class:`MultiPhaseProblem` (rather than a one-phase
    :class:`~hgvmodel.problem.GlideProblem`)."""
    return isinstance(problem, MultiPhaseProblem)


@dataclass(frozen=True)
class PhaseView:
    """Any problem as a trajectory of phases: what the transcription builds, extracts and
    initializes phase by phase (see :func:`phase_view`).

    A :class:`~hgvmodel.problem.GlideProblem` is one unnamed phase (``names`` is None), built
    at the top level of its model; a :class:`MultiPhaseProblem`'s phases are named, each
    built on the block ``phases[k]`` of its model.
    """

    problem: GlideProblem | MultiPhaseProblem
    names: tuple[str, ...] | None
    waypoints: tuple[Waypoint | None, ...]
    continuous_controls: bool

    @cached_property
    def problems(self) -> tuple[GlideProblem, ...]:
        """Every phase as a GlideProblem (see :meth:`MultiPhaseProblem.phase_problems`)."""
        return (self.problem,) if self.names is None else self.problem.phase_problems()

    @property
    def top_level(self) -> bool:
        """Whether the one phase is the model itself (a GlideProblem's)."""
        return self.names is None

    @property
    def count(self) -> int:
        return len(self.waypoints)

    @property
    def vehicles(self) -> tuple[Vehicle, ...]:
        return tuple(problem.vehicle for problem in self.problems)

    @property
    def column_prefixes(self) -> tuple[str, ...]:
        """What a table's per-phase columns start with: ``"<name>_"``, or nothing for the
        unnamed phase."""
        return ("",) if self.names is None else tuple(f"{name}_" for name in self.names)

    def blocks(self, model) -> list:
        """The phases' blocks of ``model`` (a model built for this problem), in order."""
        return [model] if self.names is None else [model.phases[k] for k in range(self.count)]

    def trajectory(self, parts) -> Trajectory:
        """The phases' trajectories (one per phase) as the problem's: the one part itself,
        or a :class:`~hgvmodel.trajectory.PhasedTrajectory` of the named phases."""
        if self.names is None:
            (part,) = parts
            return part
        return PhasedTrajectory.join(self.names, parts)


def phase_view(problem) -> PhaseView:
    """``problem`` (a GlideProblem or a MultiPhaseProblem) as a trajectory of phases."""
    if isinstance(problem, MultiPhaseProblem):
        return PhaseView(
            problem,
            tuple(phase.name for phase in problem.phases),
            tuple(phase.waypoint for phase in problem.phases),
            problem.continuous_controls,
        )
    return PhaseView(problem, None, (None,), False)


def phase_problems(problem) -> tuple[GlideProblem, ...]:
    """The phases of any problem: a GlideProblem is its own single phase."""
    return phase_view(problem).problems


__all__ = [
    "MultiPhaseProblem",
    "Phase",
    "PhaseView",
    "Waypoint",
    "is_multi_phase",
    "phase_problems",
    "phase_view",
]
