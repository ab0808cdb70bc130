"""``report.md`` of the thesis study, and ``tables/table8.md``, ``table9.md``.

:func:`report` computes the facts (:mod:`.evidence`, :mod:`.claims`, :mod:`.tables`) and
fills the prose of ``templates/*.md`` with them (:mod:`.prose`), one function per section
(the longer ones in :mod:`.limits` and :mod:`.differences`). A section function returns its
lines joined (a rendered block may span several lines); the report is the join of the
sections, so a section that ends with a blank line is followed by one.
"""

from __future__ import annotations

from pathlib import Path

from hgvmodel_studies.markdown import counts, e_notation, fmt, lines, markdown_table

from .claims import MONOTONE_RTOL, claims
from .definition import (
    FINAL_ALTITUDE_M,
    INITIAL_ALTITUDE_M,
    LOWERING_PER_STEP,
    STEP0_STATE,
    STEP1,
    STEP4_FRACTION_OF_LARGEST_PEAK,
)
from .differences import differences_section
from .evidence import heat_rate_lower_bound_w_m2
from .limits import cold_start_section, lowest_limit_section, printed_limits_section
from .prose import render
from .reference import (
    THESIS_LIMITS_W_M2,
    THESIS_STEP3_FLIGHT_TIME_S,
    THESIS_STEP3_PEAKS_TEXT,
    THESIS_STEP3_RANGE_KM,
    THESIS_STEP4_LIMIT_KW_M2,
    THESIS_TABLE8,
)
from .results import ACTIVE_TOLERANCE, label, result_table, step_row, steps_table
from .tables import table8_markdown, table9_markdown

NAN = float("nan")
#: Statuses of a converged step.
CONVERGED = ("optimal", "acceptable", "propagated")
#: Summary columns of the solver table, and their headers.
SOLVER_COLUMNS = {
    "number": "step",
    "name": "name",
    "status": "status",
    "iterations": "iterations",
    "wall_time_s": "wall time [s]",
    "model": "model",
    "verify_max_state_error": "re-propagation error",
    "verify_final_altitude_miss_m": "final alt. miss [m]",
}
SOLVER_FORMATS = {
    "wall time [s]": ".2f",
    "re-propagation error": ".2e",
    "final alt. miss [m]": ".3g",
}


def _intro(result) -> str:
    summary = steps_table(result)
    converged = int(summary["euclidean_range_km"].notna().sum())
    return lines(render("report", "intro", steps=len(summary), with_trajectory=converged), "")


def _glance(result, facts, claim_table) -> str:
    """Key results in a few computed bullets."""
    parts = [render("report", "glance"), ""]
    held = claim_table[claim_table["holds"]]["claim"].str[:3].tolist()
    failed = claim_table[~claim_table["holds"]]["claim"].str[:3].tolist()
    tally = {"held": len(held), "claims": len(claim_table), "not_confirmed": ", ".join(failed)}
    block = "glance_claims_some" if failed else "glance_claims_all"
    parts.append(render("report", block, **tally))
    if "step3_range_km" in facts:
        parts.append(
            render(
                "report",
                "glance_step3",
                **facts,
                thesis_range_km=THESIS_STEP3_RANGE_KM,
                thesis_time_s=THESIS_STEP3_FLIGHT_TIME_S,
                peak_chapman=facts["peaks"]["chapman"],
                thesis_peak_chapman=THESIS_STEP3_PEAKS_TEXT["chapman"],
            )
        )
    lowest = result_table(result, "lowest_limits")
    if lowest is not None:
        limits = ", ".join(
            f"{label(r['heating_model'])} {r['heat_limit_kW_m2']:.4g} kW/m² "
            f"({r['euclidean_range_km']:.0f} km)"
            for _, r in lowest.iterrows()
        )
        parts.append(render("report", "glance_lowest", limits=limits))
    summary = steps_table(result)
    solves = summary[summary["iterations"] > 0] if "iterations" in summary else summary.iloc[0:0]
    bad = summary[~summary["status"].isin(CONVERGED)]
    block = "glance_solver_failed" if len(bad) else "glance_solver_converged"
    parts.append(render("report", block, solves=len(solves), failed=len(bad)))
    return lines(*parts, "")


def _claims_section(claim_table) -> str:
    shown = claim_table.assign(
        holds=claim_table["holds"].map({True: "**holds**", False: "**fails**"})
    )
    text = render(
        "report",
        "claims",
        active_tolerance=ACTIVE_TOLERANCE,
        monotone_rtol=MONOTONE_RTOL,
        table=markdown_table(shown),
    )
    return lines(text, "")


def _thesis_lowering() -> tuple[float, float]:
    """Smallest and largest per-step lowering of the thesis' limits below the previous peak
    (Table 8, Steps 5-7)."""
    cuts = []
    for values in THESIS_TABLE8.values():
        for n in (2, 3, 4):
            cuts.append(1.0 - values["heat_limit_kW_m2"][n] / values["peak_heat_rate_kW_m2"][n - 1])
    return min(cuts), max(cuts)


def _step1_altitude_km(result) -> float:
    row = step_row(result, STEP1)
    return (
        float(row["initial_altitude_km"])
        if row is not None and "initial_altitude_km" in row
        else NAN
    )


def _decisions_section(result, facts) -> str:
    """The decisions this study makes where the thesis leaves room for interpretation, with
    the numbers they set."""
    low, high = _thesis_lowering()
    drop = (facts["step3_h0_km"] - FINAL_ALTITUDE_M / 1e3) if "step3_h0_km" in facts else NAN
    largest = max(THESIS_STEP3_PEAKS_TEXT, key=THESIS_STEP3_PEAKS_TEXT.get)
    printed = "; ".join(
        f"{label(m)} " + ", ".join(f"{v / 1e3:.4g}" for v in values)
        for m, values in THESIS_LIMITS_W_M2.items()
    )
    text = render(
        "decisions",
        "decisions",
        altitude_drop_km=fmt(drop, ".0f"),
        thesis_step4_limit=e_notation(THESIS_STEP4_LIMIT_KW_M2),
        thesis_largest_model=label(largest),
        thesis_largest_peak=e_notation(THESIS_STEP3_PEAKS_TEXT[largest]),
        step4_fraction=STEP4_FRACTION_OF_LARGEST_PEAK,
        lowering_low=low,
        lowering_high=high,
        lowering=LOWERING_PER_STEP,
        printed_limits=printed,
        galman_coefficient=facts["galman_coefficient"],
        step0_altitude_km=STEP0_STATE["altitude"] / 1e3,
        step0_speed_km_s=STEP0_STATE["speed"] / 1e3,
        step0_flight_path_angle=STEP0_STATE["flight_path_angle"],
        step0_heading=STEP0_STATE["heading"],
        step0_latitude=STEP0_STATE["latitude"],
        final_altitude_km=FINAL_ALTITUDE_M / 1e3,
        initial_altitude_km=INITIAL_ALTITUDE_M / 1e3,
        step1_altitude_km=fmt(_step1_altitude_km(result), ".1f"),
        lower_bound_kW_m2=format(heat_rate_lower_bound_w_m2() / 1e3, "g"),
    )
    return lines(text, "")


def _solver_lines(result, summary) -> list[str]:
    """The lines under the solver table: statuses, totals, largest error, search, timings."""
    parts = [render("solver", "statuses", statuses=counts(summary["status"]))]
    solved = summary[summary["iterations"] > 0] if "iterations" in summary else summary.iloc[0:0]
    if len(solved):
        parts.append(
            render(
                "solver",
                "solves",
                solves=len(solved),
                iterations=int(solved["iterations"].sum()),
                median_iterations=solved["iterations"].median(),
                max_iterations=int(solved["iterations"].max()),
                wall_time_s=solved["wall_time_s"].sum(),
            )
        )
    errors = summary.get("verify_max_state_error")
    if errors is not None and errors.notna().any():
        worst = summary.loc[errors.idxmax()]
        parts.append(
            render(
                "solver",
                "largest_error",
                error=worst["verify_max_state_error"],
                name=worst["name"],
                harv_error=summary[summary["number"] >= 3]["verify_max_state_error"].max(),
            )
        )
    trials = result_table(result, "limit_search")
    if trials is not None:
        parts.append(
            render(
                "solver",
                "limit_search",
                trials=len(trials),
                statuses=counts(trials["status"]),
                iterations=int(trials["iterations"].sum()),
                wall_time_s=trials["wall_time_s"].sum(),
            )
        )
    timings = getattr(result, "timings", None) or {}
    if timings:
        shown = ", ".join(f"{k} {v:.1f} s" for k, v in timings.items() if isinstance(v, float))
        parts.append(render("solver", "timings", timings=shown))
    return parts


def _solver_section(result) -> str:
    """Solver facts: every step's status, iterations, time, model reuse and verification."""
    summary = steps_table(result)
    present = [c for c in SOLVER_COLUMNS if c in summary]
    table = summary[present].rename(columns=SOLVER_COLUMNS)
    mesh = (
        " " + render("solver", "mesh_note", mesh=summary["mesh"].iloc[-1])
        if "mesh" in summary
        else ""
    )
    text = render("solver", "solver", mesh_note=mesh, table=markdown_table(table, SOLVER_FORMATS))
    return lines(text, "", *_solver_lines(result, summary), "")


def _figures_section(out: Path) -> str:
    folder = out / "figures"
    heading = render("report", "figures_heading")
    if not folder.is_dir():
        return lines(heading, "", render("report", "figures_none"), "")
    files = sorted(p.name for p in folder.glob("fig*.png"))
    return lines(heading, "", *[render("report", "figure", name=name) for name in files], "")


def report_draft(result, out) -> list[str]:
    """Write ``out/tables/table8.md``, ``table9.md``; return the sections of ``report.md``
    but the figure list (which :func:`report_finish` reads from the figures on disk)."""
    from hgvmodel.storage import atomic_write_text

    from .evidence import evidence

    out = Path(out)
    facts = evidence(result)
    table8_md, table9_md = table8_markdown(result), table9_markdown(result)
    for name, table in (("table8", table8_md), ("table9", table9_md)):
        text = render("tables", f"{name}_file", table=table)
        atomic_write_text(out / "tables" / f"{name}.md", text)
    claim_table = claims(result)
    return [
        _intro(result),
        _glance(result, facts, claim_table),
        lines(render("report", "table8", table=table8_md), ""),
        lines(render("report", "table9", table=table9_md), ""),
        printed_limits_section(result, facts),
        lowest_limit_section(result, facts),
        cold_start_section(result),
        _claims_section(claim_table),
        differences_section(facts),
        _decisions_section(result, facts),
        _solver_section(result),
    ]


def report_finish(sections: list[str], out) -> Path:
    """Write ``out/report.md``: the sections of :func:`report_draft` and the list of the
    figures in ``out/figures``."""
    from hgvmodel.storage import atomic_write_text

    out = Path(out)
    text = "\n".join([*sections, _figures_section(out)]).rstrip() + "\n"
    return atomic_write_text(out / "report.md", text)


def report(result, out) -> Path:
    """Write ``out/report.md`` and ``out/tables/table8.md``, ``table9.md``; return report.md.
    (``hgv study thesis`` runs :func:`report_draft` beside the figures, then
    :func:`report_finish`.)"""
    return report_finish(report_draft(result, out), out)
