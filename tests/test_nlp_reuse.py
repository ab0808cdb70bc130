"""A clone that differs only in bounds is solved on its seed's NLP, with the same result as
on a newly written NLP; any other difference gets a new NLP."""

from __future__ import annotations

import numpy as np
import pytest

pytestmark = pytest.mark.solver


@pytest.fixture(scope="module")
def solved_heat_limited():
    from hgvmodel_studies import shuttle

    from hgvmodel.solver import solve
    from hgvmodel.transcription import build_model

    problem = shuttle.problem("heat-limited", elements=20)
    model = build_model(problem)
    result = solve(model, shuttle.study().solver)
    assert result.converged, result.message
    assert not result.nlp_reused
    return problem, model, result


def _tighter(problem, factor=0.97):
    (limit,) = problem.path_constraints
    return problem.with_heat_limit(limit.model, factor * limit.maximum)


def _values(model):
    from hgvmodel.transcription import trajectory_from_model

    trajectory = trajectory_from_model(model)
    return np.concatenate(
        [*trajectory.states.values(), *trajectory.controls.values(), [trajectory.final_time]]
    )


def test_a_tighter_limit_reuses_the_nlp_and_matches_a_new_one(solved_heat_limited):
    from hgvmodel_studies import shuttle

    from hgvmodel.solver import nlp_reuse, solve
    from hgvmodel.transcription import apply_problem_data, clone_model

    problem, model, result = solved_heat_limited
    options = shuttle.study().solver
    tighter = _tighter(problem)
    reused_model, fresh_model = clone_model(model), clone_model(model)
    for clone in (reused_model, fresh_model):
        apply_problem_data(clone, tighter)
    delattr(fresh_model, nlp_reuse._RECORD)  # forces a newly written NL file
    seed_values = _values(model)

    reused = solve(reused_model, options, result.multipliers)
    fresh = solve(fresh_model, options, result.multipliers)
    assert reused.nlp_reused and not fresh.nlp_reused
    assert reused.converged and fresh.converged
    assert reused.iterations == fresh.iterations
    np.testing.assert_allclose(_values(reused_model), _values(fresh_model), rtol=1e-10, atol=1e-10)
    # the limit is enforced: the peak heat rate moved down to the tighter limit
    (limit,) = tighter.path_constraints
    component = limit.block(reused_model).rows
    peak = max(c.body() for c in component.values()) * problem.path_constraints[0].maximum
    assert peak == pytest.approx(limit.maximum, rel=1e-6)
    # the seed's model is untouched by its clones' solves on the shared NLP
    np.testing.assert_array_equal(_values(model), seed_values)
    assert np.max(np.abs(_values(reused_model) - seed_values)) > 1e-6


def test_a_new_fixed_value_gets_a_new_nlp(solved_heat_limited):
    from hgvmodel_studies import shuttle

    from hgvmodel.problem import BoundaryConditions
    from hgvmodel.solver import solve
    from hgvmodel.transcription import apply_problem_data, clone_model

    problem, model, result = solved_heat_limited
    initial = problem.initial.fixed()
    initial["altitude"] = initial["altitude"] - 100.0
    moved = problem.with_changes(initial=BoundaryConditions(**initial))
    clone = clone_model(model)
    apply_problem_data(clone, moved)
    outcome = solve(clone, shuttle.study().solver, result.multipliers)
    assert not outcome.nlp_reused
    assert outcome.converged
    assert clone.altitude[clone.tau.first()].value * 1e3 == pytest.approx(initial["altitude"])


def test_a_plain_pyomo_clone_shares_the_problem_and_the_record(solved_heat_limited):
    from hgvmodel.solver import nlp_reuse

    problem, model, _ = solved_heat_limited
    clone = model.clone()
    assert clone.hgv_problem is problem
    assert getattr(clone, nlp_reuse._RECORD) is getattr(model, nlp_reuse._RECORD)
    np.testing.assert_array_equal(_values(clone), _values(model))


@pytest.fixture(scope="module")
def harv_heat_limited():
    """HARV 20 x 3 with a heat-rate limit, converged (its IPOPT runs leave the objective
    unscaled, so IPOPT asks for Hessians with factor exactly 1 outside restoration)."""
    from test_path_constraints import GUESS, UNCONSTRAINED

    from hgvmodel.constraints import HeatRateLimit
    from hgvmodel.continuation import ContinuationManager, Solve

    manager = ContinuationManager(keep_models=True)
    limit = (HeatRateLimit(model="chapman", maximum=4.0e6),)
    manager.run([GUESS, Solve(name="free", problem=UNCONSTRAINED)])
    outcome = manager.run_step(Solve(name="limited", changes=dict(path_constraints=limit)))
    assert outcome.converged
    return outcome


def test_a_failed_solve_on_the_shared_nlp_does_not_change_the_next_one(harv_heat_limited):
    """IPOPT's restoration phase asks for Hessians without the objective (factor 0), and the
    shared NLP keeps the factor it was last given (PyNumero's CyIpoptNLP takes it to be 1):
    a solve after a failed one on the same NLP must still be the solve it is after a
    converged one, iterate for iterate (it was not: 4 iterations instead of 10)."""
    from hgvmodel.solver import SolverOptions, nlp_reuse, solve
    from hgvmodel.transcription import apply_problem_data, clone_model

    seed = harv_heat_limited
    record = getattr(seed.model, nlp_reuse._RECORD)

    def solved(limit, max_iterations):
        clone = clone_model(seed.model)
        apply_problem_data(clone, seed.problem.with_heat_limit("chapman", limit))
        options = SolverOptions(max_iterations=max_iterations)
        return clone, solve(clone, options, seed.solve.multipliers)

    first_model, first = solved(3.6e6, 200)
    _, failed = solved(5.0e3, 300)  # far below the reachable peak heat rate
    assert failed.nlp_reused and not failed.converged
    assert record.nlp.get_obj_factor() == 0.0  # restoration's, left on the shared NLP
    again_model, again = solved(3.6e6, 200)
    assert first.converged and again.nlp_reused
    assert again.iterations == first.iterations and again.objective == first.objective
    np.testing.assert_array_equal(_values(again_model), _values(first_model))
