"""The mission study end to end: CAV-H over two waypoints and around two no-fly zones, maximum
final speed, by continuation. Checked against what must hold whatever the numbers: every added
requirement can only lower the optimum (each step's feasible set lies inside its seed's), the
zones hold on the re-propagated trajectory between the nodes, the waypoints are passed within
their radii, and a mesh twice as fine gives the same optimum."""

from __future__ import annotations

import math

import pytest
from hgvmodel_studies import mission

from hgvmodel import registry
from hgvmodel.errors import InputError
from hgvmodel.phases import MultiPhaseProblem
from hgvmodel.study import run_study


def test_the_study_is_registered_and_takes_no_case():
    assert registry.studies.get("mission") is mission.study
    study = mission.study()
    assert [step.name for step in study.steps] == ["guess", *mission.solve_names()]
    with pytest.raises(InputError, match="no cases"):
        mission.study(case="x")
    with pytest.raises(InputError, match="elements"):
        mission.study(elements=0)


def test_the_mission_problem_has_three_linked_phases_with_both_zones():
    problem = mission.mission_problem(10.0, 1.0)
    assert isinstance(problem, MultiPhaseProblem)
    assert [phase.name for phase in problem.phases] == list(mission.PHASE_NAMES)
    for phase in problem.phases:
        assert {zone.zone for zone in phase.path_constraints} == {"z1", "z2"}
    assert [p.waypoint.name for p in problem.phases[:2]] == ["w1", "w2"]
    assert problem.phases[2].waypoint is None
    # growing a zone or pulling in a waypoint changes bounds only: the same model structure
    assert (
        mission.mission_problem(300.0, 0.0).structure_key()
        == mission.mission_problem(10.0, 1.0).structure_key()
    )


@pytest.mark.solver
@pytest.mark.slow
def test_the_mission_is_reached_by_continuation(tmp_path):
    result = run_study(mission.study(), tmp_path, progress=None)
    assert result.succeeded
    table = result.tables["mission_steps"].set_index("name")
    assert (table["status"] == "optimal").all()

    # every step from the first three-phase one only adds or tightens requirements
    chain = list(mission.solve_names()[1:-1])
    speeds = table.loc[chain, "final_speed_m_s"].to_numpy()
    assert all(later <= earlier + 0.05 for earlier, later in zip(speeds, speeds[1:], strict=False))
    assert speeds[-1] < table.loc[mission.DIRECT, "final_speed_m_s"] - 100.0  # the detour costs

    for radius in mission.WAYPOINT_RADII_KM:
        row = table.loc[mission.waypoint_step(radius)]
        assert row["w1_miss_km"] <= radius + 1e-3 and row["w2_miss_km"] <= radius + 1e-3
    for name in (mission.EXACT, mission.FINE):
        row = table.loc[name]
        assert row["w1_miss_km"] < 1e-6 and row["w2_miss_km"] < 1e-6
        for zone in ("z1", "z2"):
            assert row[f"{zone}_margin_km"] > -1e-3  # at the nodes
            assert row[f"{zone}_worst_incursion_between_nodes_km"] < 0.1  # re-propagated
        assert row["verify_max_state_error"] < 1e-2
    # both zones shape the final track: each is touched (margin within 2 km)
    final = table.loc[mission.FINE]
    assert final["z1_margin_km"] < 2.0 and final["z2_margin_km"] < 2.0

    # the cross-check: twice the elements per phase, the same optimum to 1e-3
    coarse = table.loc[mission.EXACT, "final_speed_m_s"]
    fine = table.loc[mission.FINE, "final_speed_m_s"]
    assert math.isclose(fine, coarse, rel_tol=1e-3)
    assert "Mesh cross-check" in (tmp_path / "report.md").read_text()
    assert (tmp_path / "figures" / "ground_track.png").stat().st_size > 10_000
