"""The README's Python API example, run as written (it must stay true)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.mark.solver
@pytest.mark.slow
def test_the_readme_python_example_solves_and_verifies(capsys):
    block = re.search(r"## Python API.*?```python\n(.*?)```", README.read_text(), re.S)
    assert block is not None, "README.md lost its Python API example"
    namespace: dict = {}
    exec(compile(block.group(1), str(README), "exec"), namespace)
    result = namespace["result"]
    assert result.converged, result.message
    printed = capsys.readouterr().out.strip().splitlines()
    printed_error = float(printed[-1])
    assert 0.0 <= printed_error < 1e-4  # the collocation solution re-propagates
    # hgvmodel.solve re-propagated it already, and says so in its one-line repr
    assert result.verified is True and result.verify_max_state_error == printed_error
    assert printed[-2].startswith("SolveResult(optimal, ") and "verified (re-prop" in printed[-2]
    problem, trajectory = namespace["problem"], namespace["trajectory"]
    (limit,) = problem.path_constraints
    rates = limit.values(trajectory, problem.vehicle, problem.planet)
    assert np.max(rates) <= limit.maximum * (1.0 + 1e-6)
    assert "heat_rate_chapman_kW_m2" in namespace["frame"].columns
