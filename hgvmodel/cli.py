"""The ``hgv`` command line.

    hgv doctor [--fix]                         report the solver stack (exit 1 if broken)
                                               and which IPOPT and MUMPS solve
    hgv plugins                                list every plugin group
    hgv study NAME --out OUT [--steps A-B] [--no-figures] [--fresh] [--max-solve-seconds S]
              [--case CASE] [--scheduler ADDRESS] [--workers N] [--accept-unverified]
    hgv sweep SPEC.toml --out OUT [--scheduler ADDRESS] [--workers N] [--fresh]
              [--accept-unverified]

A study resumes by default: finished steps stored in OUT/steps are loaded when their
configuration is unchanged; a sweep likewise reuses the points stored in OUT/points.

Bad input exits with code 2 and a one-line message (no traceback): an unusable ``--out``
too (a file, a path under a file, ``/proc/...``, a read-only file system, ``""``), before
anything is solved. A study with a step that did not converge, or a sweep with a point that
did not, exits with code 1 after writing what it has; so does one with a converged step
(point) whose re-propagation error exceeds the tolerance, unless ``--accept-unverified`` is
given (the steps are named either way), and a full disk (one line naming the file: rerun the
same command once space is freed). SIGINT (Ctrl-C) or SIGTERM stops the run after the step
in flight is stored (a second one: at once), says how to resume and exits with code 130 or
143.
"""

from __future__ import annotations

import argparse
import gc
import os
import shlex
import sys
import warnings
from contextlib import contextmanager
from pathlib import Path

#: The re-propagation tolerance (``hgvmodel.analysis.verification.VERIFY_TOLERANCE``; written
#: here too so that ``hgv --help`` imports nothing heavy; tests/test_cli.py checks they agree).
VERIFY_TOLERANCE = 1.0e-2


def _doctor(arguments) -> int:
    from hgvmodel.solver import stack

    report = stack.check_stack()
    if not report.ok and arguments.fix and report.cyipopt_version is None:
        from hgvmodel.solver import install

        print("installing cyipopt ...", flush=True)
        install.ensure()
        stack.check_stack.cache_clear()
        report = stack.check_stack()
    if not report.ok and arguments.fix and report.cyipopt_version is not None:
        print("building PyNumero's ASL interface ...", flush=True)
        stack.build_pynumero()
    report = stack.probe_stack()
    print("\n".join(report.lines()))
    _print_fast_paths()
    if report.ok:
        print("solver stack OK")
        return 0
    print("\n".join(["", "problems:"] + [f"  - {problem}" for problem in report.problems]))
    return 1


def _print_fast_paths() -> None:
    """Which fast paths (hgvmodel.fast_paths) this process takes, and why not; the
    build-time one with what the cyipopt installer recorded."""
    from hgvmodel import fast_paths
    from hgvmodel.solver import install

    print("\n".join(fast_paths.report_lines(install.read_record())))


def _plugins(arguments) -> int:
    import warnings

    from hgvmodel import registry

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for group in registry.GROUPS:
            print(f"{group.group}:")
            infos = group.infos()
            if not infos:
                print("  (none)")
            duplicates = group.duplicates()
            for info in infos:
                if info.error is not None:
                    print(f"  {info.name:<20} FAILED TO LOAD ({info.origin}): {info.error}")
                    continue
                if info.name in duplicates:
                    print(f"  {info.name:<20} DUPLICATE NAME ({info.origin})")
                    continue
                plugin = info.plugin
                description = (
                    getattr(plugin, "description", "")
                    or (plugin.__doc__ or "").strip().split("\n")[0]
                )
                reference = getattr(plugin, "reference", "")
                print(f"  {info.name:<20} {description}")
                details = f"[{info.distribution}]" + (f" ref: {reference}" if reference else "")
                print(f"  {'':<20} {details}{_gas_details(plugin)}")
    for warning in caught:
        print(f"warning: {warning.message}", file=sys.stderr)
    return 0


def _gas_details(plugin) -> str:
    """`` gas: CO2`` for an atmosphere, `` gases: air, CO2`` for a heating model, else ``""``."""
    gas, gases = getattr(plugin, "gas", None), getattr(plugin, "gases", None)
    if isinstance(gas, str):
        return f" gas: {gas}"
    if isinstance(gases, tuple):
        return f" gases: {', '.join(gases)}"
    return ""


def _unverified_exit(unverified: str, accepted: bool, what: str) -> int:
    """Report the converged steps or points that do not re-propagate (``unverified``, text);
    exit code 1 unless they were accepted (``--accept-unverified``)."""
    if not unverified:
        return 0
    if accepted:
        print(f"warning: {what} not verified by re-propagation (accepted): {unverified}")
        return 0
    print(
        f"error: {what} not verified by re-propagation (normalized error above the tolerance "
        f"{VERIFY_TOLERANCE:g}): {unverified}; refine the mesh, or pass --accept-unverified",
        file=sys.stderr,
    )
    return 1


def _start_local_workers(scheduler, workers) -> None:
    """When the run will start a local cluster, start the process its workers are forked
    from now, before the study is built (:func:`~hgvmodel.execution.cluster.
    start_worker_forkserver`): it imports the stack on another core meanwhile. Bad
    arguments are left for the run to report."""
    from hgvmodel.errors import InputError
    from hgvmodel.execution.cluster import local_cluster_size, start_worker_forkserver
    from hgvmodel.study.runner import WORKER_MODULES

    try:
        if local_cluster_size(scheduler, workers) is not None:
            start_worker_forkserver(WORKER_MODULES)
    except InputError:
        return


def _study(arguments) -> int:
    _start_local_workers(arguments.scheduler, arguments.workers)
    from hgvmodel import registry
    from hgvmodel.errors import InputError
    from hgvmodel.study import run_study
    from hgvmodel.study.runner import unverified_text

    factory = registry.studies.get(arguments.name)
    options = {"case": arguments.case} if arguments.case is not None else {}
    try:
        study = factory(**options)
    except TypeError as error:
        raise InputError(
            f"study '{arguments.name}' does not take {sorted(options)}: {error}"
        ) from None
    out = Path(_out(arguments))
    if arguments.max_solve_seconds is not None:
        from hgvmodel.validation import require_positive

        require_positive("--max-solve-seconds", arguments.max_solve_seconds, "s")
    result = run_study(
        study,
        arguments.out,
        steps=arguments.steps,
        figures=not arguments.no_figures,
        fresh=arguments.fresh,
        max_solve_seconds=arguments.max_solve_seconds,
        scheduler=arguments.scheduler,
        workers=arguments.workers,
        verify_criterion=arguments.verify_criterion,
    )
    print(f"wrote {out / 'summary.csv'} ({len(result.summary)} steps), {out / 'manifest.json'}")
    columns = [
        c
        for c in (
            "step",
            "name",
            "status",
            "iterations",
            "wall_time_s",
            "flight_time_s",
            "flown_downrange_km",
            "verify_max_state_error",
            "verified",
        )
        if c in result.summary
    ]
    print(result.summary[columns].to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    code = _unverified_exit(unverified_text(result), arguments.accept_unverified, "step(s)")
    if not result.succeeded:
        failed = [o.name for o in result.outcomes if not o.converged]
        print(f"error: step(s) did not converge: {', '.join(failed)}", file=sys.stderr)
        return 1
    return code


def _sweep(arguments) -> int:
    from hgvmodel.errors import InputError
    from hgvmodel.sweep import load_sweep, run_sweep

    out = Path(_out(arguments))
    if not arguments.spec.strip():
        raise InputError("SPEC.toml must name a sweep file, got ''")
    sweep = load_sweep(Path(arguments.spec))
    result = run_sweep(
        sweep,
        arguments.out,
        scheduler=arguments.scheduler,
        workers=arguments.workers,
        fresh=arguments.fresh,
    )
    print(f"wrote {out / 'sweep.parquet'}, {out / 'sweep.csv'} ({len(result.table)} points)")
    errors = {}
    if result.unverified:  # then the table has the column
        table = result.table
        errors = dict(zip(table["point"], table["verify_max_state_error"], strict=True))
    unverified = ", ".join(
        f"{point} (error {errors.get(point, float('nan')):.2g})" for point in result.unverified[:20]
    ) + (" ..." if len(result.unverified) > 20 else "")
    code = _unverified_exit(
        unverified, arguments.accept_unverified, f"{len(result.unverified)} point(s)"
    )
    if not result.succeeded:
        print(
            f"error: {len(result.failed)} of {len(result.points)} points did not converge "
            f"({len(result.errors)} task failures); see the status column",
            file=sys.stderr,
        )
        return 1
    return code


def _accept_unverified(command) -> None:
    command.add_argument(
        "--accept-unverified",
        action="store_true",
        help="exit 0 even if a converged solution does not re-propagate within the tolerance "
        f"({VERIFY_TOLERANCE:g}, normalized state error; column 'verified'); default: exit 1",
    )


def _out(arguments) -> str:
    """``--out``, if it names something (``--out ""`` would be the current folder)."""
    from hgvmodel.errors import InputError

    if not arguments.out.strip():
        raise InputError(f"--out must name a folder, got {arguments.out!r} (use '.' for this one)")
    return arguments.out


def resume_command(argv: list[str]) -> str:
    """The command that resumes the run of ``argv``: the same one, without ``--fresh``."""
    return shlex.join(["hgv", *(argument for argument in argv if argument != "--fresh")])


class _Parser(argparse.ArgumentParser):
    """argparse with a bad flag reported in one line (exit code 2, no usage dump)."""

    def error(self, message: str):
        self.exit(2, f"error: {message} (see {self.prog} --help)\n")


def parser() -> argparse.ArgumentParser:
    """The ``hgv`` argument parser: one subcommand per command, each calling its handler
    (``arguments.run``); a bad flag exits with code 2 and a one-line message."""
    main = _Parser(
        prog="hgv", description="Hypersonic glide trajectory optimization with continuation."
    )
    commands = main.add_subparsers(dest="command", required=True)
    doctor = commands.add_parser("doctor", help="report the IPOPT/PyNumero solver stack")
    doctor.add_argument(
        "--fix",
        action="store_true",
        help="install cyipopt and build PyNumero's ASL interface if missing",
    )
    doctor.set_defaults(run=_doctor)
    plugins = commands.add_parser("plugins", help="list plugins of every group")
    plugins.set_defaults(run=_plugins)
    study = commands.add_parser("study", help="run a registered study (e.g. thesis)")
    study.add_argument("name", help="study name from the hgvmodel.studies group (see hgv plugins)")
    study.add_argument("--out", required=True, help="output folder")
    study.add_argument(
        "--steps",
        help="run only the steps numbered up to B, given as 'A-B' or 'B' (every predecessor "
        "runs too); the study's analyses run only without --steps",
    )
    study.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    study.add_argument(
        "--fresh", action="store_true", help="recompute every step (default: resume from OUT/steps)"
    )
    study.add_argument(
        "--max-solve-seconds",
        type=float,
        help="wall-clock budget of each step [s]: model builds (a slow plugin's time), NLP "
        "set-up, IPOPT and retries included",
    )
    study.add_argument(
        "--case", help="study-specific case, e.g. shuttle: unconstrained|heat-limited|heat-load"
    )
    _cluster_arguments(study)
    _verbose_argument(study)
    study.add_argument(
        "--verify-criterion",
        choices=("global", "local"),
        help="what decides a solved step's 'verified': the whole control re-propagated "
        "(global) or each element from its collocated start (local, for dynamically unstable "
        "arcs); default: the study's own (global unless it says otherwise)",
    )
    _accept_unverified(study)
    study.set_defaults(run=_study)
    sweep = commands.add_parser(
        "sweep", help="run a sweep file (TOML) as Dask tasks: one row per point in OUT/sweep.*"
    )
    sweep.add_argument(
        "spec",
        metavar="SPEC.toml",
        help="sweep file (TOML; its format: docs/reference/sweep-file.md)",
    )
    sweep.add_argument("--out", required=True, help="output folder")
    _cluster_arguments(sweep)
    _verbose_argument(sweep)
    sweep.add_argument(
        "--fresh", action="store_true", help="recompute every point (default: reuse OUT/points)"
    )
    _accept_unverified(sweep)
    sweep.set_defaults(run=_sweep)
    return main


def _verbose_argument(command) -> None:
    command.add_argument(
        "--verbose",
        action="store_true",
        help="print IPOPT's iteration log of every solve (print_level 5, through "
        "HGV_IPOPT_PRINT_LEVEL); changes what is printed, not what is solved or stored",
    )


@contextmanager
def _ipopt_log(arguments):
    """``--verbose``: IPOPT's log in this process and the workers it starts, for the
    command's duration."""
    from hgvmodel.solver.ipopt import PRINT_LEVEL_VARIABLE

    if not getattr(arguments, "verbose", False):
        yield
        return
    previous = os.environ.get(PRINT_LEVEL_VARIABLE)
    os.environ[PRINT_LEVEL_VARIABLE] = "5"
    try:
        yield
    finally:
        if previous is None:
            os.environ.pop(PRINT_LEVEL_VARIABLE, None)
        else:
            os.environ[PRINT_LEVEL_VARIABLE] = previous


def _cluster_arguments(command) -> None:
    """``--scheduler`` and ``--workers``: where the command's tasks run."""
    command.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="address of a running Dask scheduler (e.g. tcp://host:8786) whose workers run "
        "the tasks; one that does not answer within 3 s is an error (exit 2), one lost "
        "mid-run ends it (exit 1, what finished kept); default: a local cluster started and "
        "closed by hgv",
    )
    command.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="worker processes of the local cluster, at most 4 per CPU (default: one per core; "
        "1: every task in this process, no cluster; not with --scheduler)",
    )


def command() -> int:
    """The ``hgv`` console script and ``python -m hgvmodel``: :func:`main` on ``sys.argv``,
    then the process ends without Python's final garbage collection walking what is left
    (``gc.freeze``): a solved Pyomo model is some 10^5-10^6 objects, and walking them is a
    sizable share of a short command such as ``hgv study shuttle``. Exit handlers still run
    and memory is still released; the collector has nothing to find that the end of the
    process does not free."""
    code = main()
    gc.freeze()
    return code


def main(argv: list[str] | None = None) -> int:
    """Run the ``hgv`` command ``argv`` (default: ``sys.argv[1:]``) and return its exit code:
    0 on success; 1 for a step or point that did not converge or is not verified, a plugin
    fault, a failed write or a broken solver stack (``hgv doctor``); 2 for bad input; 3 for
    an unusable solver stack; 130 or 143 when SIGINT or SIGTERM stopped it. A bad flag (or
    ``--help``) raises argparse's :class:`SystemExit` with code 2 (0) instead."""
    argv = sys.argv[1:] if argv is None else list(argv)
    arguments = parser().parse_args(argv)
    from hgvmodel.errors import (
        InputError,
        Interrupted,
        PluginError,
        SchedulerLostError,
        SolverStackError,
        StorageError,
        UnverifiedSolutionWarning,
    )
    from hgvmodel.interrupts import handle_signals

    try:
        with (
            handle_signals(),
            _one_line_warnings(),
            warnings.catch_warnings(),
            _ipopt_log(arguments),
        ):
            # the command reports unverified solutions itself
            warnings.simplefilter("ignore", UnverifiedSolutionWarning)
            from hgvmodel import fast_paths

            fast_paths.check_switch()  # a bad HGV_FAST_PATHS: exit 2 before anything runs
            return arguments.run(arguments)
    except InputError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except (PluginError, StorageError, SchedulerLostError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    except SolverStackError as error:
        print(f"error: {error}", file=sys.stderr)
        return 3
    except Interrupted as interrupt:
        return _interrupted(arguments, argv, interrupt)


@contextmanager
def _one_line_warnings():
    """Warnings (a damaged stored file, a stale lock taken over) as ``warning: ...`` lines,
    without the source line Python adds."""
    import warnings

    previous = warnings.formatwarning
    warnings.formatwarning = lambda message, *details, **more: f"warning: {message}\n"
    try:
        yield
    finally:
        warnings.formatwarning = previous


def _interrupted(arguments, argv: list[str], interrupt) -> int:
    """One line: what stopped the run, what is kept where, how to resume."""
    out = getattr(arguments, "out", None)
    what = "points" if arguments.command == "sweep" else "steps"
    kept = f"; the finished {what} are stored in {out}" if out else ""
    resume = f"; resume with: {resume_command(argv)}" if out else ""
    print(f"hgv: {interrupt}{kept}{resume}", file=sys.stderr, flush=True)
    return interrupt.exit_code


if __name__ == "__main__":
    sys.exit(main())
