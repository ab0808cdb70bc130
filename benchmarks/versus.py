"""The main job against another revision: ``hgv study thesis --fresh`` of this working tree
and of ``REV``, as whole processes, interleaved.

    python benchmarks/versus.py REV [--rounds N] [-- EXTRA HGV ARGUMENTS]

``REV`` (a commit, branch or tag of this repository) is checked out into a temporary folder
(``git worktree``) and run with this venv's interpreter, its packages first on ``sys.path``
(``hgvmodel``, ``hgvmodel_plugins``, ``hgvmodel_studies``, ``hgv_apollo``: links into the
checkout); the installed dependencies and entry points are this venv's. Each round runs the
two in turn (the order alternating), so that the machine's drift hits both alike. Prints every
run (wall, CPU), the medians and their ratio, and whether the two runs' tables are equal.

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
#: import name -> folder of the tree that holds it
PACKAGES = {
    "hgvmodel": "hgvmodel",
    "hgvmodel_plugins": "plugins",
    "hgvmodel_studies": "studies",
    "hgv_apollo": "studies/apollo/hgv_apollo",
}


def _tree(rev: str, folder: Path) -> Path:
    """A checkout of ``rev`` in ``folder`` and a folder of links to its packages."""
    subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(folder / "tree"), rev],
        check=True,
        capture_output=True,
    )
    links = folder / "path"
    links.mkdir()
    for name, where in PACKAGES.items():
        (links / name).symlink_to(folder / "tree" / where)
    return links


def _run(path: Path | None, out: Path, extra: list[str]) -> dict:
    command = [sys.executable, "-m", "hgvmodel", "study", "thesis", "--fresh", "--out", str(out)]
    environment = dict(os.environ)
    if path is not None:
        environment["PYTHONPATH"] = str(path)
    previous = os.environ.copy()
    os.environ.clear()
    os.environ.update(environment)
    try:
        run = run_process(command + extra)
    finally:
        os.environ.clear()
        os.environ.update(previous)
    require_success(run, " ".join(command))
    return run


def _same_tables(a: Path, b: Path) -> bool:
    import pandas as pd

    for path in sorted(a.rglob("*.csv")):
        twin = b / path.relative_to(a)
        if not twin.exists():
            return False
        x, y = pd.read_csv(path), pd.read_csv(twin)
        drop = [c for c in ("wall_time_s", "resumed", "model") if c in x]
        try:
            pd.testing.assert_frame_equal(x.drop(columns=drop), y.drop(columns=drop))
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
        path = _tree(arguments.rev, folder)
        times = {"this tree": [], arguments.rev: []}
        outs = {}
        try:
            for number in range(arguments.rounds):
                order = [("this tree", None), (arguments.rev, path)]
                for name, where in order if number % 2 == 0 else order[::-1]:
                    out = folder / f"{name.replace(' ', '_')}_{number}"
                    run = _run(where, out, extra)
                    times[name].append(run["total_s"])
                    outs[name] = out
                    wall, cpu = run["total_s"], run["cpu_s"]
                    print(f"round {number}: {name:>12}  {wall:6.1f} s (CPU {cpu:.1f} s)")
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
