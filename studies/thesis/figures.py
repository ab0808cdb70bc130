"""The thesis study's figures: Khan (2023) Figs 25-42 on our numbers, and the lowest-limit
frontier.

:func:`figures` draws every figure whose steps have a trajectory; the figure plan is one small
function per group of figures, each returning ``(name, draw)`` pairs.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Callable
from functools import partial
from pathlib import Path

import numpy as np
import pandas as pd

from .definition import DERIVED, STEP3, derived_name
from .definition import HEATING_MODELS as MODELS
from .results import (
    label,
    limit_of,
    limit_series,
    model_frames,
    model_of,
    step_frame,
    step_numbers,
    steps_table,
)

FIGURE = {
    "speed_rate_terms": "fig29_speed_rate_terms.png",
    "v2rho": "fig30_v2rho.png",
    "heat_rates_step3": "fig34_heat_rates_step3.png",
    "heat_rate_step4": "fig35_heat_rate_step4.png",
    "heat_rate_step7": "fig36_heat_rate_step7.png",
    "altitude_step7": "fig37_altitude_step7.png",
    "speed_step7": "fig38_speed_step7.png",
    "range_vs_peak": "fig39_range_vs_peak_heat_rate.png",
    "heat_load_step4": "fig40_heat_load_step4.png",
    "heat_load_step7": "fig41_heat_load_step7.png",
    "load_vs_peak": "fig42_heat_load_vs_peak_heat_rate.png",
    "frontier": "fig_lowest_limit_frontier.png",
}
#: (file written by plot_continuation_steps, its thesis figure name)
CONTINUATION_FIGURES = (
    ("altitude.png", "fig25_altitude.png"),
    ("ground_track.png", "fig26_ground_track.png"),
    ("bank.png", "fig27_bank.png"),
    ("speed.png", "fig28_speed.png"),
)
#: Quantities of the frontier figure: (column, axis label).
FRONTIER_QUANTITIES = (
    ("euclidean_range_km", "Euclidean range [km]"),
    ("flight_time_s", "flight time [s]"),
    ("heat_load_MJ_m2", "own-model heat load [MJ/m²]"),
)
#: Margins of the frontier figure [in] (:func:`hgvmodel.analysis.canvas.grid_margins`):
#: fixed, not matplotlib's constrained layout, which measures every text of the figure on
#: each draw (and ``savefig`` draws it twice).
FRONTIER_MARGINS_IN = {
    "left": 0.95,
    "right": 0.2,
    "bottom": 0.6,
    "top": 0.35,
    "wgap": 0.0,
    "hgap": 0.2,
}

Plan = list[tuple[str, Callable[[], object]]]


def model_figure(kind: str, model: str) -> str:
    """File name of Fig. 31-33 (``kind`` heat_rate, altitude, speed) for ``model``."""
    number = {"heat_rate": 31, "altitude": 32, "speed": 33}[kind]
    return f"fig{number}_{kind}_{model}.png"


def _own_heat_rate(frame: pd.DataFrame, model: str) -> pd.DataFrame:
    return pd.DataFrame(
        {"time_s": frame["time_s"], "heat_rate_kW_m2": frame[f"heat_rate_{model}_kW_m2"]}
    )


def _tradeoff_summary(result) -> pd.DataFrame:
    """Step 3 (no heating model: joins every line) and the derived Steps 4-7, thesis numbers."""
    summary = steps_table(result)
    keep = (summary["name"] == STEP3) | (summary["series"] == DERIVED)
    rows = summary[keep & summary["euclidean_range_km"].notna()].copy()
    rows["step"] = rows["number"]
    rows.loc[rows["name"] == STEP3, "heating_model"] = ""
    return rows


def _frontier_axis(ax, series: dict[str, pd.DataFrame], column: str, ylabel: str) -> None:
    for model, points in series.items():
        points = points.sort_values("limit_kW_m2")
        (line,) = ax.plot(
            points["limit_kW_m2"], points[column], "-", marker=".", label=label(model)
        )
        steps = points[points["source"].str.startswith("step")]
        ax.plot(steps["limit_kW_m2"], steps[column], "o", mfc="none", color=line.get_color())
        lowest = points.iloc[0]
        ax.axvline(lowest["limit_kW_m2"], color=line.get_color(), linestyle=":", linewidth=0.8)
    ax.set_ylabel(ylabel)
    ax.set_xscale("log")
    ax.grid(True, alpha=0.35, which="both")


def plot_lowest_limit_frontier(result, path: Path) -> Path | None:
    """Range, flight time and own-model heat load vs the enforced limit, per heating model.

    Lines: accepted trials of the lowest-limit search (and Steps 4-7 where the limit is
    active); open markers: the derived Steps 4-7. Log limit axis.
    """
    series = {model: limit_series(result, model) for model in MODELS}
    series = {m: s[s["active"] & np.isfinite(s["limit_kW_m2"])] for m, s in series.items()}
    series = {m: s for m, s in series.items() if len(s)}
    if not series:
        return None
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from hgvmodel.analysis.canvas import TITLE_PLACE, grid_margins, save_figure

    figure = Figure(figsize=(7.0, 9.0), dpi=120)
    FigureCanvasAgg(figure)
    grid_margins(figure, len(FRONTIER_QUANTITIES), 1, **FRONTIER_MARGINS_IN)
    axes = figure.subplots(len(FRONTIER_QUANTITIES), 1, sharex=True)
    for ax, (column, ylabel) in zip(axes, FRONTIER_QUANTITIES, strict=True):
        _frontier_axis(ax, series, column, ylabel)
    axes[0].set_title(
        "Lowest-limit frontier: converged trials and Steps 4-7 (open), dotted = lowest limit",
        fontsize=10,
        **TITLE_PLACE,
    )
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("enforced heat-rate limit [kW/m²] (own model)")
    return save_figure(figure, path)


def _draw_continuation(result, folder: Path) -> list[Path] | None:
    """Figs 25-28 (Steps 0-3), renamed to the thesis' figure numbers."""
    from hgvmodel.analysis import plotting

    names = [o.name for o in getattr(result, "outcomes", None) or () if o.number <= 3]
    names = names or [n for n in result.frames if step_numbers(result).get(n, 99) <= 3]
    frames = {n: result.frames[n] for n in names if step_frame(result, n) is not None}
    if not frames:
        return None
    staging = Path(tempfile.mkdtemp(dir=folder, prefix=".continuation."))
    try:
        written = []
        plotting.plot_continuation_steps(frames, staging)
        for source, target in CONTINUATION_FIGURES:
            os.replace(staging / source, folder / target)
            written.append(folder / target)
        return written
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def _step3_figures(result, folder: Path) -> Plan:
    """Figs 29, 30 and 34: the Step-3 HARV trajectory."""
    from hgvmodel.analysis import plotting

    step3 = step_frame(result, STEP3)
    if step3 is None:
        return []
    rates = [f"heat_rate_{m}_kW_m2" for m in MODELS if f"heat_rate_{m}_kW_m2" in step3]
    return [
        (
            FIGURE["speed_rate_terms"],
            partial(
                plotting.plot_speed_rate_terms,
                step3,
                folder / FIGURE["speed_rate_terms"],
                title="Terms of Eq. 27d, Step-3 HARV (Khan 2023, Fig. 29)",
            ),
        ),
        (
            FIGURE["v2rho"],
            partial(
                plotting.plot_v2rho,
                step3,
                folder / FIGURE["v2rho"],
                title="V²ρ of Eq. 26, Step-3 HARV (Khan 2023, Fig. 30)",
            ),
        ),
        (
            FIGURE["heat_rates_step3"],
            partial(
                plotting.plot_heat_rates_all_models,
                step3[["time_s", *rates]],
                folder / FIGURE["heat_rates_step3"],
                title="Heat rate of each model, Step-3 HARV trajectory (Khan 2023, Fig. 34)",
            ),
        ),
    ]


def _per_model_figures(result, folder: Path) -> Plan:
    """Figs 31-33: each model's Steps 4-7 (heat rate with its limits, altitude, speed)."""
    from hgvmodel.analysis import plotting

    plan = []
    for model in MODELS:
        names = {f"Step {n}": derived_name(model, n) for n in (4, 5, 6, 7)}
        frames = {k: step_frame(result, v) for k, v in names.items()}
        frames = {k: v for k, v in frames.items() if v is not None}
        if not frames:
            continue
        limits = {k: limit_of(result, names[k]) for k in frames}
        for kind, column, number in (
            ("heat_rate", f"heat_rate_{model}_kW_m2", 31),
            ("altitude", "altitude_km", 32),
            ("speed", "speed_km_s", 33),
        ):
            plan.append(
                (
                    model_figure(kind, model),
                    partial(
                        plotting.plot_profiles_by_step,
                        frames,
                        column,
                        folder / model_figure(kind, model),
                        limits_kW_m2=limits if kind == "heat_rate" else None,
                        title=f"{label(model)}, Steps 4-7: {kind.replace('_', ' ')} "
                        f"(Khan 2023, Fig. {number})",
                    ),
                )
            )
    return plan


def _own_heat_rate_figures(result, folder: Path) -> Plan:
    """Figs 35-36: Steps 4 and 7, each model's trajectory with its own heat rate and limit."""
    from hgvmodel.analysis import plotting

    plan = []
    for number, key, fig in ((4, "heat_rate_step4", 35), (7, "heat_rate_step7", 36)):
        frames = {label(m): f for m, f in model_frames(result, number, _own_heat_rate).items()}
        if not frames:
            continue
        limits = {
            label(m): limit_of(result, derived_name(m, number))
            for m in MODELS
            if label(m) in frames
        }
        plan.append(
            (
                FIGURE[key],
                partial(
                    plotting.plot_profiles_by_step,
                    frames,
                    "heat_rate_kW_m2",
                    folder / FIGURE[key],
                    ylabel="heat rate of the constraining model [kW/m²]",
                    limits_kW_m2=limits,
                    title=f"Step {number}: each model's trajectory, its own heat rate "
                    f"(Khan 2023, Fig. {fig})",
                ),
            )
        )
    return plan


def _step7_figures(result, folder: Path) -> Plan:
    """Figs 37-38: Step 7 per heating model, altitude and speed."""
    from hgvmodel.analysis import plotting

    frames7 = {label(m): f for m, f in model_frames(result, 7).items()}
    if not frames7:
        return []
    return [
        (
            FIGURE[key],
            partial(
                plotting.plot_profiles_by_step,
                frames7,
                column,
                folder / FIGURE[key],
                title=f"Step 7, per heating model: {column.split('_')[0]} (Khan 2023, Fig. {fig})",
            ),
        )
        for key, column, fig in (
            ("altitude_step7", "altitude_km", 37),
            ("speed_step7", "speed_km_s", 38),
        )
    ]


def _tradeoff_figures(result, folder: Path) -> Plan:
    """Figs 39 and 42: range and heat load against the peak heat rate, Steps 3-7."""
    from hgvmodel.analysis import plotting

    tradeoff = _tradeoff_summary(result)
    if not (tradeoff["heating_model"] != "").any():
        return []
    return [
        (
            FIGURE["range_vs_peak"],
            partial(
                plotting.plot_summary_tradeoff,
                tradeoff,
                "euclidean_range_km",
                "peak_heat_rate_{group}_kW_m2",
                folder / FIGURE["range_vs_peak"],
                invert_x=True,
                ylabel="peak heat rate, own model [kW/m²]",
                title="Range vs peak heat rate, Steps 3-7 (Khan 2023, Fig. 39)",
            ),
        ),
        (
            FIGURE["load_vs_peak"],
            partial(
                plotting.plot_summary_tradeoff,
                tradeoff,
                "peak_heat_rate_{group}_kW_m2",
                "heat_load_{group}_MJ_m2",
                folder / FIGURE["load_vs_peak"],
                xlabel="peak heat rate, own model [kW/m²]",
                ylabel="heat load, own model [MJ/m²]",
                title="Heat load vs peak heat rate, Steps 3-7 (Khan 2023, Fig. 42)",
            ),
        ),
    ]


def _heat_load_figures(result, folder: Path) -> Plan:
    """Figs 40-41: Steps 4 and 7, heat-load histories, each model's own."""
    from hgvmodel.analysis import plotting

    plan = []
    for number, key, fig in ((4, "heat_load_step4", 40), (7, "heat_load_step7", 41)):
        frames = {label(m): f for m, f in model_frames(result, number).items()}
        if frames:
            plan.append(
                (
                    FIGURE[key],
                    partial(
                        plotting.plot_heat_load_histories,
                        frames,
                        folder / FIGURE[key],
                        column_for=lambda shown: f"heat_load_{model_of(shown)}_MJ_m2",
                        title=f"Step {number}: heat load of each model's trajectory, own model "
                        f"(Khan 2023, Fig. {fig})",
                    ),
                )
            )
    return plan


def figure_plan(result, folder: Path) -> Plan:
    """(figure name, draw) pairs for every figure whose steps have a trajectory, the longest
    to draw first (Figs 25-28, four figures, and the frontier each take several times as long
    as the others), so that the cores drawing them finish together."""
    return [
        ("figs 25-28", partial(_draw_continuation, result, folder)),
        (
            FIGURE["frontier"],
            partial(plot_lowest_limit_frontier, result, folder / FIGURE["frontier"]),
        ),
        *_step3_figures(result, folder),
        *_per_model_figures(result, folder),
        *_own_heat_rate_figures(result, folder),
        *_step7_figures(result, folder),
        *_tradeoff_figures(result, folder),
        *_heat_load_figures(result, folder),
    ]


def figures(result, folder) -> list[Path]:
    """Write thesis Figs 25-42 and the lowest-limit frontier as PNGs; return the files.

    The figures of :func:`figure_plan` are drawn on every core
    (:func:`hgvmodel.study.products.draw_figure_plan`; ``hgv study thesis`` draws them beside
    its report and verification figures). A figure whose steps did not converge is left out
    (its steps have no trajectory); a figure that cannot be drawn from what is there is
    skipped with a warning.
    """
    from hgvmodel.study.products import draw_figure_plan

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    return draw_figure_plan(figure_plan(result, folder), "thesis report")
