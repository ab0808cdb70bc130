"""The thesis study's analyses: Tables 8-9, the lowest enforceable limit (by the
continuation search and directly, as one min-max problem) and cold starts.

:func:`analyses` is the study's analysis (its tables are stored with the study's results and
loaded again on a rerun of the same steps); :func:`table8` and :func:`table9` are the
tables in the study's own units.
"""

from __future__ import annotations

import math
from dataclasses import replace

import pandas as pd

from hgvmodel.solver import SolverOptions

from .definition import (
    COLD_START_MAX_ITERATIONS,
    DERIVED,
    HEATING_MODELS,
    LIMIT_SEARCH_MAX_ITERATIONS,
    STEP3,
)
from .reference import THESIS_LIMITS_W_M2

#: Columns of the ``lowest_limits`` table (one row per model).
LOWEST_LIMIT_COLUMNS = [
    "heating_model",
    "heat_limit_kW_m2",
    "euclidean_range_km",
    "flight_time_s",
    "heat_load_MJ_m2",
    "initial_speed_km_s",
]


def _derived(summary):
    return summary[summary.get("series", "") == DERIVED]


def table8(result):
    """Table 8 analog: Steps 3-7 per model (flight time, limit, achieved peak, range, load)."""
    summary = result.summary
    step3 = summary[summary["name"] == STEP3].iloc[0]
    rows = []
    for model in HEATING_MODELS:
        chain = _derived(summary)
        chain = chain[chain["branch"] == model].sort_values("step")
        entries = [(3, step3, float("nan"))] + [
            (int(r["step"]), r, r["heat_limit_kW_m2"]) for _, r in chain.iterrows()
        ]
        for number, row, limit in entries:
            rows.append(
                {
                    "heating_model": model,
                    "step": number,
                    "status": row["status"],
                    "flight_time_s": row.get("flight_time_s"),
                    "heat_limit_kW_m2": limit,
                    "peak_heat_rate_kW_m2": row.get(f"peak_heat_rate_{model}_kW_m2"),
                    "euclidean_range_km": row.get("euclidean_range_km"),
                    "heat_load_MJ_m2": row.get(f"heat_load_{model}_MJ_m2"),
                    "initial_speed_km_s": row.get("initial_speed_km_s"),
                }
            )
    return pd.DataFrame(rows)


def table9(result):
    """Table 9 analog: radiative-equilibrium wall temperature (Eq. 22) of every limit used."""
    from hgvmodel.physics.thermal import radiative_equilibrium_temperature

    limits = sorted(set(_derived(result.summary)["heat_limit_kW_m2"].dropna()), reverse=True)
    thesis = sorted(
        {v / 1e3 for values in THESIS_LIMITS_W_M2.values() for v in values}, reverse=True
    )
    rows = [{"source": "ours", "heat_rate_kW_m2": q} for q in limits]
    rows += [{"source": "thesis", "heat_rate_kW_m2": q} for q in thesis]
    frame = pd.DataFrame(rows)
    frame["temperature_K"] = radiative_equilibrium_temperature(
        frame["heat_rate_kW_m2"].to_numpy() * 1e3
    )
    frame["temperature_C"] = frame["temperature_K"] - 273.15
    return frame


def lowest_limits(limit_search: pd.DataFrame) -> pd.DataFrame:
    """Each model's lowest accepted limit of the search, with its range, time, load, V0."""
    accepted = limit_search[limit_search["accepted"]]
    lowest = accepted.sort_values("heat_limit_kW_m2").groupby("heating_model", as_index=False)
    return lowest.first()[LOWEST_LIMIT_COLUMNS]


def analyses(result):
    """Tables of the full study: Tables 8-9, lowest limits (directly, then the search down to
    the direct optimum: its frontier), cold starts. Each model's limits and each of its cold
    starts is a task of the run's executor (:func:`hgvmodel.execution.current`), the longest
    kinds first (limits, then straight-line cold starts, then propagated ones) so that the
    workers finish together."""
    from hgvmodel.continuation.cold_start import COLD_STARTS, continuation_row, seed_chain
    from hgvmodel.execution import current

    tables = {"table8": table8(result), "table9": table9(result)}
    usable = [m for m in HEATING_MODELS if result.outcome(f"step7 {m}").usable]
    tasks = [("limits", m) for m in usable]
    tasks += [(start, m) for start in reversed(COLD_STARTS) for m in usable]
    executor = current()
    # what the tasks read, without the models (a model never leaves its process)
    seeds = {m: replace(result.outcome(f"step7 {m}"), model=None) for m in usable}
    shared = executor.share((seeds, replace(result.outcomes[0], model=None)), key="thesis-seeds")
    handles = [
        executor.submit(_model_task, shared, task, key=f"thesis-{task[0]}-{task[1]}")
        for task in tasks
    ]
    done = dict(zip(tasks, executor.values(handles), strict=True))
    if usable:
        limits = [done[("limits", m)] for m in usable]
        tables["limit_search"] = pd.concat([frontier for frontier, _ in limits], ignore_index=True)
        tables["lowest_limits"] = lowest_limits(tables["limit_search"])
        tables["lowest_limit_direct"] = pd.DataFrame([direct for _, direct in limits])
        rows = []
        for model in usable:
            last = result.outcome(f"step7 {model}")
            path = seed_chain(result.outcomes, last.name)
            starts = [continuation_row(last, path)] + [done[(s, model)] for s in COLD_STARTS]
            rows += [{"heating_model": model, **row} for row in starts]
        tables["cold_start"] = pd.DataFrame(rows)
    return tables


def _model_task(seeds: tuple, task: tuple[str, str]):
    """``("limits", model)``: the lowest limit (min-max, then the search above it), as
    ``(search trials, min-max row)``; ``(cold start, model)``: that cold start of the
    model's Step 7, its row."""
    from hgvmodel.continuation.cold_start import cold_start_row
    from hgvmodel.continuation.limit_search import (
        LimitSearch,
        lowest_limit,
        lowest_limit_direct,
    )

    kind, model = task
    step7, first = seeds
    last = step7[model]
    if kind != "limits":
        solver = SolverOptions(max_iterations=COLD_START_MAX_ITERATIONS)
        return cold_start_row(last, kind, solver, first)
    direct = lowest_limit_direct(last, model)
    floor = direct["peak_heat_rate_kW_m2"] * 1e3
    trial_solver = SolverOptions(max_iterations=LIMIT_SEARCH_MAX_ITERATIONS)
    frontier = lowest_limit(
        last, model, LimitSearch(), trial_solver, floor=floor if math.isfinite(floor) else None
    )
    return frontier, direct
