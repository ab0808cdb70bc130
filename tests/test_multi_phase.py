"""Multi-phase problems solved: Betts' shuttle in two phases.

With the boundary left free, two phases of 25 elements give the single-phase optimum on 50
(measured: 34.14122 vs 34.14119 deg, 2008.582 vs 2008.585 s; Betts 34.1412 deg, 2008.59 s).
A waypoint at the phase boundary, pulled in by continuation (its radius 800 -> 300 -> 50 km,
then exact), costs crossrange, and every shrinking step reuses or clones the model.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgvmodel import ContinuationManager, InputError, Solve, verify
from hgvmodel.analysis.results import summary_row, trajectory_frame
from hgvmodel.continuation.store import StepStore
from hgvmodel.phases import MultiPhaseProblem, Phase, Waypoint
from hgvmodel.problem import Mesh
from hgvmodel.trajectory import PhasedTrajectory
from hgvmodel.transcription import build_model, trajectory_from_model
from hgvmodel.transcription.context import MultiPhaseContext

pytestmark = pytest.mark.solver

WAYPOINT_LATITUDE, WAYPOINT_LONGITUDE = math.radians(9.0), math.radians(45.0)


def two_phases(waypoint=None, *, glide_constraints=(), continuous_controls=False):
    from hgvmodel_studies import shuttle

    phases = (
        Phase(
            name="entry",
            bounds=shuttle.BOUNDS,
            initial=shuttle.INITIAL,
            mesh=Mesh(elements=25),
            waypoint=waypoint,
        ),
        Phase(
            name="glide",
            bounds=shuttle.BOUNDS,
            final=shuttle.FINAL,
            mesh=Mesh(elements=25),
            path_constraints=glide_constraints,
        ),
    )
    return MultiPhaseProblem(
        phases=phases,
        vehicle=shuttle.SHUTTLE,
        objective="crossrange",
        planet=shuttle.PLANET,
        continuous_controls=continuous_controls,
    )


def waypoint(radius_m: float) -> Waypoint:
    return Waypoint(
        name="w1", latitude=WAYPOINT_LATITUDE, longitude=WAYPOINT_LONGITUDE, radius_m=radius_m
    )


@pytest.fixture(scope="module")
def single():
    from hgvmodel_studies import shuttle

    manager = ContinuationManager(keep_models=True)
    manager.run_step(Solve(name="single", problem=shuttle.problem(elements=50)))
    return manager


def test_two_phases_with_a_free_boundary_give_the_single_phase_optimum(single):
    outcome = single.run_step(Solve(name="two phases", problem=two_phases(), seed="single"))
    assert outcome.converged, outcome.status
    trajectory = outcome.trajectory
    assert isinstance(trajectory, PhasedTrajectory) and trajectory.phase_names == ("entry", "glide")
    reference = single.outcome("single").trajectory
    latitude = math.degrees(trajectory.final_state()["latitude"])
    assert latitude == pytest.approx(math.degrees(reference.final_state()["latitude"]), abs=1e-4)
    assert trajectory.final_time == pytest.approx(reference.final_time, abs=0.05)
    assert latitude == pytest.approx(34.1412, abs=3e-4)  # Betts
    # the state is continuous across the boundary, which is free (not at half time)
    entry, glide = trajectory.parts
    for name in entry.states:
        assert entry.states[name][-1] == pytest.approx(glide.states[name][0], rel=1e-9, abs=1e-9)
    assert 0.2 < entry.final_time / trajectory.final_time < 0.9
    # re-propagated through both phases, from the first phase's start
    check = verify(trajectory, outcome.vehicle, outcome.planet)
    assert check.max_state_error < 1e-3
    frame = trajectory_frame(trajectory, outcome.vehicle, outcome.planet)
    assert list(frame["phase"].unique()) == ["entry", "glide"]
    assert np.all(np.diff(frame["time_s"]) >= 0.0)
    row = summary_row(outcome, frame, check)
    assert row["mesh"] == "25x3+25x3" and row["flight_time_s"] == pytest.approx(
        trajectory.final_time
    )


def test_a_waypoint_pulled_in_by_continuation(single):
    manager = single
    previous = "single"
    latitudes = []
    for radius in (800e3, 300e3, 50e3, 0.0):
        outcome = manager.run_step(
            Solve(
                name=f"waypoint {radius:.0f}", problem=two_phases(waypoint(radius)), seed=previous
            )
        )
        assert outcome.converged, (radius, outcome.status)
        end = outcome.trajectory.parts[0].final_state()
        chord = _chord(end["latitude"], end["longitude"], 6.371203925e6)
        assert chord <= 2 * 6.371203925e6 * math.sin(radius / (2 * 6.371203925e6)) + 1.0
        latitudes.append(outcome.trajectory.final_state()["latitude"])
        if 0.0 < radius < 800e3:
            assert outcome.model_origin in ("cloned", "reused")  # the radius is only a bound
        previous = outcome.name
    assert end["latitude"] == pytest.approx(WAYPOINT_LATITUDE, abs=1e-12)  # exact: fixed
    assert latitudes[-1] < latitudes[0] - math.radians(0.01)  # the detour costs crossrange


def _chord(latitude, longitude, radius):
    a = np.array(
        [
            math.cos(latitude) * math.cos(longitude),
            math.cos(latitude) * math.sin(longitude),
            math.sin(latitude),
        ]
    )
    b = np.array(
        [
            math.cos(WAYPOINT_LATITUDE) * math.cos(WAYPOINT_LONGITUDE),
            math.cos(WAYPOINT_LATITUDE) * math.sin(WAYPOINT_LONGITUDE),
            math.sin(WAYPOINT_LATITUDE),
        ]
    )
    return radius * float(np.linalg.norm(a - b))


def test_a_path_constraint_in_one_phase_is_reported_for_it(single, tmp_path):
    from hgvmodel_studies import shuttle

    limited = two_phases(glide_constraints=(shuttle.HEAT_LIMIT,))
    manager = ContinuationManager(store=StepStore(tmp_path))
    manager.outcomes.append(single.outcome("single"))
    outcome = manager.run_step(Solve(name="limited", problem=limited, seed="single"))
    assert outcome.converged, outcome.status
    row = summary_row(outcome, None, verify(outcome.trajectory, outcome.vehicle, outcome.planet))
    assert (
        "glide_heat_rate_shuttle_max_W_m2" in row and "entry_heat_rate_shuttle_max_W_m2" not in row
    )
    assert row["glide_heat_rate_shuttle_margin"] > -1e-6
    # stored and loaded back as the same phased trajectory
    again = ContinuationManager(store=StepStore(tmp_path))
    again.outcomes.append(single.outcome("single"))
    loaded = again.run_step(Solve(name="limited", problem=limited, seed="single"))
    assert loaded.resumed and isinstance(loaded.trajectory, PhasedTrajectory)
    for part, stored in zip(outcome.trajectory.parts, loaded.trajectory.parts, strict=True):
        np.testing.assert_array_equal(part.states["speed"], stored.states["speed"])
        np.testing.assert_array_equal(part.element_boundaries, stored.element_boundaries)


def test_continuous_controls_are_linked(single):
    outcome = single.run_step(
        Solve(name="controls linked", problem=two_phases(continuous_controls=True), seed="single")
    )
    assert outcome.converged, outcome.status
    entry, glide = outcome.trajectory.parts
    for name in ("bank", "angle_of_attack"):
        assert entry.controls[name][-1] == pytest.approx(glide.controls[name][0], abs=1e-9)


def test_a_multi_phase_objective_sees_the_whole_trajectory_only():
    model = build_model(two_phases())
    context = MultiPhaseContext([])
    with pytest.raises(InputError, match="state, controls and heat_rate at a point belong"):
        context.state(0.0)
    assert model.find_component("link_altitude") is not None
    assert len(model.link_altitude) == 1 and model.find_component("link_bank") is None


def test_a_glide_problem_is_the_one_phase_case_of_the_same_path(single):
    """One builder, one extraction, one re-propagation: a GlideProblem's one phase is its
    model itself, its trajectory that phase's, and verifying it with its vehicle as the one
    phase's gives the same check."""
    from hgvmodel_studies import shuttle

    from hgvmodel.phases import phase_view

    problem = shuttle.problem(elements=50)
    view = phase_view(problem)
    assert view.top_level and view.problems == (problem,) and view.column_prefixes == ("",)
    model = single.outcome("single").model
    assert view.blocks(model) == [model]
    assert model.find_component("phases") is None and model.find_component("link_altitude") is None

    trajectory = single.outcome("single").trajectory
    assert len(trajectory.phases) == 1 and trajectory.phases[0] is trajectory
    assert trajectory.with_phases([trajectory]) is trajectory
    alone = verify(trajectory, problem.vehicle, problem.planet)
    as_phases = verify(trajectory, view.vehicles, problem.planet)
    assert as_phases.max_state_error == alone.max_state_error
    assert not isinstance(as_phases.propagated, PhasedTrajectory)
    np.testing.assert_array_equal(as_phases.element_errors, alone.element_errors)


def test_one_named_phase_is_a_block_without_links():
    from hgvmodel_studies import shuttle

    problem = MultiPhaseProblem(
        phases=(
            Phase(
                name="only",
                bounds=shuttle.BOUNDS,
                initial=shuttle.INITIAL,
                final=shuttle.FINAL,
                mesh=Mesh(elements=4),
            ),
        ),
        vehicle=shuttle.SHUTTLE,
        objective="crossrange",
        planet=shuttle.PLANET,
    )
    model = build_model(problem)
    assert len(model.phases) == 1 and model.find_component("link_altitude") is None
    trajectory = trajectory_from_model(model)
    assert isinstance(trajectory, PhasedTrajectory) and trajectory.phase_names == ("only",)
