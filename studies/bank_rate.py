"""What a bank-rate limit does to thesis Step 3 (HARV) and to Betts' shuttle (thesis §5).

Each case is solved without a rate limit and then with the bank angle a collocation state
whose rate is the control, bounded by ``+-limit`` (``GlideProblem.control_rates``,
:mod:`hgvmodel.transcription.control_rates`), through :class:`hgvmodel.ContinuationManager`:

* thesis Steps 0-3 (``hgvmodel_studies.thesis``, the thesis study's solver settings), then
  Step 3 with :data:`THESIS_LIMITS_DEG_S`;
* the shuttle's unconstrained maximum crossrange (``hgvmodel_studies.shuttle``), then with
  :data:`SHUTTLE_LIMITS_DEG_S`.

Each limited solve is seeded by the one before it: the first by the unlimited solution (a new
model: the rate is part of the structure; its rate guess is the finite differences of the
seed's bank, clipped), the next ones by the previous limit (the same model with other bounds,
warm-started). The 5 and 1 deg/s limits do not bind on either optimum -- the shuttle's bank
turns at 0.1 deg/s at most, and the HARV (L/D = 0.014) flies at zero bank -- so the shuttle
goes on to 0.05 and 0.02 deg/s, which do.

``python studies/bank_rate.py --out OUT [--elements 50]`` writes ``OUT/bank_rate.csv`` (one
row per solve: the objective -- Step 3's Euclidean range [km], the shuttle's final latitude
[deg] -- and its change from the unlimited optimum, flight time, the largest ``|d bank/dt|``,
whether the limit is active, the worst excursion beyond it between the nodes, the
re-propagation errors, IPOPT iterations) and ``OUT/bank_rate.png`` (bank and bank-rate
histories of every solve). It exits with 1 if a solve did not converge.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from hgvmodel.analysis.rate_limits import rate_extremes
from hgvmodel.analysis.results import euclidean_range_m
from hgvmodel.analysis.verification import control_polynomials, verify
from hgvmodel.continuation import ContinuationManager, Solve, StepOutcome
from hgvmodel.problem import ControlRates, Mesh
from hgvmodel.solver import SolverOptions
from hgvmodel.storage import atomic_write_csv
from hgvmodel.study import select_steps
from hgvmodel.units import DEG_PER_RAD, RAD_PER_DEG
from hgvmodel.validation import require_int

#: Bank-rate limits [deg/s] of thesis Step 3 and of the shuttle, in continuation order.
THESIS_LIMITS_DEG_S = (5.0, 1.0)
SHUTTLE_LIMITS_DEG_S = (5.0, 1.0, 0.05, 0.02)
THESIS, SHUTTLE = "thesis step 3", "shuttle"
#: A limit counts as active when the largest |rate| is within this fraction of it: the hull
#: rows hold the rate's Bernstein coefficients, so at an active limit the polynomial itself
#: may stay a hair below it (the shuttle at 0.05 deg/s: 1.7e-8 rad/s, 3e-7 relative); the
#: inactive limits here leave a margin of 60 % or more.
ACTIVE_FRACTION = 1.0 - 1e-4


def limit_name(case: str, limit: float) -> str:
    """Name of the solve of ``case`` with bank-rate limit ``limit`` [deg/s]."""
    return f"{case}, bank rate <= {limit:g} deg/s"


def limit_steps(case: str, seed: str, limits: Sequence[float]) -> list[Solve]:
    """One solve per limit [deg/s], the first seeded by ``seed``, each next by the last."""
    steps = []
    for limit in limits:
        rate = limit * RAD_PER_DEG
        steps.append(
            Solve(
                name=limit_name(case, limit),
                seed=seed,
                changes={"control_rates": ControlRates(bank=(-rate, rate))},
                labels={"case": case, "limit_deg_s": f"{limit:g}"},
            )
        )
        seed = steps[-1].name
    return steps


def thesis_steps(elements: int) -> tuple[list, str]:
    """Thesis Steps 0-3 on ``elements`` x 3 Radau points, then Step 3's rate limits; and the
    name of the unlimited solve."""
    from hgvmodel_studies import thesis

    mesh = Mesh(elements=elements, collocation_points=3)
    steps = list(select_steps(tuple(thesis.steps(mesh)), "3"))
    return steps + limit_steps(THESIS, thesis.STEP3, THESIS_LIMITS_DEG_S), thesis.STEP3


def shuttle_steps(elements: int) -> tuple[list, str]:
    """The shuttle's unconstrained case on ``elements`` x 3 points, then its rate limits; and
    the name of the unlimited solve."""
    from hgvmodel_studies import shuttle

    steps = shuttle.steps("unconstrained", elements)
    return steps + limit_steps(SHUTTLE, "unconstrained", SHUTTLE_LIMITS_DEG_S), "unconstrained"


def max_rate(trajectory) -> float:
    """Largest ``|d bank/dt|`` [rad/s]: of the bank's polynomial in every element (between the
    nodes included) and between consecutive nodes (which also sees an unlimited bank's jumps
    at element boundaries)."""
    between = rate_extremes(trajectory, "bank").max_abs
    steps = np.abs(np.diff(trajectory.controls["bank"]) / np.diff(trajectory.time))
    return float(max(between, np.max(steps)))


def objective(case: str, outcome: StepOutcome) -> tuple[str, float]:
    """The case's objective: Step 3's Euclidean range [km], the shuttle's final latitude."""
    if case == THESIS:
        return "euclidean_range_km", euclidean_range_m(outcome.trajectory, outcome.planet) / 1e3
    return "final_latitude_deg", outcome.trajectory.final_state()["latitude"] * DEG_PER_RAD


def case_row(case: str, outcome: StepOutcome) -> dict:
    """One table row for a solve of ``case``."""
    rates = outcome.problem.control_rates if outcome.problem else None
    limit = rates.bank[1] if rates is not None else math.inf
    row = {
        "case": case,
        "bank_rate_limit_deg_s": limit * DEG_PER_RAD,
        "status": outcome.status_text,
        "iterations": outcome.solve.iterations if outcome.solve else 0,
        "model": str(outcome.model_origin or "-"),
    }
    if not outcome.converged or outcome.trajectory is None:
        return row
    trajectory = outcome.trajectory
    check = verify(trajectory, outcome.vehicle, outcome.planet)
    name, value = objective(case, outcome)
    fastest = max_rate(trajectory)
    row.update(
        objective=name,
        objective_value=value,
        flight_time_s=trajectory.final_time,
        max_abs_bank_rate_deg_s=fastest * DEG_PER_RAD,
        limit_active=bool(fastest >= ACTIVE_FRACTION * limit),
        worst_excursion_between_nodes_deg_s=(
            rate_extremes(trajectory, "bank").worst_excursion(rates.bank) * DEG_PER_RAD
            if rates is not None
            else math.nan
        ),
        verify_max_state_error=check.max_state_error,
        verify_max_element_error=check.max_element_error,
        wall_time_s=outcome.wall_time_s,
    )
    return row


def solve_cases(
    elements: int = 50, *, progress: Callable[[str], None] | None = print
) -> dict[str, list[StepOutcome]]:
    """Run both continuations; per case, the unlimited outcome and then the limited ones."""
    from hgvmodel_studies.thesis.definition import COLD_MU_INIT

    require_int("elements", elements, 1, 5000)
    cases = {}
    for case, (steps, unlimited), solver in (
        (THESIS, thesis_steps(elements), SolverOptions(mu_init=COLD_MU_INIT)),
        (SHUTTLE, shuttle_steps(elements), SolverOptions()),
    ):
        manager = ContinuationManager(solver=solver, progress=progress)
        manager.run(steps)
        limited = [s.name for s in steps if isinstance(s, Solve) and s.labels.get("case") == case]
        cases[case] = [manager.outcome(name) for name in (unlimited, *limited)]
    return cases


def table(cases: dict[str, list[StepOutcome]]) -> pd.DataFrame:
    """One row per solve, with the objective's change from the case's unlimited optimum."""
    rows = [case_row(case, outcome) for case, outcomes in cases.items() for outcome in outcomes]
    frame = pd.DataFrame(rows)
    if "objective_value" in frame:
        unlimited = frame[np.isinf(frame["bank_rate_limit_deg_s"])]
        reference = frame["case"].map(unlimited.set_index("case")["objective_value"])
        frame.insert(
            frame.columns.get_loc("objective_value") + 1,
            "objective_change",
            frame["objective_value"] - reference,
        )
    return frame


def _rate_history(trajectory, limited: bool) -> tuple[np.ndarray, np.ndarray]:
    """``(time [s], d bank/dt [deg/s])``: the polynomial's derivative densely in every element
    for a rate-limited solve, finite differences between the nodes otherwise."""
    if not limited:
        time, bank = trajectory.time, trajectory.controls["bank"]
        return 0.5 * (time[1:] + time[:-1]), np.diff(bank) / np.diff(time) * DEG_PER_RAD
    edges = trajectory.element_boundaries * trajectory.final_time
    times, rates = [], []
    for (start, coefficients), end in zip(
        control_polynomials(trajectory, "bank"), edges[1:], strict=True
    ):
        local = np.linspace(0.0, end - start, 12)
        times.append(start + local)
        rates.append(np.polyval(np.polyder(np.asarray(coefficients)), local) * DEG_PER_RAD)
    return np.concatenate(times), np.concatenate(rates)


#: Margins of :func:`figure` [in] (``hgvmodel.analysis.canvas.grid_margins``): fixed, not
#: matplotlib's constrained layout; room for tick labels of up to seven characters.
FIGURE_MARGINS_IN = {
    "left": 1.0,
    "right": 0.15,
    "bottom": 0.55,
    "top": 0.35,
    "wgap": 0.9,
    "hgap": 0.6,
}


def figure(cases: dict[str, list[StepOutcome]], path) -> Path:
    """Bank [deg] (top) and bank rate [deg/s] (bottom) vs time, one column per case, one line
    per limit. The rate axis spans 1.3 times the unlimited optimum's largest rate; a solve
    whose rate leaves it (the free initial bank moving in the first element) is named in the
    panel's title."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from hgvmodel.analysis.canvas import grid_margins, save_figure

    canvas = Figure(figsize=(12.0, 7.5), dpi=110)
    FigureCanvasAgg(canvas)
    grid_margins(canvas, 2, len(cases), **FIGURE_MARGINS_IN)
    axes = canvas.subplots(2, len(cases), squeeze=False)
    for column, (case, outcomes) in enumerate(cases.items()):
        _plot_case(axes[0, column], axes[1, column], case, outcomes)
    return save_figure(canvas, Path(path))


def _plot_case(top, bottom, case: str, outcomes: list[StepOutcome]) -> None:
    """One column of :func:`figure`: ``outcomes[0]`` is the unlimited solve."""
    span = 1.3 * max_rate(outcomes[0].trajectory) * DEG_PER_RAD
    off_scale = []
    for outcome in outcomes:
        if outcome.trajectory is None:
            continue
        rates, trajectory = outcome.problem.control_rates, outcome.trajectory
        limit = rates.bank[1] * DEG_PER_RAD if rates is not None else None
        label = "no limit" if limit is None else f"|rate| <= {limit:g} deg/s"
        plain = {"color": "black", "ls": "--", "lw": 1.6, "zorder": 3}
        style = plain if limit is None else {"lw": 1.1}
        top.plot(trajectory.time, trajectory.controls["bank"] * DEG_PER_RAD, label=label, **style)
        time, rate = _rate_history(trajectory, limit is not None)
        bottom.plot(time, rate, label=label, **style)
        if np.max(np.abs(rate)) > span:
            off_scale.append(f"{limit:g} deg/s: {np.max(np.abs(rate)):.2f}")
    note = f" (off scale: {'; '.join(off_scale)} deg/s)" if off_scale else ""
    from hgvmodel.analysis.canvas import TITLE_PLACE

    top.set(ylabel="bank [deg]")
    top.set_title(f"{case}: bank angle", **TITLE_PLACE)
    bottom.set(xlabel="time [s]", ylabel="d bank/dt [deg/s]", ylim=(-span, span))
    bottom.set_title(f"{case}: bank rate{note}", **TITLE_PLACE)
    for ax in (top, bottom):
        ax.grid(True, alpha=0.35)
        ax.legend(fontsize=8)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="bank_rate", description="Bank-rate limits on thesis Step 3 and the shuttle."
    )
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--elements", type=int, default=50, help="finite elements (x3 Radau)")
    arguments = parser.parse_args(argv)
    cases = solve_cases(arguments.elements)
    result = table(cases)
    out = Path(arguments.out)
    path = atomic_write_csv(out / "bank_rate.csv", result)
    picture = figure(cases, out / "bank_rate.png")
    with pd.option_context("display.width", 250, "display.max_columns", None):
        print(result.to_string())
    print(f"wrote {path} and {picture}")
    return 0 if (result["status"] == "optimal").all() else 1


if __name__ == "__main__":
    sys.exit(main())
