"""Heating model ``coefficient_limited``: a heat-rate limit of the study uses it."""

from __future__ import annotations

from hgvmodel.plugin_api import NUMPY, HeatingModel

#: q = COEFFICIENT sqrt(rho / Rn) V^3 [W/m^2] (Tauber's Earth value; the tests edit it)
COEFFICIENT = 1.83e-4


class LimitedModel(HeatingModel):
    """Tauber-like stagnation-point heat rate with a module-level coefficient."""

    description = "COEFFICIENT sqrt(rho/Rn) V^3 (limits steps of coefficient_demo)"

    def heat_rate(self, density, speed, nose_radius, *, angle_of_attack=0.0, xp=NUMPY):
        return COEFFICIENT * (density / nose_radius) ** 0.5 * speed**3
