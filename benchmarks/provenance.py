"""Where a benchmark run comes from: the command, the commit, the package versions and the
machine's load, as the report's preamble."""

from __future__ import annotations

import os
import platform
import subprocess
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: The folders whose uncommitted changes mark the commit
CORE = ("hgvmodel", "plugins", "studies")


def _git(*arguments: str, check: bool = False) -> str:
    return subprocess.run(
        ["git", "-C", str(ROOT), *arguments], capture_output=True, text=True, check=check
    ).stdout.strip()


def commit() -> str:
    """HEAD, marked if the core (hgvmodel, plugins, studies) has uncommitted changes."""
    try:
        head = _git("rev-parse", "--short", "HEAD", check=True)
        dirty = _git("status", "--porcelain", "--", *CORE)
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + (" (+ uncommitted changes in hgvmodel/plugins/studies)" if dirty else "")


def versions() -> str:
    from importlib.metadata import PackageNotFoundError, version

    parts = [f"python {platform.python_version()}"]
    for package in ("hgvmodel", "pyomo", "cyipopt-wheels", "cyipopt", "casadi", "numpy"):
        try:
            parts.append(f"{package} {version(package)}")
        except PackageNotFoundError:
            continue
    return ", ".join(parts)


def command_line(quick: bool, repeats: int | None, out: Path | None) -> str:
    """The benchmark's command as given (the options that change what it measures)."""
    return (
        "python benchmarks/run.py"
        + (" --quick" if quick else "")
        + (f" --repeats {repeats}" if repeats else "")
        + (f" --out {out}" if out else "")
    )


class Provenance:
    """Taken at the start of a run: time, load and commit; :meth:`preamble` at its end."""

    def __init__(self, command: str) -> None:
        self.command = command
        self.started = time.perf_counter()
        self.load = os.getloadavg()
        self.commit = commit()

    def preamble(self, repeats: int, thesis_runs: int) -> list[str]:
        elapsed = time.perf_counter() - self.started
        at_end = commit()
        changed = (
            ""
            if at_end == self.commit
            else f" at start, {at_end} at end (the code changed during the run)"
        )
        return [
            f"Benchmark: `{self.command}`, {time.strftime('%Y-%m-%d %H:%M')}, {elapsed:.0f} s, "
            f"{os.cpu_count()} cores, load average {self.load[0]:.2f} at start, "
            f"{os.getloadavg()[0]:.2f} at end; best of {repeats} for the in-process figures of "
            f"items 2 and 4, medians of interleaved rounds for the CasADi peer (item 3), best "
            f"of {thesis_runs} for the thesis processes.",
            "",
            versions() + f", commit {self.commit}" + changed + ".",
        ]
