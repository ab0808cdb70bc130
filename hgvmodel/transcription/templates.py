"""Expressions built once on placeholder variables and copied to every collocation point.

The equations of motion have the same expression tree at every node of the mesh; only the
variables differ. An :class:`ExpressionTemplate` calls the physics once, on placeholder
variables of a scratch model, and makes each node's copy by putting that node's variables in
the placeholders' places (:meth:`ExpressionTemplate.instantiate`). Every copy is therefore
the template's tree node for node, by construction rather than by assumption; the NL writer
(:mod:`hgvmodel.solver.nl_writer`) uses that to compile one copy and derive the others'
compiled form by substituting variables, instead of walking every copy (the walk is most of
the NL file's cost).

Each copy is listed in the model's :data:`INSTANCES` attribute as ``(root, key, variables)``:
the copy's root expression, the template's key (the same for every copy of one root) and
the node's variables in placeholder order. :func:`record` lists other copies built alike:
the collocation rows (:mod:`.equations`), listed under the key of their slope coefficients.
A clone of the model (``model.clone()``) copies the list with the model, so the clone's
entries name the clone's expressions and variables.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence

from hgvmodel.lean_imports import pyomo_core

#: the model attribute listing the template copies (see the module docstring)
INSTANCES = "_hgv_template_instances"

_numbers = itertools.count()


class NotTemplatable(ValueError):
    """The expressions cannot be copied by substitution (see :class:`ExpressionTemplate`)."""


class ExpressionTemplate:
    """``build(placeholders)`` once, copied by :meth:`instantiate` with other variables.

    ``build`` receives ``count`` placeholder variables and returns a sequence of Pyomo
    expressions (the roots) built on them. A root that does not depend on a placeholder is
    handed out as it is. Raises :class:`NotTemplatable` if a root holds a named expression
    (an ``Expression`` component) that depends on a placeholder: such a component cannot be
    copied.
    """

    def __init__(self, count: int, build: Callable[[list], Sequence]):
        pyo = pyomo_core()

        self._scratch = pyo.ConcreteModel()  # owns the placeholders
        self._scratch.placeholder = pyo.Var(range(count))
        placeholders = [self._scratch.placeholder[i] for i in range(count)]
        self.roots = tuple(build(placeholders))
        self.count = count
        self.number = next(_numbers)  # tells this template's roots from another template's
        self._plan, self._root_positions = _plan(self.roots, placeholders)

    def instantiate(self, variables: Sequence, model=None) -> tuple:
        """The roots with ``variables[i]`` in the place of placeholder ``i``; listed in
        ``model``'s :data:`INSTANCES` when ``model`` is given. A placeholder may be given a
        number or a fixed variable too (such a copy is walked by the NL writer as usual)."""
        if len(variables) != self.count:
            raise ValueError(f"a template of {self.count} placeholders got {len(variables)}")
        values = list(variables)
        for node, arguments in self._plan:
            values.append(
                node.create_node_with_local_data(
                    [constant if index is None else values[index] for index, constant in arguments]
                )
            )
        copies = tuple(
            root if position is None else values[position]
            for root, position in zip(self.roots, self._root_positions, strict=True)
        )
        if model is not None:
            variables = tuple(variables)
            for index, (copy, position) in enumerate(
                zip(copies, self._root_positions, strict=True)
            ):
                if position is not None and position >= self.count:  # an expression copy
                    record(model, copy, (self.number, index), variables)
        return copies


def record(model, root, key, variables) -> None:
    """List ``root`` on ``model`` as a copy of template ``key`` with ``variables``: every
    root listed under one key must be the same tree with other variables in the same places
    (``variables`` in the same order) and equal constants -- built by the same code from
    equal constants, as :meth:`ExpressionTemplate.instantiate` builds its copies."""
    _instances(model).append((root, key, tuple(variables)))


def instances(model) -> list:
    """The template copies listed on ``model`` (empty if none)."""
    return getattr(model, INSTANCES, None) or []


def _instances(model) -> list:
    top = model.model()  # a phase block lists its copies with the model it is part of
    listed = getattr(top, INSTANCES, None)
    if listed is None:
        listed = []
        setattr(top, INSTANCES, listed)
    return listed


def _plan(roots: Sequence, placeholders: Sequence) -> tuple[list, list]:
    """The nodes to copy, children first: ``[(node, [(index, constant), ...]), ...]``, where
    an argument is ``values[index]`` (a placeholder, then the copies made so far) or, with
    ``index`` None, the template's own ``constant``; and each root's position in ``values``
    (None: it does not depend on a placeholder)."""
    from pyomo.core.expr.numvalue import native_types

    position = {id(p): i for i, p in enumerate(placeholders)}
    plan: list = []
    independent: set[int] = set()

    def visit(node) -> int | None:
        key = id(node)
        if key in position:
            return position[key]
        if key in independent or node.__class__ in native_types or not node.is_expression_type():
            return None
        arguments = [(visit(argument), argument) for argument in node.args]
        if all(index is None for index, _ in arguments):
            independent.add(key)
            return None
        if node.is_named_expression_type():
            raise NotTemplatable("a named expression depends on the template's placeholders")
        plan.append((node, [(i, None if i is not None else a) for i, a in arguments]))
        position[key] = len(placeholders) + len(plan) - 1
        return position[key]

    return plan, [visit(root) for root in roots]
