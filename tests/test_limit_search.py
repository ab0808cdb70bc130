"""The adaptive lowest-limit search and the cold-start comparison on a small HARV problem."""

from __future__ import annotations

import numpy as np
import pytest
from test_path_constraints import GUESS, UNCONSTRAINED

from hgvmodel.constraints import HeatRateLimit
from hgvmodel.continuation import ContinuationManager, Solve
from hgvmodel.continuation.cold_start import compare_cold_starts, seed_chain
from hgvmodel.continuation.limit_search import LimitSearch, lowest_limit
from hgvmodel.errors import InputError
from hgvmodel.solver import SolverOptions

pytestmark = pytest.mark.solver


@pytest.fixture(scope="module")
def limited():
    manager = ContinuationManager()
    manager.run(
        [
            GUESS,
            Solve(name="free", problem=UNCONSTRAINED),
            Solve(
                name="limited",
                changes=dict(path_constraints=(HeatRateLimit(model="chapman", maximum=4.0e6),)),
            ),
        ]
    )
    assert manager.outcomes[-1].converged
    return manager


def test_search_lowers_until_the_step_is_below_resolution(limited):
    settings = LimitSearch(initial_step=0.3, resolution=0.02, max_solves=40)
    trials = lowest_limit(
        limited.outcome("limited"), "chapman", settings, SolverOptions(max_iterations=200)
    )
    accepted = trials[trials["accepted"]]
    assert len(accepted) >= 2
    limits = accepted["heat_limit_kW_m2"].to_numpy()
    assert np.all(np.diff(limits) < 0)  # every accepted trial lowers the limit
    # each accepted trial enforces its limit: achieved peak equals it (the limit binds)
    np.testing.assert_allclose(accepted["peak_heat_rate_kW_m2"], limits, rtol=1e-5)
    # after a failure the step halves, after a success it grows (capped)
    fractions = trials["step_fraction"].to_numpy()
    outcomes = trials["accepted"].to_numpy()
    for previous, current, ok in zip(fractions[:-1], fractions[1:], outcomes[:-1], strict=True):
        expected = min(previous * settings.growth, settings.max_step) if ok else previous / 2
        assert current == pytest.approx(expected)
    # it stopped because the step fell below the resolution, not at the solve cap: the last
    # trial failed and its halved step is below the resolution
    assert len(trials) < settings.max_solves
    assert not trials["accepted"].iloc[-1]
    assert fractions[-1] / 2 < settings.resolution
    # lower limit, shorter range
    assert np.all(np.diff(accepted["euclidean_range_km"].to_numpy()) < 0)


def test_search_rejects_bad_settings_and_seeds(limited):
    with pytest.raises(InputError, match="resolution"):
        LimitSearch(resolution=0.5, initial_step=0.2)
    with pytest.raises(InputError, match="no heat-rate limit"):
        lowest_limit(limited.outcome("free"), "chapman")


def test_cold_start_rows(limited):
    target = limited.outcome("limited")
    table = compare_cold_starts(
        target,
        seed_chain(limited.outcomes, "limited"),
        limited.outcome("guess"),
        SolverOptions(max_iterations=300),
    )
    assert list(table["start"]) == [
        "continuation",
        "cold: step-0 propagation",
        "cold: straight line",
    ]
    assert table["converged"].iloc[0]
    assert table["steps"].iloc[0] == 2  # free -> limited
    converged = table[table["converged"]]
    # whoever converges finds the same optimum (to discretization accuracy)
    np.testing.assert_allclose(
        converged["euclidean_range_km"], table["euclidean_range_km"].iloc[0], rtol=1e-3
    )


def test_a_search_bounded_by_the_min_max_optimum_ends_there_without_failures(limited):
    """With the min-max optimum as its floor the search never tries a limit below floor x
    (1 + resolution): every trial converges, the last one is at that bound, and the unbounded
    search's lowest accepted limit is no lower (the min-max optimum is its floor too)."""
    from hgvmodel.continuation.limit_search import lowest_limit_direct

    seed = limited.outcome("limited")
    direct = lowest_limit_direct(seed, "chapman")
    assert direct["status"] == "optimal"
    floor_kW = direct["peak_heat_rate_kW_m2"]
    settings = LimitSearch(initial_step=0.3, resolution=0.02, max_solves=40)
    solver = SolverOptions(max_iterations=200)
    bounded = lowest_limit(seed, "chapman", settings, solver, floor=floor_kW * 1e3)
    assert bounded["accepted"].all()
    assert bounded["heat_limit_kW_m2"].iloc[-1] == pytest.approx(floor_kW * 1.02, rel=1e-9)
    free = lowest_limit(seed, "chapman", settings, solver)
    lowest_free = free[free["accepted"]]["heat_limit_kW_m2"].min()
    assert lowest_free >= floor_kW * (1 - 1e-6)
    assert len(bounded) < len(free)
