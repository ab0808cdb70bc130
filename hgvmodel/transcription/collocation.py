"""The collocation mesh's mathematics: node times, collocation points, quadrature weights.

Integrals along a collocation solution (heat load, Lagrange cost terms) use the quadrature
that the collocation itself implies: within each element, the interpolating polynomial
through the element's collocation points (Radau: the interior points and the right end;
Legendre: the interior Gauss points), integrated exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hgvmodel.errors import InputError

#: Pyomo.DAE rounds the collocation points it adds to 6 decimals (pyomo.dae.misc).
PYOMO_POINT_RESOLUTION = 1.0e-6
#: Narrowest element allowed, in multiples of the width at which that rounding could merge
#: two points of one element (see :func:`minimum_element_width`).
WIDTH_SAFETY_FACTOR = 10.0


def element_quadrature(tau: np.ndarray, element_boundaries: np.ndarray, scheme: str) -> np.ndarray:
    """Weights ``w`` such that ``sum(w * f(tau))`` approximates ``int_0^1 f dtau``.

    Parameters
    ----------
    tau : ndarray
        All points of the discretized normalized-time set, sorted.
    element_boundaries : ndarray
        Finite-element boundaries (a subset of ``tau``), sorted, from 0 to 1.
    scheme : str
        ``"LAGRANGE-RADAU"`` or ``"LAGRANGE-LEGENDRE"``.
    """
    tau = np.asarray(tau, dtype=float)
    weights = np.zeros_like(tau)
    for start, end in zip(element_boundaries[:-1], element_boundaries[1:], strict=True):
        if scheme == "LAGRANGE-RADAU":
            inside = (tau > start + 1e-14) & (tau <= end + 1e-14)
        else:
            inside = (tau > start + 1e-14) & (tau < end - 1e-14)
        index = np.flatnonzero(inside)
        nodes = (tau[index] - start) / (end - start)
        powers = np.arange(len(nodes))
        vandermonde = nodes[np.newaxis, :] ** powers[:, np.newaxis]
        moments = 1.0 / (powers + 1.0)
        weights[index] += np.linalg.solve(vandermonde, moments) * (end - start)
    return weights


def cumulative_integral(
    time: np.ndarray,
    values: np.ndarray,
    element_boundaries: np.ndarray | None,
    scheme: str,
) -> np.ndarray:
    """Running integral of ``values`` over ``time``.

    At element boundaries it is the collocation quadrature (exact for the collocation
    polynomial); in between, and for trajectories without a mesh, the trapezoidal rule.
    """
    return cumulative_integrals(time, [values], element_boundaries, scheme)[0]


def cumulative_integrals(
    time: np.ndarray,
    columns: list[np.ndarray],
    element_boundaries: np.ndarray | None,
    scheme: str,
) -> list[np.ndarray]:
    """:func:`cumulative_integral` of each of ``columns`` (values over the same ``time``),
    the quadrature computed once for all (a trajectory table's five heat loads share one)."""
    if element_boundaries is None:
        return [_trapezoid(time, values) for values in columns]
    tau = time / time[-1]
    weights = element_quadrature(tau, element_boundaries, scheme) * time[-1]
    boundary_index = np.searchsorted(tau, element_boundaries - 1e-12)
    integrals = []
    for values in columns:
        trapezoid = _trapezoid(time, values)
        result = trapezoid.copy()
        running = 0.0
        for start, end in zip(boundary_index[:-1], boundary_index[1:], strict=True):
            running_end = running + float(
                np.dot(weights[start + 1 : end + 1], values[start + 1 : end + 1])
            )
            # inside the element, keep the trapezoid shape but pin both ends to the quadrature
            segment = trapezoid[start : end + 1] - trapezoid[start]
            span = segment[-1] if segment[-1] != 0 else 1.0
            result[start : end + 1] = running + segment * ((running_end - running) / span)
            running = running_end
        integrals.append(result)
    return integrals


def _trapezoid(time: np.ndarray, values: np.ndarray) -> np.ndarray:
    return np.concatenate(([0.0], np.cumsum(0.5 * np.diff(time) * (values[1:] + values[:-1]))))


def collocation_times(model) -> np.ndarray:
    """The exact normalized time of every point of ``model.tau``, in the set's order.

    Pyomo.DAE rounds the collocation points it adds to 6 decimals
    (``pyomo.dae.misc.generate_colloc_points``), so a point's *label* is off by up to 5e-7.
    Its collocation equations use the exact reference points and element widths, so the
    discretization itself is unaffected, but results must not use the labels as times: on
    thesis Step 3 with 100 elements the rounding alone made the re-propagation error 1.3e-6
    instead of 1.0e-7. Element boundaries are kept as they are.

    Raises
    ------
    InputError
        If an element is so narrow that rounding merged or reordered its points.
    """
    labels = np.array(list(model.tau), dtype=float)
    boundaries = np.array(sorted(model.tau.get_finite_elements()), dtype=float)
    reference = np.array(model.tau.get_discretization_info()["tau_points"], dtype=float)
    interior = reference[(reference > 0.0) & (reference < 1.0)]
    times = labels.copy()
    position = np.searchsorted(labels, boundaries)
    for start, end, first, last in zip(
        boundaries[:-1], boundaries[1:], position[:-1], position[1:], strict=True
    ):
        if last - first - 1 != interior.size:
            raise InputError(
                f"mesh: element [{float(start)!r}, {float(end)!r}] is too narrow (width "
                f"{end - start:.3g}) for Pyomo.DAE, which rounds collocation points to 1e-6"
            )
        times[first + 1 : last] = start + (end - start) * interior
    return times


def collocation_nodes(collocation_points: int, scheme: str) -> np.ndarray:
    """The collocation points of one element mapped to [0, 1] (Radau: the right end included)."""
    legendre = np.polynomial.legendre
    if scheme == "LAGRANGE-RADAU":
        coefficients = np.zeros(collocation_points + 1)
        coefficients[collocation_points] = 1.0
        coefficients[collocation_points - 1] = -1.0  # P_K - P_(K-1): Radau IIA, root at +1
        roots = legendre.legroots(coefficients)
    else:
        roots, _ = legendre.leggauss(collocation_points)
    nodes = np.sort(np.clip((np.real(roots) + 1.0) / 2.0, 0.0, 1.0))
    nodes[np.isclose(nodes, 1.0, rtol=0.0, atol=1e-12)] = 1.0  # the root at +1, exactly
    return nodes


def minimum_element_width(collocation_points: int, scheme: str) -> float:
    """Narrowest element (normalized time) whose points Pyomo.DAE's rounding keeps distinct.

    Pyomo.DAE rounds each added collocation point to :data:`PYOMO_POINT_RESOLUTION`; two
    points closer than that could merge. The narrowest gap between an element's points
    (boundaries included) is a fixed fraction ``g`` of its width, so the width must exceed
    ``resolution / g``; this returns :data:`WIDTH_SAFETY_FACTOR` times that.
    """
    points = np.concatenate(([0.0], collocation_nodes(collocation_points, scheme), [1.0]))
    gaps = np.diff(np.unique(points))
    return WIDTH_SAFETY_FACTOR * PYOMO_POINT_RESOLUTION / float(gaps.min())


@dataclass(frozen=True)
class ElementIndex:
    """Where every point of ``tau`` sits in its element, and the element's coefficients."""

    points: list
    ncp: int
    adot: list  # adot[j][k]: derivative of the j-th Lagrange basis at collocation point k
    afinal: list  # afinal[j]: the j-th basis at the element's end (Legendre)
    legendre: bool
    tau_points: list  # the reference points of one element, in [0, 1]
    collocation: dict  # collocation point -> (index of its element's start, k, 1 / h)
    element_end: dict  # element end -> index of its element's start

    @property
    def element_starts(self) -> list[int]:
        """The index (in :attr:`points`) of every element's first point, in order."""
        return sorted({low for low, _k, _w in self.collocation.values()})

    def weights(self, fraction: float) -> tuple[np.ndarray, np.ndarray]:
        """Lagrange weights at ``fraction`` of an element's width: on its ``ncp + 1`` state
        points (the start and the collocation points: the state polynomial) and on its
        ``ncp`` collocation points (the control polynomial, as the verification has it)."""
        reference = np.asarray(self.tau_points, dtype=float)
        return _lagrange(reference, fraction), _lagrange(reference[1:], fraction)

    def slopes(self, variable) -> dict:
        """``{t_k: sum_j adot_jk x(t_j) / h}``: d ``variable`` / d tau of its collocation
        polynomial at every collocation point ``t_k``. Each is the ``LinearExpression`` that
        ``sum(x(t_j) * adot_jk / h)`` builds (the same terms and coefficients), made at once
        from the node values, each looked up once rather than once per term."""
        from pyomo.core.expr.numeric_expr import LinearExpression, MonomialTermExpression

        adot, terms = self.adot, range(self.ncp + 1)
        nodes = [variable[point] for point in self.points]
        return {
            point: LinearExpression(
                [MonomialTermExpression((adot[j][k] * width, nodes[low + j])) for j in terms]
            )
            for point, (low, k, width) in self.collocation.items()
        }

    @classmethod
    def of(cls, model) -> ElementIndex:
        info = model.tau.get_discretization_info()
        ncp = info["ncp"]
        legendre = info["scheme"] == "LAGRANGE-LEGENDRE"
        points = list(model.tau)
        position = {point: index for index, point in enumerate(points)}
        collocation, element_end = {}, {}
        for start in sorted(model.tau.get_finite_elements())[:-1]:
            low = position[start]
            high = low + ncp + 1 if legendre else low + ncp
            inverse_width = 1.0 / (points[high] - points[low])
            for k in range(1, ncp + 1):
                collocation[points[low + k]] = (low, k, inverse_width)
            element_end[points[high]] = low
        return cls(
            points,
            ncp,
            info["adot"],
            info["afinal"],
            legendre,
            list(info["tau_points"]),
            collocation,
            element_end,
        )


def _lagrange(nodes: np.ndarray, x: float) -> np.ndarray:
    """The Lagrange basis through ``nodes``, evaluated at ``x``."""
    return np.array(
        [
            float(np.prod([(x - other) / (node - other) for other in nodes if other != node]))
            for node in nodes
        ]
    )
