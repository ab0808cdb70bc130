"""Input checks shared by every configuration object.

Each check raises :class:`ValueError` naming the field, the value and the allowed range, so
bad input is reported before any model is built.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from hgvmodel.errors import InputError


def require_number(field: str, value) -> float:
    """A finite real number: not a bool or a string (``float("1e3")`` and ``float(True)``
    would pass :func:`require_finite`)."""
    if isinstance(value, bool | str | bytes):
        raise InputError(f"{field} must be a finite number, got {value!r}")
    return require_finite(field, value)


def require_finite(field: str, value: float) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{field} must be a finite number, got {value!r}") from None
    if not math.isfinite(number):
        raise InputError(f"{field} must be a finite number, got {value!r}")
    return number


def require_positive(field: str, value: float, unit: str = "") -> float:
    number = require_finite(field, value)
    if number <= 0.0:
        suffix = f" {unit}" if unit else ""
        raise InputError(f"{field} must be > 0{suffix} (allowed range: (0, inf)), got {value!r}")
    return number


def require_range(field: str, value: float, low: float, high: float, unit: str = "") -> float:
    number = require_finite(field, value)
    if not low <= number <= high:
        suffix = f" {unit}" if unit else ""
        raise InputError(
            f"{field} = {number!r}{suffix} is outside the allowed range [{low!r}, {high!r}]{suffix}"
        )
    return number


def require_interval(field: str, interval: Sequence[float]) -> tuple[float, float]:
    if len(interval) != 2:
        raise InputError(f"{field} must be a (min, max) pair, got {interval!r}")
    low = require_finite(f"{field} min", interval[0])
    high = require_finite(f"{field} max", interval[1])
    if low > high:
        raise InputError(f"{field}: min {low!r} is greater than max {high!r} (need min <= max)")
    return low, high


def require_int(field: str, value: int, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise InputError(f"{field} must be an integer in [{low}, {high}], got {value!r}")
    if not low <= value <= high:
        raise InputError(f"{field} = {value} is outside the allowed range [{low}, {high}]")
    return value
