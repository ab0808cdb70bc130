"""A study as a graph of tasks (hgvmodel.study.plan, hgvmodel.study.tasks): how steps split
into segments, and a study run on a local Dask cluster gives the numbers, tables and figures
of the serial executor, stores every step, and resumes from them."""

from __future__ import annotations

import pandas as pd
import pytest
from test_path_constraints import GUESS, UNCONSTRAINED

from hgvmodel.constraints import HeatRateLimit
from hgvmodel.continuation import Solve
from hgvmodel.continuation.store import folder_name
from hgvmodel.problem import Mesh
from hgvmodel.study import Study, products, run_study
from hgvmodel.study.plan import segments

PROBLEM = UNCONSTRAINED.with_changes(mesh=Mesh(elements=15, collocation_points=3))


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


def _names(found) -> list[tuple[list[str], str | None, int | None]]:
    return [([step.name for step in s.steps], s.seed, s.parent) for s in found]


def test_steps_split_into_segments_at_each_step_with_two_children():
    assert _names(segments(_steps())) == [
        (["guess", "free"], None, None),
        (["chapman 1", "chapman 2"], "free", 0),
        (["galman 1", "galman 2"], "free", 0),
    ]
    # a linear study is one segment
    assert _names(segments(_steps()[:4])) == [
        (["guess", "free", "chapman 1", "chapman 2"], None, None)
    ]
    # a fork inside a chain: "chapman 1" seeds two steps, each starts a segment of its own
    forked = [*_steps(), Solve(name="chapman 3", seed="chapman 1", changes=_limit("chapman", 2e6))]
    assert _names(segments(forked)) == [
        (["guess", "free"], None, None),
        (["chapman 1"], "free", 0),
        (["chapman 2"], "chapman 1", 1),
        (["galman 1", "galman 2"], "free", 0),
        (["chapman 3"], "chapman 1", 1),
    ]
    # a step seeded by the one before it joins its segment only while that one has no other
    # child; an unseeded solve or a propagation starts one of its own
    alone = [GUESS, Solve(name="cold", problem=PROBLEM, seed=None)]
    assert len(segments(alone)) == 1


def _numbers(summary: pd.DataFrame) -> pd.DataFrame:
    timings = [
        column for column in summary if column.endswith("time_s") or column in ("resumed", "model")
    ]
    return summary.drop(columns=timings)


def _same_outputs(result, alone, out, alone_out) -> None:
    pd.testing.assert_frame_equal(_numbers(result.summary), _numbers(alone.summary))
    tables = sorted((out / "steps").glob("*/trajectory.csv"))
    assert tables
    for path in tables:
        twin = alone_out / "steps" / path.parent.name / "trajectory.csv"
        assert path.read_bytes() == twin.read_bytes()
    for name, check in result.verifications.items():
        assert check.max_state_error == alone.verifications[name].max_state_error
    figures = sorted(p.name for p in (out / "figures" / "verification").glob("*.png"))
    assert figures == sorted(p.name for p in (alone_out / "figures" / "verification").iterdir())


@pytest.mark.solver
def test_a_study_on_a_local_cluster_gives_the_serial_executor_s_outputs(tmp_path):
    study = Study(name="branches", description="two limit chains", steps=tuple(_steps()))
    cluster = run_study(study, tmp_path / "cluster", progress=None, workers=2)
    serial = run_study(study, tmp_path / "serial", progress=None, workers=1)
    assert cluster.executor["executor"] == "dask" and cluster.executor["workers"] == 2
    assert serial.executor["executor"] == "serial"
    assert cluster.succeeded and serial.succeeded
    assert [o.name for o in cluster.outcomes] == [step.name for step in _steps()]
    assert [o.index for o in cluster.outcomes] == list(range(6))
    _same_outputs(cluster, serial, tmp_path / "cluster", tmp_path / "serial")
    # every step was stored (by this process, from what the workers sent back) and a rerun,
    # serial this time, loads them all and gives the same numbers
    again = run_study(study, tmp_path / "cluster", figures=False, progress=None)
    assert all(outcome.resumed for outcome in again.outcomes[1:])
    pd.testing.assert_frame_equal(_numbers(again.summary), _numbers(cluster.summary))


@pytest.mark.solver
def test_a_study_naming_its_verification_figures_gets_only_those(tmp_path):
    steps = tuple(_steps()[:3])
    study = Study(
        name="chosen",
        description="one chosen figure",
        steps=steps,
        verification_figures=("chapman 1",),
    )
    result = run_study(study, tmp_path / "run", progress=None)
    kinds = [(p.kind, p.name) for p in products.product_list(result, tmp_path, figures=True)]
    assert kinds == [(products.VERIFICATION, "chapman 1")]
    drawn = sorted(p.name for p in (tmp_path / "run" / "figures" / "verification").iterdir())
    assert drawn == ["02_chapman_1.png"]


@pytest.mark.solver
def test_each_step_is_checked_and_drawn_as_soon_as_it_is_recorded(tmp_path, monkeypatch):
    # serially, in the order the tasks are submitted and run: a seeding segment's steps get
    # their post-processing tasks (and figures) while it runs, before its children run; the
    # figures of a segment that seeds none are submitted as it completes
    from hgvmodel.execution import SerialExecutor
    from hgvmodel.execution import executor as execution

    events = []
    run_here, submit = execution.run_here, SerialExecutor.submit

    def running(handle):
        events.append(("run", handle.name))
        run_here(handle)

    def submitting(self, function, *args, key, **options):
        events.append(("submit", key))
        return submit(self, function, *args, key=key, **options)

    monkeypatch.setattr(execution, "run_here", running)
    monkeypatch.setattr(SerialExecutor, "submit", submitting)
    study = Study(name="order", description="two limit chains", steps=tuple(_steps()))
    result = run_study(study, tmp_path / "run", progress=None)
    assert result.succeeded
    at = {event: position for position, event in enumerate(events)}
    assert at[("run", "order-segment-0")] < at[("submit", "order-check-1")]  # "free"
    assert at[("submit", "order-check-1")] < at[("run", "order-segment-1")]
    assert at[("submit", "order-verification-1")] < at[("run", "order-segment-1")]
    assert at[("run", "order-segment-1")] < at[("submit", "order-verification-2")]
    assert at[("submit", "order-verification-2")] < at[("run", "order-segment-2")]
    assert ("submit", "order-segment-0-check") not in at  # no check of the whole segment
    drawn = sorted(p.name for p in (tmp_path / "run" / "figures" / "verification").iterdir())
    assert drawn == sorted(f"{folder_name(o.index, o.name)}.png" for o in result.outcomes[1:])
