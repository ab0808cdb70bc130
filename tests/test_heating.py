"""Heating plugins (Eq. 21, 35-38) at hand-computed values, their ratios, their evaluation on
NumPy arrays and inside Pyomo, and the radiative-equilibrium temperature (Eq. 22, Table 9).

The plugins are reached through the registry, exactly as the transcription reaches them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hgvmodel_studies.thesis import reference

from hgvmodel import registry
from hgvmodel.physics.mathns import PYOMO
from hgvmodel.physics.thermal import STEFAN_BOLTZMANN_W_M2_K4, radiative_equilibrium_temperature

# Round inputs that make the hand arithmetic short: rho / Rn = 0.01, sqrt = 0.1, V^3 = 6.4e10.
RHO_KG_M3 = 3.0e-4
SPEED_M_S = 4000.0
NOSE_RADIUS_M = 0.03  # the HARV's

# Hand-computed heat rates [W/m^2] at (RHO, SPEED, NOSE_RADIUS)
HAND_HEAT_RATES = {
    # 1.63e-4 * 0.1 * 6.4e10
    "chapman": 1.0432e6,
    # 1.7415e-4 * 0.1 * 6.4e10
    "sutton_graves": 1.11456e6,
    # 11.35377 * 0.06^-0.5 * 3.18 * sqrt(3e-4) * 4000^3.2 * 1e-9 kW/m^2
    # = 46.3515 * 0.0550792 * 336.196 = 858.310 kW/m^2   (4000^3.2 = 6.4e10 * 5.25306)
    "galman": 8.58310e5,
    # 9.4369e-5 / sqrt(0.03) * sqrt(3e-4) * 4000^3.05 = 9.4369e-6 * 6.4e10 * 4000^0.05
    # = 6.03962e5 * 1.51391 = 9.14350e5
    "scott": 9.14350e5,
}


@pytest.mark.parametrize("name", sorted(HAND_HEAT_RATES))
def test_heat_rate_at_hand_computed_value(name):
    model = registry.heating.create(name)
    rate = model.heat_rate(RHO_KG_M3, SPEED_M_S, NOSE_RADIUS_M)
    assert rate == pytest.approx(HAND_HEAT_RATES[name], rel=1e-5)


def test_printed_formulas_at_another_point():
    # HARV at 31 km and 5 km/s (thesis §4, Fig. 38 discussion), formulas typed from Eq. 36-38
    rho = 1.225 * math.exp(-0.14 * 31.0)
    speed, nose = 5000.0, 0.03
    expected = {
        "chapman": 1.63e-4 * (rho / nose) ** 0.5 * speed**3,
        "sutton_graves": 1.7415e-4 * (rho / nose) ** 0.5 * speed**3,
        "galman": 1e3 * 11.35377 * (2 * nose) ** -0.5 * 3.18 * rho**0.5 * speed**3.2 * 1e-9,
    }
    for name, value in expected.items():
        rate = registry.heating.create(name).heat_rate(rho, speed, nose)
        assert rate == pytest.approx(value, rel=1e-13), name


@pytest.mark.parametrize("speed", [500.0, 2000.0, 4000.0, 6500.0, 8000.0])
def test_galman_over_chapman_is_0_1566_v_to_the_0_2(speed):
    galman = registry.heating.create("galman").heat_rate(RHO_KG_M3, speed, NOSE_RADIUS_M)
    chapman = registry.heating.create("chapman").heat_rate(RHO_KG_M3, speed, NOSE_RADIUS_M)
    # exact coefficient: 11.35377 * 3.18 * 1e-9 [kW] * 1e3 [W/kW] / (sqrt(2) * 1.63e-4)
    coefficient = 11.35377 * 3.18 * 1e-6 / (math.sqrt(2.0) * 1.63e-4)
    assert coefficient == pytest.approx(0.1566, rel=2e-4)
    assert galman / chapman == pytest.approx(coefficient * speed**0.2, rel=1e-12)
    assert galman / chapman == pytest.approx(0.1566 * speed**0.2, rel=2e-4)
    # below Table 8's 0.97 everywhere up to 8 km/s (0.94511 at 8 km/s)
    assert galman / chapman < 0.9452


@pytest.mark.parametrize("speed", [1000.0, 5000.0])
@pytest.mark.parametrize("rho", [1e-5, 1e-2])
def test_sutton_graves_over_chapman(speed, rho):
    sutton = registry.heating.create("sutton_graves").heat_rate(rho, speed, NOSE_RADIUS_M)
    chapman = registry.heating.create("chapman").heat_rate(rho, speed, NOSE_RADIUS_M)
    assert sutton / chapman == pytest.approx(1.7415 / 1.63, rel=1e-13)


def test_chapman_hot_wall_factor():
    # Eq. 35 with h_inf = V^2 / 2 = 8e6 J/kg at 4 km/s; h_w = 2e6 J/kg -> factor 1 - 1/4
    cold = registry.heating.create("chapman")
    hot = registry.heating.create("chapman", wall_enthalpy_J_kg=2.0e6)
    assert hot.heat_rate(RHO_KG_M3, SPEED_M_S, NOSE_RADIUS_M) == pytest.approx(
        0.75 * 1.0432e6, rel=1e-13
    )
    assert cold.heat_rate(RHO_KG_M3, SPEED_M_S, NOSE_RADIUS_M) == pytest.approx(1.0432e6)
    # and it depends on speed: at 2 km/s, h_inf = 2e6, so the hot wall gets no heat
    assert hot.heat_rate(RHO_KG_M3, 2000.0, NOSE_RADIUS_M) == pytest.approx(0.0, abs=1e-6)


def test_chapman_general_form_exponents():
    model = registry.heating.create(
        "chapman", coefficient=2.0e-4, density_exponent=0.4, speed_exponent=3.1
    )
    expected = 2.0e-4 / NOSE_RADIUS_M**0.5 * RHO_KG_M3**0.4 * SPEED_M_S**3.1
    assert model.heat_rate(RHO_KG_M3, SPEED_M_S, NOSE_RADIUS_M) == pytest.approx(expected)


HEATING_CASES = [
    ("chapman", {}),
    ("chapman", {"wall_enthalpy_J_kg": 1.0e6}),
    ("sutton_graves", {}),
    ("galman", {}),
    ("scott", {}),
]


@pytest.mark.parametrize(("name", "options"), HEATING_CASES)
def test_numpy_arrays_match_scalar_evaluation(name, options):
    model = registry.heating.create(name, **options)
    densities = np.array([1e-5, 3e-4, 1e-2, 0.1])
    speeds = np.array([1500.0, 4000.0, 6000.0, 7900.0])
    rates = model.heat_rate(densities, speeds, NOSE_RADIUS_M)
    assert isinstance(rates, np.ndarray) and rates.shape == (4,)
    for index in range(4):
        scalar = model.heat_rate(float(densities[index]), float(speeds[index]), NOSE_RADIUS_M)
        assert rates[index] == pytest.approx(scalar, rel=1e-14)


@pytest.mark.parametrize(("name", "options"), HEATING_CASES)
def test_pyomo_expression_matches_numpy(name, options):
    pyo = pytest.importorskip("pyomo.environ")
    model = registry.heating.create(name, **options)
    block = pyo.ConcreteModel()
    block.rho = pyo.Var(initialize=RHO_KG_M3)
    block.speed = pyo.Var(initialize=SPEED_M_S)
    # as the transcription builds it: density from a Pyomo altitude, through xp=PYOMO
    block.altitude = pyo.Var(initialize=40.0e3)
    expression = model.heat_rate(block.rho, block.speed, NOSE_RADIUS_M, xp=PYOMO)
    assert not isinstance(expression, float)  # a real expression of the variables
    numpy_value = model.heat_rate(np.array([RHO_KG_M3]), np.array([SPEED_M_S]), NOSE_RADIUS_M)
    assert pyo.value(expression) == pytest.approx(float(numpy_value[0]), rel=1e-14)
    density = 1.225 * pyo.exp(-block.altitude / (1000.0 / 0.14))
    from_altitude = model.heat_rate(density, block.speed, NOSE_RADIUS_M, xp=PYOMO)
    rho_40km = 1.225 * math.exp(-5.6)
    assert pyo.value(from_altitude) == pytest.approx(
        model.heat_rate(rho_40km, SPEED_M_S, NOSE_RADIUS_M), rel=1e-13
    )
    # the expression follows the variables (it is not a frozen number)
    block.speed.set_value(2.0 * SPEED_M_S)
    assert pyo.value(expression) == pytest.approx(
        model.heat_rate(RHO_KG_M3, 2.0 * SPEED_M_S, NOSE_RADIUS_M), rel=1e-14
    )


# --- radiative-equilibrium temperature (Eq. 22) and Table 9 -----------------------------------

# Khan (2023) Table 9 as the thesis study types it in: heat rate [kW/m^2], T [K], T [deg C]
THESIS_TABLE_9 = list(reference.THESIS_TABLE9)


@pytest.mark.parametrize(("heat_rate_kw", "kelvin", "celsius"), THESIS_TABLE_9)
def test_table_9_reproduced_within_1_kelvin(heat_rate_kw, kelvin, celsius):
    temperature = radiative_equilibrium_temperature(heat_rate_kw * 1e3)
    assert abs(temperature - kelvin) < 1.0
    assert abs((temperature - 273.15) - celsius) < 1.0


def test_temperature_on_arrays_and_by_hand():
    rates_kw = np.array([row[0] for row in THESIS_TABLE_9])
    temperatures = radiative_equilibrium_temperature(rates_kw * 1e3)
    assert isinstance(temperatures, np.ndarray) and temperatures.shape == rates_kw.shape
    np.testing.assert_allclose(temperatures, [row[1] for row in THESIS_TABLE_9], atol=1.0)
    # 4 MW/m^2 (carbon-carbon limit, thesis §2.5): (4e6 / 4.536e-8)^0.25 = 3064.4 K
    assert radiative_equilibrium_temperature(4.0e6) == pytest.approx(3064.4, abs=0.1)
    assert radiative_equilibrium_temperature(0.0) == 0.0


def test_temperature_emissivity_and_constant():
    assert STEFAN_BOLTZMANN_W_M2_K4 == 5.67e-8
    # black body: sigma T^4 = q
    assert radiative_equilibrium_temperature(5.67e-8 * 1000.0**4, emissivity=1.0) == (
        pytest.approx(1000.0, rel=1e-14)
    )
    # lower emissivity -> hotter wall, by eps^-1/4
    ratio = radiative_equilibrium_temperature(1e6, emissivity=0.5) / (
        radiative_equilibrium_temperature(1e6, emissivity=1.0)
    )
    assert ratio == pytest.approx(2.0**0.25, rel=1e-14)


@pytest.mark.parametrize(
    ("heat_rate", "emissivity", "field"),
    [
        (-1.0, 0.8, "heat_rate_W_m2"),
        (float("nan"), 0.8, "heat_rate_W_m2"),
        (float("inf"), 0.8, "heat_rate_W_m2"),
        (np.array([1e6, -5.0]), 0.8, "heat_rate_W_m2"),
        ("hot", 0.8, "heat_rate_W_m2"),
        (1e6, 0.0, "emissivity"),
        (1e6, 1.2, "emissivity"),
        (1e6, -0.5, "emissivity"),
        (1e6, float("nan"), "emissivity"),
    ],
)
def test_temperature_rejects_bad_input(heat_rate, emissivity, field):
    with pytest.raises(ValueError, match=field) as caught:
        radiative_equilibrium_temperature(heat_rate, emissivity=emissivity)
    assert "allowed range" in str(caught.value)
