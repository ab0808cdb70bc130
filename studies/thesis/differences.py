"""The report's section "Why our numbers differ from the thesis": the facts of
:func:`.evidence.evidence` set beside the thesis' (:mod:`.reference`) in the prose of
``templates/differences.md``, one function per subsection.

Each function returns the subsection's lines (a rendered block may span several); the section
is their join.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from hgvmodel_studies.markdown import e_notation, fmt, markdown_table

from .definition import HEATING_MODELS as MODELS
from .prose import render
from .reference import (
    STEP7_CHAPMAN_PEAK_STATE,
    THESIS_LIMITS_W_M2,
    THESIS_STATES,
    THESIS_STEP3_FLIGHT_TIME_S,
    THESIS_STEP3_PEAKS_TEXT,
    THESIS_STEP3_RANGE_KM,
    THESIS_STEP4_CHAPMAN_PEAK_TEXT_KW_M2,
    THESIS_TABLE8,
    THESIS_TABLE9,
    V2RHO_PEAK_STATE,
)
from .results import label

NAN = math.nan
#: A solved V0 within this of the t = 0 prediction counts as limited at t = 0 [km/s].
V0_AT_START_KM_S = 1e-4
STATES_FORMATS = {
    "ρ thesis [kg/m³]": ".3g",
    "ρ Eq. 24 [kg/m³]": ".3g",
    "Chapman thesis [kW/m²]": ".4g",
    "Chapman Eq. 36 [kW/m²]": ".4g",
    "drag decel. D/m [m/s²]": ".4g",
    "D/m [g0]": ".0f",
    "V/(D/m) [s]": ".2f",
}
CHECKS_FORMATS = {
    "limit [kW/m²]": ".6g",
    "V0 [km/s]": ".5f",
    "V0 if peak at t=0 [km/s]": ".5f",
    "peak at t [s]": ".3g",
}


def _render(block: str, **facts) -> str:
    return render("differences", block, **facts)


def lowest_printed_limit_kW_m2() -> float:
    """The lowest of the thesis' printed limits (Steps 4-7, every model) [kW/m^2]."""
    return min(v for values in THESIS_LIMITS_W_M2.values() for v in values) / 1e3


def _worst_relative(table: pd.DataFrame, reference: str, value: str) -> float:
    ratio = (table[value] / table[reference] - 1.0).abs()
    return float(ratio.max()) if ratio.notna().any() else NAN


def _range(f) -> list[str]:
    """1. The HARV range of Step 3, and what would give the thesis' range."""
    thesis = {"thesis_range_km": THESIS_STEP3_RANGE_KM, "thesis_time_s": THESIS_STEP3_FLIGHT_TIME_S}
    lines = [
        _render(
            "range",
            **f,
            **thesis,
            supercircular_s=fmt(f["step3_supercircular_s"], ".1f"),
            final_speed_m_s=f["final_speed_km_s"] * 1e3,
        )
    ]
    factor = f.get("mass_factor_for_thesis_range", NAN)
    if np.isfinite(factor):
        climbs = f["mass_factor_max_altitude_km"] > f["altitude_bound_km"] + 1e-3
        lines.append(
            _render(
                "range_sensitivity",
                **f,
                **thesis,
                mass_factor=factor,
                heavier_ballistic_coefficient=factor * f["ballistic_coefficient_kg_m2"],
                heavier_mass_kg=factor * f["mass_kg"],
                ceiling_note=" " + _render("above_ceiling") if climbs else "",
            )
        )
    lines += [_render("range_mean_speed", **f, **thesis), ""]
    return lines


def _states(f) -> list[str]:
    """2. The thesis' states through our equations."""
    states = f["thesis_states"]
    density = _worst_relative(states, "ρ thesis [kg/m³]", "ρ Eq. 24 [kg/m³]")
    chapman = _worst_relative(states, "Chapman thesis [kW/m²]", "Chapman Eq. 36 [kW/m²]")
    text = _render(
        "states",
        table=markdown_table(states, STATES_FORMATS),
        density_agreement=fmt(density, ".0%"),
        chapman_agreement=fmt(chapman, ".0%"),
    )
    return [text, ""]


def _peak(f) -> list[str]:
    """3. Where our Step-3 heat peak sits, and what the thesis' peak would need."""
    dlnq = f["dlnq_density_per_s"] + f["dlnq_speed_per_s"]
    needed = "; at ".join(
        _render("density_needed", speed_km_s=v, density=rho, altitude_km=h)
        for v, (rho, h) in f["thesis_peak_needs_density"].items()
    )
    v2rho = THESIS_STATES[V2RHO_PEAK_STATE]
    text = _render(
        "peak",
        **f,
        thesis_table8_peak=e_notation(THESIS_TABLE8["chapman"]["peak_heat_rate_kW_m2"][0]),
        dlnq_per_s=dlnq,
        dlnq_meaning=_render("heat_rate_falls" if dlnq < 0 else "heat_rate_rises"),
        thesis_v2rho_speed_km_s=v2rho["speed_km_s"],
        thesis_v2rho_altitude_km=v2rho["altitude_km"],
        thesis_peak_chapman=THESIS_STEP3_PEAKS_TEXT["chapman"],
        densities_needed=needed,
    )
    return [text, ""]


def _printed_limits(f) -> list[str]:
    """4. Why the thesis' printed limits are inactive for us, and our inactive Step 4."""
    peaks = f["peaks"]
    largest, lowest = max(peaks.values()), lowest_printed_limit_kW_m2()
    lines = [
        _render(
            "printed_limits",
            largest=largest,
            largest_fraction=largest / lowest,
            lowest=lowest,
            chapman_ratio=THESIS_STEP3_PEAKS_TEXT["chapman"] / peaks["chapman"],
        ),
        "",
    ]
    if f.get("step4_inactive"):
        differences = "; ".join(
            _render("step4_difference", model=label(m), range_km=d_range, peak_kW_m2=d_peak)
            for m, (d_range, d_peak) in f["step4_inactive"].items()
        )
        lines += [
            _render(
                "step4_inactive",
                models=" and ".join(label(m) for m in f["step4_inactive"]),
                differences=differences,
                thesis_step4_peak=e_notation(THESIS_STEP4_CHAPMAN_PEAK_TEXT_KW_M2),
                thesis_step3_peak=e_notation(THESIS_STEP3_PEAKS_TEXT["chapman"]),
            ),
            "",
        ]
    return lines


def _initial_speed(f) -> list[str]:
    """5. Our limits act on the initial speed (only with active limited solutions)."""
    checks = f["initial_speed_checks"]
    if not len(checks):
        return []
    steps = checks[checks["source"].str.startswith("step")]
    error = (checks["V0 [km/s]"] - checks["V0 if peak at t=0 [km/s]"]).abs()
    at_start = error < V0_AT_START_KM_S
    holds_to = []
    for model in MODELS:
        mine = checks[(checks["model"] == label(model)) & at_start]
        if len(mine):
            limit = mine["limit [kW/m²]"].min()
            holds_to.append(_render("holds_to", model=label(model), limit_kW_m2=limit))
    steps_at_start = int(at_start[steps.index].sum())
    thesis_peak = THESIS_STATES[STEP7_CHAPMAN_PEAK_STATE]
    text = _render(
        "initial_speed",
        tolerance=e_notation(V0_AT_START_KM_S),
        steps_at_start=steps_at_start,
        steps=len(steps),
        latest_peak_s=fmt(steps["peak at t [s]"].max(), ".3g"),
        trials_at_start=int(at_start.sum()) - steps_at_start,
        trials=len(checks) - len(steps),
        holds_to=", ".join(holds_to),
        thesis_peak_altitude_km=thesis_peak["altitude_km"],
        thesis_peak_speed_km_s=thesis_peak["speed_km_s"],
        table=markdown_table(steps, CHECKS_FORMATS),
    )
    return [text, ""]


def _printing_slips() -> dict[str, str]:
    """The thesis' Step-3 peaks of its text, and the rates of Table 9 that are no limit of
    Table 8 and vice versa."""
    table8 = {
        q
        for values in THESIS_TABLE8.values()
        for q in values["heat_limit_kW_m2"]
        if math.isfinite(q)
    }
    table9 = {q for q, _, _ in THESIS_TABLE9}
    return {
        "step3_peaks_text": ", ".join(e_notation(THESIS_STEP3_PEAKS_TEXT[m]) for m in MODELS),
        "table9_only": ", ".join(e_notation(q) for q in sorted(table9 - table8)),
        "table8_only": ", ".join(e_notation(q) for q in sorted(table8 - table9)),
    }


def _galman(f) -> list[str]:
    """6. Galman vs Chapman under Eq. 38 as printed, and two printing slips."""
    (speed_low, ratio_low), (speed_high, ratio_high) = f["galman_ratio_at"].items()
    text = _render(
        "galman",
        **f,
        **_printing_slips(),
        ratio_low=ratio_low,
        ratio_high=ratio_high,
        speed_low_km_s=speed_low / 1e3,
        speed_high_km_s=speed_high / 1e3,
    )
    return [text, ""]


def differences_section(facts) -> str:
    """The section, from :func:`.evidence.evidence`'s facts (a stub if Step 3 did not
    converge)."""
    lines = [_render("heading"), ""]
    if "step3_range_km" not in facts:
        return "\n".join([*lines, _render("no_step3"), ""])
    for subsection in (_range, _states, _peak, _printed_limits, _initial_speed, _galman):
        lines += subsection(facts)
    return "\n".join(lines)
