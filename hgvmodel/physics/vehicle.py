"""Vehicles as plain data: mass, reference area, nose radius and an aerodynamics model."""

from __future__ import annotations

from dataclasses import dataclass

from hgvmodel import registry
from hgvmodel.errors import InputError
from hgvmodel.physics.aero_table import CavHCoefficients
from hgvmodel.physics.aerodynamics import AerodynamicModel, ConstantCoefficients
from hgvmodel.validation import require_optional_number, require_positive, require_text


@dataclass(frozen=True, kw_only=True)
class Vehicle:
    """A point-mass glide vehicle.

    Parameters
    ----------
    name : str
    mass_kg : float
        Mass [kg], > 0.
    reference_area_m2 : float
        Aerodynamic reference (the thesis: wetted) area ``S`` [m^2], > 0.
    aerodynamics : AerodynamicModel or str
        Gives ``(CL, CD)``: a model, or the name of a plugin of the ``hgvmodel.aerodynamics``
        group (``hgv plugins`` lists them), created without options.
    nose_radius_m : float or None
        Effective nose radius ``Rn`` [m] for stagnation-point heating; ``None`` if unknown
        (then no heating model can be evaluated).
    wall_temperature_K : float
        Wall temperature [K] that heating models may use (e.g. a hot-wall or
        reference-enthalpy correlation), > 0; default 300 K, a cold wall (the built-in
        correlations are cold-wall ones and ignore it).
    """

    name: str
    mass_kg: float
    reference_area_m2: float
    aerodynamics: AerodynamicModel
    nose_radius_m: float | None = None
    wall_temperature_K: float = 300.0

    def __post_init__(self) -> None:
        require_text("vehicle name", self.name)
        require_positive(f"vehicle '{self.name}' mass_kg", self.mass_kg, "kg")
        require_positive(f"vehicle '{self.name}' reference_area_m2", self.reference_area_m2, "m^2")
        require_positive(f"vehicle '{self.name}' wall_temperature_K", self.wall_temperature_K, "K")
        require_optional_number(f"vehicle '{self.name}' nose_radius_m", self.nose_radius_m)
        if self.nose_radius_m is not None:
            require_positive(f"vehicle '{self.name}' nose_radius_m", self.nose_radius_m, "m")
        try:
            model = registry.resolve(registry.aerodynamics, self.aerodynamics)
        except InputError as error:
            raise InputError(f"vehicle '{self.name}' aerodynamics: {error}") from None
        object.__setattr__(self, "aerodynamics", model)


#: Generic CAV-like lifting body (thesis §3.1): CL = 2, CD = 1, m = 1000 kg, S = 4.4 m^2.
CAV = Vehicle(
    name="CAV",
    mass_kg=1000.0,
    reference_area_m2=4.4,
    aerodynamics=ConstantCoefficients(lift_coefficient=2.0, drag_coefficient=1.0),
)

#: High-speed Army Reference Vehicle (thesis §3.1): CL = 0.01, CD = 0.7, m = 150 kg,
#: S = 2 m^2, Rn = 0.03 m.
HARV = Vehicle(
    name="HARV",
    mass_kg=150.0,
    reference_area_m2=2.0,
    aerodynamics=ConstantCoefficients(lift_coefficient=0.01, drag_coefficient=0.7),
    nose_radius_m=0.03,
)

#: Effective nose radius of :data:`CAV_H` [m]. The public sources of the CAV-H table give none
#: (Phillips' report is not reprinted in them); 0.1 m is the value public reentry-guidance
#: codes pair with the 907-kg CAV model (their heating ``Q = C1 / sqrt(Rd) ...``, ``Rd = 0.1``;
#: found in the code index, repositories not identified). An assumption of this package, used
#: only by heating models.
CAV_H_NOSE_RADIUS_M = 0.1

#: Common Aero Vehicle-H (Phillips 2003): m = 907 kg (2000 lb), S = 0.4839 m^2 (750 in^2),
#: CL and CD from the 7 x 3 (Mach, angle of attack) table of
#: :class:`~hgvmodel.physics.aero_table.CavHCoefficients` (source cited there), Rn = 0.1 m
#: (:data:`CAV_H_NOSE_RADIUS_M`, an assumption).
CAV_H = Vehicle(
    name="CAV-H",
    mass_kg=907.0,
    reference_area_m2=0.4839,
    aerodynamics=CavHCoefficients(),
    nose_radius_m=CAV_H_NOSE_RADIUS_M,
)

BUILTIN_VEHICLES = {vehicle.name: vehicle for vehicle in (CAV, HARV, CAV_H)}
