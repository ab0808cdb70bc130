"""IPOPT options checked by the installed IPOPT before anything is solved.

:func:`check_ipopt_options` gives every option of ``SolverOptions.extra`` to a scratch IPOPT
problem (never solved): IPOPT itself says whether the name is one of its options and the
value of its type and range, and why not -- its own message, with the valid settings and
close names, becomes the :class:`~hgvmodel.errors.InputError`. :func:`check_linear_solver`
solves a one-variable NLP with the linear solver asked for (an HSL solver IPOPT cannot load,
``ma27`` say, is refused). Answers are cached per process; what IPOPT prints while it is
asked goes to a scratch file, not the terminal. Without a usable cyipopt nothing is checked
(a solve then raises :class:`~hgvmodel.errors.SolverStackError`).
"""

from __future__ import annotations

import difflib
import numbers
import os
import re
import tempfile
import threading
from contextlib import contextmanager
from functools import cache
from pathlib import Path

from hgvmodel.errors import InputError
from hgvmodel.validation import is_number

#: The linear solver every supported build has (``hgv doctor``): not probed.
DEFAULT_LINEAR_SOLVER = "mumps"

_LOCK = threading.RLock()


def check_ipopt_options(field: str, options: dict) -> dict:
    """``options`` (``{IPOPT name: value}``) as IPOPT takes them: an integer given for a
    real-valued option becomes a float; an unknown name, a value of the wrong type or out of
    the option's range is an :class:`InputError` naming the option (``field['name']``)."""
    checked = {}
    for name, value in options.items():
        if not isinstance(name, str) or not name:
            raise InputError(f"{field} keys must be IPOPT option names (strings), got {name!r}")
        where = f"{field}[{name!r}]"
        if isinstance(value, str):
            pass
        elif is_number(value):
            value = int(value) if isinstance(value, numbers.Integral) else float(value)
        else:
            raise InputError(
                f"{where} = {value!r}: IPOPT options take a string, an integer or a real "
                "number (yes/no options take 'yes' or 'no')"
            )
        checked[name] = _accepted(where, name, value)
    return checked


def _accepted(where: str, name: str, value):
    """``value`` as IPOPT accepts it for option ``name``, else an :class:`InputError`."""
    verdict = _verdict(name, type(value).__name__, value)
    if verdict is None:  # no usable IPOPT here: the solve will say so
        return value
    accepted, said = verdict
    if accepted is not None:
        return accepted
    raise InputError(f"{where} = {value!r} is refused by IPOPT: {_reason(name, said)}")


@cache
def _verdict(name: str, kind: str, value):
    """``(value IPOPT accepts or None, what IPOPT printed)``, or None without an IPOPT."""
    with _LOCK:
        problem = _scratch_problem()
        if problem is None:
            return None
        ok, said = _try_option(problem, name, value)
        if not ok and kind == "int":  # a real-valued option given an integer
            as_float, _ = _try_option(problem, name, float(value))
            if as_float:
                return float(value), ""
        return (value if ok else None), said


def _try_option(problem, name: str, value) -> tuple[bool, str]:
    with _captured_stdout() as captured:
        try:
            problem.add_option(name, value)
            ok = True
        except TypeError:
            ok = False
    return ok, captured.text


def _reason(name: str, said: str) -> str:
    """IPOPT's message in one line: its first sentence, the option's type, valid settings or
    range; close names for an unknown one."""
    lines = [line.strip() for line in said.splitlines() if line.strip()]
    if not lines:
        return "not an IPOPT option, or a value of the wrong type"
    first = re.sub(r"\s+", " ", lines[0])
    first = re.sub(
        r"\.? ?(Please check|Check) the (option )?documentation( for options)?\.?", "", first
    )
    if "not a valid option" in first:
        close = difflib.get_close_matches(name, sorted(ipopt_option_names()), n=3)
        hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
        return f"'{name}' is not an IPOPT option{hint} (IPOPT {_ipopt_version()})"
    settings = _settings(lines)
    return f"{first.rstrip('.')}{'; ' + settings if settings else ''}"


def _settings(lines: list[str]) -> str:
    """The valid settings (a string option) or the range (a numeric one) IPOPT printed."""
    if "Valid Settings:" in lines:
        start = lines.index("Valid Settings:") + 1
        names = [line.split(" (")[0] for line in lines[start:] if not line.startswith("Default")]
        return f"valid settings: {', '.join(names)}"
    ranges = [line for line in lines if re.search(r"[<>]=? \(", line)]
    return f"allowed range: {ranges[0]} (the default in parentheses)" if ranges else ""


def check_linear_solver(field: str, name: str) -> str:
    """``name`` if IPOPT can solve with that linear solver here (``mumps``, the default, is
    not probed), else an :class:`InputError` naming ``field`` and what IPOPT said."""
    if name == DEFAULT_LINEAR_SOLVER:
        return name
    _accepted(field, "linear_solver", name)
    failure = _linear_solver_failure(name)
    if failure:
        raise InputError(
            f"{field} = {name!r} is not available in this IPOPT {_ipopt_version()}: "
            f"{failure}; '{DEFAULT_LINEAR_SOLVER}' is (see hgv doctor)"
        )
    return name


@cache
def _linear_solver_failure(name: str) -> str:
    """Why a one-variable NLP does not solve with linear solver ``name`` ("" if it does)."""
    solved = _scratch_solve(
        "hgv-linear-solver-", (("file_print_level", 5), ("linear_solver", name))
    )
    if solved is None:
        return ""
    info, text = solved
    if int(info["status"]) in (0, 1):
        return ""
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    found = [line for line in lines if line.startswith(("Exception message:", "EXIT:"))]
    said = " ".join(found or lines[:1]) or f"IPOPT status {info['status']}"
    return re.sub(r"\s+", " ", said.replace("Exception message: ", "IPOPT says: "))


@cache
def ipopt_option_names() -> frozenset[str]:
    """The names of IPOPT's documented options (its ``print_options_documentation``), from
    a one-variable NLP written to a scratch file; empty without an IPOPT."""
    options = (
        ("file_print_level", 3),
        ("print_options_documentation", "yes"),
        ("print_advanced_options", "yes"),
        ("print_options_mode", "doxygen"),
        ("max_iter", 0),
    )
    solved = _scratch_solve("hgv-ipopt-options-", options)
    text = "" if solved is None else solved[1]
    return frozenset(re.findall(r"\\anchor OPT_(\w+)", text))


def _scratch_solve(prefix: str, options) -> tuple[dict, str] | None:
    """IPOPT's ``info`` and its output (the file it wrote with ``options``, then anything it
    printed) of the one-variable NLP solved silently in a scratch folder named ``prefix...``;
    None without an IPOPT."""
    with _LOCK:
        cyipopt = _cyipopt()
        if cyipopt is None:
            return None
        import numpy as np

        with tempfile.TemporaryDirectory(prefix=prefix) as folder:
            output = Path(folder) / "ipopt.out"
            problem = one_variable_problem(cyipopt)
            quiet = (("print_level", 0), ("sb", "yes"), ("output_file", str(output)))
            for key, value in (*quiet, *options):
                problem.add_option(key, value)
            with _captured_stdout() as captured:
                _, info = problem.solve(np.zeros(1))
            return info, (output.read_text() if output.exists() else "") + captured.text


def _cyipopt():
    try:
        from hgvmodel.solver.stack import single_threaded_cyipopt

        return single_threaded_cyipopt()
    except Exception:  # noqa: BLE001 -- no usable cyipopt: nothing to check against
        return None


@cache
def _ipopt_version() -> str:
    cyipopt = _cyipopt()
    version = getattr(cyipopt, "IPOPT_VERSION", ()) if cyipopt is not None else ()
    return ".".join(str(part) for part in version) if version else "unknown version"


@cache
def _scratch_problem():
    """A cyipopt problem only ever given options (never solved); None without cyipopt."""
    cyipopt = _cyipopt()
    return None if cyipopt is None else one_variable_problem(cyipopt)


def one_variable_problem(cyipopt):
    """A one-variable NLP: ``min (x - 1)^2`` on ``[-1, 3]``."""
    import numpy as np

    class OneVariable:
        objective = staticmethod(lambda x: float((x[0] - 1) ** 2))
        gradient = staticmethod(lambda x: 2 * (x - 1))
        constraints = staticmethod(lambda x: np.zeros(0))
        jacobian = staticmethod(lambda x: np.zeros(0))
        jacobianstructure = staticmethod(lambda: (np.zeros(0, int), np.zeros(0, int)))
        hessian = staticmethod(lambda x, lagrange, factor: np.array([2.0 * factor]))
        hessianstructure = staticmethod(lambda: (np.array([0]), np.array([0])))

    return cyipopt.Problem(n=1, m=0, problem_obj=OneVariable(), lb=[-1.0], ub=[3.0], cl=[], cu=[])


class _Captured:
    text = ""


@contextmanager
def _captured_stdout():
    """What C code (IPOPT's console) writes to file descriptor 1 meanwhile, kept in
    ``.text`` instead of shown; nothing is captured where descriptor 1 cannot be copied."""
    import ctypes
    import sys

    captured = _Captured()
    try:
        saved = os.dup(1)
    except OSError:
        yield captured
        return
    libc = ctypes.CDLL(None)
    with tempfile.TemporaryFile(mode="w+b") as scratch:
        sys.stdout.flush()
        libc.fflush(None)
        os.dup2(scratch.fileno(), 1)
        try:
            yield captured
        finally:
            libc.fflush(None)
            os.dup2(saved, 1)
            os.close(saved)
            scratch.seek(0)
            captured.text = scratch.read().decode(errors="replace")
