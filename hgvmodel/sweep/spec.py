"""The sweep file (TOML): the same as a :class:`~hgvmodel.sweep.definition.Sweep`.

::

    name = "shuttle heat limit"          # optional
    start = "base"                       # or "cold" (default "base")

    [base]                               # a study's step ...
    study = "shuttle"
    step = "unconstrained"
    options = { case = "unconstrained", elements = 20 }
    # ... or a problem: problem = "package.module:name" (a GlideProblem, or a function
    # returning one, called with options)
    path_constraints = [{ type = "heat_rate", model = "shuttle", maximum = 1.0e6 }]

    [[parameter]]                        # one table per parameter: path and one of
    path = "path_constraints.heat_rate_shuttle.maximum"
    grid = { start = 9.0e5, stop = 8.0e5, num = 3 }     # values = [...], random = {...}

    [random]                             # with random parameters
    samples = 10
    seed = 1

    [variants]                           # named constraint sets, each point under each
    unlimited = []                       # (optional; the table's "variant" column)
    limited = [{ type = "dynamic_pressure", maximum = 2.0e4 }]

    [chain]                              # continuation along one parameter (optional)
    along = "path_constraints.heat_rate_shuttle.maximum"
    segments = 1

    [solver]                             # SolverOptions fields (optional)
    max_iterations = 500

Every table's fields are checked: an unknown one is an :class:`~hgvmodel.errors.InputError`
naming it and the allowed ones.
"""

from __future__ import annotations

import importlib
import tomllib
from dataclasses import fields
from pathlib import Path

from hgvmodel.errors import InputError
from hgvmodel.problem import GlideProblem
from hgvmodel.solver import SolverOptions
from hgvmodel.sweep.definition import (
    Chain,
    Parameter,
    RandomParameter,
    StudyStep,
    Sweep,
    grid,
)

TOP = ("name", "start", "base", "parameter", "random", "chain", "solver", "variants")
BASE = ("study", "step", "options", "problem", "path_constraints")
PARAMETER = ("path", "values", "grid", "random")
GRID = ("start", "stop", "num")
RANDOM_PARAMETER = ("distribution", "low", "high", "mean", "std")
RANDOM = ("samples", "seed")
CHAIN = ("along", "segments")


def _table(where: str, value, allowed: tuple[str, ...], required: tuple[str, ...] = ()) -> dict:
    if not isinstance(value, dict):
        raise InputError(f"{where} must be a table, got {value!r}")
    unknown = sorted(set(value) - set(allowed))
    if unknown:
        raise InputError(f"{where}: unknown field(s) {unknown}; allowed: {list(allowed)}")
    missing = [name for name in required if name not in value]
    if missing:
        raise InputError(f"{where}: missing field(s) {missing}")
    return value


def load_sweep(path: Path) -> Sweep:
    """The sweep described by the TOML file at ``path``."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as error:
        raise InputError(f"sweep file {str(path)!r} cannot be read: {error}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise InputError(f"sweep file {str(path)!r} is not valid TOML: {error}") from None
    return parse_sweep(data, where=str(path))


def parse_sweep(data: dict, where: str = "sweep") -> Sweep:
    """The sweep described by ``data`` (a parsed TOML document)."""
    _table(where, data, TOP, required=("base", "parameter"))
    try:
        parameters = data["parameter"]
        if not isinstance(parameters, list) or not parameters:
            raise InputError("give at least one [[parameter]] table")
        randoms = _table("[random]", data.get("random", {}), RANDOM)
        chain = data.get("chain")
        base, constraints = _base(data["base"])
        return Sweep(
            name=str(data.get("name", Path(where).stem)),
            start=data.get("start", "base"),
            base=base,
            path_constraints=constraints,
            parameters=tuple(_parameter(i, item) for i, item in enumerate(parameters)),
            samples=randoms.get("samples", 0),
            seed=randoms.get("seed", 0),
            chain=Chain(**_table("[chain]", chain, CHAIN, ("along",))) if chain else None,
            solver=_solver(data["solver"]) if "solver" in data else None,
            variants=_variants(data.get("variants", {})),
        )
    except InputError as error:
        raise InputError(f"{where}: {error}") from None


def _variants(value) -> dict:
    if not isinstance(value, dict):
        raise InputError(f"[variants] must be a table of constraint lists, got {value!r}")
    for name, constraints in value.items():
        if not isinstance(constraints, list):
            raise InputError(
                f"[variants] {name}: give a list of constraint tables, got {constraints!r}"
            )
    return {name: tuple(constraints) for name, constraints in value.items()}


def _base(value) -> tuple[GlideProblem | StudyStep, tuple]:
    table = _table("[base]", value, BASE)
    constraints = table.get("path_constraints", [])
    if not isinstance(constraints, list):
        raise InputError(f"[base] path_constraints must be a list of tables, got {constraints!r}")
    options = table.get("options", {})
    if not isinstance(options, dict):
        raise InputError(f"[base] options must be a table, got {options!r}")
    if ("study" in table) == ("problem" in table):
        raise InputError("[base] needs either study (with step) or problem, not both")
    if "study" in table:
        if "step" not in table:
            raise InputError("[base] study needs step (the name of one of its steps)")
        return StudyStep(study=table["study"], step=table["step"], options=options), tuple(
            constraints
        )
    if "step" in table:
        raise InputError("[base] step goes with study, not with problem")
    return _import_problem(table["problem"], options), tuple(constraints)


def _import_problem(reference: str, options: dict) -> GlideProblem:
    module_name, _, attribute = str(reference).partition(":")
    if not module_name or not attribute:
        raise InputError(f"[base] problem must look like 'package.module:name', got {reference!r}")
    try:
        target = getattr(importlib.import_module(module_name), attribute)
    except (ImportError, AttributeError) as error:
        raise InputError(f"[base] problem {reference!r} cannot be imported: {error}") from None
    if callable(target) and not isinstance(target, GlideProblem):
        try:
            target = target(**options)
        except TypeError as error:
            raise InputError(f"[base] problem {reference!r}({options}): {error}") from None
    elif options:
        raise InputError(f"[base] options given, but {reference!r} is not a function")
    if not isinstance(target, GlideProblem):
        raise InputError(f"[base] problem {reference!r} is not a GlideProblem: {target!r}")
    return target


def _parameter(position: int, value) -> Parameter | RandomParameter:
    where = f"[[parameter]] {position + 1}"
    table = _table(where, value, PARAMETER, required=("path",))
    kinds = [name for name in ("values", "grid", "random") if name in table]
    if len(kinds) != 1:
        raise InputError(f"{where} ({table['path']!r}): give exactly one of values, grid, random")
    path = table["path"]
    if "values" in table:
        return Parameter(path=path, values=table["values"])
    if "grid" in table:
        spec = _table(f"{where} grid", table["grid"], GRID, required=GRID)
        return grid(path, spec["start"], spec["stop"], spec["num"])
    spec = _table(f"{where} random", table["random"], RANDOM_PARAMETER)
    return RandomParameter(path=path, **spec)


def _solver(value) -> dict:
    """The ``SolverOptions`` fields to change from the default (the study's settings)."""
    allowed = tuple(item.name for item in fields(SolverOptions))
    table = dict(_table("[solver]", value, allowed))
    SolverOptions(**table)  # each value checked now
    return table
