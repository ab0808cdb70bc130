"""Maximum-range glide of the CAV-H with its tabulated aerodynamics, by continuation from an
unconstrained glide to one under heat-rate, dynamic-pressure and normal-load limits.

The vehicle is :data:`hgvmodel.physics.vehicle.CAV_H` (907 kg, 0.4839 m^2, the 7 x 3
(Mach, angle of attack) table of Phillips 2003 via public code: see
:mod:`hgvmodel.physics.aero_table`; nose radius 0.1 m, an assumption). The planet is the
thesis' Earth (:data:`hgvmodel.physics.planet.EARTH_THESIS`: 6371 km, inverse-square gravity,
exponential isothermal atmosphere), so the speed of sound is one constant, 313.16 m/s, and the
table's Mach range 3.5-23 is exactly the speed range 1096-7203 m/s: the speed bounds are set to
it, and the angle-of-attack bounds to the table's 10-20 deg. Nothing is extrapolated, and every
solution is still checked (:func:`table_violations`): a step seeded by a solution that leaves
the table stops the study with an :class:`~hgvmodel.errors.InputError` naming the field (CLI
exit code 2), and so does the report if any solution leaves it.

Problem: entry at 80 km, 7 km/s, level (flight-path angle 0), heading east on the equator;
final altitude 25 km, everything else free (final speed within the table); maximize the
longitudinal (down-)range ``theta_f - theta_0`` (plugin ``longitudinal_range``; with bank 0
the glide stays on the equator and this is the great-circle downrange). Controls: angle of
attack in the table's range, bank within +-80 deg. Mesh: 100 elements x 3 Radau points
(the unconstrained step re-propagates to 8.4e-3 on 50 elements, to 5.4e-4 on 100).

Steps (each seeded by the one before):

0. ``guess``: a zero-bank propagation of a stand-in with the CAV-H's mass and area and
   constant ``CL``, ``CD`` = the table's at 10 deg and Mach 15, down to 25 km. From the
   straight-line default guess the first solve does not converge (50 x 3: the downrange
   objective stops after 1300 iterations with primal infeasibility 10, the Euclidean range
   at "acceptable" after 367); from this propagated glide it converges in 45.
1. ``unconstrained``: the maximum-range glide.
2. ``heat-rate limited``: Chapman stagnation heat rate (plugin ``chapman``, Rn = 0.1 m) at most
   :data:`HEAT_FRACTION` of step 1's peak.
3. ``+ dynamic pressure``: also ``q`` at most :data:`DYNAMIC_PRESSURE_FRACTION` of step 2's
   peak.
4. ``+ normal load``: also the aerodynamic load at most :data:`NORMAL_LOAD_FRACTION` of
   step 3's peak: all three limits.

Each limit is derived from the previous solution's peak (as the thesis study derives its
heat limits), so each is below the peak it would otherwise reach; the report says which are
active (peak within :data:`ACTIVE_TOLERANCE` of the limit) in each step.

Solver: IPOPT ``acceptable_iter`` is raised to 500 (default 15). The table's bicubic is C^1,
not C^2: where a node crosses a Mach breakpoint between iterations the Hessian jumps, and near
the optimum IPOPT's steps alternate with slowly falling infeasibility; with the default it stops
at "acceptable" (the unconstrained step, 50 x 3: after 62 iterations, dual infeasibility
4e-8); with 500 it reaches "optimal" at the default tolerance 1e-8 ten iterations
later.

Run as ``hgv study cav_h --out OUT`` or ``python studies/cav_h.py --out OUT``.

References
----------
Phillips, T. H., "A Common Aero Vehicle (CAV) Model, Description, and Employment Guide",
Schafer Corp. for AFRL and AFSPC (2003); Khan (2023), Eq. 11-12 and 35-36 (load, dynamic
pressure, Chapman heating).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from hgvmodel.constraints import DynamicPressureLimit, HeatRateLimit, NormalLoadLimit
from hgvmodel.continuation import Propagate, Solve
from hgvmodel.errors import InputError
from hgvmodel.physics.aerodynamics import ConstantCoefficients
from hgvmodel.physics.planet import EARTH_THESIS
from hgvmodel.physics.vehicle import CAV_H, Vehicle
from hgvmodel.problem import BoundaryConditions, Bounds, GlideProblem, Mesh
from hgvmodel.solver import SolverOptions
from hgvmodel.units import DEG_PER_RAD, RAD_PER_DEG
from hgvmodel.validation import require_int

if TYPE_CHECKING:
    import pandas as pd

PLANET = EARTH_THESIS
TABLE = CAV_H.aerodynamics
#: The thesis atmosphere's (constant) speed of sound [m/s].
SPEED_OF_SOUND_M_S = float(PLANET.atmosphere.speed_of_sound(0.0))

ENTRY = dict(
    altitude=80.0e3, longitude=0.0, latitude=0.0, speed=7000.0, flight_path_angle=0.0, heading=0.0
)
FINAL_ALTITUDE_M = 25.0e3
BANK_LIMIT_RAD = 80.0 * RAD_PER_DEG
ELEMENTS = 100

#: Fractions of the previous step's peak at which each new limit is set.
HEAT_FRACTION = 0.8
DYNAMIC_PRESSURE_FRACTION = 0.8
NORMAL_LOAD_FRACTION = 0.8
#: A limit is *active* when the solution's peak is within this fraction of it.
ACTIVE_TOLERANCE = 1.0e-3
HEATING_MODEL = "chapman"

#: Zero-bank stand-in for the first guess: CAV-H mass and area, the table's CL and CD at
#: 10 deg (its best lift-to-drag angle) and Mach 15.
_GUESS_CL, _GUESS_CD = (float(c) for c in TABLE.coefficients(10.0 * RAD_PER_DEG, mach=15.0))
GUESS_VEHICLE = Vehicle(
    name="CAV-H stand-in (CL, CD at 10 deg, Mach 15)",
    mass_kg=CAV_H.mass_kg,
    reference_area_m2=CAV_H.reference_area_m2,
    aerodynamics=ConstantCoefficients(lift_coefficient=_GUESS_CL, drag_coefficient=_GUESS_CD),
    nose_radius_m=CAV_H.nose_radius_m,
)

SOLVER = SolverOptions(mu_init=1.0e-2, extra={"acceptable_iter": 500})

STEP_NAMES = ("unconstrained", "heat-rate limited", "+ dynamic pressure", "+ normal load")
#: Quantity columns of the trajectory tables, per constraint kind: (column, display unit,
#: factor from SI to the column's unit).
QUANTITIES = {
    "heat_rate": (f"heat_rate_{HEATING_MODEL}_kW_m2", "kW/m²", 1e-3),
    "dynamic_pressure": ("dynamic_pressure_kPa", "kPa", 1e-3),
    "normal_load": ("normal_load_m_s2", "m/s²", 1.0),
}


def bounds() -> Bounds:
    """Speed and angle of attack within the table (Mach = V / 313.16 m/s), bank +-80 deg."""
    mach_low, mach_high = TABLE.mach_range
    return Bounds(
        final_time=(100.0, 10000.0),
        altitude=(0.0, 100.0e3),
        speed=(mach_low * SPEED_OF_SOUND_M_S, mach_high * SPEED_OF_SOUND_M_S),
        heading=(-math.pi, math.pi),
        bank=(-BANK_LIMIT_RAD, BANK_LIMIT_RAD),
        angle_of_attack=TABLE.angle_of_attack_range,
    )


def problem(elements: int = ELEMENTS) -> GlideProblem:
    """The unconstrained maximum-range glide on ``elements`` x 3 Radau points."""
    return GlideProblem(
        vehicle=CAV_H,
        objective="longitudinal_range",
        planet=PLANET,
        bounds=bounds(),
        initial=BoundaryConditions(**ENTRY),
        final=BoundaryConditions(altitude=FINAL_ALTITUDE_M),
        mesh=Mesh(elements=elements, collocation_points=3),
    )


def table_violations(outcome) -> tuple:
    """Where a step's solution leaves the aerodynamic table (empty: nowhere)."""
    trajectory = outcome.trajectory
    aerodynamics = outcome.vehicle.aerodynamics
    if trajectory is None or not hasattr(aerodynamics, "domain_violations"):
        return ()
    mach = outcome.planet.atmosphere.mach(trajectory.states["altitude"], trajectory.states["speed"])
    return aerodynamics.domain_violations(mach, trajectory.controls["angle_of_attack"])


def check_in_table(outcome) -> None:
    """Raise :class:`~hgvmodel.errors.InputError` naming the field if ``outcome`` left the
    table."""
    violations = table_violations(outcome)
    if violations:
        raise InputError(
            f"step '{outcome.name}': " + "; ".join(violation.message() for violation in violations)
        )


def peak(outcome, kind: str) -> float:
    """Peak of the quantity a constraint of ``kind`` limits, along ``outcome`` [SI]."""
    limit = {
        "heat_rate": HeatRateLimit(model=HEATING_MODEL, maximum=1.0, minimum=0.0),
        "dynamic_pressure": DynamicPressureLimit(maximum=1.0),
        "normal_load": NormalLoadLimit(maximum=1.0),
    }[kind]
    return float(np.max(limit.values(outcome.trajectory, outcome.vehicle, outcome.planet)))


def add_limit(kind: str, fraction: float):
    """``derive`` callable: the seed's problem plus a ``kind`` limit at ``fraction`` of the
    seed's peak, after checking that the seed stayed in the table."""

    def derive(previous_problem: GlideProblem, previous) -> GlideProblem:
        check_in_table(previous)
        maximum = fraction * peak(previous, kind)
        limit = {
            "heat_rate": lambda: HeatRateLimit(model=HEATING_MODEL, maximum=maximum, minimum=0.0),
            "dynamic_pressure": lambda: DynamicPressureLimit(maximum=maximum),
            "normal_load": lambda: NormalLoadLimit(maximum=maximum),
        }[kind]()
        return previous_problem.with_changes(
            path_constraints=(*previous_problem.path_constraints, limit)
        )

    return derive


def steps(elements: int = ELEMENTS) -> list:
    """Propagated guess, then the four solves (module docstring)."""
    kinds = ("heat_rate", "dynamic_pressure", "normal_load")
    fractions = (HEAT_FRACTION, DYNAMIC_PRESSURE_FRACTION, NORMAL_LOAD_FRACTION)
    limited = [
        Solve(
            name=name,
            number=number,
            derive=add_limit(kind, fraction),
            description=f"adds a {kind.replace('_', ' ')} limit at {fraction:.0%} of the "
            "previous step's peak",
        )
        for number, (name, kind, fraction) in enumerate(
            zip(STEP_NAMES[1:], kinds, fractions, strict=True), start=2
        )
    ]
    return [
        Propagate(
            name="guess",
            number=0,
            vehicle=GUESS_VEHICLE,
            planet=PLANET,
            initial_state=ENTRY,
            final_time_s=20000.0,
            stop_altitude_m=FINAL_ALTITUDE_M,
        ),
        Solve(
            name=STEP_NAMES[0],
            number=1,
            problem=problem(elements),
            description="maximum longitudinal range, no path constraint",
        ),
        *limited,
    ]


# --- analyses ----------------------------------------------------------------------------------
def _limits(problem: GlideProblem) -> dict[str, float]:
    return {constraint.kind: constraint.maximum for constraint in problem.path_constraints}


def step_row(result, outcome) -> dict:
    """One step's numbers: status, range, time, peaks against limits, table coverage."""
    trajectory = outcome.trajectory
    row = {"step": outcome.number, "name": outcome.name, "status": outcome.status_text}
    row["iterations"] = outcome.solve.iterations if outcome.solve else 0
    row["wall_time_s"] = outcome.wall_time_s
    if trajectory is None:
        return row
    first, last = trajectory.initial_state(), trajectory.final_state()
    downrange = (last["longitude"] - first["longitude"]) * outcome.planet.radius_m
    mach = outcome.planet.atmosphere.mach(trajectory.states["altitude"], trajectory.states["speed"])
    alpha = trajectory.controls["angle_of_attack"] * DEG_PER_RAD
    row.update(
        downrange_km=downrange / 1e3,
        flight_time_s=trajectory.final_time,
        final_speed_km_s=last["speed"] / 1e3,
        final_mach=float(mach[-1]),
        mach_min=float(np.min(mach)),
        mach_max=float(np.max(mach)),
        alpha_min_deg=float(np.min(alpha)),
        alpha_max_deg=float(np.max(alpha)),
        in_table=not table_violations(outcome),
    )
    limits = _limits(outcome.problem) if outcome.problem is not None else {}
    for kind, (_, _, factor) in QUANTITIES.items():
        value = peak(outcome, kind)
        row[f"peak_{kind}"] = value * factor
        row[f"limit_{kind}"] = limits.get(kind, math.nan) * factor
        if kind in limits:
            row[f"active_{kind}"] = bool(value >= (1.0 - ACTIVE_TOLERANCE) * limits[kind])
    check = result.verifications.get(outcome.name)
    row["verify_max_state_error"] = check.max_state_error if check is not None else math.nan
    return row


def steps_table(result) -> pd.DataFrame:
    """:func:`step_row` for every solved step."""
    import pandas as pd

    return pd.DataFrame([step_row(result, o) for o in result.outcomes if o.name in STEP_NAMES])


def analyses(result) -> dict[str, pd.DataFrame]:
    return {"cav_h_steps": steps_table(result)}


# --- figures -----------------------------------------------------------------------------------
def _frames(result) -> dict[str, pd.DataFrame]:
    """The solved steps' tables, with the Mach number added."""
    frames = {}
    for outcome in result.outcomes:
        if outcome.name in STEP_NAMES and outcome.name in result.frames:
            frame = result.frames[outcome.name].copy()
            frame["mach"] = outcome.planet.atmosphere.mach(
                frame["altitude_km"].to_numpy() * 1e3, frame["speed_km_s"].to_numpy() * 1e3
            )
            frames[outcome.name] = frame
    return frames


def figures(result, folder) -> list:
    """Profiles of every step against time; each limited quantity with its limits."""
    from pathlib import Path

    from hgvmodel.analysis.plotting import plot_profiles_by_step

    folder = Path(folder)
    frames = _frames(result)
    if not frames:
        return []
    profiles = (
        ("altitude_km", "altitude [km]"),
        ("speed_km_s", "speed [km/s]"),
        ("mach", "Mach number"),
        ("angle_of_attack_deg", "angle of attack [deg]"),
        ("bank_deg", "bank [deg]"),
    )
    paths = [
        plot_profiles_by_step(
            frames, column, folder / f"{column}.png", ylabel=label, title=f"CAV-H: {label}"
        )
        for column, label in profiles
    ]
    for kind, (column, unit, factor) in QUANTITIES.items():
        limits = {}
        for outcome in result.outcomes:
            if outcome.name in frames:
                limits[outcome.name] = _limits(outcome.problem).get(kind, math.nan) * factor
        label = f"{kind.replace('_', ' ')} [{unit}]"
        paths.append(
            plot_profiles_by_step(
                frames,
                column,
                folder / f"{kind}.png",
                ylabel=label,
                limits_kW_m2=limits,
                title=f"CAV-H: {kind.replace('_', ' ')} and its limits",
                limit_unit=unit,
                limit_format=".4g",
            )
        )
    return paths


# --- report ------------------------------------------------------------------------------------
def _cell(value, spec: str) -> str:
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, float) and not math.isfinite(value):
        return "-"
    return format(value, spec) if isinstance(value, int | float) else str(value)


def report_lines(table: pd.DataFrame) -> list[str]:
    """The report's Markdown lines from the steps table."""
    columns = [
        ("name", "step", "s"),
        ("status", "status", "s"),
        ("iterations", "iterations", "d"),
        ("wall_time_s", "wall time [s]", ".1f"),
        ("downrange_km", "downrange [km]", ".1f"),
        ("flight_time_s", "time [s]", ".1f"),
        ("peak_heat_rate", "peak q̇ [kW/m²]", ".5g"),
        ("limit_heat_rate", "q̇ limit", ".5g"),
        ("peak_dynamic_pressure", "peak q [kPa]", ".5g"),
        ("limit_dynamic_pressure", "q limit", ".5g"),
        ("peak_normal_load", "peak load [m/s²]", ".5g"),
        ("limit_normal_load", "load limit", ".5g"),
        ("mach_min", "Mach min", ".3f"),
        ("mach_max", "Mach max", ".3f"),
        ("alpha_min_deg", "α min [deg]", ".3f"),
        ("alpha_max_deg", "α max [deg]", ".3f"),
        ("in_table", "in table", "s"),
        ("verify_max_state_error", "re-propagation error", ".1e"),
    ]
    lines = [
        "| " + " | ".join(title for _, title, _ in columns) + " |",
        "|" + "---|" * len(columns),
    ]
    for row in table.to_dict("records"):
        cells = [_cell(row.get(key, math.nan), spec) for key, _, spec in columns]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def activity_lines(table: pd.DataFrame) -> list[str]:
    """Which limits are active in each limited step."""
    lines = []
    for row in table.to_dict("records"):
        flags = [
            f"{kind.replace('_', ' ')} {'active' if row[f'active_{kind}'] else 'inactive'} "
            f"(peak / limit {row[f'peak_{kind}'] / row[f'limit_{kind}']:.4f})"
            for kind in QUANTITIES
            if isinstance(row.get(f"active_{kind}"), bool | np.bool_)
        ]
        if flags:
            lines.append(f"- {row['name']}: " + ", ".join(flags))
    return lines


def final_speed_lines(table: pd.DataFrame) -> list[str]:
    """A note if the glides end at the table's lowest Mach number (the speed bound)."""
    import pandas as pd

    low = TABLE.mach_range[0]
    final = table["final_mach"].dropna() if "final_mach" in table else pd.Series(dtype=float)
    if final.empty or not np.all(np.abs(final - low) <= 1e-3 * low):
        return []
    return [
        f"Every glide ends at Mach {low:g}, the table's lowest Mach number and the speed bound "
        "(a longer glide would slow down further; the table does not cover it).",
        "",
    ]


def report(result, out):
    """``OUT/report.md``; then an :class:`InputError` if any solution left the table."""
    from pathlib import Path

    from hgvmodel.storage import atomic_write_text

    table = result.tables.get("cav_h_steps")
    if table is None:
        table = steps_table(result)
    lines = [
        "# CAV-H maximum-range glide under heat-rate, dynamic-pressure and load limits",
        "",
        f"Entry 80 km, 7 km/s, level, due east; final altitude {FINAL_ALTITUDE_M / 1e3:g} km; "
        "maximize downrange. CAV-H: 907 kg, 0.4839 m², CL/CD from the 7 x 3 (Mach, α) table "
        "(Phillips 2003, via public code), Rn = 0.1 m (assumed); thesis Earth (exponential "
        f"atmosphere, speed of sound {SPEED_OF_SOUND_M_S:.2f} m/s). Heat rate: Chapman. "
        f"Limits: {HEAT_FRACTION:.0%}, {DYNAMIC_PRESSURE_FRACTION:.0%} and "
        f"{NORMAL_LOAD_FRACTION:.0%} of the previous step's peak; active = peak within "
        f"{ACTIVE_TOLERANCE:.1%} of the limit.",
        "",
        *report_lines(table),
        "",
        "Active limits:",
        "",
        *activity_lines(table),
        "",
        *final_speed_lines(table),
    ]
    path = Path(out) / "report.md"
    atomic_write_text(path, "\n".join(lines))
    for outcome in result.outcomes:
        if outcome.name in STEP_NAMES:
            check_in_table(outcome)
    return path


def study(case: str | None = None, elements: int = ELEMENTS):
    """The CAV-H study as a :class:`hgvmodel.study.Study` named ``cav_h``.

    Parameters
    ----------
    case : None
        The study has one case; ``--case`` is rejected.
    elements : int
        Finite elements (3 Radau points each), 1..5000.
    """
    from hgvmodel.study import Study

    if case is not None:
        raise InputError(f"study cav_h has no cases, got --case {case!r}")
    require_int("elements", elements, 1, 5000)
    return Study(
        name="cav_h",
        description="CAV-H (tabulated aerodynamics) maximum-range glide: unconstrained, then "
        "heat-rate, dynamic-pressure and normal-load limits by continuation",
        steps=tuple(steps(elements)),
        solver=SOLVER,
        figures=figures,
        report=report,
        analyses=(analyses,),
        configuration={
            "elements": elements,
            "collocation_points": 3,
            "entry": ENTRY,
            "final_altitude_m": FINAL_ALTITUDE_M,
            "heating_model": HEATING_MODEL,
            "fractions": {
                "heat_rate": HEAT_FRACTION,
                "dynamic_pressure": DYNAMIC_PRESSURE_FRACTION,
                "normal_load": NORMAL_LOAD_FRACTION,
            },
            "speed_of_sound_m_s": SPEED_OF_SOUND_M_S,
        },
    )


if __name__ == "__main__":
    import sys

    from hgvmodel.cli import main

    sys.exit(main(["study", "cav_h", *sys.argv[1:]]))
