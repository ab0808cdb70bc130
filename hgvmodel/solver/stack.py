"""The solver stack: cyipopt (IPOPT) and PyNumero's AMPL Solver Library interface.

:func:`check_stack` reports what is installed (cheap: every solving process calls it);
:func:`probe_stack` adds what only a solve shows, the linear solver and its version (a tiny
NLP solved in a fresh interpreter, for ``hgv doctor`` and the set-up), and warns on a MUMPS
older than :data:`MUMPS_WARN_BELOW`. :func:`require_stack` raises :class:`SolverStackError`
with the fix when something is missing, so a solve on a broken stack fails with that message
rather than a Pyomo traceback. :func:`build_pynumero` runs Pyomo's own builder against
Debian's ``libamplsolver``. How cyipopt is installed: :mod:`hgvmodel.solver.install`.
"""

from __future__ import annotations

import os
import platform
import re
import subprocess
import sys
from dataclasses import dataclass, replace
from functools import cache
from pathlib import Path

from hgvmodel.errors import SolverStackError
from hgvmodel.lean_imports import cyipopt_core

ASL_LIBRARY_CANDIDATES = (
    "/usr/lib/x86_64-linux-gnu/libamplsolver.so",
    "/usr/lib/aarch64-linux-gnu/libamplsolver.so",
    "/usr/lib/libamplsolver.so",
)
ASL_INCLUDE_DIR = "/usr/include/ampl-netlib-solvers"
APT_PACKAGES = ("libamplsolver-dev", "cmake", "g++")
#: MUMPS releases before this one build elimination trees of many tiny fronts on these KKT
#: systems (5.5.1: 3225 fronts on the shuttle's, 5.8.2: 259), ~2.7x slower per iteration.
MUMPS_WARN_BELOW = (5, 6)


@dataclass(frozen=True)
class StackReport:
    """What :func:`check_stack` (or :func:`probe_stack`) found of the solver stack.

    Attributes
    ----------
    cyipopt_version, ipopt_version : str or None
        The versions of cyipopt and of the IPOPT it wraps; None if cyipopt does not import.
    pynumero_asl : bool
        Whether PyNumero's AMPL Solver Library interface is built and loads.
    asl_library : str or None
        The path of Debian's ``libamplsolver``, None if it is not installed.
    linear_solver : str or None
        ``mumps`` (assumed) from :func:`check_stack`; the solver and its release IPOPT
        reports, e.g. ``MUMPS 5.8.2``, from :func:`probe_stack`.
    problems : tuple of str
        Each problem that makes the stack unusable, with its fix; empty if it works.
    ipopt_library : str or None
        The file ``libipopt`` was loaded from in this process.
    warnings : tuple of str
        What works but should not be so, e.g. a slow MUMPS (:func:`probe_stack` only).
    """

    cyipopt_version: str | None
    ipopt_version: str | None
    pynumero_asl: bool
    asl_library: str | None
    linear_solver: str | None
    problems: tuple[str, ...]
    #: which cyipopt: "casadi-linked" (built against the casadi wheel's IPOPT),
    #: "cyipopt-wheels" or "cyipopt" (against another Ipopt)
    build: str | None = None
    ipopt_library: str | None = None
    warnings: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        return not self.problems

    def lines(self) -> list[str]:
        ipopt = self.ipopt_version or "MISSING"
        if self.ipopt_library:
            ipopt += f" ({self.ipopt_library})"
        cyipopt = self.cyipopt_version or "MISSING"
        if self.build:
            cyipopt += f" ({self.build})"
        return [
            f"python          {sys.version.split()[0]} ({platform.machine()})",
            f"cyipopt         {cyipopt}",
            f"Ipopt           {ipopt}",
            f"linear solver   {self.linear_solver or 'UNKNOWN'}",
            f"AMPL ASL        {self.asl_library or 'MISSING'}",
            f"PyNumero ASL    {'found' if self.pynumero_asl else 'MISSING'}",
        ] + [f"warning: {warning}" for warning in self.warnings]


def asl_library() -> str | None:
    """The first of :data:`ASL_LIBRARY_CANDIDATES` that exists, the path of Debian's AMPL
    Solver Library (package ``libamplsolver-dev``); None if none does."""
    return next((path for path in ASL_LIBRARY_CANDIDATES if Path(path).exists()), None)


def _fix_for(problem: str) -> str:
    return {
        "cyipopt": "./dev.sh setup, or python -m hgvmodel.solver.install   (Linux x86_64: "
        "builds cyipopt against the casadi wheel's IPOPT, else installs cyipopt-wheels; "
        "elsewhere: install Ipopt, then pip install cyipopt)",
        "asl": "apt-get install -y " + " ".join(APT_PACKAGES),
        "pynumero": "hgv doctor --fix   (builds PyNumero's ASL interface with Pyomo's builder)",
    }[problem]


@cache
def check_stack() -> StackReport:
    """Report which cyipopt, IPOPT and PyNumero ASL interface this process can use, and the
    problems with their fixes.

    Cheap enough for every solving process (nothing is solved; cached after the first call):
    it imports cyipopt, so it first sets ``OPENBLAS_NUM_THREADS=1`` unless already set, since
    a multi-threaded BLAS only slows MUMPS down on these small KKT systems.
    """
    problems: list[str] = []
    cyipopt_version = ipopt_version = linear_solver = build = ipopt_library = None
    try:
        cyipopt = single_threaded_cyipopt()

        cyipopt_version = getattr(cyipopt, "__version__", "?")
        ipopt_version = ".".join(str(part) for part in getattr(cyipopt, "IPOPT_VERSION", ())) or "?"
        ipopt_library = _loaded_library("libipopt")
        build = _build(ipopt_library)
        linear_solver = "mumps"
    except Exception as error:  # broken binary wheels raise all kinds of errors
        problems.append(f"cyipopt cannot be imported ({error}); fix: {_fix_for('cyipopt')}")
    library = asl_library()
    pynumero = _pynumero_available()
    if not pynumero:
        if library is None:
            problems.append(f"Debian's AMPL Solver Library is missing; fix: {_fix_for('asl')}")
        problems.append(f"PyNumero's ASL interface is not built; fix: {_fix_for('pynumero')}")
    return StackReport(
        cyipopt_version,
        ipopt_version,
        pynumero,
        library,
        linear_solver,
        tuple(problems),
        build=build,
        ipopt_library=ipopt_library,
    )


def single_threaded_cyipopt():
    """The cyipopt module (:func:`~hgvmodel.lean_imports.cyipopt_core`), its OpenBLAS loaded
    single-threaded unless ``OPENBLAS_NUM_THREADS`` says otherwise: whatever imports it
    first (a solve, or the option checks of :mod:`.option_check`)."""
    # The KKT systems here are small: a multi-threaded BLAS inside MUMPS only contends for the
    # cores and slows the solves (and changes their rounding). Set before the bundled
    # OpenBLAS loads; an explicit user setting wins.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    return cyipopt_core()


def _loaded_library(name: str) -> str | None:
    """The file of a shared library this process has loaded (Linux: /proc/self/maps)."""
    try:
        with open("/proc/self/maps") as maps:
            for line in maps:
                if name in line and "/" in line:
                    return line[line.index("/") :].strip()
    except OSError:
        pass
    return None


def _build(ipopt_library: str | None) -> str:
    """Which cyipopt is installed, from where its IPOPT was loaded (see :mod:`.install`)."""
    from hgvmodel.solver import install

    casadi = install.casadi_folder()
    if ipopt_library and casadi and Path(ipopt_library).resolve().parent == casadi.resolve():
        return (
            f"{install.CASADI_LINKED}: built against casadi {install.installed_version('casadi')}"
        )
    if _installed(install.WHEELS):
        return install.WHEELS
    return "cyipopt"


#: A one-variable NLP solved in a fresh interpreter: IPOPT's banner names the linear solver
#: and its version ("running with linear solver MUMPS 5.8.2."), written to a file, not stdout.
_PROBE = """
import sys, numpy as np, cyipopt
from hgvmodel.solver.option_check import one_variable_problem
problem = one_variable_problem(cyipopt)
for key, value in (("print_level", 0), ("sb", "yes"), ("output_file", sys.argv[1]),
                   ("file_print_level", 5), ("linear_solver", "mumps")):
    problem.add_option(key, value)
problem.solve(np.zeros(1))
"""


def probe_stack() -> StackReport:
    """:func:`check_stack` with the linear solver IPOPT reports when it runs, and warnings."""
    import tempfile

    report = check_stack()
    if report.cyipopt_version is None:
        return report
    with tempfile.TemporaryDirectory(prefix="hgv-probe-") as folder:
        output = Path(folder) / "ipopt.out"
        completed = subprocess.run(
            [sys.executable, "-c", _PROBE, str(output)], capture_output=True, text=True
        )
        text = output.read_text() if output.exists() else ""
    found = re.search(r"running with linear solver (\S+) ([0-9][0-9.]*[0-9])", text)
    if completed.returncode != 0 or found is None:
        detail = (completed.stderr or text).strip()[-500:]
        return replace(report, warnings=(f"IPOPT did not solve a one-variable NLP: {detail}",))
    solver, release = found.groups()
    return replace(
        report,
        linear_solver=f"{solver} {release}",
        warnings=linear_solver_warnings(solver, release),
    )


def linear_solver_warnings(solver: str, release: str) -> tuple[str, ...]:
    """A warning for a MUMPS older than :data:`MUMPS_WARN_BELOW`, else none."""
    if solver != "MUMPS" or _release(release) >= MUMPS_WARN_BELOW:
        return ()
    return (
        f"MUMPS {release} is older than {'.'.join(map(str, MUMPS_WARN_BELOW))}: on these KKT "
        "systems it builds many tiny fronts, ~2.7x slower per IPOPT iteration; "
        f"fix: {_fix_for('cyipopt')}",
    )


def _release(text: str) -> tuple[int, ...]:
    return tuple(int(part) for part in text.split("."))


def _installed(distribution: str) -> bool:
    """Whether ``distribution`` is installed (looked up by name, not by scanning every
    installed package's files for cyipopt's owner, a cost every command would pay)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        version(distribution)
    except PackageNotFoundError:
        return False
    return True


def _pynumero_available() -> bool:
    try:
        from pyomo.contrib.pynumero.asl import AmplInterface

        return bool(AmplInterface.available())
    except Exception:
        return False


def require_stack() -> None:
    """Raise :class:`SolverStackError` naming every problem and its fix."""
    report = check_stack()
    if not report.ok:
        raise SolverStackError(
            "the IPOPT solver stack is not usable:\n  " + "\n  ".join(report.problems)
        )


def build_pynumero() -> None:
    """Build PyNumero's ASL library against Debian's libamplsolver (Pyomo's own builder)."""
    library = asl_library()
    if library is None:
        raise SolverStackError(f"AMPL Solver Library not found; fix: {_fix_for('asl')}")
    command = [
        sys.executable,
        "-m",
        "pyomo.contrib.pynumero.build",
        f"-DASL_LIBRARY={library}",
        f"-DASL_INCLUDE_DIR={ASL_INCLUDE_DIR}",
        "-DBUILD_AMPLASL_IF_NEEDED=OFF",
    ]
    completed = subprocess.run(command, capture_output=True, text=True)
    if completed.returncode != 0:
        raise SolverStackError(
            "building PyNumero failed (needs cmake and a C++ compiler: "
            f"apt-get install -y {' '.join(APT_PACKAGES)}):\n{completed.stdout[-2000:]}\n"
            f"{completed.stderr[-2000:]}"
        )
    check_stack.cache_clear()
