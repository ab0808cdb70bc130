"""Verification everywhere: ``hgvmodel.solve`` re-propagates what it
solves, studies and sweeps mark a converged solution that does not re-propagate within the
tolerance (``verified`` column, warning), and ``hgv study`` / ``hgv sweep`` exit 1 for one
unless ``--accept-unverified``."""

from __future__ import annotations

import json
import re
import warnings

import pandas as pd
import pytest
from test_path_constraints import FINAL, GUESS, UNCONSTRAINED

import hgvmodel
from hgvmodel import HARV, BoundaryConditions, GlideProblem, Mesh, build_model, registry
from hgvmodel import cli as hgv_cli
from hgvmodel.analysis.verification import VERIFY_TOLERANCE, verify
from hgvmodel.cli import main
from hgvmodel.continuation import Solve
from hgvmodel.errors import InputError, UnverifiedSolutionWarning
from hgvmodel.solver import SolverOptions, SolveStatus
from hgvmodel.study import Study, run_study
from hgvmodel.transcription import trajectory_from_model

pytestmark = pytest.mark.solver

#: The issue's case: IPOPT calls a minimum-heat-load solve from the default guess optimal,
#: but its collocation states are no trajectory of the equations of motion (measured: the
#: normalized re-propagation error is 0.10 on 20 x 3, 1.7e-2 on 50 x 3).
HEAT_LOAD = GlideProblem(
    vehicle=HARV,
    objective="heat_load",
    initial=BoundaryConditions(altitude=66e3),
    final=FINAL,
    mesh=Mesh(elements=20, collocation_points=3),
)


def _unverified_warnings(caught) -> list[str]:
    return [str(w.message) for w in caught if issubclass(w.category, UnverifiedSolutionWarning)]


def test_the_tolerance_is_stated_once_for_the_command_line_too():
    assert hgv_cli.VERIFY_TOLERANCE == VERIFY_TOLERANCE == 1.0e-2


def test_solve_flags_an_optimal_solution_that_does_not_re_propagate():
    model = build_model(HEAT_LOAD)
    with pytest.warns(UnverifiedSolutionWarning, match=r"IPOPT says optimal, but .* > tolerance"):
        result = hgvmodel.solve(model)
    assert result.status is SolveStatus.OPTIMAL and result.converged
    assert result.verified is False
    # the number is the re-propagation of the solved model, done independently here
    check = verify(trajectory_from_model(model), HEAT_LOAD.vehicle, HEAT_LOAD.planet)
    assert result.verify_max_state_error == pytest.approx(check.max_state_error, rel=1e-9)
    assert result.verify_max_state_error > 5 * VERIFY_TOLERANCE
    assert result.verification.max_state_error == result.verify_max_state_error
    assert "NOT verified" in repr(result) and len(repr(result)) < 240


def test_solve_verifies_a_solution_that_re_propagates_and_says_so():
    model = build_model(UNCONSTRAINED)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = hgvmodel.solve(model)
    assert not _unverified_warnings(caught)
    assert result.verified is True and result.verify_max_state_error < VERIFY_TOLERANCE / 10
    check = verify(trajectory_from_model(model), UNCONSTRAINED.vehicle, UNCONSTRAINED.planet)
    assert result.verify_max_state_error == pytest.approx(check.max_state_error, rel=1e-9)
    assert ", verified (re-propagation error" in repr(result)


def test_what_is_not_checked_says_none():
    bare = hgvmodel.solve(build_model(UNCONSTRAINED), verify=False)
    assert bare.converged and bare.verified is None and bare.verification is None
    assert "verified" not in repr(bare)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        stopped = hgvmodel.solve(build_model(HEAT_LOAD), SolverOptions(max_iterations=2))
    assert stopped.status is SolveStatus.MAX_ITERATIONS
    assert stopped.verified is None and stopped.verify_max_state_error is None
    assert not _unverified_warnings(caught)  # nothing converged, nothing to verify


@pytest.mark.parametrize(
    ("keywords", "message"),
    [
        ({"verify": "no"}, "verify must be True or False, got 'no'"),
        ({"tolerance": 0.0}, r"tolerance = 0.0 is outside the allowed range \[1e-14, 1.0\]"),
        ({"tolerance": float("nan")}, "tolerance"),
    ],
)
def test_bad_verification_arguments_fail_before_the_solve(keywords, message):
    with pytest.raises(InputError, match=message):
        hgvmodel.solve(None, **keywords)


def _mixed_study() -> Study:
    return Study(
        name="mixed",
        description="one verified and one unverified minimum-heat-load step",
        steps=(
            GUESS,
            Solve(name="free", problem=UNCONSTRAINED),
            # warm-started on 20 x 3: re-propagates (measured 1.1e-3)
            Solve(name="heat load", seed="free", changes={"objective": "heat_load"}),
            # the same on 6 x 3 (measured 2.1e-2)
            Solve(
                name="heat load 6",
                seed="free",
                changes={"objective": "heat_load", "mesh": Mesh(elements=6)},
            ),
        ),
    )


def test_a_study_marks_each_step_and_warns_naming_the_unverified(tmp_path):
    with pytest.warns(UnverifiedSolutionWarning, match=r"1 converged step.*: heat load 6 \(error"):
        result = run_study(_mixed_study(), tmp_path, figures=False, progress=None)
    assert result.succeeded and not result.verified and result.unverified == ["heat load 6"]
    summary = pd.read_csv(tmp_path / "summary.csv").set_index("name")
    errors = summary["verify_max_state_error"]
    assert summary.loc["free", "verified"] and summary.loc["heat load", "verified"]
    assert not summary.loc["heat load 6", "verified"] and errors["heat load 6"] > 1.5e-2
    assert pd.isna(summary.loc["guess", "verified"])  # a propagation is not a solution
    solved = summary.loc[["free", "heat load", "heat load 6"]]
    assert (solved["verified"] == (solved["verify_max_state_error"] <= VERIFY_TOLERANCE)).all()
    manifest = json.loads((tmp_path / "manifest.json").read_text())["payload"]
    assert manifest["unverified"] == ["heat load 6"] and manifest["verify_tolerance"] == 1e-2
    assert [s["verified"] for s in manifest["steps"]] == [None, True, True, False]
    assert repr(result) == "StudyResult('mixed': 4 steps, 4 converged, 1 unverified, 0 tables)"
    pattern = (
        r"StepOutcome\(step 1 'free', solve: optimal, \d+ iterations, [\d.]+ s, 61 nodes, "
        r"model (built|reused|cloned), seed 'guess'\)"
    )
    assert re.fullmatch(pattern, repr(result.outcome("free"))), repr(result.outcome("free"))


def test_hgv_study_exits_1_for_an_unverified_step_unless_accepted(tmp_path, capsys):
    registry.studies.register("mixed_test_study", _mixed_study, distribution="tests")
    try:
        code = main(["study", "mixed_test_study", "--out", str(tmp_path), "--no-figures"])
        captured = capsys.readouterr()
        accepted = main(
            ["study", "mixed_test_study", "--out", str(tmp_path), "--no-figures",
             "--accept-unverified"]
        )  # fmt: skip
        captured_accepted = capsys.readouterr()
    finally:
        registry.studies.unregister("mixed_test_study")
    assert code == 1
    assert "error: step(s) not verified by re-propagation" in captured.err
    assert "heat load 6 (error 0.02" in captured.err and "--accept-unverified" in captured.err
    assert "did not converge" not in captured.err
    assert accepted == 0 and "(accepted): heat load 6" in captured_accepted.out
    assert "loaded from" in captured_accepted.out  # the rerun resumed: nothing solved again


@pytest.mark.slow
def test_hgv_sweep_exits_1_for_an_unverified_point_unless_accepted(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text(  # the shuttle on 6 x 3 (measured: re-propagation error 3.1e-2)
        'start = "cold"\n[base]\nstudy = "shuttle"\nstep = "unconstrained"\n'
        "options = { case = 'unconstrained', elements = 6 }\n"
        '[[parameter]]\npath = "vehicle.mass_kg"\nvalues = [92079.0]\n'
    )
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "1"]) == 1
    error = capsys.readouterr().err
    assert "error: 1 point(s) not verified by re-propagation" in error
    assert "p00000 (error 0.03" in error
    table = pd.read_csv(out / "sweep.csv")
    assert table["verified"].tolist() == [False] and table["verify_max_state_error"][0] > 0.02
    assert json.loads((out / "sweep.json").read_text())["payload"]["unverified"] == ["p00000"]
    # the stored point is reused and still reported; accepted, the exit code is 0
    assert main(["sweep", str(spec), "--out", str(out), "--accept-unverified"]) == 0
    assert "(accepted): p00000" in capsys.readouterr().out


def test_a_sweep_result_prints_short():
    from types import SimpleNamespace

    from hgvmodel.sweep.runner import SweepResult

    result = SweepResult(
        sweep=SimpleNamespace(name="masses"),
        points=[object()] * 3,
        table=pd.DataFrame({"x": range(3000)}),
        failed=["p00002"],
        errors=[],
        reused=1,
        unverified=["p00001"],
    )
    assert repr(result) == (
        "SweepResult('masses': 3 points, 2 converged, 1 unverified, 1 reused, 0 task failures)"
    )
