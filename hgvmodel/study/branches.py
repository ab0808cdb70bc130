"""Run a study's independent chains of steps on both cores.

A study's steps form a tree: each solve step is seeded by one earlier step. :func:`plan`
splits them into a *trunk* -- the leading steps up to the first one that seeds two or more
others -- and the *chains* after it: maximal runs of steps each seeded by the one before,
each starting from a trunk step (the thesis: Steps 0-3, then six chains of Steps 4-7, one per
heating model and series). :func:`run_steps` runs the trunk in this process, then each chain
in a worker forked from it (:func:`~hgvmodel.study.parallel.map_in_pool`): the worker inherits
the manager with the trunk's models and store, runs its chain exactly as a serial run would
(stored steps are loaded, new ones stored by the worker), and returns its outcomes without
their Pyomo models. A step tree of another shape (a fork inside a chain) runs serially.
"""

from __future__ import annotations

from dataclasses import replace

import cloudpickle

from hgvmodel.continuation import ContinuationManager, Solve, Step, StepOutcome
from hgvmodel.study.parallel import can_fork, map_in_pool

#: What the forked workers of :func:`run_steps` inherit: the manager and the chains.
_FORKED: tuple[ContinuationManager, list[list[Step]]] | None = None


def plan(steps: list[Step], previous: str | None = None) -> tuple[list[Step], list[list[Step]]]:
    """``(trunk, chains)`` of ``steps`` (module docstring); ``(steps, [])`` when they do not
    split into at least two chains after a trunk. ``previous``: the step run before them."""
    seeds, children = {}, {}
    for step in steps:
        seed = (step.seed or previous) if isinstance(step, Solve) else None
        seeds[step.name] = seed
        children.setdefault(seed, []).append(step.name)
        previous = step.name
    fork = next((i for i, s in enumerate(steps) if len(children.get(s.name, ())) > 1), None)
    if fork is None:
        return steps, []
    trunk, rest = steps[: fork + 1], steps[fork + 1 :]
    trunk_names = {step.name for step in trunk}
    by_name = {step.name: step for step in rest}
    chains, placed = [], set()
    for step in rest:
        if step.name in placed:
            continue
        if seeds[step.name] is not None and seeds[step.name] not in trunk_names:
            return steps, []  # seeded inside another chain, but not by its last step
        chain = [step]
        while len(children.get(chain[-1].name, ())) == 1:
            chain.append(by_name[children[chain[-1].name][0]])
        if len(children.get(chain[-1].name, ())) > 1:
            return steps, []  # a fork inside a chain
        placed.update(member.name for member in chain)
        chains.append(chain)
    return (trunk, chains) if len(chains) > 1 else (steps, [])


def run_steps(manager: ContinuationManager, steps: list[Step]) -> list[StepOutcome]:
    """``manager.run(steps)``, with the chains after the trunk on forked workers when there
    are two or more and the machine can fork; every outcome so far, in ``steps`` order."""
    global _FORKED
    previous = manager.outcomes[-1].name if manager.outcomes else None
    trunk, chains = plan(steps, previous)
    if not chains or not can_fork():
        return manager.run(steps)
    manager.run(trunk)
    _FORKED = (manager, chains)
    try:
        results = map_in_pool(_run_chain, list(range(len(chains))))
    finally:
        _FORKED = None
    done = {
        outcome.name: (outcome, key)
        for chain in results
        for outcome, key in cloudpickle.loads(chain)
    }
    for step in steps[len(trunk) :]:
        outcome, key = done[step.name]
        index = len(manager.outcomes)  # a step without a number is numbered by its position
        number = step.number if step.number is not None else index
        manager.outcomes.append(replace(outcome, index=index, number=number))
        manager.keys[step.name] = key
    return manager.outcomes


def _run_chain(number: int) -> bytes:
    """In a forked worker: run chain ``number``; its outcomes (no models) and store keys, as
    ``[(outcome, key), ...]`` pickled by cloudpickle (a problem's options are a read-only
    mapping, which the standard pickle refuses)."""
    manager, chains = _FORKED
    chain = chains[number]
    manager.run(chain)
    names = {step.name for step in chain}
    return cloudpickle.dumps(
        [
            (replace(outcome, model=None), manager.keys[outcome.name])
            for outcome in manager.outcomes
            if outcome.name in names
        ]
    )
