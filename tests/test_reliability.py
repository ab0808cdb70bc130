"""Reliability: resumable studies, honest failures and faulty plugins, by real fault injection."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
import warnings

import numpy as np
import pytest
from test_path_constraints import GUESS, UNCONSTRAINED

from hgvmodel import errors, registry
from hgvmodel.cli import main
from hgvmodel.constraints import HeatRateLimit
from hgvmodel.continuation import ContinuationManager, Solve
from hgvmodel.continuation.store import StepStore
from hgvmodel.errors import InputError, StoredStepWarning
from hgvmodel.plugin_api import HeatingModel, Objective
from hgvmodel.solver import SolverOptions, SolveStatus, solve
from hgvmodel.study import Study, run_study
from hgvmodel.transcription import build_model

pytestmark = pytest.mark.solver


def chain(limit_w_m2: float = 4.0e6):
    return [
        GUESS,
        Solve(name="free", problem=UNCONSTRAINED),
        Solve(
            name="limited",
            changes=dict(path_constraints=(HeatRateLimit(model="chapman", maximum=limit_w_m2),)),
        ),
    ]


def run_chain(folder, steps, fresh=False):
    manager = ContinuationManager(store=StepStore(folder, fresh=fresh))
    manager.run(steps)
    return manager.outcomes


def test_rerun_resumes_and_gives_the_same_results(tmp_path):
    first = run_chain(tmp_path, chain())
    assert not any(o.resumed for o in first)
    second = run_chain(tmp_path, chain())
    assert all(o.resumed for o in second)
    for a, b in zip(first, second, strict=True):
        assert a.status == b.status
        np.testing.assert_array_equal(a.trajectory.time, b.trajectory.time)
        for name in a.trajectory.states:
            np.testing.assert_array_equal(a.trajectory.states[name], b.trajectory.states[name])
    assert second[2].solve.iterations == first[2].solve.iterations
    fresh = run_chain(tmp_path, chain(), fresh=True)
    assert not any(o.resumed for o in fresh)


def test_changed_configuration_invalidates_only_the_affected_steps(tmp_path):
    run_chain(tmp_path, chain(4.0e6))
    changed = run_chain(tmp_path, chain(3.5e6))
    assert [o.resumed for o in changed] == [True, True, False]
    assert changed[2].problem.path_constraints[0].maximum == 3.5e6


@pytest.mark.parametrize("damage", ["truncate", "checksum", "garbage", "format"])
def test_damaged_step_file_is_detected_and_recomputed(tmp_path, damage):
    first = run_chain(tmp_path, chain())
    path = StepStore(tmp_path).path(2, "limited")
    text = path.read_text()
    if damage == "truncate":
        path.write_text(text[: len(text) // 2])
    elif damage == "checksum":
        document = json.loads(text)
        document["payload"]["trajectory"]["states"]["speed"][5] *= 1.01
        path.write_text(json.dumps(document))
    elif damage == "format":  # an older hgvmodel's file (format 1 named multipliers otherwise)
        document = json.loads(text)
        document["format"] = 1
        path.write_text(json.dumps(document))
    else:
        path.write_bytes(os.urandom(256))
    expected = "written in format 1 by another hgvmodel version" if damage == "format" else ""
    with pytest.warns(StoredStepWarning, match=f"unreadable.*{expected}"):
        again = run_chain(tmp_path, chain())
    assert [o.resumed for o in again] == [True, True, False]
    np.testing.assert_allclose(
        again[2].trajectory.states["speed"], first[2].trajectory.states["speed"], rtol=1e-6
    )
    json.loads(path.read_text())  # rewritten intact


def impossible(name: str = "impossible"):
    """1 kW/m^2 is far below the lowest enforceable Chapman limit (about 21 kW/m^2)."""
    return Solve(
        name=name, changes=dict(path_constraints=(HeatRateLimit(model="chapman", maximum=1.0e3),))
    )


def test_failed_step_is_retried_then_reported_never_passed_on(tmp_path):
    steps = chain() + [
        impossible(),
        Solve(
            name="after",
            changes=dict(path_constraints=(HeatRateLimit(model="chapman", maximum=0.9e3),)),
        ),
    ]
    manager = ContinuationManager()
    manager.run(steps)
    failed, after = manager.outcome("impossible"), manager.outcome("after")
    assert not failed.converged and failed.trajectory is None and failed.model is None
    attempts = [a["attempt"] for a in failed.attempts]
    # limit 4e6 -> 1e3 is a numeric change: retried through intermediate limits first
    assert attempts[0] == "as given" and "intermediate problem" in attempts
    assert any(a.startswith("alternative IPOPT") for a in attempts)
    assert after.kind == "skipped" and after.trajectory is None
    assert manager.outcome("limited").converged  # earlier work is kept


def test_cli_exits_1_with_a_partial_result(tmp_path, capsys):
    def failing_study():
        return Study(
            name="failing",
            description="a step that cannot converge",
            steps=(*chain(), impossible()),
        )

    registry.studies.register("failing_test_study", failing_study, distribution="tests")
    try:
        code = main(["study", "failing_test_study", "--out", str(tmp_path), "--no-figures"])
    finally:
        registry.studies.unregister("failing_test_study")
    assert code == 1
    assert "did not converge: impossible" in capsys.readouterr().err
    summary = (tmp_path / "summary.csv").read_text()
    assert "locally_infeasible" in summary or "restoration_failed" in summary
    assert json.loads((tmp_path / "manifest.json").read_text())["payload"]["succeeded"] is False


def _read_until(process: subprocess.Popen, text: str, *, seconds: float) -> str:
    """What ``process`` printed until a line holding ``text`` (or its end, or ``seconds``)."""
    import selectors

    lines: list[str] = []
    deadline = time.monotonic() + seconds
    with selectors.DefaultSelector() as selector:
        selector.register(process.stdout, selectors.EVENT_READ)
        while time.monotonic() < deadline:
            if not selector.select(timeout=max(0.0, deadline - time.monotonic())):
                break
            line = process.stdout.readline()
            if not line:  # the process ended
                break
            lines.append(line)
            if text in line:
                break
    return "".join(lines)


@pytest.mark.slow
def test_sigkill_mid_solve_loses_only_the_step_in_flight(tmp_path):
    command = [
        sys.executable,
        "-m",
        "hgvmodel",
        "study",
        "thesis",
        "--steps",
        "0-3",
        "--out",
        str(tmp_path),
        "--no-figures",
    ]
    process = subprocess.Popen(
        command,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},  # each progress line as it is printed
    )
    starting = "step 2 (step2 CAV max Euclidean range): starting"
    printed = _read_until(process, starting, seconds=120)
    assert starting in printed, printed
    time.sleep(0.3)  # step 2 (its model, then 204 IPOPT iterations: over a second) runs
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    step1 = StepStore(tmp_path / "steps").path(1, "step1 CAV max longitudinal range")
    assert step1.exists(), "step 1 was not stored before step 2 started"
    saved = step1.read_bytes()
    assert not (tmp_path / "summary.csv").exists()
    rerun = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stdout + rerun.stderr
    assert "step 0 (step0 propagate CAV, bank 0): loaded" in rerun.stdout
    assert "step 1 (step1 CAV max longitudinal range): loaded" in rerun.stdout
    assert "step 2 (step2 CAV max Euclidean range): starting" in rerun.stdout
    assert step1.read_bytes() == saved
    assert not list(tmp_path.rglob("*.tmp"))  # no half-written files left behind


class RaisingObjective(Objective):
    description = "raises while building"

    def expression(self, context):
        raise RuntimeError("boom")


class StringObjective(Objective):
    description = "returns a string"

    def expression(self, context):
        return "not an expression"


class NanObjective(Objective):
    description = "NaN at every state"

    def expression(self, context):
        return context.final("speed") * math.nan


class RaisingHeating(HeatingModel):
    description = "raises while building"

    def heat_rate(self, density, speed, nose_radius, *, angle_of_attack=0.0, xp=None):
        raise ZeroDivisionError("bad plugin math")


@pytest.mark.parametrize(
    ("group", "plugin", "message"),
    [
        (
            "objectives",
            RaisingObjective,
            "raised while building its expression: RuntimeError: boom",
        ),
        ("objectives", StringObjective, "returned str 'not an expression', not a Pyomo expression"),
        ("objectives", NanObjective, "gives nan at the initial guess"),
        # caught when the problem is made, before any model is built
        ("heating", RaisingHeating, "fails on floats at a state within the bounds: ZeroDivision"),
    ],
)
def test_faulty_plugin_error_names_plugin_and_origin(group, plugin, message):
    name = f"faulty_{plugin.__name__.lower()}"
    registry_group = getattr(registry, group)
    registry_group.register(name, plugin, distribution="faulty-test-dist")
    try:
        with pytest.raises(errors.PluginError) as caught:
            if group == "objectives":
                problem = UNCONSTRAINED.with_changes(objective=name)
            else:
                problem = UNCONSTRAINED.with_changes(
                    path_constraints=(HeatRateLimit(model=name, maximum=1e7),)
                )
            build_model(problem, "straight-line")  # the plugin's fault, not the guess's
        text = str(caught.value)
        assert f"'{name}'" in text and "faulty-test-dist" in text and message in text
        # the rest of the registry keeps working
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            build_model(UNCONSTRAINED, "straight-line")
    finally:
        registry_group.unregister(name)


def test_wall_time_limit_is_reported_as_time_limit():
    model = build_model(UNCONSTRAINED)
    result = solve(model, SolverOptions(max_wall_time_s=1e-3))
    assert result.status is SolveStatus.TIME_LIMIT and not result.converged


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: Solve(name="s", changes={"mass": 3.0}), "changes ['mass']"),
        (lambda: SolverOptions(tolerance=-1.0), "solver.tolerance"),
        (lambda: SolverOptions(max_iterations=1.5), "solver.max_iterations"),
        (lambda: SolverOptions(max_wall_time_s=0.0), "solver.max_wall_time_s"),
    ],
)
def test_malformed_step_and_solver_settings(make, field):
    with pytest.raises(InputError) as caught:
        make()
    assert field in str(caught.value)


def test_max_solve_seconds_caps_steps_with_their_own_solver():
    study = Study(
        name="capped",
        description="one step with its own IPOPT settings",
        steps=(
            Solve(name="own settings", problem=UNCONSTRAINED, solver=SolverOptions(mu_init=1e-2)),
        ),
    )
    result = run_study(study, None, figures=False, progress=None, max_solve_seconds=1e-3)
    (outcome,) = result.outcomes
    assert outcome.attempts[0]["status"] == "time_limit"


def test_max_solve_seconds_is_a_budget_for_the_step_and_its_retries(tmp_path):
    """With a 1 ms budget the first attempt stops at IPOPT's time limit and no retry starts
    (before: an uncapped alternative-settings retry ran on to 'optimal'); the manifest
    records the budget."""
    study = Study(
        name="budget",
        description="one step",
        steps=(Solve(name="only", problem=UNCONSTRAINED),),
    )
    result = run_study(study, tmp_path, figures=False, progress=None, max_solve_seconds=1e-3)
    (outcome,) = result.outcomes
    assert not outcome.converged
    assert [attempt["status"] for attempt in outcome.attempts] == ["time_limit"]
    manifest = json.loads((tmp_path / "manifest.json").read_text())["payload"]
    assert manifest["max_solve_seconds"] == 1e-3


def _lock_file(folder, pid: int) -> None:
    import socket

    folder.mkdir(parents=True, exist_ok=True)
    payload = {"pid": pid, "host": socket.gethostname(), "started": time.time()}
    (folder / ".hgv.lock").write_text(json.dumps(payload))


def test_a_second_run_on_the_same_out_fails_at_once(tmp_path):
    """A live holder (another process) makes run_study fail before anything is written;
    the CLI says so in one line with exit code 2."""
    study = Study(name="locked", description="guess only", steps=(GUESS,))
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        _lock_file(tmp_path, holder.pid)
        with pytest.raises(InputError, match=f"in use by another run \\(pid {holder.pid}"):
            run_study(study, tmp_path, figures=False, progress=None)
        assert sorted(p.name for p in tmp_path.iterdir()) == [".hgv.lock"]
        registry.studies.register("locked_test_study", lambda: study, distribution="tests")
        try:
            code = main(["study", "locked_test_study", "--out", str(tmp_path), "--no-figures"])
        finally:
            registry.studies.unregister("locked_test_study")
        assert code == 2
    finally:
        holder.kill()
        holder.wait()


def test_a_stale_lock_is_taken_over_with_a_warning(tmp_path):
    study = Study(name="stale", description="guess only", steps=(GUESS,))
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    _lock_file(tmp_path, gone.pid)
    with pytest.warns(UserWarning, match="taking over the stale lock"):
        result = run_study(study, tmp_path, figures=False, progress=None)
    assert result.succeeded and (tmp_path / "summary.csv").exists()
    assert not (tmp_path / ".hgv.lock").exists()  # released when the run ends
