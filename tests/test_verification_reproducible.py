"""The re-propagation check gives the same numbers in every process: one that has solved (read
an NL file into AMPL's library, which sets the x87 precision to 53 bits) and one that has not
(a resumed run, a worker forked before the solve)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from hgvmodel.analysis.verification import interpolating_polynomial


@pytest.mark.parametrize("count", [2, 3, 4, 5])
def test_the_interpolating_polynomial_is_the_polynomial_through_the_points(count):
    """Against a known polynomial of the same degree at Legendre-Gauss-Radau-like nodes."""
    rng = np.random.default_rng(count)
    exact = rng.normal(size=count)
    nodes = np.sort(np.concatenate(([0.0], rng.uniform(0.05, 1.0, count - 1))))
    found = interpolating_polynomial(nodes, np.polyval(exact, nodes))
    assert found.shape == (count,)
    np.testing.assert_allclose(found, exact, rtol=0, atol=1e-11 * np.max(np.abs(exact)))


SCRIPT = """
import multiprocessing, numpy as np
from concurrent.futures import ProcessPoolExecutor
from hgvmodel.analysis.verification import verify
from hgvmodel_studies import shuttle

def check(arguments):
    found = verify(*arguments)
    return [repr(float(value)) for value in (found.max_state_error, *found.element_errors)]

def precision(_):
    return repr(np.longdouble(1) / np.longdouble(3))

before = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork"))
before.submit(int).result()  # forked now: it never reads an NL file
from hgvmodel.solver import solve
from hgvmodel.transcription import build_model, trajectory_from_model
problem = shuttle.problem("unconstrained", 10)
model = build_model(problem)
assert solve(model, shuttle.study().solver).converged
arguments = (trajectory_from_model(model), problem.vehicle, problem.planet)
print(before.submit(precision, 0).result() != precision(0))  # the x87 states differ
print(before.submit(check, arguments).result() == check(arguments))
"""


def test_a_process_that_never_solved_checks_alike():
    completed = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True)
    assert completed.returncode == 0, completed.stderr[-2000:]
    differs, same = completed.stdout.split()
    if differs != "True":
        pytest.skip("reading an NL file leaves the x87 precision alone on this machine")
    assert same == "True"
