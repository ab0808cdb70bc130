"""The report's Tables 8 and 9: ours beside the thesis' (:mod:`.reference`), as data frames
and as the markdown of ``tables/table8.md`` and ``tables/table9.md``."""

from __future__ import annotations

import math

import pandas as pd
from hgvmodel_studies.markdown import markdown_table

from .definition import DERIVED, STEP3, derived_name
from .definition import HEATING_MODELS as MODELS
from .prose import render
from .reference import THESIS_TABLE8, THESIS_TABLE9
from .results import label, step_row, steps_table

NAN = math.nan

TABLE8_FORMATS = {
    "limit ours [kW/m²]": ".6g",
    "limit thesis [kW/m²]": ".5g",
    "peak ours [kW/m²]": ".6g",
    "peak thesis [kW/m²]": ".5g",
    "range ours [km]": ".2f",
    "range thesis [km]": ".0f",
    "time ours [s]": ".2f",
    "time thesis [s]": ".0f",
    "heat load ours [MJ/m²]": ".2f",
    "V0 ours [km/s]": ".4f",
}
TABLE9_OURS_FORMATS = {"heat rate [kW/m²]": ".5g", "T [K]": ".0f", "T [°C]": ".0f"}
TABLE9_THESIS_FORMATS = {
    "heat rate [kW/m²]": ".4g",
    "T thesis [K]": ".0f",
    "T thesis [°C]": ".0f",
    "T Eq. 22 [K]": ".1f",
}


def _ours(row, number: int, model: str) -> dict:
    """Our Table-8 values of one step (empty if it has no trajectory)."""
    if row is None:
        return {}
    return {
        "limit": NAN if number == 3 else row["heat_limit_kW_m2"],
        "peak": row.get(f"peak_heat_rate_{model}_kW_m2", NAN),
        "range": row["euclidean_range_km"],
        "time": row["flight_time_s"],
        "load": row.get(f"heat_load_{model}_MJ_m2", NAN),
        "v0": row.get("initial_speed_km_s", NAN),
    }


def _table8_row(result, model: str, column: int, number: int) -> dict:
    """Table 8's row of ``model`` at step ``number`` (the thesis' ``column``, 0 = Step 3)."""
    thesis = THESIS_TABLE8[model]
    name = STEP3 if number == 3 else derived_name(model, number)
    summary = steps_table(result)
    found = summary[summary["name"] == name]
    ours = _ours(step_row(result, name), number, model)
    return {
        "model": label(model),
        "step": number,
        "status": found.iloc[0]["status"] if len(found) else "not run",
        "limit ours [kW/m²]": ours.get("limit", NAN),
        "limit thesis [kW/m²]": thesis["heat_limit_kW_m2"][column],
        "peak ours [kW/m²]": ours.get("peak", NAN),
        "peak thesis [kW/m²]": thesis["peak_heat_rate_kW_m2"][column],
        "range ours [km]": ours.get("range", NAN),
        "range thesis [km]": float(thesis["euclidean_range_km"][column]),
        "time ours [s]": ours.get("time", NAN),
        "time thesis [s]": float(thesis["flight_time_s"][column]),
        "heat load ours [MJ/m²]": ours.get("load", NAN),
        "V0 ours [km/s]": ours.get("v0", NAN),
    }


def table8_comparison(result) -> pd.DataFrame:
    """Our Table 8 (derived series) beside the thesis' (THESIS_TABLE8), Steps 3-7 per model."""
    return pd.DataFrame(
        [
            _table8_row(result, model, column, number)
            for model in MODELS
            for column, number in enumerate((3, 4, 5, 6, 7))
        ]
    )


def table9_comparison(result) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(ours, thesis): Eq. 22 temperatures of our derived limits, and the thesis' Table 9 with
    Eq. 22 recomputed beside its printed temperatures."""
    from hgvmodel.physics.thermal import radiative_equilibrium_temperature

    summary = steps_table(result)
    derived = summary[(summary["series"] == DERIVED) & summary["heat_limit_kW_m2"].notna()]
    rows = []
    for q, group in derived.groupby("heat_limit_kW_m2", sort=False):
        temperature = float(radiative_equilibrium_temperature(float(q) * 1e3))
        users = ", ".join(
            f"Step {int(r['number'])} {label(r['branch'] or r['heating_model'])}"
            for _, r in group.iterrows()
        )
        rows.append(
            {
                "heat rate [kW/m²]": float(q),
                "limit of": users,
                "T [K]": temperature,
                "T [°C]": temperature - 273.15,
            }
        )
    ours = pd.DataFrame(rows, columns=["heat rate [kW/m²]", "limit of", "T [K]", "T [°C]"])
    ours = ours.sort_values("heat rate [kW/m²]", ascending=False).reset_index(drop=True)
    theirs = pd.DataFrame(
        [
            {
                "heat rate [kW/m²]": q,
                "T thesis [K]": float(t),
                "T thesis [°C]": float(c),
                "T Eq. 22 [K]": float(radiative_equilibrium_temperature(q * 1e3)),
            }
            for q, t, c in THESIS_TABLE9
        ]
    )
    return ours, theirs


def table8_markdown(result) -> str:
    """Table 8, ours beside the thesis', as a markdown table (ends with a newline)."""
    return markdown_table(table8_comparison(result), TABLE8_FORMATS)


def table9_markdown(result) -> str:
    """Table 9 in markdown: our limits' temperatures, then the thesis' with Eq. 22 recomputed
    (ends with a newline)."""
    from hgvmodel.physics.thermal import THESIS_EMISSIVITY

    ours, theirs = table9_comparison(result)
    return render(
        "tables",
        "table9",
        emissivity=THESIS_EMISSIVITY,
        ours=markdown_table(ours, TABLE9_OURS_FORMATS),
        theirs=markdown_table(theirs, TABLE9_THESIS_FORMATS),
    )
