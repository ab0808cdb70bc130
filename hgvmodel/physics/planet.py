"""The central body: a sphere with an atmosphere and inverse-square gravity, optionally
rotating."""

from __future__ import annotations

from dataclasses import dataclass, field

from hgvmodel import registry
from hgvmodel.errors import InputError
from hgvmodel.physics.atmosphere import Atmosphere, ExponentialAtmosphere
from hgvmodel.physics.gravity import InverseSquareGravity
from hgvmodel.validation import require_finite, require_instance, require_positive, require_text

#: Earth's sidereal rotation rate [rad/s] (IERS: 7.292115e-5).
EARTH_ROTATION_RATE_RAD_S = 7.292115e-5


@dataclass(frozen=True, kw_only=True)
class Planet:
    """Spherical planet.

    Parameters
    ----------
    name : str
    radius_m : float
        Surface radius ``Re`` [m], > 0; altitude is ``r - Re``.
    atmosphere : Atmosphere or str
        An atmosphere model, or the name of a plugin of the ``hgvmodel.atmospheres`` group
        (``hgv plugins`` lists them), created without options. Default: the thesis'
        exponential model.
    gravity : InverseSquareGravity
    rotation_rate : float
        Rotation rate about the polar axis [rad/s], finite; negative is retrograde. 0 (the
        default, the thesis' and Betts' non-rotating Earth) leaves the Coriolis and
        centripetal terms out of the equations of motion; Earth turns at
        :data:`EARTH_ROTATION_RATE_RAD_S`.
    """

    name: str = "Earth (thesis)"
    radius_m: float = 6.371e6
    atmosphere: Atmosphere = field(default_factory=ExponentialAtmosphere)
    gravity: InverseSquareGravity = field(default_factory=InverseSquareGravity)
    rotation_rate: float = 0.0

    def __post_init__(self) -> None:
        require_text("planet.name", self.name)
        require_positive("planet.radius_m", self.radius_m, "m")
        require_instance("planet.gravity", self.gravity, InverseSquareGravity)
        object.__setattr__(
            self, "rotation_rate", require_finite("planet.rotation_rate", self.rotation_rate)
        )
        try:
            model = registry.resolve(registry.atmospheres, self.atmosphere)
        except InputError as error:
            raise InputError(f"planet '{self.name}' atmosphere: {error}") from None
        object.__setattr__(self, "atmosphere", model)

    @property
    def rotates(self) -> bool:
        return self.rotation_rate != 0.0


#: The thesis' Earth: Re = 6371 km, g0 = 9.8 m/s^2, rho0 = 1.225 kg/m^3, beta = 0.14 / km.
EARTH_THESIS = Planet()
