"""Shared timing helpers: a wall + CPU stopwatch, repeats, best-of and interleaved rounds.

Every measurement returns a dict of figures (``total_s`` at least); the best run is the one
with the smallest value of a key. Interleaving runs the measurements of one comparison in
turn, round after round, so that a change of the machine's speed during the benchmark hits
all of them alike.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

Measurement = Callable[[], dict]


class Stopwatch:
    """Wall time (``time.perf_counter``) and CPU time (``time.process_time``) since start."""

    def __init__(self) -> None:
        self._cpu = time.process_time()
        self._wall = time.perf_counter()

    def wall(self) -> float:
        return time.perf_counter() - self._wall

    def cpu(self) -> float:
        return time.process_time() - self._cpu


def best(samples: list[dict], key: str = "total_s") -> dict:
    """The sample with the smallest ``key``."""
    return min(samples, key=lambda sample: sample[key])


def repeat(function: Measurement, count: int) -> list[dict]:
    """``count`` runs of ``function``, in order."""
    return [function() for _ in range(count)]


def best_of(function: Measurement, count: int, key: str = "total_s") -> dict:
    """The best of ``count`` runs (at least one) of ``function``."""
    return best(repeat(function, max(1, count)), key)


def interleave(measurements: Sequence[Measurement], rounds: int) -> list[list[dict]]:
    """``rounds`` rounds (at least one), each running every measurement once in the given
    order; returns each measurement's samples, in the order of ``measurements``."""
    samples: list[list[dict]] = [[] for _ in measurements]
    for _ in range(max(1, rounds)):
        for function, runs in zip(measurements, samples, strict=True):
            runs.append(function())
    return samples


def median_sample(samples: list[dict], key: str = "total_s") -> dict:
    """The sample whose ``key`` is the median (the lower one of an even count)."""
    ordered = sorted(samples, key=lambda sample: sample[key])
    return ordered[(len(ordered) - 1) // 2]


def round_ratios(ours: list[dict], theirs: list[dict], key: str = "total_s") -> list[float]:
    """Per interleaved round, our ``key`` over theirs (ratios measured side by side)."""
    return [a[key] / b[key] for a, b in zip(ours, theirs, strict=True)]


def median(values: list[float]) -> float:
    ordered = sorted(values)
    middle = len(ordered) // 2
    return ordered[middle] if len(ordered) % 2 else 0.5 * (ordered[middle - 1] + ordered[middle])
