"""Heating model ``coefficient_tabulated``: no step uses it; it is only tabulated post hoc."""

from __future__ import annotations

from hgvmodel.plugin_api import NUMPY, HeatingModel

#: q = COEFFICIENT sqrt(rho / Rn) V^3 [W/m^2] (the tests edit it)
COEFFICIENT = 1.0e-4


class TabulatedModel(HeatingModel):
    """Tauber-like stagnation-point heat rate with a module-level coefficient."""

    description = "COEFFICIENT sqrt(rho/Rn) V^3 (tabulated only)"

    def heat_rate(self, density, speed, nose_radius, *, angle_of_attack=0.0, xp=NUMPY):
        return COEFFICIENT * (density / nose_radius) ** 0.5 * speed**3
