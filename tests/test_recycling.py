"""A spent model given another model's state (``copy_state``) is that model's clone: the same
NL file as Pyomo writes it, the same IPOPT iterates to the last bit, also when the spent model
was a failed trial's with other bounds, fixed variables and active constraints; the limit
search that recycles its spent models gives the same table as one that clones throughout."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest
from test_path_constraints import GUESS, UNCONSTRAINED

from hgvmodel.constraints import HeatRateLimit
from hgvmodel.continuation import ContinuationManager, Solve
from hgvmodel.continuation.limit_search import LimitSearch, lowest_limit
from hgvmodel.continuation.model_pool import ModelPool
from hgvmodel.solver import SolverOptions, solve
from hgvmodel.transcription import (
    apply_problem_data,
    build_model,
    clone_model,
    copy_state,
    trajectory_from_model,
)

pytestmark = pytest.mark.solver


@pytest.fixture(scope="module")
def seeds():
    """Two converged, heat-limited HARV steps, the same problem from the same seed: equal
    to the last bit, each solved on its own NLP, so that the two solve sequences compared
    below share no state (a model's clones are solved on its NLP)."""
    limit = (HeatRateLimit(model="chapman", maximum=4.0e6),)
    manager = ContinuationManager(keep_models=True)
    manager.run(
        [
            GUESS,
            Solve(name="free", problem=UNCONSTRAINED),
            Solve(name="a", seed="free", changes=dict(path_constraints=limit)),
            Solve(name="b", seed="free", changes=dict(path_constraints=limit)),
        ]
    )
    a, b = manager.outcome("a"), manager.outcome("b")
    assert a.converged and a.model is not None and b.model is not None
    assert a.solve.objective == b.solve.objective
    np.testing.assert_array_equal(_trajectory(a.model), _trajectory(b.model))
    return a, b


def _nl_files(model, folder) -> bytes:
    """What Pyomo's NL writer makes of ``model`` (with names): expressions, bounds, fixed
    values, active rows, initial point."""
    folder.mkdir()
    path = folder / "model.nl"
    model.write(str(path), format="nl", io_options={"symbolic_solver_labels": True})
    return b"".join(path.with_suffix(suffix).read_bytes() for suffix in (".nl", ".row", ".col"))


def _spent(seed_model):
    """A clone of ``seed_model`` used for something else: the bank frozen (fixed variables,
    control ties deactivated: another NL file, so its own NLP record), another limit, one
    heat-rate row deactivated, and a solve stopped after 3 iterations (values off the
    solution)."""
    problem = seed_model.hgv_problem
    frozen = dataclasses.replace(
        problem.with_heat_limit("chapman", 3.0e6),
        bounds=dataclasses.replace(problem.bounds, bank=(0.3, 0.3)),
    )
    spent = clone_model(seed_model)
    apply_problem_data(spent, frozen)
    spent.heat_rate_chapman.rows[spent.tau.at(2)].deactivate()
    failed = solve(spent, SolverOptions(max_iterations=3))
    assert not failed.converged and not failed.nlp_reused
    assert not spent.initial_bank.active and spent.bank[0.0].fixed
    return spent


def _trajectory(model) -> np.ndarray:
    trajectory = trajectory_from_model(model)
    return np.concatenate(
        [*trajectory.states.values(), *trajectory.controls.values(), [trajectory.final_time]]
    )


def test_a_recycled_model_writes_the_clones_nl_file(seeds, tmp_path):
    seed_model = seeds[0].model
    clone, recycled = clone_model(seed_model), _spent(seed_model)
    assert _nl_files(recycled, tmp_path / "a") != _nl_files(clone, tmp_path / "b")
    assert copy_state(seed_model, recycled)
    assert recycled.initial_bank.active and not recycled.bank[0.0].fixed
    assert recycled.heat_rate_chapman.rows[recycled.tau.at(2)].active
    assert recycled.hgv_problem is seed_model.hgv_problem
    assert _nl_files(recycled, tmp_path / "c") == _nl_files(clone, tmp_path / "d")


def test_a_solve_on_a_recycled_model_is_bit_identical_to_one_on_a_clone(seeds):
    """A clone of ``a``'s model against a spent model given ``b``'s (``a``'s equal) state:
    the same tighter limit, warm-started alike, on each seed's NLP."""
    a, b = seeds
    tighter = a.problem.with_heat_limit("chapman", 3.6e6)
    clone, recycled = clone_model(a.model), _spent(b.model)
    assert copy_state(b.model, recycled)
    results = []
    for model, seed in ((clone, a), (recycled, b)):
        apply_problem_data(model, tighter)
        results.append(solve(model, SolverOptions(), seed.solve.multipliers))
    on_clone, on_recycled = results
    assert on_clone.converged and on_clone.nlp_reused and on_recycled.nlp_reused
    assert on_recycled.iterations == on_clone.iterations
    assert on_recycled.objective == on_clone.objective  # to the last bit
    np.testing.assert_array_equal(_trajectory(recycled), _trajectory(clone))
    for kind in ("constraints", "lower_bounds", "upper_bounds"):
        mine, theirs = (getattr(r.multipliers, kind) for r in (on_recycled, on_clone))
        assert mine.keys() == theirs.keys()
        np.testing.assert_array_equal(list(mine.values()), list(theirs.values()))


def test_copy_state_refuses_what_it_cannot_copy(seeds):
    import pyomo.environ as pyo

    seed_model = seeds[0].model
    assert not copy_state(seed_model, seed_model)
    # the same problem built anew: another lineage (its expressions are not known to match)
    assert not copy_state(seed_model, build_model(seed_model.hgv_problem))
    with_suffix = clone_model(seed_model)
    with_suffix.dual = pyo.Suffix(direction=pyo.Suffix.IMPORT)
    assert not copy_state(seed_model, with_suffix)
    assert not copy_state(with_suffix, clone_model(seed_model))  # a component more
    bound_by_parameter = clone_model(seed_model)
    bound_by_parameter.final_time.setub(bound_by_parameter.heat_rate_chapman.upper)
    assert not copy_state(bound_by_parameter, clone_model(seed_model))
    with_attribute = clone_model(seed_model)
    with_attribute.user_notes = ["a list a clone would copy"]
    assert not copy_state(with_attribute, clone_model(seed_model))
    assert copy_state(seed_model, clone_model(seed_model))


def test_the_limit_search_recycles_and_gives_the_same_table(seeds, monkeypatch):
    """The search recycles failed and superseded trials' models; a search that clones
    throughout (nothing released) gives the same table, every number to the last bit."""
    a, b = seeds
    settings = LimitSearch(initial_step=0.3, resolution=0.02, max_solves=40)
    solver = SolverOptions(max_iterations=200)
    with monkeypatch.context() as patch:
        patch.setattr(ModelPool, "release", lambda self, model: None)
        cloning = lowest_limit(a, "chapman", settings, solver)
    recycling = lowest_limit(b, "chapman", settings, solver)
    assert not recycling["accepted"].all()  # failed trials among them
    assert set(cloning["model"]) == {"cloned"}
    # clones: the first trial (no spent model yet) and the one after the first accepted
    # trial (which superseded the caller's seed, not released); the others are recycled
    origins = recycling["model"]
    assert origins.iloc[0] == "cloned" and set(origins) == {"cloned", "recycled"}
    assert (origins == "cloned").sum() <= 2 and len(origins) >= 5
    assert b.model is not None  # the caller's seed keeps its model
    same = recycling.drop(columns=["wall_time_s", "model"])
    pd.testing.assert_frame_equal(
        same, cloning.drop(columns=["wall_time_s", "model"]), check_exact=True
    )
