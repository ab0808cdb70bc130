"""Derived heating outputs: collocation quadrature of the heat load, faulty heating plugins."""

from __future__ import annotations

import numpy as np
import pytest

from hgvmodel import errors, registry
from hgvmodel.analysis.results import heat_rates, trajectory_frame
from hgvmodel.physics.planet import EARTH_THESIS
from hgvmodel.physics.vehicle import HARV
from hgvmodel.plugin_api import HeatingModel
from hgvmodel.trajectory import Trajectory
from hgvmodel.transcription.collocation import cumulative_integral, element_quadrature

RADAU_3 = np.array([(4 - 6**0.5) / 10, (4 + 6**0.5) / 10, 1.0])  # Radau IIA nodes


def radau_mesh(elements: int) -> tuple[np.ndarray, np.ndarray]:
    edges = np.linspace(0.0, 1.0, elements + 1)
    points = [0.0] + [
        a + (b - a) * c for a, b in zip(edges[:-1], edges[1:], strict=True) for c in RADAU_3
    ]
    return np.array(points), edges


def test_radau_quadrature_is_exact_to_degree_4():
    tau, edges = radau_mesh(5)
    weights = element_quadrature(tau, edges, "LAGRANGE-RADAU")
    for degree in range(5):
        assert np.dot(weights, tau**degree) == pytest.approx(1.0 / (degree + 1), rel=1e-12)
    assert np.dot(weights, tau**6) != pytest.approx(1.0 / 7, rel=1e-12)  # not beyond


def test_cumulative_heat_load_matches_the_analytic_integral_at_element_ends():
    tau, edges = radau_mesh(8)
    time = tau * 300.0
    rate = 1.0e6 * (1 + np.sin(time / 50.0))  # W/m^2
    load = cumulative_integral(time, rate, edges, "LAGRANGE-RADAU")
    exact = 1.0e6 * (time + 50.0 * (1 - np.cos(time / 50.0)))
    at_edges = np.searchsorted(tau, edges - 1e-12)
    # 3-point Radau on 37.5 s elements of a 50 s sine: measured error <= 2.3e-6 relative
    np.testing.assert_allclose(load[at_edges], exact[at_edges], rtol=1e-5)
    assert np.all(np.diff(load) >= 0)


class NegativeHeating(HeatingModel):
    description = "test fixture: a 'hot wall' heat rate, negative at low speed"

    def heat_rate(self, density, speed, nose_radius, *, angle_of_attack=0.0, xp=None):
        return speed - 6500.0


class NanHeating(HeatingModel):
    description = "test fixture that returns NaN"

    def heat_rate(self, density, speed, nose_radius, *, angle_of_attack=0.0, xp=None):
        return speed * float("nan")


def _two_node_trajectory() -> Trajectory:
    return Trajectory(
        time=np.array([0.0, 1.0]),
        states={
            "altitude": np.array([6e4, 5e4]),
            "longitude": np.zeros(2),
            "latitude": np.zeros(2),
            "speed": np.array([7e3, 6e3]),
            "flight_path_angle": np.zeros(2),
            "heading": np.zeros(2),
        },
        controls={},
    )


def test_a_negative_heat_rate_is_tabulated_with_no_equilibrium_temperature():
    """A hot-wall model may give heat back to the gas (q < 0): kept, T_w undefined there."""
    registry.heating.register("negative_fixture", NegativeHeating, distribution="tests")
    try:
        frame = trajectory_frame(_two_node_trajectory(), HARV, EARTH_THESIS)
        np.testing.assert_allclose(frame["heat_rate_negative_fixture_kW_m2"], [0.5, -0.5])
        temperature = frame["wall_temperature_negative_fixture_K"].to_numpy()
        assert temperature[0] == pytest.approx((500.0 / (5.67e-8 * 0.8)) ** 0.25)
        assert np.isnan(temperature[1])
    finally:
        registry.heating.unregister("negative_fixture")


def test_a_nan_heat_rate_is_skipped_with_a_warning_unless_the_model_is_required():
    """A plugin only tabulated never fails the tables (skipped, warning naming it); one the
    problem uses (``required``) is an error naming it."""
    registry.heating.register("nan_fixture", NanHeating, distribution="tests")
    try:
        with pytest.warns(errors.PluginWarning, match="nan_fixture.*must be finite"):
            rates = heat_rates(_two_node_trajectory(), HARV, EARTH_THESIS)
        assert "nan_fixture" not in rates and "chapman" in rates
        with pytest.raises(errors.PluginError, match="nan_fixture.*must be finite"):
            heat_rates(_two_node_trajectory(), HARV, EARTH_THESIS, required=("nan_fixture",))
    finally:
        registry.heating.unregister("nan_fixture")


class RaisingHeating(HeatingModel):
    def heat_rate(self, density, speed, nose_radius, *, angle_of_attack=0.0, xp=None):
        raise RuntimeError("broken coefficient table")


class StringHeating(HeatingModel):
    def heat_rate(self, density, speed, nose_radius, *, angle_of_attack=0.0, xp=None):
        return "hot"


@pytest.mark.parametrize(
    "plugin, message", [(RaisingHeating, "broken"), (StringHeating, "non-numeric")]
)
def test_a_raising_or_non_numeric_plugin_does_not_break_the_tables(plugin, message):
    registry.heating.register("faulty_fixture", plugin, distribution="tests")
    try:
        with pytest.warns(errors.PluginWarning, match=f"faulty_fixture.*{message}"):
            frame = trajectory_frame(_two_node_trajectory(), HARV, EARTH_THESIS)
        assert "heat_rate_chapman_kW_m2" in frame
        assert not any("faulty_fixture" in column for column in frame.columns)
    finally:
        registry.heating.unregister("faulty_fixture")
