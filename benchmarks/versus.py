"""The main job against another revision: ``hgv study thesis --fresh`` of this working tree
and of ``REV``, as whole processes, interleaved.

    python benchmarks/versus.py REV [--rounds N] [-- EXTRA HGV ARGUMENTS]

``REV`` (a commit, branch or tag of this repository) is checked out into a temporary folder
(``git worktree``) and set up there by its own ``./dev.sh setup``: a venv of its own, with
its own dependencies, entry points and cyipopt build (about 1.5 min), so that a revision
whose plugins or studies take another API than this tree's runs as it did. Each round runs
the two in turn (the order alternating), so that the machine's drift hits both alike. Prints
every run (wall; CPU of the process and of the children it waited for: not of the workers of
a local Dask cluster, which their forkserver waits for, so compare CPU only between runs of
the same executor), the medians and their ratio, and whether the two runs' tables are
equal.

A script of its own (not an item of ``run.py``): it needs a second tree, and its answer is a
ratio measured side by side.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from processes import require_success, run_process

ROOT = Path(__file__).resolve().parents[1]


def _tree(rev: str, folder: Path) -> tuple[Path, Path]:
    """A checkout of ``rev`` in ``folder``, set up by its own ``dev.sh``: ``(its folder, its
    venv's interpreter)``."""
    tree = folder / "tree"
    subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), rev],
        check=True,
        capture_output=True,
    )
    setup = subprocess.run(["./dev.sh", "setup"], cwd=tree, capture_output=True, text=True)
    if setup.returncode != 0:
        raise RuntimeError(f"{rev}: ./dev.sh setup failed: {setup.stderr[-2000:]}")
    return tree, tree / ".venv" / "bin" / "python"


def _run(python: Path, cwd: Path, out: Path, extra: list[str]) -> dict:
    command = [str(python), "-m", "hgvmodel", "study", "thesis", "--fresh", "--out", str(out)]
    previous = Path.cwd()
    os.chdir(cwd)
    try:
        run = run_process(command + extra)
    finally:
        os.chdir(previous)
    require_success(run, " ".join(command))
    return run


def _same_tables(a: Path, b: Path) -> bool:
    """Whether every table of run ``a`` has its twin in run ``b``, equal on the columns both
    have (a newer revision may add columns), timings and provenance aside."""
    import pandas as pd

    for path in sorted(a.rglob("*.csv")):
        twin = b / path.relative_to(a)
        if not twin.exists():
            return False
        x, y = pd.read_csv(path), pd.read_csv(twin)
        common = [c for c in x.columns if c in y.columns]
        common = [c for c in common if c not in ("wall_time_s", "resumed", "model")]
        try:
            pd.testing.assert_frame_equal(x[common], y[common])
        except AssertionError:
            return False
    return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rev", help="the revision to compare with (e.g. a commit)")
    parser.add_argument("--rounds", type=int, default=3)
    arguments, extra = parser.parse_known_args()
    extra = [item for item in extra if item != "--"]
    with tempfile.TemporaryDirectory(prefix="hgv-versus-") as scratch:
        folder = Path(scratch)
        tree, python = _tree(arguments.rev, folder)
        times = {"this tree": [], arguments.rev: []}
        outs = {}
        try:
            for number in range(arguments.rounds):
                order = [
                    ("this tree", (Path(sys.executable), ROOT)),
                    (arguments.rev, (python, tree)),
                ]
                for name, (interpreter, cwd) in order if number % 2 == 0 else order[::-1]:
                    out = folder / f"{name.replace(' ', '_')}_{number}"
                    run = _run(interpreter, cwd, out, extra)
                    times[name].append(run["total_s"])
                    outs[name] = out
                    wall, cpu = run["total_s"], run["cpu_s"]
                    print(f"round {number}: {name:>12}  {wall:6.1f} s (CPU waited for {cpu:.1f} s)")
        finally:
            subprocess.run(
                ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(folder / "tree")],
                check=False,
                capture_output=True,
            )
        here, there = (statistics.median(times[name]) for name in times)
        print(
            f"medians: this tree {here:.1f} s, {arguments.rev} {there:.1f} s: {here / there:.3f}x"
        )
        print(f"tables equal: {_same_tables(outs['this tree'], outs[arguments.rev])}")


if __name__ == "__main__":
    main()
