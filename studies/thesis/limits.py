"""The report's sections on the limited steps: the thesis' printed limits run for reference,
the lowest enforceable limit (the adaptive search and why it stops), and Step 7 by
continuation against cold starts. Prose in ``templates/limits.md``.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from hgvmodel_studies.markdown import counts, fmt, lines, markdown_table

from .definition import HEATING_MODELS as MODELS
from .definition import LIMIT_SEARCH_MAX_ITERATIONS, STEP3, THESIS_SERIES
from .differences import lowest_printed_limit_kW_m2
from .evidence import DROP_FLIGHT_PATH_ANGLES_DEG
from .figures import FIGURE
from .prose import render
from .results import label, result_table, step_row, steps_table

NAN = math.nan
PRINTED_LIMITS_FORMATS = {
    "limit [kW/m²]": ".5g",
    "our peak [kW/m²]": ".5g",
    "peak / limit": ".3f",
    "range − Step 3 [km]": ".2e",
}
LOWEST_LIMIT_FORMATS = {
    "lowest limit [kW/m²]": ".5g",
    "closest failure [kW/m²]": ".5g",
    "bracket width": ".2%",
    "range [km]": ".2f",
    "time [s]": ".1f",
    "heat load [MJ/m²]": ".4g",
    "V0 [km/s]": ".4f",
    "drop floor [kW/m²]": ".4g",
    "min-max [kW/m²]": ".5g",
    "search / min-max − 1": ".2%",
}
COLD_START_COLUMNS = [
    "model",
    "start",
    "converged",
    "status",
    "iterations",
    "wall_time_s",
    "euclidean_range_km",
    "steps",
]


def _render(block: str, **facts) -> str:
    return render("limits", block, **facts)


def _printed_limit_rows(result, rows: pd.DataFrame) -> list[dict]:
    row3 = step_row(result, STEP3)
    table = []
    for _, row in rows.iterrows():
        model = row["branch"] or row["heating_model"]
        peak = row.get(f"peak_heat_rate_{model}_kW_m2", NAN)
        table.append(
            {
                "step": int(row["number"]),
                "model": label(model),
                "status": row["status"],
                "limit [kW/m²]": row["heat_limit_kW_m2"],
                "our peak [kW/m²]": peak,
                "peak / limit": peak / row["heat_limit_kW_m2"],
                "range − Step 3 [km]": row["euclidean_range_km"] - row3["euclidean_range_km"]
                if row3 is not None
                else NAN,
            }
        )
    return table


def printed_limits_section(result, facts) -> str:
    """The thesis' printed limits run as a second series (inactive for us, if they are)."""
    summary = steps_table(result)
    rows = summary[summary["series"] == THESIS_SERIES]
    parts = [_render("printed_heading"), ""]
    if rows.empty:
        return lines(*parts, _render("printed_not_run"), "")
    table = pd.DataFrame(_printed_limit_rows(result, rows))
    parts.append(markdown_table(table, PRINTED_LIMITS_FORMATS))
    if "peaks" in facts:
        lowest, largest = lowest_printed_limit_kW_m2(), max(facts["peaks"].values())
        peaks = ", ".join(f"{label(m)} {facts['peaks'][m]:.5g}" for m in MODELS)
        text = _render(
            "printed_inactive", peaks=peaks, lowest=lowest, largest_fraction=largest / lowest
        )
        parts += ["", text, ""]
    return lines(*parts)


def _lowest_limit_row(model: str, trials: pd.DataFrame, floor: dict) -> dict:
    """One model's row of the lowest-limit table: its lowest converged limit, the closest
    failure below it, the failures' statuses and the drop floor."""
    mine = trials[trials["heating_model"] == model]
    accepted = mine[mine["accepted"].astype(bool)]
    if accepted.empty:
        return {"model": label(model), "trials": len(mine), "lowest limit [kW/m²]": NAN}
    best = accepted.sort_values("heat_limit_kW_m2").iloc[0]
    failed = mine[
        ~mine["accepted"].astype(bool) & (mine["heat_limit_kW_m2"] < best["heat_limit_kW_m2"])
    ]
    closest = failed["heat_limit_kW_m2"].max() if len(failed) else NAN
    statuses = counts(failed["status"])
    return {
        "model": label(model),
        "trials": len(mine),
        "converged": len(accepted),
        "lowest limit [kW/m²]": float(best["heat_limit_kW_m2"]),
        "closest failure [kW/m²]": closest,
        "bracket width": (best["heat_limit_kW_m2"] - closest) / best["heat_limit_kW_m2"]
        if np.isfinite(closest)
        else NAN,
        "failures below": statuses or "–",
        "range [km]": float(best["euclidean_range_km"]),
        "time [s]": float(best["flight_time_s"]),
        "heat load [MJ/m²]": float(best.get(f"heat_load_{model}_MJ_m2", NAN)),
        "V0 [km/s]": float(best["initial_speed_km_s"]),
        "drop floor [kW/m²]": floor.get("floor_kW_m2", NAN),
    }


def _angles(degrees) -> str:
    """``0°, −30°, −60° or −90°``."""
    shown = [f"{a:.0f}°".replace("-", "−") for a in degrees]
    return ", ".join(shown[:-1]) + " or " + shown[-1]


def _why_it_stops(facts, lowest: dict[str, float]) -> str:
    """The paragraph comparing the lowest limits with the plain drop's heating."""
    floors = facts["floors"]
    slowest = ", ".join(
        _render("lowest_slowest_start", model=label(m), speed_m_s=floors[m]["v_min_m_s"])
        for m in MODELS
    )
    reached = ", ".join(
        _render(
            "lowest_floor",
            model=label(m),
            floor_kW_m2=floors[m]["floor_kW_m2"],
            from_limit=floors[m]["floor_kW_m2"] / lowest[m] - 1,
        )
        for m in MODELS
        if m in lowest
    )
    peak_speed = floors["chapman"]["peak_speed_m_s"]
    return _render(
        "lowest_why",
        start_altitude_km=fmt(facts["step3_h0_km"], ".0f"),
        lower_bound_kW_m2=fmt(facts["q_min_kW_m2"], "g"),
        slowest_starts=slowest,
        angles=_angles(DROP_FLIGHT_PATH_ANGLES_DEG),
        floors=reached,
        peak_speed_m_s=peak_speed,
        galman_ratio=facts["galman_coefficient"] * peak_speed**0.2,
    )


def _direct_comparison_text(result, direct: dict[str, float], lowest: dict[str, float]) -> str:
    table, trials = (
        result_table(result, "lowest_limit_direct"),
        result_table(result, "limit_search"),
    )
    from hgvmodel.continuation.limit_search import LimitSearch

    return _direct_comparison(
        direct,
        lowest,
        iterations=int(table["iterations"].sum()),
        wall_time_s=float(table["wall_time_s"].sum()),
        trials=len(trials),
        converged=int(trials["accepted"].astype(bool).sum()),
        resolution=LimitSearch().resolution,
    )


def _direct_optima(result) -> dict[str, float]:
    """Each model's min-max optimum [kW/m^2] (converged solves only)."""
    table = result_table(result, "lowest_limit_direct")
    if table is None:
        return {}
    return {
        row["heating_model"]: float(row["peak_heat_rate_kW_m2"])
        for _, row in table.iterrows()
        if np.isfinite(row["peak_heat_rate_kW_m2"])
    }


def _direct_comparison(direct: dict[str, float], lowest: dict[str, float], **solves) -> str:
    """The paragraph putting the min-max optima beside the search's lowest limits."""
    differences = ", ".join(
        f"{label(m)} {lowest[m] / direct[m] - 1:+.2%}"
        for m in MODELS
        if m in lowest and m in direct
    )
    return _render(
        "lowest_direct",
        **solves,
        optima=", ".join(f"{label(m)} {direct[m]:.5g} kW/m²" for m in MODELS if m in direct),
        differences=differences or "– (no model has both)",
    )


def lowest_limit_section(result, facts) -> str:
    """The adaptive search for the lowest enforceable limit, its results and its floor."""
    from hgvmodel.continuation.limit_search import LimitSearch

    settings = LimitSearch()
    trials = result_table(result, "limit_search")
    parts = [_render("lowest_heading"), ""]
    if trials is None:
        return lines(*parts, _render("lowest_not_run"), "")
    method = _render(
        "lowest_method",
        initial_step=settings.initial_step,
        growth=settings.growth,
        max_step=settings.max_step,
        resolution=settings.resolution,
        max_solves=settings.max_solves,
        max_iterations=LIMIT_SEARCH_MAX_ITERATIONS,
    )
    floors = facts.get("floors", {})
    rows = [_lowest_limit_row(m, trials, floors.get(m, {})) for m in MODELS]
    lowest = {
        m: r["lowest limit [kW/m²]"]
        for m, r in zip(MODELS, rows, strict=True)
        if np.isfinite(r["lowest limit [kW/m²]"])
    }
    direct = _direct_optima(result)
    for model, row in zip(MODELS, rows, strict=True):
        row["min-max [kW/m²]"] = direct.get(model, NAN)
        row["search / min-max − 1"] = row["lowest limit [kW/m²]"] / direct.get(model, NAN) - 1
    parts += [method, "", markdown_table(pd.DataFrame(rows), LOWEST_LIMIT_FORMATS)]
    if direct:
        parts += ["", _direct_comparison_text(result, direct, lowest)]
    if "floors" in facts:
        parts += ["", _why_it_stops(facts, lowest), ""]
    return lines(*parts, _render("lowest_figure", figure=FIGURE["frontier"]), "")


def cold_start_section(result) -> str:
    """Step 7's problem along the continuation chain and from cold starts."""
    table = result_table(result, "cold_start")
    parts = [_render("cold_start_heading"), ""]
    if table is None:
        return lines(*parts, _render("cold_start_not_run"), "")
    shown = table.assign(model=table["heating_model"].map(label))[COLD_START_COLUMNS]
    text = _render(
        "cold_start",
        table=markdown_table(
            shown,
            {"wall_time_s": ".2f", "euclidean_range_km": ".3f"},
            {"wall_time_s": "wall time [s]", "euclidean_range_km": "range [km]"},
        ),
    )
    return lines(*parts, text, "")
