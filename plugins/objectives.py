"""Cost functions (entry-point group ``hgvmodel.objectives``).

Each returns its quantity in SI units through the :class:`~hgvmodel.plugin_api.ModelContext`
it is given; the core divides by ``scale`` and minimizes or maximizes per ``sense``.
"""

from __future__ import annotations

from hgvmodel.physics.dynamics import cartesian_position, downrange_crossrange
from hgvmodel.plugin_api import PYOMO, Objective, stagnation_heat_rate
from hgvmodel.validation import require_int, require_range, require_text


class LongitudinalRange(Objective):
    """Maximize ``theta_f - theta_0`` [rad].

    The thesis prints ``J = -theta`` (Eq. 30) with ``theta_f`` fixed; with the final longitude
    fixed that only makes sense as the longitudinal range ``theta_f - theta_0``.
    """

    description = "maximize longitudinal range theta_f - theta_0"
    reference = "Khan (2023) Eq. 30"
    sense = "maximize"
    unit = "rad"
    scale = 1.0

    def expression(self, context):
        return context.final("longitude") - context.initial("longitude")


class EuclideanRange(Objective):
    """Maximize the squared chord distance between the initial and final points [m^2].

    Eq. 31 is printed as ``-(x2-x1)^2 + (y2-y1)^2 + (z2-z1)^2``; the intent (implemented) is
    ``-[(x2-x1)^2 + (y2-y1)^2 + (z2-z1)^2]``. The range is reported as the chord length.
    """

    description = "maximize Euclidean (chord) range between initial and final positions"
    reference = "Khan (2023) Eq. 31-34"
    sense = "maximize"
    unit = "m^2"
    scale = 1.0e12  # (1000 km)^2

    def expression(self, context):
        start = cartesian_position(
            context.initial("altitude"),
            context.initial("longitude"),
            context.initial("latitude"),
            context.planet,
            xp=PYOMO,
        )
        end = cartesian_position(
            context.final("altitude"),
            context.final("longitude"),
            context.final("latitude"),
            context.planet,
            xp=PYOMO,
        )
        return sum((b - a) ** 2 for a, b in zip(start, end, strict=True))


class MinimumFinalTime(Objective):
    """Minimize the final time ``t_f`` [s] (Eq. 19)."""

    description = "minimize final time t_f"
    reference = "Khan (2023) Eq. 19"
    sense = "minimize"
    unit = "s"
    scale = 1.0e3

    def expression(self, context):
        return context.final_time


class MaximumFinalSpeed(Objective):
    """Maximize the speed at the final time ``V(t_f)`` [m/s]: arrive with the most energy."""

    description = "maximize final speed V(t_f)"
    reference = "Khan (2023) §2.1 (cost functions of glide problems)"
    sense = "maximize"
    unit = "m/s"
    scale = 1.0e3

    def expression(self, context):
        return context.final("speed")


class IntegratedSpeed(Objective):
    """Maximize ``int V dt`` [m], the flown path length (Eq. 20)."""

    description = "maximize integral of speed (path length)"
    reference = "Khan (2023) Eq. 20"
    sense = "maximize"
    unit = "m"
    scale = 1.0e6

    def expression(self, context):
        return context.integral(lambda state, controls: state.speed)


class Crossrange(Objective):
    """Maximize the final latitude ``phi_f`` [rad] (crossrange for an eastward start)."""

    description = "maximize crossrange (final latitude)"
    reference = "Betts, Practical Methods for Optimal Control, Example 6.1"
    sense = "maximize"
    unit = "rad"
    scale = 1.0

    def expression(self, context):
        return context.final("latitude")


class ProjectedRange(Objective):
    """Maximize the range projected on a direction: ``R (D cos xi + C sin xi)`` [m], with
    ``D`` and ``C`` the downrange and crossrange angles of the final ground point from the
    initial one, in the frame of the initial heading
    (:func:`hgvmodel.physics.dynamics.downrange_crossrange`). Maximized for every ``xi``
    from 0 (straight ahead) to 180 deg (straight back), it traces the footprint: the
    reachable region's support function, the boundary of its convex hull.

    Parameters
    ----------
    direction_deg : float
        ``xi`` [deg], -180..180 (positive: to the left of the initial heading).
    """

    description = "maximize range projected on a direction (downrange cos xi + crossrange sin xi)"
    reference = "entry footprints, e.g. Vinh, Busemann & Culp (1980), ch. 9"
    sense = "maximize"
    unit = "m"
    scale = 1.0e6
    continuation_parameters = ("direction_deg",)  # a footprint's chain in xi keeps one model

    def __init__(self, direction_deg: float = 0.0):
        self.direction_deg = require_range(
            "projected_range.direction_deg", direction_deg, -180.0, 180.0, "deg"
        )

    def expression(self, context):
        import math

        names = ("longitude", "latitude", "heading")
        start = {name: context.initial(name) for name in names}
        end = {name: context.final(name) for name in names[:2]}
        downrange, crossrange = downrange_crossrange(start, end, xp=PYOMO)
        xi = context.parameter("direction_deg") * (math.pi / 180.0)
        return context.planet.radius_m * (downrange * PYOMO.cos(xi) + crossrange * PYOMO.sin(xi))


class MinimumHeatLoad(Objective):
    """Minimize the stagnation-point heat load ``int q dt`` [J/m^2] (Eq. 39).

    Parameters
    ----------
    heating_model : str
        Name of the ``hgvmodel.heating`` plugin that gives ``q``; default ``chapman``.
    """

    description = "minimize stagnation-point heat load int q dt"
    reference = "Khan (2023) Eq. 39"
    sense = "minimize"
    unit = "J/m^2"
    scale = 1.0e9

    def __init__(self, heating_model: str = "chapman"):
        self.heating_model = require_text("heat_load.heating_model", heating_model, empty=False)

    def expression(self, context):
        heating = context.heating_model(self.heating_model)
        planet, vehicle = context.planet, context.vehicle

        def integrand(state, controls):
            return stagnation_heat_rate(heating, state, controls, vehicle, planet, xp=PYOMO)

        return context.integral(integrand)


class PeakHeatRate(Objective):
    """Minimize the largest stagnation-point heat rate over the nodes [W/m^2]: the lowest
    heat-rate limit the problem's other conditions allow, found directly as one min-max
    problem (epigraph form: a variable bounds ``q`` at every node and is minimized).

    Parameters
    ----------
    heating_model : str
        Name of the ``hgvmodel.heating`` plugin that gives ``q``; default ``chapman``.
    points_between_nodes : int
        Points inside every element where ``q`` is also bounded (default 2, 0..20): at the
        nodes alone the optimizer can hide the peak between them (see
        :meth:`hgvmodel.transcription.context.TranscriptionContext.peak`).
    """

    description = "minimize the peak stagnation-point heat rate (min-max over the nodes)"
    reference = "epigraph form of a min-max problem, e.g. Betts (2010) §4.12"
    sense = "minimize"
    unit = "W/m^2"
    scale = 1.0e6

    def __init__(self, heating_model: str = "chapman", points_between_nodes: int = 2):
        self.heating_model = require_text(
            "peak_heat_rate.heating_model", heating_model, empty=False
        )
        self.points_between_nodes = require_int(
            "peak_heat_rate.points_between_nodes", points_between_nodes, 0, 20
        )

    def expression(self, context):
        heating = context.heating_model(self.heating_model)
        planet, vehicle = context.planet, context.vehicle

        def heat_rate(state, controls):
            return stagnation_heat_rate(heating, state, controls, vehicle, planet, xp=PYOMO)

        return context.peak(
            heat_rate, scale=self.scale, points_between_nodes=self.points_between_nodes
        )
