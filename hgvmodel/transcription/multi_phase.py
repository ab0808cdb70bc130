"""The Pyomo model of a :class:`~hgvmodel.phases.MultiPhaseProblem`: one block per phase,
linked.

==============================  ===========================================================
component                       meaning
==============================  ===========================================================
``phases[k]``                   phase ``k``'s block: everything a single-phase model has
                                (``tau``, states, controls, ``final_time`` = the phase's
                                duration, collocation rows, path constraints) but the
                                objective (see :mod:`hgvmodel.transcription.build`)
``link_<state>[k]``             the state at the end of phase ``k`` equals it at the start
                                of phase ``k + 1``
``link_<control>[k]``           likewise for the controls (``continuous_controls``)
``waypoint_<name>``             a waypoint within a radius at the end of its phase: the
                                squared chord to it ``<=`` the radius' (mutable ``Param``
                                ``waypoint_<name>_limit``, in the bound only)
``objective_value``,            as for one phase; the objective plugin sees the whole
``objective``                   trajectory (:class:`MultiPhaseContext`), the phases' control
                                smoothing terms are added
==============================  ===========================================================
"""

from __future__ import annotations

import numpy as np

from hgvmodel import registry
from hgvmodel.constraints.base import BOUND_PARAMETERS
from hgvmodel.errors import InputError, PluginError
from hgvmodel.lean_imports import pyomo_core
from hgvmodel.phases import MultiPhaseProblem
from hgvmodel.physics.dynamics import STATE_NAMES, unit_chord_squared
from hgvmodel.physics.mathns import NUMPY, PYOMO
from hgvmodel.trajectory import PhasedTrajectory, Trajectory, split_in_phases
from hgvmodel.transcription.build import build_phase
from hgvmodel.transcription.context import (
    TranscriptionContext,
    add_objective_parameters,
    decision_controls,
    objective_parameter,
    set_objective_parameters,
)
from hgvmodel.transcription.extraction import trajectory_from_model
from hgvmodel.transcription.initialization import (
    apply_problem_data,
    default_guess,
    initialize,
    initialize_peak,
)
from hgvmodel.transcription.recycling import start_lineage


class MultiPhaseContext:
    """The :class:`~hgvmodel.plugin_api.ModelContext` of a multi-phase model's objective:
    ``initial`` is the first phase's start, ``final`` the last phase's end, ``final_time``
    the total time, ``integral`` the sum over the phases. A node-wise question (``state``,
    ``controls``, ``heat_rate`` at a point) has no single answer here and is an error."""

    def __init__(self, contexts: list[TranscriptionContext]):
        self.contexts = contexts

    @property
    def vehicle(self):
        return self.contexts[0].vehicle

    @property
    def planet(self):
        return self.contexts[0].planet

    @property
    def final_time(self):
        """Total time [s]: the sum of the phases' durations."""
        return sum(context.final_time for context in self.contexts)

    def initial(self, name: str):
        return self.contexts[0].initial(name)

    def final(self, name: str):
        return self.contexts[-1].final(name)

    def integral(self, integrand):
        return sum(context.integral(integrand) for context in self.contexts)

    def heating_model(self, name: str):
        return self.contexts[0].heating_model(name)

    def parameter(self, name: str):
        return objective_parameter(self.contexts[0].model.parent_block(), name)

    def peak(self, quantity, scale: float = 1.0, *, points_between_nodes: int = 0):
        """One variable bounding ``quantity`` in every phase (see
        :meth:`TranscriptionContext.peak`)."""
        holder = self.contexts[0].model.parent_block()
        peaks = [
            context.peak(quantity, scale, points_between_nodes=points_between_nodes, holder=holder)
            for context in self.contexts
        ]
        return peaks[0]

    def _nodewise(self, *args, **kwargs):
        raise InputError(
            "a multi-phase objective sees initial(name), final(name), final_time and "
            "integral(f); state, controls and heat_rate at a point belong to one phase"
        )

    state = controls = heat_rate = _nodewise


def build_multi_phase_model(problem: MultiPhaseProblem, guess: Trajectory | None):
    """The linked model of ``problem``, initialized from ``guess`` (see the module docstring)."""
    pyo = pyomo_core()

    names = ", ".join(phase.name for phase in problem.phases)
    model = pyo.ConcreteModel(name=f"glide[multi-phase: {names}; {problem.objective}]")
    phase_problems = problem.phase_problems()
    model.phases = pyo.Block(range(len(phase_problems)))
    contexts = [build_phase(model.phases[k], p) for k, p in enumerate(phase_problems)]
    _add_links(model, problem)
    _add_waypoints(model, problem)
    _add_objective(model, problem, contexts)
    model.hgv_problem = problem
    start_lineage(model)  # see build.build_model
    set_up_multi_phase(model, problem, guess)
    return model


def _ends(block):
    tau = list(block.tau)
    return tau[0], tau[-1]


def _add_links(model, problem: MultiPhaseProblem) -> None:
    """``link_<name>[k]``: continuity of every state (and control, if asked) across the
    boundary after phase ``k``."""
    pyo = pyomo_core()

    boundaries = range(len(problem.phases) - 1)
    names = list(STATE_NAMES)
    if problem.continuous_controls:
        names += list(decision_controls(problem.phase_problems()[0]))

    for name in names:

        def link(_model, k, name=name):
            before, after = model.phases[k], model.phases[k + 1]
            end, start = _ends(before)[1], _ends(after)[0]
            return getattr(before, name)[end] == getattr(after, name)[start]

        setattr(model, f"link_{name}", pyo.Constraint(boundaries, rule=link))


def _add_waypoints(model, problem: MultiPhaseProblem) -> None:
    """A waypoint within a radius: the squared chord [m^2] from the phase's final ground point
    to it, over the waypoint's scale, ``<=`` the radius' squared chord (a Param in the bound)."""
    pyo = pyomo_core()

    radius = problem.planet.radius_m
    for k, phase in enumerate(problem.phases):
        waypoint = phase.waypoint
        if waypoint is None or waypoint.exact:
            continue
        block = model.phases[k]
        end = _ends(block)[1]
        limit = pyo.Param(mutable=True, initialize=waypoint.chord_m(radius) ** 2)
        model.add_component(f"waypoint_{waypoint.name}_limit", limit)
        names = set(getattr(model, BOUND_PARAMETERS, ()))
        setattr(model, BOUND_PARAMETERS, frozenset(names | {limit.name}))
        chord_squared = _chord_squared(block.latitude[end], block.longitude[end], waypoint, radius)
        model.add_component(
            f"waypoint_{waypoint.name}",
            pyo.Constraint(expr=chord_squared / waypoint.scale <= limit / waypoint.scale),
        )


def _chord_squared(latitude, longitude, waypoint, planet_radius_m: float, *, xp=PYOMO):
    """Squared chord [m^2] on the surface sphere between a ground point and the waypoint."""
    return planet_radius_m**2 * unit_chord_squared(
        latitude, longitude, waypoint.latitude, waypoint.longitude, xp=xp
    )


def _add_objective(model, problem: MultiPhaseProblem, contexts) -> None:
    pyo = pyomo_core()

    plugin = registry.objectives.create(problem.objective, **problem.objective_options)
    add_objective_parameters(model, plugin)
    sign = -1.0 if plugin.sense == "maximize" else 1.0
    context = MultiPhaseContext(contexts)
    expression = registry.plugin_expression(
        registry.objectives, problem.objective, lambda: plugin.expression(context)
    )
    model.objective_value = pyo.Expression(expr=sign * expression / plugin.scale)
    objective = model.objective_value
    for phase_context in contexts:
        term = _smoothing_term(phase_context)
        if term is not None:
            objective = objective + term
    model.objective = pyo.Objective(expr=objective, sense=pyo.minimize)


def _smoothing_term(context: TranscriptionContext):
    """A phase's control-smoothing term (its ``control_smoothing`` Expression), or None."""
    pyo = pyomo_core()

    problem, block = context.problem, context.model
    if problem.control_smoothing <= 0.0:
        return None
    tau = list(block.tau)
    block.control_smoothing = pyo.Expression(
        expr=problem.control_smoothing
        * sum(
            (getattr(block, name)[b] - getattr(block, name)[a]) ** 2
            for name in decision_controls(problem)
            for a, b in zip(tau[:-1], tau[1:], strict=True)
        )
    )
    return block.control_smoothing


def apply_multi_phase_data(model, problem: MultiPhaseProblem) -> None:
    """Every phase's bounds, fixed values and limits, and the waypoints' radii."""
    built_for = model.hgv_problem
    if built_for.structure_key() != problem.structure_key():
        raise InputError(
            "problem differs in structure (phases, their vehicles, objective, meshes, path-"
            "constraint kinds, exact waypoints) from the one this model was built for"
        )
    for k, phase_problem in enumerate(problem.phase_problems()):
        apply_problem_data(model.phases[k], phase_problem, objective=False)
    set_objective_parameters(
        model, registry.objectives.create(problem.objective, **problem.objective_options)
    )
    radius = problem.planet.radius_m
    for phase in problem.phases:
        if phase.waypoint is not None and not phase.waypoint.exact:
            limit = model.component(f"waypoint_{phase.waypoint.name}_limit")
            limit.set_value(phase.waypoint.chord_m(radius) ** 2)
    model.hgv_problem = problem


def set_up_multi_phase(model, problem: MultiPhaseProblem, guess: Trajectory | None) -> None:
    """Data of ``problem`` and values from ``guess`` (split into the phases), checked."""
    apply_multi_phase_data(model, problem)
    phase_problems = problem.phase_problems()
    guesses = phase_guesses(problem, guess)
    for k, phase_problem in enumerate(phase_problems):
        initialize(model.phases[k], guesses[k] or default_guess(phase_problem))
    initialize_peak(model, list(model.phases.values()))
    _check_objective(model, problem)
    for k, phase_problem in enumerate(phase_problems):
        for constraint in phase_problem.path_constraints:
            constraint.check_at_guess(model.phases[k])


def _check_objective(model, problem: MultiPhaseProblem) -> None:
    pyo = pyomo_core()

    try:
        value = pyo.value(model.objective.expr, exception=False)
    except (ArithmeticError, ValueError):
        value = None
    if value is None or not np.isfinite(value):
        origin = registry.objectives.info(problem.objective).origin
        raise PluginError(
            f"objective '{problem.objective}' ({origin}) gives {value!r} at the initial guess; "
            "it must return finite numbers at valid states"
        )


def phase_guesses(problem: MultiPhaseProblem, guess: Trajectory | None) -> list:
    """One guess per phase (``None``: that phase's straight line): a phased guess with as
    many phases part by part; a single trajectory split where it passes closest to each
    waypoint, or in equal parts of its time where a phase has none."""
    count = len(problem.phases)
    if guess is None:
        return [None] * count
    if isinstance(guess, PhasedTrajectory) and len(guess.parts) == count:
        return list(guess.parts)
    times = _boundary_times(problem, guess)
    return list(split_in_phases(guess, times, [p.name for p in problem.phases]).parts)


def _boundary_times(problem: MultiPhaseProblem, guess: Trajectory) -> list[float]:
    radius = problem.planet.radius_m
    total = guess.final_time
    times, previous = [], 0.0
    for k, phase in enumerate(problem.phases[:-1]):
        share = previous + (total - previous) / (len(problem.phases) - k)
        if phase.waypoint is not None:
            states = guess.states
            distance = _chord_squared(
                states["latitude"], states["longitude"], phase.waypoint, radius, xp=NUMPY
            )
            later = guess.time > previous
            share = float(guess.time[later][np.argmin(distance[later])])
        share = min(max(share, previous + 1e-6 * total), total * (1 - 1e-6))
        times.append(share)
        previous = share
    return times


def trajectory_from_multi_phase(model) -> PhasedTrajectory:
    """The phases' trajectories, and their concatenation."""
    problem: MultiPhaseProblem = model.hgv_problem
    parts = [trajectory_from_model(model.phases[k]) for k in range(len(problem.phases))]
    return PhasedTrajectory.join([phase.name for phase in problem.phases], parts)
