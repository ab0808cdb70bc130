"""A study's independent chains on both cores (hgvmodel.study.branches): how steps split into
a trunk and chains, and a study run with its chains in forked workers gives the numbers of a
serial run, stores every step, and resumes from them. The steps solved in the study's own
process (the trunk, or a serial run's) are post-processed on the side worker as they are
recorded: the same checks, tables and figures as without it, each figure drawn once."""

from __future__ import annotations

import os
import time

import pandas as pd
import pytest

from hgvmodel.constraints import HeatRateLimit
from hgvmodel.continuation import Propagate, Solve
from hgvmodel.physics.vehicle import HARV
from hgvmodel.problem import BoundaryConditions, GlideProblem, Mesh
from hgvmodel.study import Study, branches, products, run_study
from hgvmodel.study import parallel as parallel_module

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


# the side worker: the steps solved in this process, post-processed as they are recorded


def _drawing_recorded(monkeypatch, folder):
    """Record every verification figure drawn (``<figure>.<pid>`` files in ``folder``),
    wherever it is drawn: forked workers inherit the patch."""
    folder.mkdir()
    draw = products.draw_verification

    def recorded(trajectory, propagated, path, title):
        (folder / f"{path.stem}.{os.getpid()}").touch()
        return draw(trajectory, propagated, path, title)

    monkeypatch.setattr(products, "draw_verification", recorded)
    # the runner imported it by name
    monkeypatch.setattr("hgvmodel.study.runner.draw_verification", recorded)


def _drawn(folder) -> dict[str, list[int]]:
    drawn: dict[str, list[int]] = {}
    for marker in folder.iterdir():
        figure, pid = marker.name.rsplit(".", 1)
        drawn.setdefault(figure, []).append(int(pid))
    return drawn


def _side_work_started(monkeypatch):
    """Make the side worker's collect() wait until what was sent has started, so that it is
    not taken back (it would be when the steps end before the worker took it: a race the
    tests must not depend on)."""
    from hgvmodel.study.side_worker import SideWorker

    collect = SideWorker.collect

    def collect_started(self):
        for future in self._futures.values():
            while not (future.running() or future.done()):
                time.sleep(0.01)
        return collect(self)

    monkeypatch.setattr(SideWorker, "collect", collect_started)


def _without_forks(monkeypatch, study, out):
    with monkeypatch.context() as patch:
        patch.setattr(parallel_module, "usable_cpus", lambda: 1)
        return run_study(study, out, progress=None)


def _same_outputs(result, alone, out, alone_out) -> None:
    pd.testing.assert_frame_equal(_numbers(result.summary), _numbers(alone.summary))
    for path in sorted((out / "steps").glob("*/trajectory.csv")):
        twin = alone_out / "steps" / path.parent.name / "trajectory.csv"
        assert path.read_bytes() == twin.read_bytes()
    for name, check in result.verifications.items():
        assert check.max_state_error == alone.verifications[name].max_state_error
    figures = sorted(p.name for p in (out / "figures" / "verification").glob("*.png"))
    assert figures == sorted(p.name for p in (alone_out / "figures" / "verification").iterdir())


@pytest.mark.solver
def test_a_serial_run_post_processes_all_but_its_last_step_on_the_side(tmp_path, monkeypatch):
    if not parallel_module.can_fork():
        pytest.skip("this machine cannot fork two workers")
    steps = tuple(_steps()[:3])  # guess, free, chapman 1: no fork
    study = Study(name="serial", description="three steps", steps=steps)
    _drawing_recorded(monkeypatch, tmp_path / "drawn")
    _side_work_started(monkeypatch)
    result = run_study(study, tmp_path / "run", progress=None)
    drawn = _drawn(tmp_path / "drawn")
    assert result.succeeded and result.verified
    # one figure per solved step, each drawn once; the first solve's while the next solved
    assert sorted(drawn) == ["01_free", "02_chapman_1"]
    assert all(len(pids) == 1 for pids in drawn.values())
    # the last step's is the products' one task, drawn here; the first's on the side worker
    assert drawn["02_chapman_1"] == [os.getpid()] and drawn["01_free"][0] != os.getpid()
    alone = _without_forks(monkeypatch, study, tmp_path / "alone")
    _same_outputs(result, alone, tmp_path / "run", tmp_path / "alone")


@pytest.mark.solver
def test_a_chain_run_post_processes_its_trunk_on_the_side(tmp_path, monkeypatch):
    if not parallel_module.can_fork():
        pytest.skip("this machine cannot fork two workers")
    study = Study(name="branches", description="two limit chains", steps=tuple(_steps()))
    _drawing_recorded(monkeypatch, tmp_path / "drawn")
    _side_work_started(monkeypatch)
    result = run_study(study, tmp_path / "run", progress=None)
    drawn = _drawn(tmp_path / "drawn")
    assert result.succeeded and result.verified
    assert len(drawn) == 5 and all(len(pids) == 1 for pids in drawn.values())
    trunk = drawn.pop("01_free")[0]
    assert trunk != os.getpid()
    assert trunk not in {pid for pids in drawn.values() for pid in pids}  # not a product's
    alone = _without_forks(monkeypatch, study, tmp_path / "alone")
    _same_outputs(result, alone, tmp_path / "run", tmp_path / "alone")


@pytest.mark.solver
def test_a_study_naming_its_verification_figures_gets_only_those(tmp_path, monkeypatch):
    steps = tuple(_steps()[:3])
    study = Study(
        name="chosen",
        description="one chosen figure",
        steps=steps,
        verification_figures=("chapman 1",),
    )
    _drawing_recorded(monkeypatch, tmp_path / "drawn")
    run_study(study, tmp_path / "run", progress=None)
    assert sorted(_drawn(tmp_path / "drawn")) == ["02_chapman_1"]


@pytest.mark.solver
def test_the_products_leave_out_the_verification_figures_drawn_already(tmp_path):
    study = Study(name="one", description="one solve", steps=tuple(_steps()[:2]))
    result = run_study(study, tmp_path, figures=False, progress=None)
    folder = tmp_path / "figures" / "verification"
    jobs = products.verification_figure_jobs(result, folder)
    assert [job[2].name for job in jobs] == ["01_free.png"]
    assert products.verification_figure_jobs(result, folder, frozenset({jobs[0][2]})) == []
    kinds = products.product_tasks(result, tmp_path, figures=True, drawn=frozenset({jobs[0][2]}))
    assert kinds == []


def _slow_finish(outcome):
    time.sleep(0.5)
    return None, outcome.name, None


def test_the_side_worker_gives_back_what_it_has_not_started():
    """Steps the side worker has not started when the steps end are taken back (the runner
    post-processes them itself): collect() returns only those it ran, in the order sent."""
    from hgvmodel.continuation import StepKind, StepOutcome, StepStatus
    from hgvmodel.physics.planet import EARTH_THESIS
    from hgvmodel.study.side_worker import SideWorker

    if not parallel_module.can_fork():
        pytest.skip("this machine cannot fork two workers")
    side = SideWorker(_slow_finish, None, ahead=False)
    names = [f"step {index}" for index in range(6)]
    for index, name in enumerate(names):
        outcome = StepOutcome(
            index=index,
            number=index,
            name=name,
            kind=StepKind.SKIPPED,
            status=StepStatus.SKIPPED,
            wall_time_s=0.0,
            trajectory=None,
            vehicle=HARV,
            planet=EARTH_THESIS,
        )
        side.submit(outcome)
    try:
        finished, drawn = side.collect()
    finally:
        side.close()
    assert list(finished) == names[: len(finished)] and len(finished) <= 2
    assert all(done == (None, name, None) for name, done in finished.items())
    assert drawn == set()


def test_the_collector_skips_the_settled_heap_during_the_analyses_only(tmp_path):
    """Once the steps are solved, what is alive is frozen for the garbage collector during
    the analyses and the figures (their full collections scanned it all again), and
    unfrozen when the run ends: nothing stays exempt from collection."""
    import gc

    seen = []

    def analysis(_result):
        seen.append(gc.get_freeze_count())
        return {}

    before = gc.get_freeze_count()
    study = Study(name="frozen", description="a propagation", steps=(GUESS,), analyses=(analysis,))
    run_study(study, tmp_path, progress=None)
    assert seen and seen[0] > before + 10_000
    assert gc.get_freeze_count() == before
