"""A study's independent chains on both cores (hgvmodel.study.branches): how steps split into
a trunk and chains, and a study run with its chains in forked workers gives the numbers of a
serial run, stores every step, and resumes from them."""

from __future__ import annotations

import pandas as pd
import pytest

from hgvmodel.constraints import HeatRateLimit
from hgvmodel.continuation import Propagate, Solve
from hgvmodel.physics.vehicle import HARV
from hgvmodel.problem import BoundaryConditions, GlideProblem, Mesh
from hgvmodel.study import Study, branches, run_study

PROBLEM = GlideProblem(
    vehicle=HARV,
    objective="euclidean_range",
    initial=BoundaryConditions(altitude=66e3),
    final=BoundaryConditions(altitude=10e3, longitude=2.9274, latitude=0.1522),
    mesh=Mesh(elements=15, collocation_points=3),
)
GUESS = Propagate(
    name="guess",
    vehicle=HARV,
    stop_altitude_m=10e3,
    shift_to_final={"longitude": 2.9274},
    initial_state=dict(
        altitude=66e3, longitude=0.0, latitude=0.1522, speed=7900.0, flight_path_angle=-0.001,
        heading=0.0,
    ),
)  # fmt: skip


def _limit(model: str, maximum: float) -> dict:
    return dict(path_constraints=(HeatRateLimit(model=model, maximum=maximum),))


def _steps() -> list:
    chains = []
    for model in ("chapman", "galman"):
        chains += [
            Solve(name=f"{model} 1", seed="free", changes=_limit(model, 4.0e6)),
            Solve(name=f"{model} 2", changes=_limit(model, 3.0e6)),  # seeded by the one before
        ]
    return [GUESS, Solve(name="free", problem=PROBLEM), *chains]


def test_steps_split_into_a_trunk_and_chains():
    trunk, chains = branches.plan(_steps())
    assert [step.name for step in trunk] == ["guess", "free"]
    assert [[step.name for step in chain] for chain in chains] == [
        ["chapman 1", "chapman 2"],
        ["galman 1", "galman 2"],
    ]
    # one chain only, or a fork inside a chain: run serially
    linear = _steps()[:4]
    assert branches.plan(linear) == (linear, [])
    forked = [*_steps(), Solve(name="chapman 3", seed="chapman 1", changes=_limit("chapman", 2e6))]
    assert branches.plan(forked) == (forked, [])


def _numbers(summary: pd.DataFrame) -> pd.DataFrame:
    timings = [column for column in summary if column.endswith("time_s") or column == "resumed"]
    return summary.drop(columns=timings)


@pytest.mark.solver
def test_a_study_s_chains_in_parallel_give_the_serial_numbers(tmp_path, monkeypatch):
    study = Study(name="branches", description="two limit chains", steps=tuple(_steps()))
    parallel = run_study(study, tmp_path / "parallel", figures=False, progress=None)
    with monkeypatch.context() as patch:
        patch.setattr(branches, "can_fork", lambda: False)
        serial = run_study(study, tmp_path / "serial", figures=False, progress=None)
    assert parallel.succeeded and serial.succeeded
    assert [o.name for o in parallel.outcomes] == [step.name for step in _steps()]
    assert [o.index for o in parallel.outcomes] == list(range(6))
    pd.testing.assert_frame_equal(_numbers(parallel.summary), _numbers(serial.summary))
    # the trajectory tables the chains' workers encoded are the serial run's, byte for byte
    tables = sorted((tmp_path / "parallel" / "steps").glob("*/trajectory.csv"))
    assert len(tables) == 6
    for path in tables:
        twin = tmp_path / "serial" / "steps" / path.parent.name / "trajectory.csv"
        assert path.read_bytes() == twin.read_bytes()
    # every step was stored (by the workers for the chains) and a rerun loads them all
    again = run_study(study, tmp_path / "parallel", figures=False, progress=None)
    assert all(outcome.resumed for outcome in again.outcomes[1:])
    pd.testing.assert_frame_equal(_numbers(again.summary), _numbers(parallel.summary))
