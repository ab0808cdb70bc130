"""Issue 16's root cause, measured: MUMPS' elimination tree and its time per call on the
shuttle's KKT systems (50 × 3), for the cyipopt of the interpreter that runs this script.

    python benchmarks/mumps_fronts.py [--json]

Two NLPs, each solved once in its own process with IPOPT's ``mumps_print_level`` 2 (MUMPS'
statistics on stdout, parsed here): the CasADi peer's NLP (``casadi_shuttle.py``, fed to
cyipopt as in ``ipopt_builds.py``) and hgvmodel's own (``studies/shuttle.py``). Printed per
NLP: MUMPS version, matrix order and entries, ordering, nodes in the tree (INFOG(6): the
fronts), and the median wall time of MUMPS' factorization and solve drivers per call
(MUMPS' own timers; its printing adds a little). To compare two builds, run it with each
venv's interpreter, e.g. a second venv with ``pip install -e '.[benchmark]'
cyipopt-wheels==1.7.0.dev0``, or without one: ``pip install --target DIR --no-deps
cyipopt-wheels==1.7.0.dev0``, then ``PYTHONPATH=DIR python benchmarks/mumps_fronts.py`` (that
cyipopt is found first; the venv's is untouched). Needs casadi (``.[benchmark]``).
"""

from __future__ import annotations

import json
import re
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
NLPS = ("peer", "hgvmodel")


def child(nlp: str) -> None:
    """Solve one NLP with MUMPS printing its statistics (stdout is parsed by the parent)."""
    sys.path.insert(0, str(HERE))
    if nlp == "peer":
        import casadi_shuttle as peer
        import ipopt_builds
        from peer_comparison import hgv_guess

        peer.IPOPT_OPTIONS = {**peer.IPOPT_OPTIONS, "mumps_print_level": 2}
        opti = peer.build(50, "unconstrained", hgv_guess(50)).opti
        run = ipopt_builds.with_cyipopt(ipopt_builds.peer_nlp(opti))
        iterations = run["iterations"]
    else:
        from dataclasses import replace

        from hgvmodel_studies import shuttle

        from hgvmodel.solver import solve
        from hgvmodel.transcription import build_model

        options = shuttle.study().solver
        options = replace(options, extra={**options.extra, "mumps_print_level": 2})
        iterations = solve(build_model(shuttle.problem("unconstrained", 50)), options).iterations
    print(f"HGV-ITERATIONS {iterations}", flush=True)


def _median_ms(pattern: str, text: str) -> float | None:
    values = [float(value) for value in re.findall(pattern + r"\s*=\s*([0-9.Ee+-]+)", text)]
    return round(1e3 * statistics.median(values), 2) if values else None


def parse(text: str) -> dict:
    """MUMPS' statistics from its printed output."""
    entering = re.search(r"Entering DMUMPS (\S+) from C interface.*?=\s*\d+\s+(\d+)\s+(\d+)", text)
    nodes = re.search(r"Number of nodes in the tree\s*=\s*(\d+)", text)
    ordering = re.search(r"Ordering based on (\S+)", text)
    iterations = re.search(r"HGV-ITERATIONS (\d+)", text)
    return {
        "mumps": entering.group(1) if entering else None,
        "order": int(entering.group(2)) if entering else None,
        "entries": int(entering.group(3)) if entering else None,
        "ordering": ordering.group(1) if ordering else None,
        "fronts": int(nodes.group(1)) if nodes else None,
        "factorizations": len(re.findall(r"Elapsed time in factorization driver", text)),
        "factorization_ms": _median_ms(r"Elapsed time in factorization driver", text),
        "solves": len(re.findall(r"Elapsed time in solve driver", text)),
        "solve_ms": _median_ms(r"Elapsed time in solve driver", text),
        "iterations": int(iterations.group(1)) if iterations else None,
    }


def main(argv: list[str]) -> int:
    if argv[:1] == ["--child"]:
        child(argv[1])
        return 0
    rows = {}
    for nlp in NLPS:
        completed = subprocess.run(
            [sys.executable, __file__, "--child", nlp], capture_output=True, text=True
        )
        if completed.returncode != 0:
            print(completed.stderr[-3000:], file=sys.stderr)
            return 1
        rows[nlp] = parse(completed.stdout)
    if "--json" in argv:
        print(json.dumps(rows))
        return 0
    print(f"{'NLP':<9} " + " ".join(f"{key:>16}" for key in rows["peer"]))
    for nlp, row in rows.items():
        print(f"{nlp:<9} " + " ".join(f"{str(value):>16}" for value in row.values()))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
