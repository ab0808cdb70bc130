"""Aerodynamic coefficient models: the seam between a vehicle and the equations of motion.

The equations of motion ask an aerodynamics model only for ``(CL, CD)`` at the current angle of
attack -- and, for a model that says it needs them, Mach number and altitude -- so any model
plugs in without touching them. Models register in the entry-point group
``hgvmodel.aerodynamics``.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

from hgvmodel.errors import InputError
from hgvmodel.physics.mathns import NUMPY
from hgvmodel.validation import require_bool, require_finite, require_numbers, require_positive


class AerodynamicModel(ABC):
    """Lift and drag coefficients ``(CL, CD)``, dimensionless.

    :meth:`coefficients` runs on floats, NumPy arrays and Pyomo expressions (operators or the
    ``xp`` namespace only). The class attributes say what it depends on:
    ``uses_angle_of_attack`` makes angle of attack a control of the problem; ``uses_mach`` and
    ``uses_altitude`` make the equations of motion pass the Mach number (from the atmosphere's
    speed of sound) and the altitude [m]. Make a subclass a frozen dataclass: its fields (and
    its module's source) are part of a stored step's key (:mod:`hgvmodel.fingerprint`).
    """

    description: ClassVar[str] = ""
    reference: ClassVar[str] = ""
    validity: ClassVar[str] = ""
    uses_angle_of_attack: ClassVar[bool] = False
    uses_mach: ClassVar[bool] = False
    uses_altitude: ClassVar[bool] = False
    #: True for a model whose expressions are large (a table): the transcription then writes
    #: ``(CL, CD)`` once per node (see :mod:`hgvmodel.transcription.shared`).
    shared_in_model: ClassVar[bool] = False

    @abstractmethod
    def coefficients(self, angle_of_attack_rad, *, mach=None, altitude_m=None, xp=NUMPY):
        """``(CL, CD)`` at angle of attack [rad], Mach number and altitude [m] (``None``
        for what the model does not use)."""

    def domain_violations(self, mach, angle_of_attack_rad) -> tuple:
        """Where ``(mach, angle_of_attack_rad)`` (a trajectory's nodes) leave the data the
        model is defined by, each with a ``message()``; empty if nowhere (a model defined
        everywhere, like this default, returns ``()``). Every step's summary reports them."""
        return ()


@dataclass(frozen=True, kw_only=True)
class ConstantCoefficients(AerodynamicModel):
    """Constant ``CL`` and ``CD`` (thesis §3.1: the CAV-like HGV and the HARV)."""

    lift_coefficient: float
    drag_coefficient: float

    description: ClassVar[str] = "constant CL and CD (thesis' CAV and HARV)"
    reference: ClassVar[str] = "Khan (2023) §3.1, Eq. 25-26"

    def __post_init__(self) -> None:
        require_finite("aerodynamics.lift_coefficient", self.lift_coefficient)
        require_positive("aerodynamics.drag_coefficient", self.drag_coefficient)

    def coefficients(self, angle_of_attack_rad=None, *, mach=None, altitude_m=None, xp=NUMPY):
        return self.lift_coefficient, self.drag_coefficient


@dataclass(frozen=True, kw_only=True)
class PolynomialCoefficients(AerodynamicModel):
    """``CL`` and ``CD`` as polynomials in angle of attack.

    Parameters
    ----------
    lift_polynomial, drag_polynomial : tuple of float
        Coefficients in increasing powers of ``alpha_hat``.
    alpha_in_degrees : bool
        If true, ``alpha_hat`` is the angle of attack in degrees (as in Betts' shuttle data),
        otherwise in radians.
    """

    lift_polynomial: tuple[float, ...]
    drag_polynomial: tuple[float, ...]
    alpha_in_degrees: bool = True

    description: ClassVar[str] = "CL and CD as polynomials in angle of attack (Betts' shuttle)"
    reference: ClassVar[str] = "Betts (2010), Example 6.1"
    uses_angle_of_attack: ClassVar[bool] = True

    def __post_init__(self) -> None:
        for name in ("lift_polynomial", "drag_polynomial"):
            coefficients = require_numbers(f"aerodynamics.{name}", getattr(self, name))
            if len(coefficients) == 0:
                raise InputError(f"aerodynamics.{name} needs at least one coefficient")
            object.__setattr__(self, name, coefficients)
        degrees = require_bool("aerodynamics.alpha_in_degrees", self.alpha_in_degrees)
        object.__setattr__(self, "alpha_in_degrees", degrees)

    def _alpha_hat(self, angle_of_attack_rad):
        return (
            angle_of_attack_rad * (180.0 / math.pi)
            if self.alpha_in_degrees
            else angle_of_attack_rad
        )

    def coefficients(self, angle_of_attack_rad, *, mach=None, altitude_m=None, xp=NUMPY):
        alpha_hat = self._alpha_hat(angle_of_attack_rad)
        return _horner(self.lift_polynomial, alpha_hat), _horner(self.drag_polynomial, alpha_hat)


def _horner(coefficients: tuple[float, ...], x):
    result = coefficients[-1]
    for coefficient in reversed(coefficients[:-1]):
        result = result * x + coefficient
    return result
