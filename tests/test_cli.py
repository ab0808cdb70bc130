"""The hgv command line: doctor, plugins, bad input exits 2 with a one-line message."""

from __future__ import annotations

import subprocess
import sys

import pytest

from hgvmodel import errors
from hgvmodel.cli import main
from hgvmodel.solver import stack


def run(*arguments: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "hgvmodel", *arguments], capture_output=True, text=True, timeout=120
    )


def test_doctor_reports_a_working_stack():
    completed = run("doctor")
    assert completed.returncode == 0, completed.stdout + completed.stderr
    assert "Ipopt" in completed.stdout and "3.14" in completed.stdout
    assert "PyNumero ASL    found" in completed.stdout
    assert "linear solver   MUMPS " in completed.stdout  # the version IPOPT reports
    assert "solver stack OK" in completed.stdout


def test_broken_stack_names_the_fix(monkeypatch, capsys):
    monkeypatch.setattr(stack, "_pynumero_available", lambda: False)
    stack.check_stack.cache_clear()
    try:
        assert main(["doctor"]) == 1
        assert "hgv doctor --fix" in capsys.readouterr().out
        with pytest.raises(errors.SolverStackError, match="hgv doctor --fix"):
            stack.require_stack()
    finally:
        stack.check_stack.cache_clear()


def test_plugins_lists_every_group_with_references():
    completed = run("plugins")
    assert completed.returncode == 0
    for text in (
        "hgvmodel.objectives:",
        "hgvmodel.heating:",
        "hgvmodel.studies:",
        "euclidean_range",
        "sutton_graves",
        "Eq. 37",
        "thesis",
        "[hgvmodel]",
    ):
        assert text in completed.stdout


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (("study", "no_such_study", "--out", "x"), "unknown study 'no_such_study'; available:"),
        (("study", "thesis", "--out", "x", "--steps", "3-1"), "--steps"),
        (("study", "thesis", "--out", "x", "--steps", "banana"), "--steps"),
    ],
)
def test_bad_input_exits_2_without_traceback(arguments, message, tmp_path):
    completed = run(*arguments)
    assert completed.returncode == 2
    assert message in completed.stderr
    assert "Traceback" not in completed.stderr
