"""The public API: every name ``hgvmodel`` lists resolves to the object its module defines,
and ``import hgvmodel`` loads none of the heavy libraries until a name is used."""

from __future__ import annotations

import importlib
import subprocess
import sys

import pytest

import hgvmodel


@pytest.mark.parametrize("name", hgvmodel.__all__)
def test_every_public_name_is_its_modules_object(name):
    module = importlib.import_module(f"hgvmodel.{hgvmodel._PUBLIC[name]}")
    assert getattr(hgvmodel, name) is getattr(module, name)


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        hgvmodel.no_such_name  # noqa: B018


def test_solve_is_the_verifying_function_even_after_the_solver_package_is_imported():
    import hgvmodel.analysis.verified_solve
    import hgvmodel.solver.ipopt  # binds the subpackage as an attribute of hgvmodel

    assert callable(hgvmodel.solve)
    assert hgvmodel.solve is hgvmodel.analysis.verified_solve.solve_and_verify
    assert hgvmodel.solve is hgvmodel.solve_and_verify
    assert hgvmodel.solver.solve is hgvmodel.solver.ipopt.solve  # the bare IPOPT call


SCRIPT = """
import sys
import hgvmodel
heavy = ("pyomo.environ", "pandas", "matplotlib", "scipy", "cyipopt")
print(sorted(name for name in heavy if name in sys.modules))
hgvmodel.GlideProblem
print("pyomo.environ" in sys.modules, "pandas" in sys.modules)
"""


def test_import_is_lean_until_a_name_is_used():
    output = subprocess.run(
        [sys.executable, "-c", SCRIPT], capture_output=True, text=True, check=True
    ).stdout.splitlines()
    assert output[0] == "[]"
    assert output[1] == "False False"  # a problem needs neither Pyomo's modeling layer nor pandas
