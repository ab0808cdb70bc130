"""hgvmodel's benchmark: every figure, measured in one run, against its target.

    python benchmarks/run.py [--quick] [--out FILE.md] [--repeats N] [--items 2,7]

Prints one table (figure, measured, target, PASS/MISS) and detail tables, and writes them
as markdown to ``--out``. Timings are wall clock (``time.perf_counter``), the best of
``--repeats`` runs (default 3) of each short measurement, with CPU time (``process_time``,
or user + system time of a subprocess) beside them: on a shared machine wall times are
noisy, CPU time much less so. Subprocesses are timed as whole processes (interpreter start
and imports included) with ``os.wait4``, which also gives each one's peak memory.

``--quick`` skips the slowest items (the thesis study, the 200-element mesh and its memory
figure, warm vs cold starts) and runs each measurement once: a smoke run of about a minute.
See ``benchmarks/README.md`` for what each figure means and which module measures it.

This script is the entry point only (options, the items in order, the table). It is also
the launcher of timed subprocesses (``--launch``) and runs the memory item's child
(``--child``), so the modules it imports load only the standard library at import time;
Pyomo, CasADi and hgvmodel are imported inside their functions.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import traceback
from collections.abc import Callable
from pathlib import Path

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:  # the benchmark's modules sit beside this script
    sys.path.insert(0, str(HERE))

from main_job import item_main_job  # noqa: E402
from memory import child, item_memory  # noqa: E402
from mesh_growth import item_growth  # noqa: E402
from peer_comparison import item_peer  # noqa: E402
from processes import launch  # noqa: E402
from provenance import Provenance, command_line  # noqa: E402
from report import Report  # noqa: E402
from shuttle_timings import item_shuttle  # noqa: E402
from sweep_scaling import item_sweep  # noqa: E402
from thesis_timings import THESIS_RUNS, item_thesis  # noqa: E402
from timing import Stopwatch  # noqa: E402
from warm_cold import item_warm_cold  # noqa: E402

Item = tuple[str, str, Callable[[], None]]
#: interleaved rounds of each comparison with the CasADi peer (item 3), at least
PEER_ROUNDS = 5


def parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description="hgvmodel benchmark")
    parser.add_argument(
        "--quick",
        action="store_true",
        help="skip the slowest items (thesis, 200 elements, warm vs cold); 1 run each",
    )
    parser.add_argument("--out", type=Path, help="also write the tables as markdown to this file")
    parser.add_argument(
        "--repeats",
        type=int,
        help="runs of each short measurement (best kept); default 3, 1 with --quick",
    )
    parser.add_argument(
        "--items",
        help="run only these items, e.g. '7' or '2,7' (default: all of the chosen run)",
    )
    parser.add_argument("--child", help=argparse.SUPPRESS)
    parser.add_argument("--launch", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("command", nargs="*", help=argparse.SUPPRESS)
    return parser


def load_the_stack() -> None:
    """Imports first, so that in-process figures exclude them; then the solver-stack check."""
    import casadi  # noqa: F401
    import pyomo.dae  # noqa: F401
    import pyomo.environ  # noqa: F401

    import hgvmodel.continuation  # noqa: F401
    from hgvmodel.solver.stack import require_stack

    require_stack()


def items(quick: bool, repeats: int, report: Report, tmp: Path, rounds: int = 1) -> list[Item]:
    """The items in the order they run: (number, title, measurement); ``rounds``: runs of
    each worker count in the sweep item (each takes about a minute)."""
    state: dict = {}  # what one item hands to a later one
    meshes = (25, 50, 100) if quick else (25, 50, 100, 200)
    # the peer comparisons are medians of interleaved rounds: at least 5 unless --quick
    peer_rounds = repeats if quick else max(PEER_ROUNDS, repeats)
    short = [
        ("2", "shuttle 50×3", lambda: item_shuttle(report, repeats, state)),
        ("3", "CasADi peer", lambda: item_peer(report, peer_rounds, state, tmp)),
        ("4", "cost growth", lambda: item_growth(report, repeats, meshes, state)),
    ]
    if quick:
        return short
    return (
        [("1", "thesis study", lambda: item_thesis(report, tmp))]
        + short
        + [
            ("5", "warm vs cold", lambda: item_warm_cold(report)),
            ("6", "memory at 200 elements", lambda: item_memory(report, tmp)),
            ("7", "sweep on 1 and 2 Dask workers", lambda: item_sweep(report, rounds, tmp)),
            ("8", "thesis main job, two cores and serial", lambda: item_main_job(report, tmp)),
        ]
    )


def run_items(report: Report, planned: list[Item]) -> None:
    for number, title, run in planned:
        print(f"[{number}] {title} ...", flush=True)
        clock = Stopwatch()
        try:
            run()
        except Exception as error:  # one broken item must not hide the others
            traceback.print_exc()
            report.add(
                number, f"{title}: failed", f"{type(error).__name__}: {error}", verdict="ERROR"
            )
        print(f"    ({clock.wall():.0f} s)", flush=True)


def main(argv: list[str] | None = None) -> int:
    options = parser()
    arguments = options.parse_args(argv)
    if arguments.launch:
        return launch(arguments.command)
    if arguments.command:
        options.error(f"unexpected arguments {arguments.command}")
    if arguments.child:
        return child(arguments.child)
    repeats = arguments.repeats or (1 if arguments.quick else 3)

    load_the_stack()
    report = Report()
    provenance = Provenance(command_line(arguments.quick, arguments.repeats, arguments.out))
    with tempfile.TemporaryDirectory(prefix="hgv-bench-") as folder:
        planned = items(arguments.quick, repeats, report, Path(folder), arguments.repeats or 1)
        if arguments.items:
            chosen = {part.strip() for part in arguments.items.split(",")}
            planned = [item for item in planned if item[0] in chosen]
        run_items(report, planned)
        if arguments.quick:
            report.add(
                "1,5,6",
                "thesis study, 200 elements, warm vs cold, memory",
                "—",
                verdict="skipped (--quick)",
            )
    text = report.markdown(provenance.preamble(repeats, THESIS_RUNS))
    print()
    print(text)
    if arguments.out:
        arguments.out.parent.mkdir(parents=True, exist_ok=True)
        arguments.out.write_text(text + kept_sections(arguments.out))
    return 1 if report.failed else 0


#: Sections of the results file that other scripts measure (benchmarks/fast_paths.py,
#: first_guess.py, between_nodes.py, worker_environment.py, versus.py): kept, from the
#: first of their headings to the end of the file, when this script rewrites it.
KEPT_SECTIONS = (
    "## Fast paths",
    "## First guesses",
    "## Path constraints between the nodes",
    "## Local cluster settings",
    "## The main job against another revision",
)


def kept_sections(path: Path) -> str:
    text = path.read_text() if path.exists() else ""
    starts = [text.find(f"\n{heading}\n") for heading in KEPT_SECTIONS]
    starts = [start for start in starts if start >= 0]
    return "\n" + text[min(starts) :].lstrip("\n") if starts else ""


if __name__ == "__main__":
    sys.exit(main())
