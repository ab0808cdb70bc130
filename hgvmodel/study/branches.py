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

A caller's per-step post-processing (``finish``: the study's re-propagation check and
trajectory table) runs where the outcome is: a chain's steps in the chain's worker, right
after the chain; the trunk's in one more task beside the chains, unless the caller
post-processes the trunk's steps itself as they are recorded (``ahead``: the runner's
:mod:`~hgvmodel.study.side_worker`, on the core the trunk leaves idle). The run and its
post-processing are then one pass over both cores, not two separated by a wait.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import cloudpickle

from hgvmodel.continuation import ContinuationManager, Solve, Step, StepOutcome
from hgvmodel.study.parallel import can_fork, map_in_pool

#: What the forked workers of :func:`run_steps` inherit: the manager, the trunk's outcomes,
#: the chains and the per-step post-processing.
_FORKED: tuple | None = None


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


def runs_chains(steps: list[Step], previous: str | None = None) -> bool:
    """Whether :func:`run_steps` runs ``steps``' chains on forked workers (else all of the
    steps run in this process)."""
    return bool(plan(steps, previous)[1]) and can_fork()


def run_steps(
    manager: ContinuationManager,
    steps: list[Step],
    finish: Callable[[StepOutcome], object] | None = None,
    ahead: Callable[[StepOutcome], object] | None = None,
) -> tuple[list[StepOutcome], dict[str, object]]:
    """``manager.run(steps)``, with the chains after the trunk on forked workers when there
    are two or more and the machine can fork: every outcome so far, in ``steps`` order, and
    ``{name: finish(outcome)}`` for the outcomes of ``steps`` that ran on workers (empty
    when they all ran here: the caller finishes them itself).

    ``ahead(outcome)``, if given, is called in this process for each step recorded here
    while more steps follow -- the trunk's, or in a serial run every step but the last -- so
    that the caller can post-process it while the others run; the trunk's steps are then
    not ``finish``-ed here."""
    global _FORKED
    previous = manager.outcomes[-1].name if manager.outcomes else None
    if not runs_chains(steps, previous):
        last = steps[-1].name if steps else None
        if ahead is None:
            return manager.run(steps), {}
        return manager.run(steps, lambda o: ahead(o) if o.name != last else None), {}
    trunk, chains = plan(steps, previous)
    before = len(manager.outcomes)
    manager.run(trunk, ahead)
    trunk_outcomes = manager.outcomes[before:]
    _FORKED = (manager, trunk_outcomes, chains, finish)
    # the chains, then the trunk's post-processing (short: it fills a core's last gap)
    trunk_task = finish is not None and ahead is None
    tasks = list(range(len(chains))) + ([_TRUNK] if trunk_task else [])
    try:
        results = map_in_pool(_run_chain, tasks)
    finally:
        _FORKED = None
    done, finished = {}, {}
    for chain in results:
        for name, outcome, key, post in cloudpickle.loads(chain):
            if outcome is not None:
                done[name] = (outcome, key)
            if finish is not None:
                finished[name] = post
    for step in steps[len(trunk) :]:
        outcome, key = done[step.name]
        index = len(manager.outcomes)  # a step without a number is numbered by its position
        number = step.number if step.number is not None else index
        manager.outcomes.append(replace(outcome, index=index, number=number))
        manager.keys[step.name] = key
    return manager.outcomes, finished


#: The task of :func:`_run_chain` that post-processes the trunk's outcomes.
_TRUNK = -1


def _run_chain(number: int) -> bytes:
    """In a forked worker: run chain ``number`` and post-process its steps (``_TRUNK``:
    post-process the trunk's); ``[(name, outcome without its model or None, store key,
    finish(outcome)), ...]`` pickled by cloudpickle (a problem's options are a read-only
    mapping, which the standard pickle refuses)."""
    manager, trunk_outcomes, chains, finish = _FORKED
    if number == _TRUNK:
        return cloudpickle.dumps([(o.name, None, None, finish(o)) for o in trunk_outcomes])
    chain = chains[number]
    manager.run(chain)
    names = {step.name for step in chain}
    return cloudpickle.dumps(
        [
            (
                outcome.name,
                replace(outcome, model=None),
                manager.keys[outcome.name],
                finish(outcome) if finish is not None else None,
            )
            for outcome in manager.outcomes
            if outcome.name in names
        ]
    )
