"""Whole processes: timed through a small launcher (``run.py --launch -- CMD``) with
``os.wait4``, which also gives their CPU time and peak resident memory.

Only the standard library is imported here (and by every module ``run.py`` imports at its
top): the launcher is ``run.py`` itself, and it must stay small (see :func:`run_process`).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
#: The benchmark's entry point; with ``--launch`` it is the launcher, with ``--child`` it runs
#: work whose peak memory is measured.
RUN_SCRIPT = HERE / "run.py"


def run_process(command: list[str], cwd: Path | None = None) -> dict:
    """Run ``command`` as a whole process: wall time, CPU time (user + system) and peak RSS.

    The command is started by a small launcher process (``run.py --launch``), not
    forked from this one: Linux counts the resident memory of the process that forked a
    child into the child's peak (``ru_maxrss``), so a child forked from the benchmark, which
    has Pyomo and CasADi loaded, would report at least the benchmark's own size.
    """
    launcher = [sys.executable, str(RUN_SCRIPT), "--launch", "--"]
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        finished = subprocess.run(
            launcher + command, cwd=cwd, stdout=out, stderr=err, stdin=subprocess.DEVNULL
        )
        out.seek(0)
        err.seek(0)
        stdout, stderr = out.read().decode(errors="replace"), err.read().decode(errors="replace")
    lines = stderr.rstrip().splitlines()
    if finished.returncode != 0 or not lines or not lines[-1].startswith("{"):
        raise RuntimeError(f"launcher failed ({finished.returncode}): {stderr[-500:]}")
    measured = json.loads(lines[-1])
    return {"command": command, "stdout": stdout, "stderr": "\n".join(lines[:-1]), **measured}


def launch(command: list[str]) -> int:
    """``--launch -- CMD``: run CMD, pass its output through, then print one JSON line on
    stderr: CMD's return code, wall time, user + system CPU time and peak RSS (``wait4``)."""
    started = time.perf_counter()
    process = subprocess.Popen(command)
    _, status, usage = os.wait4(process.pid, 0)
    wall = time.perf_counter() - started
    process.returncode = os.waitstatus_to_exitcode(status)
    sys.stdout.flush()
    print(
        json.dumps(
            {
                "returncode": process.returncode,
                "total_s": wall,
                "cpu_s": usage.ru_utime + usage.ru_stime,
                "max_rss_mb": usage.ru_maxrss / 1024.0,
            }
        ),
        file=sys.stderr,
    )  # Linux: KiB
    return 0


def hgv_command() -> list[str]:
    """The ``hgv`` console script beside this interpreter (not a version manager's shim)."""
    script = Path(sys.executable).with_name("hgv")
    if script.exists():
        return [str(script)]
    found = shutil.which("hgv")
    return [found] if found else [sys.executable, "-m", "hgvmodel.cli"]


def require_success(run: dict, what: str) -> None:
    if run["returncode"] != 0:
        tail = (run["stderr"] or run["stdout"]).strip().splitlines()[-5:]
        raise RuntimeError(f"{what} exited with {run['returncode']}: " + " / ".join(tail))


def answer(run: dict) -> dict:
    """The JSON line a process printed last on its standard output."""
    return json.loads(run["stdout"].strip().splitlines()[-1])


def manifest_timings(folder: Path) -> dict:
    """``timings_s`` of the manifest a study wrote to ``folder`` (a record: its payload)."""
    document = json.loads((folder / "manifest.json").read_text())
    return document.get("payload", document)["timings_s"]
