"""A mission: the CAV-H from an entry state to a target, over two waypoints and around two
no-fly zones, at the highest final speed, reached by continuation.

Objective: **maximize the final speed** (plugin ``final_speed``): a glide vehicle arriving
over its target faster keeps energy for the terminal manoeuvre, and unlike the minimum time
it does not drive the trajectory into the dense air at once (both objectives are offered;
this study uses the speed).

Vehicle and planet as in :mod:`hgvmodel_studies.cav_h` (907 kg, 0.4839 m^2, the (Mach,
angle-of-attack) table of Phillips 2003; the thesis' Earth; speed and angle of attack bounded
to the table, bank within +-80 deg). Entry: 60 km, 5 km/s, level, heading east at (0, 0).
Target: 25 km altitude over (0 N, 40 E). On the way, in this order: waypoint ``w1`` over
(0.7 N, 15 E), zone ``z1`` (150 km around 0.3 S, 21 E), waypoint ``w2`` over (0.56 S, 27 E),
zone ``z2`` (120 km around 1 S, 33 E). The problem has three phases (launch -> w1, w1 -> w2,
w2 -> target), each with its own free duration and :data:`ELEMENTS` x 3 Radau points; every
phase keeps out of both zones (:class:`~hgvmodel.constraints.NoFlyZone`, also enforced at two
points inside every element).

Steps, each seeded by the one before:

0. ``guess``: a propagation at constant 20 deg bank and 15 deg angle of attack down to 25 km.
   A zero-bank seed does not work: the first fixed-target problem seeded by a zero-bank glide
   (or by the maximum-range solution) is degenerate -- a bank of 0 has no first-order effect
   on the ground track, so the latitude rows are linearly dependent at the seed (IPOPT's
   multipliers grow to 1e25 and it stops "infeasible").
1. ``direct``: one phase of :data:`DIRECT_ELEMENTS` elements straight to the target, no zone,
   no waypoint: the unconstrained optimum.
2. ``waypoints within R km`` for R in :data:`WAYPOINT_RADII_KM`: three phases, the ground track
   at the end of phases 1 and 2 within R km of the waypoints (a bound on the squared chord:
   each step only tightens it, on the same model). The zones are in the model from here on,
   at radius 0 (inactive).
3. ``zones x s`` for s in :data:`ZONE_SCALES`: both zones at s times their radii (grown from 0;
   again only bounds change).
4. ``waypoints exact``: the ground track passes exactly over both waypoints (their latitude and
   longitude fixed at the phase boundaries: a new model, seeded by the last step).
5. ``finer mesh``: the same problem on :data:`FINE_ELEMENTS` elements per phase: the
   cross-check of the optimum (the report gives the change of the final speed).

``hgv study mission --out OUT`` writes the study's usual outputs (``summary.csv`` with every
phase's zone columns, trajectories, re-propagation checks, ``manifest.json``) and
``tables/mission_steps.csv`` (per step: final speed, time, the miss distance at each waypoint, each
zone's margin at the nodes and its deepest incursion between the nodes on the re-propagated
trajectory, the re-propagation error), ``ground_track.png`` (every step's track with the zones
and waypoints), altitude, speed and bank profiles, and ``report.md``.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from hgvmodel_studies import cav_h

from hgvmodel.constraints import NoFlyZone
from hgvmodel.continuation import Propagate, Solve
from hgvmodel.errors import InputError
from hgvmodel.phases import MultiPhaseProblem, Phase, Waypoint, is_multi_phase
from hgvmodel.physics.dynamics import great_circle_distance_m
from hgvmodel.problem import BoundaryConditions, GlideProblem, Mesh
from hgvmodel.units import RAD_PER_DEG
from hgvmodel.validation import require_int

if TYPE_CHECKING:
    import pandas as pd

OBJECTIVE = "final_speed"
ENTRY = {**cav_h.ENTRY, "altitude": 60.0e3, "speed": 5000.0}
TARGET = BoundaryConditions(
    altitude=cav_h.FINAL_ALTITUDE_M, latitude=0.0, longitude=40.0 * RAD_PER_DEG
)
#: (name, latitude [deg], longitude [deg]) in the order they are flown over.
WAYPOINTS_DEG = (("w1", 0.7, 15.0), ("w2", -0.56, 27.0))
#: (name, centre latitude [deg], centre longitude [deg], radius [km]).
ZONES_DEG = (("z1", -0.3, 21.0, 150.0), ("z2", -1.0, 33.0, 120.0))
PHASE_NAMES = ("leg_1", "leg_2", "leg_3")

DIRECT_ELEMENTS = 60
#: Elements per phase (3 Radau points each): step 7 (both zones at full size) re-propagates
#: to 1.9e-3 on 25, within the 1e-2 verification tolerance, and to 1.24e-2 on 20, above it.
ELEMENTS = 25
FINE_ELEMENTS = 50
WAYPOINT_RADII_KM = (300.0, 150.0, 50.0, 10.0)
ZONE_SCALES = (0.5, 1.0)
#: The CAV-H study's IPOPT settings, with at most 500 iterations: every step that converges
#: takes fewer (14-250), and a step that does not (growing the zones from 50 to 100 % of their
#: radii at once runs to 3000 iterations) is then retried through an intermediate problem
#: after 500 instead of 3000.
SOLVER = replace(cav_h.SOLVER, max_iterations=500)
#: Bank and angle of attack of the propagated guess [deg].
GUESS_BANK_DEG, GUESS_ALPHA_DEG = 20.0, 15.0

#: Latitude drawn this many times longer than longitude in the ground-track figure.
TRACK_STRETCH = 5.0

DIRECT = "direct"
EXACT = "waypoints exact"
FINE = "finer mesh"


def waypoint_step(radius_km: float) -> str:
    return f"waypoints within {radius_km:g} km"


def zone_step(scale: float) -> str:
    return f"zones x {scale:g}"


def zones(scale: float = 1.0) -> tuple[NoFlyZone, ...]:
    """Both no-fly zones at ``scale`` times their radii."""
    return tuple(
        NoFlyZone(
            zone=name,
            latitude=latitude * RAD_PER_DEG,
            longitude=longitude * RAD_PER_DEG,
            radius_m=scale * radius_km * 1e3,
        )
        for name, latitude, longitude, radius_km in ZONES_DEG
    )


def waypoints(radius_km: float = 0.0) -> tuple[Waypoint, ...]:
    """Both waypoints, passed within ``radius_km`` (0: exactly over them)."""
    return tuple(
        Waypoint(
            name=name,
            latitude=latitude * RAD_PER_DEG,
            longitude=longitude * RAD_PER_DEG,
            radius_m=radius_km * 1e3,
        )
        for name, latitude, longitude in WAYPOINTS_DEG
    )


def direct_problem(elements: int = DIRECT_ELEMENTS) -> GlideProblem:
    """Straight to the target, one phase: no waypoint, no zone."""
    return GlideProblem(
        vehicle=cav_h.CAV_H,
        objective=OBJECTIVE,
        planet=cav_h.PLANET,
        bounds=cav_h.bounds(),
        initial=BoundaryConditions(**ENTRY),
        final=TARGET,
        mesh=Mesh(elements=elements, collocation_points=3),
    )


def mission_problem(
    waypoint_radius_km: float, zone_scale: float, elements: int = ELEMENTS
) -> MultiPhaseProblem:
    """The three phases: launch -> w1 -> w2 -> target, both zones in every phase."""
    passes = (*waypoints(waypoint_radius_km), None)
    keep_out = zones(zone_scale)
    phases = tuple(
        Phase(
            name=name,
            bounds=cav_h.bounds(),
            initial=BoundaryConditions(**ENTRY) if number == 0 else BoundaryConditions(),
            final=TARGET if waypoint is None else BoundaryConditions(),
            path_constraints=keep_out,
            mesh=Mesh(elements=elements, collocation_points=3),
            waypoint=waypoint,
        )
        for number, (name, waypoint) in enumerate(zip(PHASE_NAMES, passes, strict=True))
    )
    return MultiPhaseProblem(
        phases=phases, vehicle=cav_h.CAV_H, objective=OBJECTIVE, planet=cav_h.PLANET
    )


def solve_names() -> tuple[str, ...]:
    """The solves' names, in order."""
    return (
        DIRECT,
        *(waypoint_step(radius) for radius in WAYPOINT_RADII_KM),
        *(zone_step(scale) for scale in ZONE_SCALES),
        EXACT,
        FINE,
    )


def steps(elements: int = ELEMENTS, fine_elements: int = FINE_ELEMENTS) -> list:
    """The propagated guess, then the solves of the module docstring, in order."""
    problems = [
        (direct_problem(), "straight to the target, one phase"),
        *(
            (
                mission_problem(radius, 0.0, elements),
                f"three phases, waypoints within {radius:g} km, zones at radius 0",
            )
            for radius in WAYPOINT_RADII_KM
        ),
        *(
            (
                mission_problem(WAYPOINT_RADII_KM[-1], scale, elements),
                f"no-fly zones at {scale:.0%} of their radii",
            )
            for scale in ZONE_SCALES
        ),
        (mission_problem(0.0, 1.0, elements), "the ground track exactly over both waypoints"),
        (
            mission_problem(0.0, 1.0, fine_elements),
            f"cross-check on {fine_elements} elements per phase",
        ),
    ]
    solves = [
        Solve(name=name, number=number, problem=problem, description=description)
        for number, (name, (problem, description)) in enumerate(
            zip(solve_names(), problems, strict=True), start=1
        )
    ]
    guess = Propagate(
        name="guess",
        number=0,
        vehicle=cav_h.GUESS_VEHICLE,
        planet=cav_h.PLANET,
        initial_state=ENTRY,
        bank=GUESS_BANK_DEG * RAD_PER_DEG,
        angle_of_attack=GUESS_ALPHA_DEG * RAD_PER_DEG,
        final_time_s=20000.0,
        stop_altitude_m=TARGET.altitude,
    )
    return [guess, *solves]


# --- analyses ----------------------------------------------------------------------------------
def waypoint_misses_km(outcome) -> dict[str, float]:
    """Great-circle distance [km] from each waypoint to the ground track at the end of the
    phase it closes (NaN for the single-phase step)."""
    misses = dict.fromkeys((name for name, _, _ in WAYPOINTS_DEG), math.nan)
    if not is_multi_phase(outcome.problem) or outcome.trajectory is None:
        return misses
    radius = outcome.planet.radius_m
    for part, (name, latitude, longitude) in zip(
        outcome.trajectory.parts, WAYPOINTS_DEG, strict=False
    ):
        end = part.final_state()
        distance = great_circle_distance_m(
            end["latitude"],
            end["longitude"],
            latitude * RAD_PER_DEG,
            longitude * RAD_PER_DEG,
            radius,
        )
        misses[name] = float(distance) / 1e3
    return misses


def zone_columns(summary_row: dict, zone: str) -> dict[str, float]:
    """A zone's margin at the nodes [km] (the smallest over the phases) and its deepest
    incursion between the nodes [km] (the largest), from the study summary's per-phase
    columns."""
    margins = [v for k, v in summary_row.items() if k.endswith(f"no_fly_{zone}_margin_km")]
    incursions = [
        v
        for k, v in summary_row.items()
        if k.endswith(f"no_fly_{zone}_worst_incursion_between_nodes_km")
    ]
    return {
        f"{zone}_margin_km": min(margins, default=math.nan),
        f"{zone}_worst_incursion_between_nodes_km": max(incursions, default=math.nan),
    }


def step_row(result, outcome) -> dict:
    """One solve's mission figures (module docstring)."""
    row = {"step": outcome.number, "name": outcome.name, "status": outcome.status_text}
    row["iterations"] = outcome.solve.iterations if outcome.solve else 0
    row["attempts"] = len(outcome.attempts)
    row["wall_time_s"] = outcome.wall_time_s
    row["model_origin"] = outcome.model_origin
    if outcome.trajectory is None:
        return row
    row["final_speed_m_s"] = float(outcome.trajectory.final_state()["speed"])
    row["flight_time_s"] = float(outcome.trajectory.final_time)
    for name, miss in waypoint_misses_km(outcome).items():
        row[f"{name}_miss_km"] = miss
    summary = result.summary
    matching = summary[summary["name"] == outcome.name].to_dict("records")
    for zone, *_ in ZONES_DEG:
        row.update(zone_columns(matching[0] if matching else {}, zone))
    check = result.verifications.get(outcome.name)
    row["verify_max_state_error"] = check.max_state_error if check is not None else math.nan
    return row


def steps_table(result) -> pd.DataFrame:
    import pandas as pd

    names = solve_names()
    return pd.DataFrame([step_row(result, o) for o in result.outcomes if o.name in names])


def analyses(result) -> dict[str, pd.DataFrame]:
    return {"mission_steps": steps_table(result)}


# --- figures -----------------------------------------------------------------------------------
def figures(result, folder) -> list[Path]:
    """The ground track of every solve, with the zones and waypoints; altitude, speed and bank
    against time."""
    from hgvmodel.analysis.maps import plot_ground_track
    from hgvmodel.analysis.plotting import plot_profiles_by_step

    folder = Path(folder)
    frames = {
        name: frame
        for name, frame in result.frames.items()
        if name in (DIRECT, waypoint_step(WAYPOINT_RADII_KM[-1]), zone_step(1.0), EXACT, FINE)
    }
    if not frames:
        return []
    marks = [(w.name, w.latitude, w.longitude) for w in waypoints()]
    paths = [
        plot_ground_track(
            frames,
            folder / "ground_track.png",
            zones=zones(),
            planet_radius_m=cav_h.PLANET.radius_m,
            waypoints=marks,
            title=f"CAV-H mission: ground tracks (latitude stretched x{TRACK_STRETCH:g})",
            latitude_stretch=TRACK_STRETCH,
        )
    ]
    for column, label in (
        ("altitude_km", "altitude [km]"),
        ("speed_km_s", "speed [km/s]"),
        ("bank_deg", "bank [deg]"),
    ):
        paths.append(
            plot_profiles_by_step(
                frames, column, folder / f"{column}.png", ylabel=label, title=f"Mission: {label}"
            )
        )
    return paths


# --- report ------------------------------------------------------------------------------------
#: The report's columns: (mission_steps column, header, format).
REPORT_COLUMNS = (
    ("name", "step", None),
    ("status", "status", None),
    ("iterations", "iterations", "d"),
    ("attempts", "attempts", "d"),
    ("wall_time_s", "wall time [s]", ".1f"),
    ("model_origin", "model", None),
    ("final_speed_m_s", "final speed [m/s]", ".2f"),
    ("flight_time_s", "time [s]", ".1f"),
    ("w1_miss_km", "w1 miss [km]", ".3g"),
    ("w2_miss_km", "w2 miss [km]", ".3g"),
    ("z1_margin_km", "z1 margin [km]", ".3g"),
    ("z1_worst_incursion_between_nodes_km", "z1 incursion between nodes [km]", ".2g"),
    ("z2_margin_km", "z2 margin [km]", ".3g"),
    ("z2_worst_incursion_between_nodes_km", "z2 incursion between nodes [km]", ".2g"),
    ("verify_max_state_error", "re-propagation error", ".1e"),
)


def table_lines(table: pd.DataFrame) -> list[str]:
    """The steps table as Markdown (a missing column: empty cells)."""
    from hgvmodel_studies.markdown import markdown_table

    keys = [key for key, _, _ in REPORT_COLUMNS]
    shown = table.reindex(columns=keys)
    formats = {key: spec for key, _, spec in REPORT_COLUMNS if spec is not None}
    headers = {key: title for key, title, _ in REPORT_COLUMNS}
    return [markdown_table(shown, formats, headers)]


def cross_check_lines(table: pd.DataFrame, elements: int = ELEMENTS) -> list[str]:
    """The finer mesh's (``2 elements`` per phase) final speed against the mission's."""
    import pandas as pd

    speeds = table.set_index("name").get("final_speed_m_s", pd.Series(dtype=float))
    coarse, fine = speeds.get(EXACT, math.nan), speeds.get(FINE, math.nan)
    if not (math.isfinite(coarse) and math.isfinite(fine)):
        return ["Mesh cross-check: not available (a step did not converge)."]
    return [
        f"Mesh cross-check: {2 * elements} elements per phase give a final speed of "
        f"{fine:.3f} m/s against {coarse:.3f} m/s on {elements} "
        f"(difference {fine - coarse:+.3g} m/s, {(fine - coarse) / coarse:+.2e} relative)."
    ]


def report(result, out) -> Path:
    from hgvmodel.storage import atomic_write_text

    table = result.tables.get("mission_steps")
    if table is None:
        table = steps_table(result)
    waypoint_text = ", ".join(f"{n} ({lat:g} N, {lon:g} E)" for n, lat, lon in WAYPOINTS_DEG)
    zone_text = ", ".join(
        f"{n} ({r:g} km around {lat:g} N, {lon:g} E)" for n, lat, lon, r in ZONES_DEG
    )
    lines = [
        "# CAV-H mission: two waypoints, two no-fly zones, maximum final speed",
        "",
        f"Entry {ENTRY['altitude'] / 1e3:g} km, {ENTRY['speed']:g} m/s, level, due east from "
        f"(0, 0); target {TARGET.altitude / 1e3:g} km over (0 N, 40 E). Waypoints: "
        f"{waypoint_text}. No-fly zones: {zone_text}. Maximize the final speed. "
        "Margins are at the collocation nodes (the smallest over the phases); incursions are "
        "the deepest point inside a zone on the re-propagated trajectory between the nodes. "
        "Iterations are the last attempt's; a step with more than one attempt was retried "
        "(through an intermediate problem: see manifest.json).",
        "",
        *table_lines(table),
        "",
        *cross_check_lines(table, result.study.configuration["elements_per_phase"]),
        "",
    ]
    path = Path(out) / "report.md"
    atomic_write_text(path, "\n".join(lines))
    return path


def study(case: str | None = None, elements: int = ELEMENTS):
    """The mission study as a :class:`hgvmodel.study.Study` named ``mission``.

    Parameters
    ----------
    case : None
        The study has one case; ``--case`` is rejected.
    elements : int
        Finite elements per phase of the mission (3 Radau points each), 1..1000; the
        cross-check uses twice as many.
    """
    from hgvmodel.study import Study

    if case is not None:
        raise InputError(f"study mission has no cases, got --case {case!r}")
    require_int("elements", elements, 1, 1000)
    return Study(
        name="mission",
        description="CAV-H from entry to a target over two waypoints and around two no-fly "
        "zones, maximum final speed, by continuation",
        steps=tuple(steps(elements, 2 * elements)),
        solver=SOLVER,
        figures=figures,
        report=report,
        analyses=(analyses,),
        configuration={
            "objective": OBJECTIVE,
            "entry": ENTRY,
            "waypoints_deg": WAYPOINTS_DEG,
            "zones_deg": ZONES_DEG,
            "elements_per_phase": elements,
            "waypoint_radii_km": WAYPOINT_RADII_KM,
            "zone_scales": ZONE_SCALES,
        },
    )


if __name__ == "__main__":
    import sys

    from hgvmodel.cli import main

    sys.exit(main(["study", "mission", *sys.argv[1:]]))
