"""No-fly zones: circles on the planet's surface the ground track must stay out of, optionally
only within an altitude band (a cylinder the vehicle may overfly or underfly).

Smooth and well scaled for IPOPT: the constraint is on the squared chord between the ground
point and the zone's centre on the surface sphere, ``c^2 = Re^2 |u - u_c|^2`` with the unit
vectors ``u = (cos phi cos theta, cos phi sin theta, sin phi)`` -- differences of smooth
functions, no ``arccos`` (whose derivative is infinite at the centre) and no cancellation
(``1 - cos`` loses digits for small zones). A great-circle distance ``d >= R`` is
``c^2 >= (2 Re sin(R / (2 Re)))^2``; the radius enters only that bound, so a zone grown by
continuation (radius 0 -> R) is solved on its seed's model and NLP. The rows are divided by
the square of the zone's size (at least :data:`MIN_SCALE_M`), so IPOPT's tolerance is a
length tolerance of ~1e-8 of the zone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hgvmodel.constraints.base import PathConstraint
from hgvmodel.errors import InputError
from hgvmodel.physics.dynamics import great_circle_distance_m, unit_chord_squared
from hgvmodel.physics.mathns import NUMPY
from hgvmodel.validation import require_finite, require_int, require_range

#: Width [m] of the smooth step by which an altitude band switches the zone off above its
#: ceiling and below its floor (a logistic: 99 % switched within 4.6 widths).
BAND_EDGE_WIDTH_M = 500.0
#: Smallest length [m] whose square scales the rows (a zone grown from radius 0 starts there).
MIN_SCALE_M = 50.0e3


@dataclass(frozen=True, kw_only=True)
class NoFlyZone(PathConstraint):
    """Keep the ground track at least ``radius_m`` (great-circle, on the surface) from a centre.

    Parameters
    ----------
    name : str
        The zone's name, unique within a problem (its block in the model and its summary
        columns are named ``no_fly_<name>``).
    latitude, longitude : float
        Centre [rad]; latitude in [-pi/2, pi/2].
    radius_m : float
        Radius on the surface [m], >= 0 and below half the planet's circumference (0 is the
        start of a continuation that grows the zone).
    floor_m, ceiling_m : float, optional
        An altitude band [m]: the zone holds only between them; ``None`` (default) means
        from the ground up to space. Outside the band the constraint is relaxed by a logistic
        step of width :data:`BAND_EDGE_WIDTH_M` (an approximation of the cylinder's edges:
        within about 2.3 km of the floor or ceiling the zone is partly in force).
    points_between_nodes : int
        Points inside every element where the zone is also enforced, on the collocation
        polynomials (default 2; 0..20): a ground track between two nodes can otherwise cut
        through the circle (Betts' shuttle on 25 elements, a 100 km zone: 28 km deep between
        nodes that both touch the circle).

    References
    ----------
    The spherical law of cosines (e.g. Vallado, *Fundamentals of Astrodynamics and
    Applications*, 4th ed., §3.2); Khan (2023), §5 (no-fly zones as future work).
    """

    zone: str
    latitude: float
    longitude: float
    radius_m: float
    floor_m: float | None = None
    ceiling_m: float | None = None
    points_between_nodes: int = 2

    kind: ClassVar[str] = "no_fly_zone"
    unit: ClassVar[str] = "m^2"  # the squared chord to the centre
    continuation_parameters: ClassVar[tuple[str, ...]] = ("radius_m",)

    def __post_init__(self) -> None:
        if not isinstance(self.zone, str) or not self.zone.isidentifier():
            raise InputError(f"no_fly_zone.zone must be a name like 'alpha_1', got {self.zone!r}")
        require_range(
            f"no_fly_zone '{self.zone}' latitude", self.latitude, -math.pi / 2, math.pi / 2, "rad"
        )
        require_finite(f"no_fly_zone '{self.zone}' longitude", self.longitude)
        require_range(f"no_fly_zone '{self.zone}' radius_m", self.radius_m, 0.0, 2.0e7, "m")
        require_int(
            f"no_fly_zone '{self.zone}' points_between_nodes", self.points_between_nodes, 0, 20
        )
        for band in ("floor_m", "ceiling_m"):
            if getattr(self, band) is not None:
                require_finite(f"no_fly_zone '{self.zone}' {band}", getattr(self, band))
        if (
            self.floor_m is not None
            and self.ceiling_m is not None
            and self.floor_m >= self.ceiling_m
        ):
            raise InputError(
                f"no_fly_zone '{self.zone}': floor_m {self.floor_m!r} must be below ceiling_m "
                f"{self.ceiling_m!r}"
            )

    @property
    def name(self) -> str:
        return f"no_fly_{self.zone}"

    def check(self, problem) -> None:
        half_circumference = math.pi * problem.planet.radius_m
        if self.radius_m >= half_circumference:
            raise InputError(
                f"no_fly_zone '{self.zone}' radius_m = {self.radius_m!r} m covers the whole "
                f"planet (allowed range [0, {half_circumference:.6g}) m)"
            )
        for end in ("initial", "final"):
            fixed = getattr(problem, end).fixed()
            if (
                "latitude" in fixed
                and "longitude" in fixed
                and self.contains_point(
                    fixed["latitude"], fixed["longitude"], problem.planet.radius_m
                )
            ):
                raise InputError(
                    f"the fixed {end} point lies inside no_fly_zone '{self.zone}' "
                    f"(radius {self.radius_m / 1e3:g} km)"
                )

    def chord_m(self, planet_radius_m: float) -> float:
        """The chord [m] of the zone's radius on the surface sphere."""
        return 2.0 * planet_radius_m * math.sin(self.radius_m / (2.0 * planet_radius_m))

    def contains_point(self, latitude: float, longitude: float, planet_radius_m: float) -> bool:
        """True if the surface point is strictly inside the zone's circle."""
        chord_squared = planet_radius_m**2 * self._unit_chord_squared(latitude, longitude)
        return bool(chord_squared < self.chord_m(planet_radius_m) ** 2)

    def bounds(self, planet) -> tuple[float, None]:
        return self.chord_m(planet.radius_m) ** 2, None

    @property
    def scale(self) -> float:
        return max(self.radius_m, MIN_SCALE_M) ** 2

    def _unit_chord_squared(self, latitude, longitude, *, xp=NUMPY):
        """``|u - u_c|^2`` of the unit vectors to the point and to the centre."""
        return unit_chord_squared(latitude, longitude, self.latitude, self.longitude, xp=xp)

    def _band_relief(self, altitude, *, xp=NUMPY):
        """0 inside the altitude band, rising smoothly to 2 outside it (times ``2 Re^2``, more
        than any squared chord on the sphere: the zone is off there)."""
        relief = 0.0 * altitude
        if self.ceiling_m is not None:
            relief = relief + 2.0 / (1.0 + xp.exp(-(altitude - self.ceiling_m) / BAND_EDGE_WIDTH_M))
        if self.floor_m is not None:
            relief = relief + 2.0 / (1.0 + xp.exp((altitude - self.floor_m) / BAND_EDGE_WIDTH_M))
        return relief

    def quantity(self, state, controls, vehicle, planet, *, xp=NUMPY):
        radius_squared = planet.radius_m**2
        chord_squared = radius_squared * self._unit_chord_squared(
            state.latitude, state.longitude, xp=xp
        )
        if self.floor_m is None and self.ceiling_m is None:
            return chord_squared
        return chord_squared + 2.0 * radius_squared * self._band_relief(state.altitude, xp=xp)

    def distances_m(self, trajectory, planet_radius_m: float) -> np.ndarray:
        """Great-circle distance [m] of every point of ``trajectory`` from the centre."""
        states = trajectory.states
        return great_circle_distance_m(
            states["latitude"], states["longitude"], self.latitude, self.longitude, planet_radius_m
        )

    def report(self, planet, values: np.ndarray, between_nodes: np.ndarray | None = None) -> dict:
        """Closest approach to the centre and the margin to the circle [km] at the nodes
        (through the band relief, for a zone with an altitude band), and the deepest
        incursion between nodes [km]."""

        def distance_km(squared_chords):
            half = np.sqrt(np.maximum(squared_chords, 0.0)) / (2.0 * planet.radius_m)
            return 2.0 * planet.radius_m * np.arcsin(np.clip(half, 0.0, 1.0)) / 1e3

        radius_km = self.radius_m / 1e3
        closest = float(np.min(distance_km(values)))
        row = {
            f"{self.name}_closest_approach_km": closest,
            f"{self.name}_margin_km": closest - radius_km,
        }
        if between_nodes is not None:
            deepest = radius_km - float(np.min(distance_km(between_nodes)))
            row[f"{self.name}_worst_incursion_between_nodes_km"] = max(deepest, 0.0)
        return row
