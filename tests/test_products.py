"""A study's figures and report (hgvmodel.study.products): every figure and the report's draft
is a task of the run's executor, drawn into a scratch folder where it runs and written under
OUT by this process; on a local cluster both workers draw; the report's finish, in this
process, sees every figure; a figure that cannot be drawn is skipped with a warning; any
other failure is raised."""

from __future__ import annotations

import os
import time
import warnings
from functools import partial
from pathlib import Path

import pandas as pd
import pytest

from hgvmodel.continuation import Propagate
from hgvmodel.errors import InputError
from hgvmodel.execution import DaskExecutor, SerialExecutor, executor_for
from hgvmodel.execution.cluster import dask_client
from hgvmodel.physics.planet import EARTH_THESIS
from hgvmodel.physics.vehicle import HARV
from hgvmodel.study import Study, StudyResult, TwoPartReport, products

STEP = Propagate(
    name="guess",
    vehicle=HARV,
    planet=EARTH_THESIS,
    stop_altitude_m=10e3,
    initial_state=dict(
        altitude=66e3, longitude=0.0, latitude=0.0, speed=7000.0, flight_path_angle=0.0, heading=0.0
    ),
)
NAMES = [f"fig{n}" for n in range(6)]


def _draw(path: Path, fail: type[Exception] | None = None) -> Path:
    time.sleep(0.2)  # long enough that both workers take tasks
    if fail is not None:
        raise fail(f"no data for {path.name}")
    path.write_text(str(os.getpid()))
    return path


def _plan(failing: dict[str, type[Exception]], result, folder: Path):
    return [(name, partial(_draw, folder / f"{name}.png", failing.get(name))) for name in NAMES]


def _draft(result, out: Path) -> dict:
    return {"pid": os.getpid(), "figures_then": sorted(p.name for p in (out / "figures").glob("*"))}


def _finish(draft: dict, out: Path) -> Path:
    written = sorted(p.name for p in (out / "figures").glob("fig*.png"))
    path = out / "report.txt"
    path.write_text(repr({**draft, "figures": written}))
    return path


def _plain_report(result, out: Path) -> Path:
    return _finish({"pid": os.getpid(), "figures_then": None}, out)


def _result(failing=None, report=None) -> StudyResult:
    study = Study(
        name="drawn",
        description="figures as tasks",
        steps=(STEP,),
        figure_plan=partial(_plan, failing or {}),
        report=report or TwoPartReport(draft=_draft, finish=_finish),
    )
    return StudyResult(study, [], {}, {}, pd.DataFrame(), {})


def _report(out: Path) -> dict:
    return eval((out / "report.txt").read_text())  # noqa: S307 (our own repr)


def _pids(out: Path, names=NAMES) -> set[int]:
    return {int((out / "figures" / f"{name}.png").read_text()) for name in names}


def test_figures_and_the_report_draft_are_tasks_and_the_finish_sees_every_figure(tmp_path):
    result = _result()
    kinds = [p.kind for p in products.product_list(result, tmp_path, figures=True, workers=2)]
    assert kinds == [products.DRAFT, *[products.PLAN] * 4]  # the draft first; two parts a worker
    with dask_client(None, 2) as client:  # a cluster that is up: every task goes there
        executor = DaskExecutor(client)
        products.write_products(result, tmp_path, figures=True, executor=executor)
    report = _report(tmp_path)
    assert report["figures"] == [f"{name}.png" for name in NAMES]  # finished after them all
    assert report["figures_then"] == []  # the draft saw its own scratch folder, not OUT
    assert result.timings["figures_and_report_s"] > 0
    pids = _pids(tmp_path) | {report["pid"]}
    assert len(_pids(tmp_path)) == 2 and os.getpid() not in pids  # two workers, not this one
    assert not list(tmp_path.rglob("*.tmp"))


def test_the_serial_executor_draws_everything_here_in_the_same_order(tmp_path):
    products.write_products(_result(), tmp_path, figures=True, executor=SerialExecutor())
    report = _report(tmp_path)
    assert report["pid"] == os.getpid() and _pids(tmp_path) == {os.getpid()}
    assert report["figures_then"] == []  # the draft ran first, before any figure
    assert len(report["figures"]) == len(NAMES)


def test_a_plain_report_is_written_after_every_figure(tmp_path):
    products.write_products(_result(report=_plain_report), tmp_path, figures=True)
    report = _report(tmp_path)
    assert report["pid"] == os.getpid() and len(report["figures"]) == len(NAMES)


def test_no_figures_still_writes_the_report(tmp_path):
    products.write_products(_result(), tmp_path, figures=False)
    assert _report(tmp_path)["figures"] == []


def test_a_figure_that_cannot_be_drawn_is_skipped_with_a_warning(tmp_path):
    result = _result(failing={"fig2": ValueError, "fig4": KeyError})
    with pytest.warns(UserWarning) as caught:
        products.write_products(result, tmp_path, figures=True)
    messages = sorted(str(w.message) for w in caught)
    assert messages == [
        "drawn report: figure fig2 skipped: no data for fig2.png",
        "drawn report: figure fig4 skipped: 'no data for fig4.png'",
    ]
    kept = [name for name in NAMES if name not in ("fig2", "fig4")]
    assert _report(tmp_path)["figures"] == [f"{name}.png" for name in kept]


@pytest.mark.parametrize("workers", [1, 2])
def test_any_other_failure_is_raised(tmp_path, workers):
    result = _result(failing={"fig1": RuntimeError})
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no skip warning: it is not a missing-data figure
        with executor_for(workers=workers) as executor:
            with pytest.raises(RuntimeError, match="no data for fig1.png"):
                products.write_products(result, tmp_path, figures=True, executor=executor)
    assert not (tmp_path / "report.txt").exists()


def test_draw_figure_plan_returns_the_files_written(tmp_path):
    plan = _plan({"fig3": ValueError}, None, tmp_path)
    with pytest.warns(UserWarning, match="plan: figure fig3 skipped"):
        paths = products.draw_figure_plan(plan, "plan")
    assert paths == [tmp_path / f"{name}.png" for name in NAMES if name != "fig3"]


def test_a_study_gives_figures_or_a_figure_plan_not_both():
    with pytest.raises(InputError, match="study.figures and study.figure_plan"):
        Study(name="both", description="", steps=(STEP,), figures=_plain_report, figure_plan=_plan)
    with pytest.raises(InputError, match="TwoPartReport.finish must be a function"):
        TwoPartReport(draft=_draft, finish="report.md")
