"""A study's steps as a graph of tasks: segments of steps, each one task.

A study's steps form a tree: each solve step is seeded by one earlier step (``seed``, else
the step before it); a propagation has none. :func:`segments` cuts the tree into
*segments*, maximal runs of steps each seeded by the one before it, so that a step with two
or more children ends its segment and each child starts one of its own. The thesis: Steps
0-3, then six segments of Steps 4-7, one per heating model and series of limits. Each
segment is one task (:func:`~hgvmodel.study.tasks.run_segment`) that takes the outcome of its
seed step from the task of the segment that holds it; segments that do not depend on each
other run at once on an executor with more than one worker.

A segment's first step is seeded by an outcome without its Pyomo model (a model never leaves
the process that built it): its model is built from the seed's trajectory and multipliers,
as when a stored step seeds it on a resumed run. Within a segment the steps hand their models
on as the continuation manager does (a clone, or the model itself for the last step a seed
seeds). A step's numbers then depend on its seed's outcome only, never on where or in which
order the segments ran: the serial and the Dask executor give the same tables.
"""

from __future__ import annotations

from dataclasses import dataclass

from hgvmodel.continuation import Solve, Step


@dataclass(frozen=True)
class Segment:
    """Steps each seeded by the one before; ``seed``: the step seeding the first (in segment
    ``parent``), or None (the first step has no seed: a propagation or a default guess)."""

    number: int
    steps: tuple[Step, ...]
    seed: str | None
    parent: int | None


def seeds(steps: list[Step], previous: str | None = None) -> dict[str, str | None]:
    """``{step: the step that seeds it, or None}``; ``previous``: the step run before them."""
    found = {}
    for step in steps:
        found[step.name] = (step.seed or previous) if isinstance(step, Solve) else None
        previous = step.name
    return found


def segments(steps: list[Step]) -> list[Segment]:
    """The segments of ``steps`` (module docstring), each after the one holding its seed."""
    seed_of = seeds(steps)
    children: dict[str, int] = {}
    for seed in seed_of.values():
        if seed is not None:
            children[seed] = children.get(seed, 0) + 1
    members: list[list[Step]] = []
    starts: list[tuple[str | None, int | None]] = []
    holder: dict[str, int] = {}  # step -> its segment
    for step in steps:
        seed = seed_of[step.name]
        number = holder.get(seed) if seed is not None else None
        joins = number is not None and members[number][-1].name == seed and children[seed] == 1
        if joins:
            members[number].append(step)
        else:
            number = len(members)
            members.append([step])
            starts.append((seed, holder.get(seed) if seed is not None else None))
        holder[step.name] = number
    return [
        Segment(number=i, steps=tuple(group), seed=starts[i][0], parent=starts[i][1])
        for i, group in enumerate(members)
    ]
