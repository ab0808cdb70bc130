"""A control as a state of the collocation, its rate the control (``GlideProblem.control_rates``).

For each control ``u`` with rate bounds (``bank``; ``angle_of_attack`` when it is a control)
the model has, besides ``u[tau]`` itself (same name, same bounds, now a collocation state):

=========================  ======  ==============================================================
component                  unit    meaning
=========================  ======  ==============================================================
``u_rate[tau]``            rad/s   the control the optimizer chooses, within the rate bounds
``ode_u[tau]``             --      ``sum_j adot_jk u(t_j) / h == t_f u_rate(t_k)`` at every
                                   collocation point (the state rows of :mod:`.equations`)
``continuity_u[tau]``      --      Legendre: ``u`` at an element's end is its polynomial's value
``end_u_rate[tau]``        --      Legendre: ``u_rate`` at an element's end is its polynomial's
``u_rate_lower``           rad/s   mutable ``Param``s, the rate bounds of the hull rows (bound
``u_rate_upper``                   parameters: a clone with other rate bounds reuses the NLP)
``u_rate_hull[tau, i]``    --      ``lower <= b_i <= upper`` for the Bernstein coefficients
                                   ``b_i`` of ``u_rate``'s polynomial in the element whose first
                                   collocation point is ``tau`` (see below)
``initial_u_rate``         --      Radau: the rate at ``tau = 0`` equals its value at the first
                                   collocation point (built with the other control ties)
=========================  ======  ==============================================================

**Between the nodes.** Within an element, ``du/dt`` of ``u``'s collocation polynomial (degree
``K``, through the element's start and its ``K`` collocation points) is a polynomial of degree
``K - 1`` that equals ``u_rate`` at the ``K`` collocation points (the ``ode_u`` rows): it *is*
the polynomial through the rate's node values. Bounds at the nodes alone let it overshoot in
between -- where the rate switches from one bound to the other inside a 3-point Radau element
(node values ``M, M, -M``) it reaches ``1.4 M`` (on the shuttle, 50 x 3, node bounds alone
let it reach 1.72 deg/s under a 1 deg/s limit, 0.028 deg/s under 0.02 deg/s). The hull rows
bound the Bernstein coefficients of that polynomial on ``[0, 1]``, whose convex hull contains
it, so the rate keeps its bounds *everywhere* in the element (a sufficient condition; its
conservatism vanishes as the mesh is refined). A coefficient that is a node value (Radau's end
point) is the variable bound itself and gets no row; a piecewise-constant rate
(``mesh.piecewise_constant_control``) needs none.

**No ``initial_u``.** A control's value at ``tau = 0`` enters no collocation row under Radau,
so the control ties it to the first collocation point. A state's value there is the start of
the first element's polynomial, which its collocation rows use (and which the optimizer
chooses, like any free initial state); the rate, the control now, is free at ``tau = 0`` and
gets the tie instead.
"""

from __future__ import annotations

from math import comb

import numpy as np

from hgvmodel.constraints.base import BOUND_PARAMETERS
from hgvmodel.lean_imports import pyomo_core
from hgvmodel.physics.dynamics import rate_name
from hgvmodel.problem import GlideProblem
from hgvmodel.trajectory import Trajectory
from hgvmodel.transcription.collocation import ElementIndex
from hgvmodel.transcription.context import TIME_UNIT_S, TranscriptionContext, rate_controls
from hgvmodel.transcription.equations import add_continuity_rows, add_control_end_rows


def add_control_rates(context: TranscriptionContext) -> None:
    """Add the components listed above for every control in ``problem.control_rates`` (none
    without it). Call after discretization, before the control ties."""
    pyo = pyomo_core()

    model, problem = context.model, context.problem
    names = rate_controls(problem)
    if not names:
        return
    mesh = ElementIndex.of(model)
    for name in names:
        rate = rate_name(name)
        model.add_component(rate, pyo.Var(model.tau))
        _add_rate_rows(model, mesh, name)
        if mesh.legendre:
            add_continuity_rows(model, mesh, name)
            add_control_end_rows(model, mesh, [rate])
        if not problem.mesh.piecewise_constant_control:
            _add_hull_rows(model, mesh, rate, getattr(problem.control_rates, name))


def _add_rate_rows(model, mesh: ElementIndex, name: str) -> None:
    """``ode_<name>``: ``d name / dt == name_rate`` at every collocation point."""
    pyo = pyomo_core()

    control, rate = model.component(name), model.component(rate_name(name))
    slopes = mesh.slopes(control)

    def ode(_model, point):
        slope = slopes.get(point)
        if slope is None:
            return pyo.Constraint.Skip
        return slope == TIME_UNIT_S * model.final_time * rate[point]

    model.add_component(f"ode_{name}", pyo.Constraint(model.tau, rule=ode))


def bernstein_matrix(nodes) -> np.ndarray:
    """``B`` with ``b = B @ p(nodes)``: the Bernstein coefficients on [0, 1] of the polynomial
    of degree ``len(nodes) - 1`` through the values ``p(nodes)``."""
    nodes = np.asarray(nodes, dtype=float)
    degree = nodes.size - 1
    basis = np.array(
        [
            [comb(degree, i) * x**i * (1.0 - x) ** (degree - i) for i in range(degree + 1)]
            for x in nodes
        ]
    )
    return np.linalg.inv(basis)


def _add_hull_rows(model, mesh: ElementIndex, rate: str, bounds: tuple[float, float]) -> None:
    """``<rate>_hull``, with its bound parameters ``<rate>_lower`` and ``<rate>_upper``."""
    pyo = pyomo_core()

    matrix = bernstein_matrix(mesh.tau_points[1:])  # the ncp collocation points in (0, 1]
    rows = [i for i, row in enumerate(matrix) if not _is_unit(row)]
    if not rows:
        return
    lower = pyo.Param(mutable=True, initialize=bounds[0])
    upper = pyo.Param(mutable=True, initialize=bounds[1])
    model.add_component(f"{rate}_lower", lower)
    model.add_component(f"{rate}_upper", upper)
    names = set(getattr(model, BOUND_PARAMETERS, ()))
    setattr(model, BOUND_PARAMETERS, frozenset(names | {lower.name, upper.name}))
    variable, points = model.component(rate), mesh.points

    def hull(_model, point, row):
        low, k, _ = mesh.collocation.get(point, (None, 0, None))
        if k != 1:
            return pyo.Constraint.Skip
        values = [variable[points[low + j]] for j in range(1, mesh.ncp + 1)]
        coefficient = sum(float(c) * v for c, v in zip(matrix[row], values, strict=True))
        return (lower, coefficient, upper)

    model.add_component(f"{rate}_hull", pyo.Constraint(model.tau, rows, rule=hull))


def _is_unit(row: np.ndarray) -> bool:
    """A row that picks one node value (up to rounding): its bound is the variable's own."""
    return bool(np.sum(np.abs(row) > 1e-12) == 1 and np.isclose(np.max(np.abs(row)), 1.0))


def apply_rate_bounds(model, problem: GlideProblem) -> None:
    """Every rate variable's bounds at every point, and the hull rows' bound parameters."""
    for name in rate_controls(problem):
        rate = rate_name(name)
        low, high = getattr(problem.control_rates, name)
        for data in model.component(rate).values():
            data.unfix()
            data.setlb(low)
            data.setub(high)
        if model.component(f"{rate}_lower") is not None:
            model.component(f"{rate}_lower").set_value(low)
            model.component(f"{rate}_upper").set_value(high)


def guess_rate(guess: Trajectory, name: str, tau: np.ndarray) -> np.ndarray:
    """Control ``name``'s rate [rad/s] at normalized times ``tau``: the guess' own
    ``<name>_rate`` if it has one, else finite differences (second order, ``np.gradient``) of
    the guess' ``name`` on its own time grid, linearly interpolated (the caller clips to the
    bounds)."""
    key = rate_name(name)
    if key in guess.controls:
        values = guess.controls[key]
    elif guess.time.size > 1:
        values = np.gradient(guess.controls[name], guess.time)
    else:
        values = np.zeros_like(guess.time)
    return np.interp(tau, guess.normalized_time, values)
