"""The ``hgv`` command line.

    hgv doctor [--fix]                         report the solver stack (exit 1 if broken)
                                               and which IPOPT and MUMPS solve
    hgv plugins                                list every plugin group
    hgv study NAME --out OUT [--steps A-B] [--no-figures] [--fresh] [--max-solve-seconds S]
              [--case CASE] [--accept-unverified]
    hgv sweep SPEC.toml --out OUT [--scheduler ADDRESS] [--workers N] [--fresh]
              [--accept-unverified]

A study resumes by default: finished steps stored in OUT/steps are loaded when their
configuration is unchanged; a sweep likewise reuses the points stored in OUT/points.

Bad input exits with code 2 and a one-line message (no traceback); a study with a step that
did not converge, or a sweep with a point that did not, exits with code 1 after writing what
it has; so does one with a converged step (point) whose re-propagation error exceeds the
tolerance, unless ``--accept-unverified`` is given (the steps are named either way).
"""

from __future__ import annotations

import argparse
import sys
import warnings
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
    if report.ok:
        print("solver stack OK")
        return 0
    print("\n".join(["", "problems:"] + [f"  - {problem}" for problem in report.problems]))
    return 1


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
                print(f"  {'':<20} {details}")
    for warning in caught:
        print(f"warning: {warning.message}", file=sys.stderr)
    return 0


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


def _study(arguments) -> int:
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
    out = Path(arguments.out)
    result = run_study(
        study,
        out,
        steps=arguments.steps,
        figures=not arguments.no_figures,
        fresh=arguments.fresh,
        max_solve_seconds=arguments.max_solve_seconds,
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
            "euclidean_range_km",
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
    from hgvmodel.sweep import load_sweep, run_sweep

    sweep = load_sweep(Path(arguments.spec))
    out = Path(arguments.out)
    result = run_sweep(
        sweep, out, scheduler=arguments.scheduler, workers=arguments.workers, fresh=arguments.fresh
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


def parser() -> argparse.ArgumentParser:
    main = argparse.ArgumentParser(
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
        help="wall-clock budget of each step, its retries included [s]",
    )
    study.add_argument(
        "--case", help="study-specific case, e.g. shuttle: unconstrained|heat-limited"
    )
    _accept_unverified(study)
    study.set_defaults(run=_study)
    sweep = commands.add_parser(
        "sweep", help="run a sweep file (TOML) as Dask tasks: one row per point in OUT/sweep.*"
    )
    sweep.add_argument(
        "spec", metavar="SPEC.toml", help="sweep file (TOML; format in README, 'Sweeps on Dask')"
    )
    sweep.add_argument("--out", required=True, help="output folder")
    sweep.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="address of a running Dask scheduler (e.g. tcp://host:8786); default: a local "
        "cluster started and closed by hgv",
    )
    sweep.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="worker processes of the local cluster (default: one per core; not with --scheduler)",
    )
    sweep.add_argument(
        "--fresh", action="store_true", help="recompute every point (default: reuse OUT/points)"
    )
    _accept_unverified(sweep)
    sweep.set_defaults(run=_sweep)
    return main


def main(argv: list[str] | None = None) -> int:
    arguments = parser().parse_args(argv)
    from hgvmodel.errors import (
        InputError,
        PluginError,
        SolverStackError,
        UnverifiedSolutionWarning,
    )

    try:
        with warnings.catch_warnings():  # the command reports unverified solutions itself
            warnings.simplefilter("ignore", UnverifiedSolutionWarning)
            return arguments.run(arguments)
    except InputError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except PluginError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    except SolverStackError as error:
        print(f"error: {error}", file=sys.stderr)
        return 3


if __name__ == "__main__":
    sys.exit(main())
