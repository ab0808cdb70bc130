"""Smooth interpolation of tabulated data that runs on floats, NumPy arrays and inside Pyomo.

:class:`PiecewiseCubic` is a cubic Hermite interpolant: on each interval between knots a
cubic given by the values and slopes at its two ends. Two ways to choose the slopes:

- :meth:`PiecewiseCubic.natural_spline`: the natural cubic spline, C^2 (for smooth data such
  as log-density against altitude);
- :meth:`PiecewiseCubic.monotone`: Fritsch-Carlson (PCHIP) slopes, C^1, and monotone wherever
  the data are, so the interpolant never overshoots the data between knots (for tables of
  measured coefficients).

In the Pyomo model the interval is chosen by nested if-then-else expressions
(``xp.where``): IPOPT sees the cubic of the interval it is in, and the cubics join with
continuous slopes (and curvature, for the spline), so there is no kink at a knot. Beyond the
first or last knot the end cubics are extended; a caller that must not extrapolate checks
:meth:`PiecewiseCubic.contains` (the tables do, at solutions).

References
----------
Fritsch & Carlson, "Monotone piecewise cubic interpolation", SIAM J. Numer. Anal. 17 (1980);
de Boor, *A Practical Guide to Splines* (1978), ch. IV (the natural spline).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hgvmodel.errors import InputError
from hgvmodel.physics.mathns import NUMPY
from hgvmodel.validation import is_number


def numeric_array(field: str, values) -> np.ndarray:
    """``values`` (numbers, or nested sequences of them) as a float array; a string, a bool,
    ``None`` or a mapping anywhere in it is an InputError naming ``field``."""
    if isinstance(values, np.ndarray) and values.dtype.kind in "iuf":
        return values.astype(float)
    try:
        array = np.asarray(values, dtype=object)
    except ValueError:
        array = None
    if array is None or array.ndim == 0 or not all(is_number(v) for v in array.flat):
        raise InputError(f"{field} must be a tuple (or nested tuples) of numbers, got {values!r}")
    return array.astype(float)


def check_breakpoints(field: str, knots: Sequence[float]) -> np.ndarray:
    """``knots`` as an array, if finite, strictly increasing and at least 2; else InputError."""
    array = numeric_array(field, knots)
    if array.ndim != 1 or array.size < 2:
        raise InputError(f"{field} needs at least 2 breakpoints, got {array.size}")
    if not np.all(np.isfinite(array)):
        raise InputError(f"{field} has a non-finite breakpoint: {array.tolist()}")
    if np.any(np.diff(array) <= 0.0):
        index = int(np.flatnonzero(np.diff(array) <= 0.0)[0])
        raise InputError(
            f"{field} must increase strictly; breakpoints {index} and {index + 1} are "
            f"{array[index]!r} and {array[index + 1]!r}"
        )
    return array


def check_values(field: str, values: Sequence[float], shape: tuple[int, ...]) -> np.ndarray:
    """``values`` as an array of ``shape`` with finite entries; else InputError."""
    array = numeric_array(field, values)
    if array.shape != shape:
        raise InputError(f"{field} has shape {array.shape}, the breakpoints need {shape}")
    if not np.all(np.isfinite(array)):
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(array))[0])
        raise InputError(f"{field} has a non-finite entry at {bad}")
    return array


@dataclass(frozen=True)
class PiecewiseCubic:
    """The cubic Hermite interpolant through ``(knots[i], values[i])`` with ``slopes[i]``.

    Build it with :meth:`natural_spline` or :meth:`monotone`; call it as ``f(x, xp=...)``.
    """

    knots: tuple[float, ...]
    values: tuple[float, ...]
    slopes: tuple[float, ...]

    def __post_init__(self) -> None:
        knots = check_breakpoints("interpolation knots", self.knots)
        check_values("interpolation values", self.values, knots.shape)
        check_values("interpolation slopes", self.slopes, knots.shape)

    @classmethod
    def natural_spline(cls, knots: Sequence[float], values: Sequence[float]) -> PiecewiseCubic:
        """The natural cubic spline (C^2, zero curvature at both ends)."""
        x = check_breakpoints("interpolation knots", knots)
        y = check_values("interpolation values", values, x.shape)
        return cls(_tuple(x), _tuple(y), _tuple(_natural_spline_slopes(x, y)))

    @classmethod
    def monotone(cls, knots: Sequence[float], values: Sequence[float]) -> PiecewiseCubic:
        """Fritsch-Carlson (PCHIP) slopes: C^1, monotone where the data are, no overshoot."""
        x = check_breakpoints("interpolation knots", knots)
        y = check_values("interpolation values", values, x.shape)
        return cls(_tuple(x), _tuple(y), _tuple(monotone_slopes(x, y)))

    @property
    def domain(self) -> tuple[float, float]:
        return self.knots[0], self.knots[-1]

    def contains(self, x, *, tolerance: float = 0.0) -> bool:
        """True if every ``x`` lies within the knots (widened by ``tolerance``)."""
        low, high = self.domain
        array = np.asarray(x, dtype=float)
        return bool(np.all((array >= low - tolerance) & (array <= high + tolerance)))

    def __call__(self, x, *, xp=NUMPY):
        """The interpolant at ``x`` (a float, an array or a Pyomo expression)."""
        last = len(self.knots) - 2
        result = self._piece(last, x)
        for index in range(last - 1, -1, -1):
            result = xp.where(x <= self.knots[index + 1], self._piece(index, x), result)
        return result

    def _piece(self, index: int, x):
        """The cubic of interval ``index``, in Hermite form."""
        x0, x1 = self.knots[index], self.knots[index + 1]
        y0, y1 = self.values[index], self.values[index + 1]
        d0, d1 = self.slopes[index], self.slopes[index + 1]
        width = x1 - x0
        t = (x - x0) / width
        # h00 y0 + h10 w d0 + h01 y1 + h11 w d1, written in powers of t
        c1 = width * d0
        c2 = 3.0 * (y1 - y0) - width * (2.0 * d0 + d1)
        c3 = 2.0 * (y0 - y1) + width * (d0 + d1)
        return y0 + t * (c1 + t * (c2 + t * c3))


def monotone_slopes(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Fritsch-Carlson slopes at the knots (the PCHIP of SciPy, by the same formulas):
    weighted harmonic means of the neighbouring secants, zero at a local extremum."""
    width = np.diff(x)
    secant = np.diff(y) / width
    slopes = np.zeros_like(y)
    if x.size == 2:
        return np.full_like(y, secant[0])
    left, right = secant[:-1], secant[1:]
    w1 = 2.0 * width[1:] + width[:-1]
    w2 = width[1:] + 2.0 * width[:-1]
    same_sign = (left * right) > 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        harmonic = (w1 + w2) / (w1 / left + w2 / right)
    slopes[1:-1] = np.where(same_sign, harmonic, 0.0)
    slopes[0] = _end_slope(width[0], width[1], secant[0], secant[1])
    slopes[-1] = _end_slope(width[-1], width[-2], secant[-1], secant[-2])
    return slopes


def _end_slope(h0: float, h1: float, m0: float, m1: float) -> float:
    """The shape-preserving three-point end slope (SciPy's PCHIP end condition)."""
    slope = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    if np.sign(slope) != np.sign(m0):
        return 0.0
    if np.sign(m0) != np.sign(m1) and abs(slope) > abs(3.0 * m0):
        return 3.0 * m0
    return float(slope)


def _natural_spline_slopes(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Slopes of the natural cubic spline: the tridiagonal system of C^2 continuity."""
    n = x.size
    width = np.diff(x)
    secant = np.diff(y) / width
    matrix = np.zeros((n, n))
    rhs = np.zeros(n)
    matrix[0, 0], matrix[0, 1], rhs[0] = 2.0, 1.0, 3.0 * secant[0]
    matrix[-1, -2], matrix[-1, -1], rhs[-1] = 1.0, 2.0, 3.0 * secant[-1]
    for i in range(1, n - 1):
        matrix[i, i - 1] = 1.0 / width[i - 1]
        matrix[i, i] = 2.0 * (1.0 / width[i - 1] + 1.0 / width[i])
        matrix[i, i + 1] = 1.0 / width[i]
        rhs[i] = 3.0 * (secant[i - 1] / width[i - 1] + secant[i] / width[i])
    return np.linalg.solve(matrix, rhs)


def _tuple(array: np.ndarray) -> tuple[float, ...]:
    return tuple(float(value) for value in array)
