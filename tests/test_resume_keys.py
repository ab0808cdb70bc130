"""Resume keys cover what produced a result: the content of every object (never an id-bearing
``repr``) and the code of every plugin involved, in every process alike.

The end-to-end case installs a real plugin package (``tests/plugin_packages/
hgv_coefficient_plugin``), runs its small study with ``python -m hgvmodel study`` in a child
process as a researcher would, edits a coefficient, reinstalls and reruns: exactly the steps
(and tables) that use the edited model are recomputed, and the outputs equal a clean run's.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import warnings
from dataclasses import dataclass

import numpy as np
import pandas as pd
import pytest
from test_path_constraints import GUESS, UNCONSTRAINED

from hgvmodel import registry
from hgvmodel.constraints import HeatRateLimit
from hgvmodel.continuation import ContinuationManager, Solve
from hgvmodel.continuation.store import StepStore
from hgvmodel.errors import FingerprintError, UnresumableStepWarning
from hgvmodel.fingerprint import canonical_text, fingerprint
from hgvmodel.physics.atmosphere import Atmosphere
from hgvmodel.physics.planet import Planet

# -- the fingerprint itself ---------------------------------------------------------------


class PlainAtmosphere(Atmosphere):
    """A researcher's atmosphere as a plain class: no dataclass, no ``__repr__`` (its default
    ``repr`` holds its memory address)."""

    def __init__(self, scale_height_m: float = 7143.0, lock=None):
        self.surface_density = 1.225
        self.scale_height_m = scale_height_m
        self.lock = lock

    def density(self, altitude_m, *, xp=None):
        import numpy

        return self.surface_density * (xp or numpy).exp(-altitude_m / self.scale_height_m)

    def temperature(self, altitude_m, *, xp=None):
        return 0.0 * altitude_m + 250.0


@dataclass(frozen=True)
class Settings:
    values: tuple
    table: object = None


def test_equal_content_gives_equal_fingerprints_and_any_change_another():
    assert "0x" in repr(PlainAtmosphere())  # the repr the old key hashed: an address
    assert fingerprint(PlainAtmosphere()) == fingerprint(PlainAtmosphere())
    assert fingerprint(PlainAtmosphere()) != fingerprint(PlainAtmosphere(7000.0))
    assert fingerprint({"a": 1, "b": 2}) == fingerprint({"b": 2, "a": 1})
    assert fingerprint({"x", "y", "z"}) == fingerprint({"z", "y", "x"})
    distinct = [1, 1.0, "1", True, None, (1, 2), (2, 1), [1, 2, 3]]
    assert len({fingerprint(value) for value in distinct}) == len(distinct)
    table = np.arange(6.0).reshape(2, 3)
    edited = table.copy()
    edited[1, 2] += 1e-12
    assert fingerprint(Settings((1,), table)) == fingerprint(Settings((1,), table.copy()))
    assert fingerprint(Settings((1,), table)) != fingerprint(Settings((1,), edited))
    assert fingerprint(Settings((1,), table)) != fingerprint(Settings((1,), table.reshape(3, 2)))


def test_functions_are_fingerprinted_by_code_and_closure_not_by_address():
    def scaled(factor):
        return lambda x: factor * x

    assert fingerprint(scaled(2.0)) == fingerprint(scaled(2.0))
    assert fingerprint(scaled(2.0)) != fingerprint(scaled(3.0))
    loop = {"name": "loop"}
    loop["self"] = loop  # a cycle is walked once, not forever
    assert fingerprint(loop) == fingerprint(loop)


def test_a_plugin_named_by_a_string_brings_in_its_code():
    text = canonical_text(HeatRateLimit(model="chapman", maximum=5e6))
    document = json.loads(text)
    assert document["plugins"] == {"hgvmodel.heating:chapman": "hgvmodel_plugins.heating:Chapman"}
    chapman = document["classes"]["hgvmodel_plugins.heating:Chapman"]
    assert chapman["distribution"] == ["hgvmodel", "0.1.0"]
    assert len(chapman["module_source"]) == 64  # sha256 of plugins/heating.py
    # a built-in constraint kind has its class source hashed (the core's version covers the rest)
    assert (
        len(document["classes"]["hgvmodel.constraints.heat_rate:HeatRateLimit"]["class_source"])
        == 64
    )
    assert fingerprint(HeatRateLimit(model="chapman", maximum=5e6)) != fingerprint(
        HeatRateLimit(model="galman", maximum=5e6)
    )


def test_a_plugin_registered_at_run_time_is_traced_too():
    class Doubled(registry.heating.get("chapman")):
        def heat_rate(self, density, speed, nose_radius, **keywords):
            return 2.0 * super().heat_rate(density, speed, nose_radius, **keywords)

    before = canonical_text(HeatRateLimit(model="doubled_test_model", maximum=5e6))
    registry.heating.register("doubled_test_model", Doubled)
    try:
        after = json.loads(canonical_text(HeatRateLimit(model="doubled_test_model", maximum=5e6)))
    finally:
        registry.heating.unregister("doubled_test_model")
    assert 'plugins":{}' in before
    assert after["plugins"]["hgvmodel.heating:doubled_test_model"].endswith("Doubled")


def test_an_object_that_cannot_be_fingerprinted_is_named_with_where_it_sits():
    with pytest.raises(FingerprintError, match=r"_thread\.lock \(at value\.lock\)"):
        fingerprint(PlainAtmosphere(lock=threading.Lock()))
    with pytest.raises(FingerprintError, match="generator"):
        fingerprint({"values": (x for x in range(3))})


KEY_SCRIPT = """
import sys
sys.path.insert(0, {tests!r})
from test_path_constraints import UNCONSTRAINED
from test_resume_keys import PlainAtmosphere
from hgvmodel import HeatRateLimit
from hgvmodel.continuation.store import solve_subject, step_key
from hgvmodel.solver import SolverOptions
from hgvmodel_plugins.atmospheres import US1976
problem = UNCONSTRAINED.with_changes(
    path_constraints=(HeatRateLimit(model="sutton_graves", maximum=4e6),),
    objective_options={{}},
)
planets = [
    problem.planet.__class__(atmosphere=PlainAtmosphere(7000.0)),
    problem.planet.__class__(atmosphere=US1976(upper_altitude_m=100e3)),
]
keys = [
    step_key(solve_subject(problem.with_changes(planet=planet)), "seed", SolverOptions())
    for planet in planets
]
print(" ".join(keys))
"""


def test_two_processes_compute_the_same_keys(tmp_path):
    """A user object without a repr and a built-in plugin instance with options, keyed in two
    processes with different hash seeds (string and set order), and in this one."""
    script = KEY_SCRIPT.format(tests=os.path.dirname(__file__))
    outputs = []
    for seed in ("1", "2"):
        environment = {**os.environ, "PYTHONHASHSEED": seed}
        completed = subprocess.run(
            [sys.executable, "-c", script],
            capture_output=True,
            text=True,
            env=environment,
            timeout=120,
            check=True,
            cwd=tmp_path,
        )
        outputs.append(completed.stdout.split())
    assert outputs[0] == outputs[1] and len(outputs[0]) == 2
    assert outputs[0][0] != outputs[0][1]
    namespace: dict = {}
    exec(script.replace("print(", "result = ("), namespace)  # noqa: S102 -- our own script
    assert namespace["keys"] == outputs[0]


# -- resuming with the manager --------------------------------------------------------------


def _steps(atmosphere, heating_model="chapman", limit=4.0e6):
    planet = Planet(atmosphere=atmosphere)
    return [
        GUESS,
        Solve(name="free", problem=UNCONSTRAINED.with_changes(planet=planet)),
        Solve(
            name="limited",
            changes=dict(path_constraints=(HeatRateLimit(model=heating_model, maximum=limit),)),
        ),
    ]


def _run(folder, steps):
    manager = ContinuationManager(store=StepStore(folder))
    manager.run(steps)
    return manager


@pytest.mark.solver
def test_a_user_object_without_a_repr_resumes_and_an_edited_one_recomputes(tmp_path):
    first = _run(tmp_path, _steps(PlainAtmosphere()))
    assert [o.resumed for o in first.outcomes] == [False, False, False]
    again = _run(tmp_path, _steps(PlainAtmosphere()))  # another instance, the same content
    assert [o.resumed for o in again.outcomes] == [True, True, True]
    assert again.keys == first.keys
    edited = _run(tmp_path, _steps(PlainAtmosphere(7000.0)))
    assert [o.resumed for o in edited.outcomes] == [True, False, False]
    other_model = _run(tmp_path, _steps(PlainAtmosphere(7000.0), heating_model="galman"))
    assert [o.resumed for o in other_model.outcomes] == [True, True, False]


@pytest.mark.solver
def test_a_step_that_cannot_be_fingerprinted_warns_and_is_never_stored(tmp_path):
    steps = _steps(PlainAtmosphere(lock=threading.Lock()))
    for run in range(2):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            manager = _run(tmp_path, steps)
        messages = [str(w.message) for w in caught if w.category is UnresumableStepWarning]
        assert any(
            "step 'free' is not resumable" in m
            and "_thread.lock" in m
            and ".planet.atmosphere.lock" in m
            for m in messages
        ), messages
        assert any(
            "step 'limited' is not resumable (its seed step 'free' is not)" in m for m in messages
        ), messages
        # the guess (no lock) resumes on the second run; the others are solved every time
        assert [o.resumed for o in manager.outcomes] == [run == 1, False, False]
        assert manager.keys["free"] is None and manager.keys["limited"] is None
        assert [o.converged for o in manager.outcomes] == [True, True, True]
    store = StepStore(tmp_path)
    assert store.path(0, "guess").exists()
    assert not store.path(1, "free").exists() and not store.path(2, "limited").exists()


def test_a_sweep_keys_its_points_as_the_manager_keys_its_steps():
    from hgvmodel.solver import SolverOptions
    from hgvmodel.sweep.base import Base
    from hgvmodel.sweep.definition import Point
    from hgvmodel.sweep.runner import point_keys

    solver = SolverOptions(max_iterations=100)
    points = [
        Point(index=0, name="p0", values={}, problem=UNCONSTRAINED, position=0),
        Point(index=1, name="p1", values={}, problem=UNCONSTRAINED.with_changes(
            path_constraints=(HeatRateLimit(model="chapman", maximum=4e6),)), position=1),
    ]  # fmt: skip
    manager = ContinuationManager(solver=solver)
    manager.keys["base"] = "base key"
    seed = type("Seed", (), {"name": "base"})()
    keys = point_keys(points, Base(UNCONSTRAINED, seed, "base key", solver))
    assert keys[0] == manager._key(
        Solve(name="p0", problem=points[0].problem), points[0].problem, seed
    )
    manager.keys["p0"] = keys[0]
    seed.name = "p0"
    assert keys[1] == manager._key(
        Solve(name="p1", problem=points[1].problem), points[1].problem, seed
    )
    # an unresumable base leaves every point unresumable
    assert point_keys(points, Base(UNCONSTRAINED, seed, None, solver)) == {0: None, 1: None}


# -- an installed plugin edited between two runs ------------------------------------------

LIMITED = "hgv_coefficient_plugin/limited.py"
TABULATED = "hgv_coefficient_plugin/tabulated.py"
#: summary columns that may differ between a resumed and a clean run (timings, provenance)
NOT_COMPARED = ("wall_time_s", "resumed", "model", "iterations", "attempts")


@pytest.fixture
def coefficient_plugin(plugin_packages):
    distribution = plugin_packages.install("hgv_coefficient_plugin")
    yield plugin_packages
    plugin_packages.uninstall(distribution)


def _study(out, *extra) -> str:
    completed = subprocess.run(
        [
            sys.executable,
            "-m",
            "hgvmodel",
            "study",
            "coefficient_demo",
            "--out",
            str(out),
            "--no-figures",
            *extra,
        ],
        capture_output=True,
        text=True,
        timeout=900,
        check=False,
        cwd=out.parent,
    )  # fmt: skip  (cwd: not a checkout whose hgvmodel/ would shadow the installed one)
    assert completed.returncode == 0, completed.stdout + completed.stderr
    return completed.stdout


def _resumed(out) -> dict[str, bool]:
    steps = json.loads((out / "manifest.json").read_text())["payload"]["steps"]
    return {step["name"]: step["resumed"] for step in steps}


def _assert_same_outputs(out, clean):
    a, b = pd.read_csv(out / "summary.csv"), pd.read_csv(clean / "summary.csv")
    assert list(a.columns) == list(b.columns)
    for column in a.columns:
        if column in NOT_COMPARED:
            continue
        if pd.api.types.is_numeric_dtype(b[column]) and not pd.api.types.is_bool_dtype(b[column]):
            # a resumed seed is rebuilt from its stored trajectory, a clean run clones the
            # solved model: the same optimum to IPOPT's tolerance
            np.testing.assert_allclose(a[column], b[column], rtol=1e-6, atol=1e-9, err_msg=column)
        else:
            assert a[column].tolist() == b[column].tolist(), column
    for name in ("peaks",):
        np.testing.assert_allclose(
            pd.read_csv(out / "tables" / f"{name}.csv").drop(columns="step"),
            pd.read_csv(clean / "tables" / f"{name}.csv").drop(columns="step"),
            rtol=1e-6,
        )


@pytest.mark.solver
@pytest.mark.slow
def test_an_edited_plugin_recomputes_exactly_what_uses_it(coefficient_plugin, tmp_path):
    out = tmp_path / "out"
    _study(out)
    assert not any(_resumed(out).values())
    # the limiting model's coefficient: its two steps are recomputed, nothing else
    edit = {LIMITED: ("COEFFICIENT = 1.83e-4", "COEFFICIENT = 1.9e-4")}
    coefficient_plugin.install("hgv_coefficient_plugin", edits=edit)
    log = _study(out)
    assert _resumed(out) == {
        "guess": True, "free": True, "chapman 5000": True,
        "plugin 5000": False, "plugin 4500": False,
    }  # fmt: skip
    assert "analyses: loaded" not in log  # they read the recomputed steps
    summary = pd.read_csv(out / "summary.csv").set_index("name")
    # the limit holds with the edited model (with the old solution, 1.9 / 1.83 above it)
    peak = summary.loc["plugin 4500", "peak_heat_rate_coefficient_limited_kW_m2"]
    assert peak == pytest.approx(4500.0, rel=1e-6)
    # the tabulated-only model's coefficient: no step is recomputed, the tables are
    edit[TABULATED] = ("COEFFICIENT = 1.0e-4", "COEFFICIENT = 1.2e-4")
    before = pd.read_csv(out / "tables" / "peaks.csv")
    coefficient_plugin.install("hgv_coefficient_plugin", edits=edit)
    log = _study(out)
    assert all(_resumed(out).values())
    assert "analyses: loaded" not in log
    after = pd.read_csv(out / "tables" / "peaks.csv")
    column = "heat_rate_coefficient_tabulated_kW_m2"
    np.testing.assert_allclose(after[column], before[column] * 1.2, rtol=1e-8)  # CSV digits
    # a third run changes nothing and loads everything
    assert "analyses: loaded" in _study(out)
    clean = tmp_path / "clean"
    _study(clean)
    _assert_same_outputs(out, clean)


def test_a_problem_pickles_with_the_standard_library_to_an_equal_problem_and_key():
    """Dask pickles a task's arguments with ``pickle`` and falls back to the slower
    ``cloudpickle`` only where it must: a problem's read-only objective options do not
    force the fallback, and come back read-only, equal and with the same fingerprint."""
    import pickle

    from test_phases_problem import _problem

    from hgvmodel.phases import Phase

    phased = _problem(Phase(name="glide"), Phase(name="dive"))
    for original in (UNCONSTRAINED, phased):
        copy = pickle.loads(pickle.dumps(original))
        assert copy == original and fingerprint(copy) == fingerprint(original)
        with pytest.raises(TypeError):
            copy.objective_options["x"] = 1  # still read-only
