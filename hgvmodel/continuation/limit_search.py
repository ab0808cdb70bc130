"""Find the lowest enforceable heat-rate limit by continuation with an adaptive step.

Starting from a converged, heat-limited step, the limit is lowered geometrically:
``limit <- limit * (1 - s)``. Each trial is a clone of the last converged model, warm-started
from it (made, after the first two trials, by recycling a spent model -- a failed trial's, or
the converged one a newer converged trial superseded -- see
:class:`~hgvmodel.continuation.model_pool.ModelPool`: the same numbers, without the ~0.1 s
deep copy). After a converged trial ``s`` grows by ``growth`` (up to ``max_step``); after a failed
one it is halved and the trial is retried from the last converged solution. The search stops
when ``s`` falls below ``resolution`` (the lowest limit is then known to that relative
precision) or after ``max_solves`` solves. Every trial is recorded: the converged ones form the
frontier limit -> range, flight time, heat load.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from hgvmodel.analysis.results import summary_row
from hgvmodel.continuation.manager import ContinuationManager
from hgvmodel.continuation.outcome import StepOutcome
from hgvmodel.continuation.retry import NO_RETRY
from hgvmodel.continuation.steps import Solve
from hgvmodel.errors import InputError
from hgvmodel.solver import SolverOptions
from hgvmodel.validation import require_int, require_range

if TYPE_CHECKING:
    import pandas as pd


@dataclass(frozen=True, kw_only=True)
class LimitSearch:
    """Settings of the lowest-limit search (see module docstring)."""

    initial_step: float = 0.2
    growth: float = 1.5
    max_step: float = 0.5
    resolution: float = 1.0e-3
    max_solves: int = 60

    def __post_init__(self) -> None:
        require_range("limit_search.initial_step", self.initial_step, 1e-6, 0.9)
        require_range("limit_search.growth", self.growth, 1.0, 10.0)
        require_range("limit_search.max_step", self.max_step, self.initial_step, 0.95)
        require_range("limit_search.resolution", self.resolution, 1e-9, self.initial_step)
        require_int("limit_search.max_solves", self.max_solves, 1, 10000)


def _with_limit(model_name: str, limit: float):
    return lambda problem, previous: problem.with_heat_limit(model_name, limit)


def lowest_limit(
    seed: StepOutcome,
    model_name: str,
    settings: LimitSearch | None = None,
    solver: SolverOptions | None = None,
    floor: float | None = None,
) -> pd.DataFrame:
    """Trials of the search from ``seed`` (a converged step limited by ``model_name``).

    ``floor`` [W/m^2], e.g. the min-max optimum (:func:`lowest_limit_direct`), is a limit
    known to be the lowest reachable: no trial goes below ``floor * (1 + resolution)``, and
    the search ends once a trial there converges (a trial below it would only fail).

    Returns one row per trial (summary columns plus ``trial``, ``step_fraction``,
    ``accepted``); the last accepted row holds the lowest enforceable limit found.
    """
    import pandas as pd

    settings = settings or LimitSearch()
    limit = _limit_of(seed, model_name)
    if not seed.usable:
        raise InputError(
            f"lowest_limit needs a converged seed step, got '{seed.name}' ({seed.status})"
        )
    # the search handles a failed trial itself (halving the step): no retries inside it
    manager = ContinuationManager(solver=solver or SolverOptions(), retry=NO_RETRY)
    manager.outcomes.append(seed)
    current, fraction, rows = seed, settings.initial_step, []
    lowest = floor * (1.0 + settings.resolution) if floor is not None else 0.0
    for trial in range(1, settings.max_solves + 1):
        if fraction < settings.resolution or limit <= lowest:
            break
        candidate = max(limit * (1.0 - fraction), lowest)
        outcome = manager.run_step(
            Solve(
                name=f"{model_name} limit trial {trial}",
                seed=current.name,
                derive=_with_limit(model_name, candidate),
                labels={"branch": model_name, "series": "lowest limit search"},
            )
        )
        row = summary_row(outcome)
        row.update(trial=trial, step_fraction=fraction, accepted=outcome.usable)
        rows.append(row)
        if outcome.usable:
            if current is not seed:  # superseded: it seeds no more trials (the seed is
                manager.models.release_outcome(current)  # the caller's: left alone)
            current, limit = outcome, candidate
            fraction = min(fraction * settings.growth, settings.max_step)
        else:
            fraction /= 2.0
    return pd.DataFrame(rows)


def lowest_limit_direct(
    seed: StepOutcome,
    model_name: str,
    solver: SolverOptions | None = None,
    points_between_nodes: int = 0,
) -> dict:
    """The lowest enforceable limit as one min-max solve: ``seed``'s problem (a converged
    step limited by ``model_name``) with the objective ``peak_heat_rate`` (minimize a
    variable bounding ``model_name``'s heat rate at every node and at
    ``points_between_nodes`` points inside every element), seeded by ``seed``'s solution;
    its other conditions (the limit's lower bound among them) are kept. The default 0
    bounds the heat rate where a heat-rate limit does (at the nodes), so the optimum is the
    lowest limit :func:`lowest_limit` could find.

    Returns the solve's summary row plus ``heating_model``, ``method`` (``"min-max"``) and
    ``peak_heat_rate_kW_m2`` (the optimum, NaN unless converged).
    """
    _limit_of(seed, model_name)  # the seed must be limited by this model
    if not seed.usable:
        raise InputError(
            f"lowest_limit_direct needs a converged seed step, got '{seed.name}' ({seed.status})"
        )
    manager = ContinuationManager(solver=solver or SolverOptions(), retry=NO_RETRY)
    manager.outcomes.append(seed)
    outcome = manager.run_step(
        Solve(
            name=f"{model_name} min-max heat rate",
            seed=seed.name,
            changes={
                "objective": "peak_heat_rate",
                "objective_options": {
                    "heating_model": model_name,
                    "points_between_nodes": points_between_nodes,
                },
            },
            labels={"branch": model_name, "series": "lowest limit, min-max"},
        )
    )
    row = summary_row(outcome)
    converged = outcome.converged and outcome.solve is not None
    row.update(
        heating_model=model_name,
        method="min-max",
        peak_heat_rate_kW_m2=outcome.solve.objective * 1e3 if converged else float("nan"),
    )
    return row


def _limit_of(outcome: StepOutcome, model_name: str) -> float:
    limit = outcome.problem.heat_limit(model_name) if outcome.problem else None
    if limit is None:
        raise InputError(f"step '{outcome.name}' has no heat-rate limit for model '{model_name}'")
    return limit.maximum
