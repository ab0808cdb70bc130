"""The Apollo study's analyses, figures and report.

* :func:`analyses`: the tables ``mesh_convergence`` (T and J per mesh, their changes and their
  differences from the reference), ``necessary_conditions`` (the reference: the problem's
  optimality system solved independently, :mod:`hgv_apollo.necessary_conditions`, from the
  finest mesh's solution) and ``necessary_conditions_trajectory`` (that extremal, 501 points);
* :func:`figures`: ``states_and_control.png`` (v, gamma, altitude and u against time: the
  collocation nodes, the DOP853 re-propagation of the collocation control and the extremal)
  and ``mesh_convergence.png``;
* :func:`report`: ``report.md``.

All in the problem's own units (10^5 ft, 10^5 ft/s, deg, s).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from hgv_apollo import data
from hgv_apollo.necessary_conditions import Extremal, solve_extremal

#: Where the optimal-control codes that pose this problem put T (none of them prints the
#: optimum): TACO's AMPL model (Kirches & Leyffer) and blockSQP2's test problem bound T to
#: [220, 240] s and start at 230 s.
LITERATURE_FINAL_TIME_BRACKET_S = (220.0, 240.0)


def solved_meshes(result) -> list:
    """The converged mesh steps, coarsest first."""
    return [
        outcome
        for outcome in result.outcomes
        if outcome.labels.get("role") == "mesh" and outcome.trajectory is not None
    ]


def in_problem_units(trajectory):
    """``(t [s], (v, gamma, xi), u [rad])`` of a Trajectory in SI."""
    states = trajectory.states
    x = np.array(
        [
            states["speed"] / data.SPEED_UNIT_M_S,
            states["flight_path_angle"],
            states["altitude"] / data.LENGTH_UNIT_M / data.RADIUS,
        ]
    )
    return trajectory.time, x, trajectory.controls["angle_of_attack"]


def reference_extremal(result) -> Extremal | None:
    """The necessary conditions solved from the finest converged mesh (``None`` if no mesh
    converged or ``solve_bvp`` failed)."""
    meshes = solved_meshes(result)
    if not meshes:
        return None
    try:
        return solve_extremal(*in_problem_units(meshes[-1].trajectory))
    except RuntimeError:
        return None


def mesh_table(result, reference: Extremal | None = None) -> pd.DataFrame:
    """One row per mesh step: T, J, their change from the coarser mesh and their difference
    from ``reference``, IPOPT iterations, re-propagation error and the range of u."""
    rows, previous = [], None
    for outcome in (o for o in result.outcomes if o.labels.get("role") == "mesh"):
        row = {
            "elements": int(outcome.labels["elements"]),
            "status": outcome.status_text,
            "iterations": outcome.solve.iterations if outcome.solve else 0,
            "wall_time_s": outcome.wall_time_s,
        }
        if outcome.trajectory is not None:
            row.update(_solution_columns(outcome, result.verifications.get(outcome.name)))
            if previous is not None:
                row["final_time_change_s"] = row["final_time_s"] - previous["final_time_s"]
                row["objective_change"] = row["objective_value"] - previous["objective_value"]
            if reference is not None:
                row["final_time_error_s"] = row["final_time_s"] - reference.final_time
                row["objective_error"] = row["objective_value"] - reference.objective
                row["objective_relative_error"] = row["objective_error"] / reference.objective
            previous = row
        rows.append(row)
    return pd.DataFrame(rows)


def _solution_columns(outcome, verification) -> dict:
    control = np.degrees(outcome.trajectory.controls["angle_of_attack"])
    columns = {
        "final_time_s": outcome.trajectory.final_time,
        "objective_value": outcome.solve.objective,
        "u_min_deg": float(control.min()),
        "u_max_deg": float(control.max()),
        "min_altitude_1e5_ft": float(outcome.trajectory.states["altitude"].min())
        / data.LENGTH_UNIT_M,
    }
    if verification is not None:
        columns["verify_max_state_error"] = verification.max_state_error
    return columns


def analyses(result) -> dict[str, pd.DataFrame]:
    """``mesh_convergence``, ``necessary_conditions`` and ``necessary_conditions_trajectory``
    (the last two only if the reference solve converged)."""
    reference = reference_extremal(result)
    tables = {"mesh_convergence": mesh_table(result, reference)}
    if reference is None:
        return tables
    finest = solved_meshes(result)[-1]
    tables["necessary_conditions"] = pd.DataFrame(
        [
            {
                "final_time_s": reference.final_time,
                "objective_value": reference.objective,
                "max_relative_residual": reference.max_residual,
                "max_abs_hamiltonian": reference.max_hamiltonian,
                "seeded_by": finest.name,
                "u_min_deg": float(np.degrees(reference.control.min())),
                "u_max_deg": float(np.degrees(reference.control.max())),
            }
        ]
    )
    every = max(1, (len(reference.time) - 1) // 500)
    tables["necessary_conditions_trajectory"] = pd.DataFrame(
        {
            "time_s": reference.time[::every],
            "speed_1e5_ft_s": reference.states[0, ::every],
            "flight_path_angle_deg": np.degrees(reference.states[1, ::every]),
            "altitude_1e5_ft": data.RADIUS * reference.states[2, ::every],
            "u_deg": np.degrees(reference.control[::every]),
        }
    )
    return tables


# --- figures ----------------------------------------------------------------------------------

_PANELS = (
    ("v [10⁵ ft/s]", lambda x: x[0]),
    ("γ [deg]", lambda x: np.degrees(x[1])),
    ("altitude R ξ [10⁵ ft]", lambda x: data.RADIUS * x[2]),
)
_REFERENCE_COLUMNS = ("speed_1e5_ft_s", "flight_path_angle_deg", "altitude_1e5_ft")


def figures(result, folder) -> list[Path]:
    """``states_and_control.png`` and ``mesh_convergence.png`` under ``folder``."""
    meshes = solved_meshes(result)
    if not meshes:
        return []
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = [_states_figure(result, meshes[-1], folder / "states_and_control.png")]
    table = result.tables.get("mesh_convergence")
    if table is not None and "objective_error" in table and len(table) > 1:
        paths.append(_convergence_figure(table, folder / "mesh_convergence.png"))
    return paths


#: Margins of the figures [in] (:func:`_canvas`): fixed, not matplotlib's constrained layout,
#: which measures every text and, in ``savefig``, draws a figure twice.
STATES_MARGINS_IN = {
    "left": 0.8,
    "right": 0.15,
    "bottom": 0.55,
    "top": 0.45,
    "wgap": 0.85,
    "hgap": 0.2,
}
CONVERGENCE_MARGINS_IN = {
    "left": 0.85,
    "right": 0.2,
    "bottom": 0.6,
    "top": 0.4,
    "wgap": 0,
    "hgap": 0,
}


def _canvas(size: tuple[float, float], rows: int, columns: int, margins: dict):
    """A figure of ``size`` [in] at 120 dpi, its ``rows`` x ``columns`` grid placed by
    ``margins`` [in] from the edges and between the axes (as hgvmodel's ``grid_margins``;
    this package uses only hgvmodel's plugin contract and public API)."""
    from matplotlib.figure import Figure

    width, height = size
    axes_width = width - margins["left"] - margins["right"] - (columns - 1) * margins["wgap"]
    axes_height = height - margins["bottom"] - margins["top"] - (rows - 1) * margins["hgap"]
    figure = Figure(figsize=size, dpi=120)
    figure.subplots_adjust(
        left=margins["left"] / width,
        right=1.0 - margins["right"] / width,
        bottom=margins["bottom"] / height,
        top=1.0 - margins["top"] / height,
        wspace=margins["wgap"] * columns / axes_width,
        hspace=margins["hgap"] * rows / axes_height,
    )
    return figure


def _states_figure(result, outcome, path: Path) -> Path:
    figure = _canvas((11, 7.5), 2, 2, STATES_MARGINS_IN)
    axes = figure.subplots(2, 2, sharex=True).ravel()
    time, x, u = in_problem_units(outcome.trajectory)
    check = result.verifications.get(outcome.name)
    reference = result.tables.get("necessary_conditions_trajectory")
    for axis, (label, value), column in zip(axes, _PANELS, _REFERENCE_COLUMNS, strict=False):
        if check is not None:
            _, propagated, _ = in_problem_units(check.propagated)
            axis.plot(check.propagated.time, value(propagated), "-", lw=1.6, label="re-propagated")
        axis.plot(time, value(x), "o", ms=2.5, mfc="none", label=f"collocation {outcome.name}")
        if reference is not None:
            axis.plot(reference["time_s"], reference[column], "k--", lw=1, label="necessary cond.")
        axis.set_ylabel(label)
    axes[3].plot(time, np.degrees(u), "o-", ms=2.5, lw=0.8, mfc="none", label="collocation")
    if reference is not None:
        axes[3].plot(reference["time_s"], reference["u_deg"], "k--", lw=1, label="necessary cond.")
    axes[3].set_ylabel("control u = angle of attack [deg]")
    for axis in axes:
        axis.grid(alpha=0.3)
    axes[2].set_xlabel("t [s]")
    axes[3].set_xlabel("t [s]")
    axes[0].legend(fontsize=8)
    axes[3].legend(fontsize=8)
    figure.suptitle(
        f"Apollo reentry, minimum heating (Stoer & Bulirsch §7.3.7): T = "
        f"{outcome.trajectory.final_time:.4f} s, J = {outcome.solve.objective:.8f}"
    )
    figure.savefig(path)
    return path


def _convergence_figure(table: pd.DataFrame, path: Path) -> Path:
    solved = table.dropna(subset=["objective_error"])
    figure = _canvas((6.5, 4.5), 1, 1, CONVERGENCE_MARGINS_IN)
    axis = figure.subplots()
    elements = solved["elements"].to_numpy(dtype=float)
    axis.loglog(
        elements, solved["objective_relative_error"].abs(), "o-", label="|J - J_ref| / J_ref"
    )
    final_time_ref = (solved["final_time_s"] - solved["final_time_error_s"]).to_numpy()
    time_error = solved["final_time_error_s"].abs().to_numpy() / final_time_ref
    axis.loglog(elements, time_error, "s-", label="|T - T_ref| / T_ref")
    slope = solved["objective_relative_error"].abs().iloc[0] * (elements / elements[0]) ** -5
    axis.loglog(elements, slope, "k:", lw=1, label="slope -5")
    axis.set_xticks(elements, [f"{n:.0f}" for n in elements])
    axis.minorticks_off()
    axis.set_xlabel("elements (3 Radau points each)")
    axis.set_ylabel("relative error against the necessary conditions")
    axis.grid(alpha=0.3, which="both")
    axis.legend(fontsize=8)
    axis.set_title("Apollo: mesh convergence", y=1.0)  # placed once, not on every draw
    figure.savefig(path)
    return path


# --- report -----------------------------------------------------------------------------------


def report(result, out) -> Path:
    """``OUT/report.md``: T and J per mesh, the reference and the comparison."""
    table = result.tables.get("mesh_convergence")
    if table is None:
        table = mesh_table(result)
    reference = result.tables.get("necessary_conditions")
    lines = [
        "# Apollo reentry, minimum heating (Stoer & Bulirsch §7.3.7)",
        "",
        "T [s] and J = ∫ 10 v³ √ρ dt in the problem's units (v in 10⁵ ft/s, ρ in slug/ft³); "
        "mapping, start and solver settings in `hgv_apollo/study.py`.",
        "",
        *_mesh_lines(table),
        "",
        *_reference_lines(reference),
        "",
    ]
    path = Path(out) / "report.md"
    temporary = path.with_name(f".{path.name}.tmp")
    temporary.write_text("\n".join(lines), encoding="utf-8")
    temporary.replace(path)  # atomic: a reader sees the old report or the new one
    return path


def _mesh_lines(table: pd.DataFrame) -> list[str]:
    lines = [
        "| mesh | status | IPOPT iterations | T [s] | J | ΔT vs coarser [s] | ΔJ vs coarser "
        "| T − T_ref [s] | (J − J_ref)/J_ref | re-propagation error | u [deg] |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    formats = (
        ("final_time_s", ".6f"),
        ("objective_value", ".10f"),
        ("final_time_change_s", ".2e"),
        ("objective_change", ".2e"),
        ("final_time_error_s", ".2e"),
        ("objective_relative_error", ".2e"),
        ("verify_max_state_error", ".1e"),
    )
    for row in table.to_dict("records"):
        cells = [f"{row['elements']}x3", str(row["status"]), str(row["iterations"])]
        cells += [_number(row.get(column), spec) for column, spec in formats]
        low, high = row.get("u_min_deg"), row.get("u_max_deg")
        cells.append(f"{_number(low, '.2f')} to {_number(high, '.2f')}")
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _number(value, spec: str) -> str:
    """``value`` formatted, or an en dash if missing."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    return format(value, spec)


def _reference_lines(reference: pd.DataFrame | None) -> list[str]:
    low, high = LITERATURE_FINAL_TIME_BRACKET_S
    lines = []
    if reference is not None and len(reference):
        row = reference.iloc[0]
        lines += [
            "Reference (the necessary conditions -- state, adjoint and H(T) = 0 equations -- "
            "solved by SciPy's solve_bvp from the finest mesh's solution, "
            "`hgv_apollo/necessary_conditions.py`): "
            f"**T_ref = {row['final_time_s']:.7f} s, J_ref = {row['objective_value']:.11f}** "
            f"(relative residual {row['max_relative_residual']:.1e}, "
            f"max |H| {row['max_abs_hamiltonian']:.1e}).",
            "",
        ]
    lines += [
        "Published values: none found. Stoer & Bulirsch's own numbers were not available to "
        "us; the codes that pose this problem (TACO's AMPL model, blockSQP2, acados, "
        "TransWORHP, ODEInterface.jl's example) print none, but TACO and blockSQP2 bound T to "
        f"[{low:.0f}, {high:.0f}] s, which brackets T_ref.",
    ]
    return lines
