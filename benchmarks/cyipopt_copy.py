"""Issue 16, what is left of the per-iteration gap with the casadi-linked build: cyipopt's
Jacobian and Hessian callbacks copy the values to IPOPT one element at a time through Python.

    python benchmarks/cyipopt_copy.py [--rounds N] [--json]

In cyipopt 1.7.0's ``ipopt_wrapper.pyx`` the arrays ``np_jac_g`` (in ``jacobian_value_cb``)
and ``np_h`` (in ``hessian_value_cb``) are not typed, so ``values[i] = np_jac_g[i]`` makes and
reads back a NumPy scalar per element: on the shuttle 50 × 3 that is 9316 + 4650 elements per
iteration on the CasADi peer's NLP, 8062 + 4629 on hgvmodel's. The gradient and constraint
callbacks type theirs and copy at C speed.

Since the installer's recipe 2 the installed build is the patched one (``WRAPPER_PATCH``);
run this on a venv built with recipe 1 to reproduce the comparison. This script builds
cyipopt 1.7.0 from its PyPI sdist as ``hgvmodel/solver/install.py`` does
(against the casadi wheel's IPOPT and MUMPS) with those two arrays declared
``np.ndarray[DTYPEd_t, ndim=1]`` (:data:`PATCH`), into a temporary folder: the venv's cyipopt
is not touched. Then ``--rounds`` rounds (default 5), each running one process with the
installed cyipopt and one with the patched one (``PYTHONPATH``), which measure the peer's NLP
against CasADi's own IPOPT as ``ipopt_builds`` does (IPOPT + MUMPS time per iteration outside
the evaluations, three solves each, median) and hgvmodel's shuttle (``solves.solve_shuttle``,
three solves, median). Needs casadi (``.[benchmark]``), pkg-config and a compiler (~20 s).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

from hgvmodel.solver.install import WRAPPER_PATCH

HERE = Path(__file__).resolve().parent
#: the two typed declarations, as the installer applies them since its recipe 2
PATCH = WRAPPER_PATCH


def build_patched(folder: Path) -> Path:
    """cyipopt from its sdist with :data:`PATCH`, unpacked into ``folder / "site"``."""
    from hgvmodel.solver.install import CYIPOPT, casadi_folder, ipopt_pc

    casadi = casadi_folder()
    (folder / "ipopt.pc").write_text(ipopt_pc(casadi))
    env = dict(os.environ, PKG_CONFIG_PATH=str(folder), LDFLAGS=f"-Wl,-rpath,{casadi}")
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "-q"]
    sdist = ["download", "--no-binary", "cyipopt", "--no-deps", f"cyipopt=={CYIPOPT}"]
    subprocess.run([*pip, *sdist, "-d", str(folder)], env=env, check=True)
    archive = next(folder.glob("cyipopt-*.tar.gz"))
    subprocess.run(["tar", "xzf", str(archive), "-C", str(folder)], check=True)
    source = next(path for path in folder.glob("cyipopt-*") if path.is_dir())
    wrapper = source / "cyipopt" / "cython" / "ipopt_wrapper.pyx"
    text = wrapper.read_text()
    for old, new in PATCH:
        if text.count(old) != 1:
            raise RuntimeError(f"cyipopt {CYIPOPT}'s ipopt_wrapper.pyx changed: {old!r}")
        text = text.replace(old, new)
    wrapper.write_text(text)
    wheels = folder / "wheels"
    wheel_command = [*pip, "wheel", "--no-deps", str(source), "-w", str(wheels)]
    subprocess.run(wheel_command, env=env, check=True)
    site = folder / "site"
    with zipfile.ZipFile(next(wheels.glob("cyipopt-*.whl"))) as wheel:
        wheel.extractall(site)
    return site


def child() -> None:
    """One process: the peer's NLP on this cyipopt vs CasADi's IPOPT, and hgvmodel's shuttle."""
    sys.path.insert(0, str(HERE))
    import casadi as ca
    import casadi_shuttle as peer
    import cyipopt
    from ipopt_builds import peer_nlp, per_iteration, with_casadi, with_cyipopt
    from peer_comparison import hgv_guess
    from solves import solve_shuttle

    opti = peer.build(50, "unconstrained", hgv_guess(50)).opti
    nlp = peer_nlp(opti)
    options = {"print_time": False, "ipopt": peer.IPOPT_OPTIONS}
    solver = ca.nlpsol("peer", "ipopt", {"x": opti.x, "f": opti.f, "g": opti.g}, options)
    ours, theirs = [], []
    for _ in range(3):
        ours.append(per_iteration(with_cyipopt(nlp)))
        theirs.append(per_iteration(with_casadi(solver, nlp)))
    solve_shuttle("unconstrained", 50)  # first call
    shuttle = [solve_shuttle("unconstrained", 50) for _ in range(3)]
    median = statistics.median
    print(
        json.dumps(
            {
                "cyipopt": cyipopt.__file__,
                "peer_ms_per_iteration": 1e3 * median(ours),
                "casadi_ms_per_iteration": 1e3 * median(theirs),
                "ratio": median(a / b for a, b in zip(ours, theirs, strict=True)),
                "shuttle_ipopt_s": median(s["linear_algebra_s"] for s in shuttle),
                "shuttle_total_s": median(s["total_s"] for s in shuttle),
                "shuttle_cpu_s": median(s["cpu_s"] for s in shuttle),
                "shuttle_iterations": shuttle[0]["iterations"],
                "shuttle_latitude_deg": shuttle[0]["final_latitude_deg"],
            }
        )
    )


def run_child(site: Path | None) -> dict:
    env = dict(os.environ)
    if site is not None:
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(site), env.get("PYTHONPATH")]))
    script = [sys.executable, str(Path(__file__).resolve()), "--child"]
    done = subprocess.run(script, env=env, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> int:
    options = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    options.add_argument("--rounds", type=int, default=5)
    options.add_argument("--json", action="store_true")
    options.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    arguments = options.parse_args()
    if arguments.child:
        child()
        return 0
    with tempfile.TemporaryDirectory(prefix="hgv-cyipopt-copy-") as folder:
        site = build_patched(Path(folder))
        runs = {"installed": [], "patched": []}
        for _ in range(max(1, arguments.rounds)):
            runs["installed"].append(run_child(None))
            runs["patched"].append(run_child(site))
    load = os.getloadavg()[0]
    if arguments.json:
        print(json.dumps({"load": load, **runs}))
        return 0
    columns = {  # key: (header, format)
        "peer_ms_per_iteration": ("peer NLP ms/it", ".2f"),
        "casadi_ms_per_iteration": ("CasADi ms/it", ".2f"),
        "ratio": ("ratio", ".3f"),
        "shuttle_ipopt_s": ("shuttle IPOPT s", ".3f"),
        "shuttle_total_s": ("shuttle wall s", ".3f"),
        "shuttle_cpu_s": ("shuttle CPU s", ".3f"),
        "shuttle_iterations": ("iterations", "d"),
        "shuttle_latitude_deg": ("latitude deg", ".8f"),
    }
    print(f"{len(runs['installed'])} rounds, medians; load average {load:.1f} at the end")
    print(f"{'cyipopt':10s}" + "".join(f"{header:>17s}" for header, _ in columns.values()))
    for name, samples in runs.items():
        formats = [fmt for _, fmt in columns.values()]
        cells = [statistics.median(sample[key] for sample in samples) for key in columns]
        pairs = zip(cells, formats, strict=True)
        cells = [round(cell) if fmt == "d" else cell for cell, fmt in pairs]
        line = "".join(f"{cell:>17{fmt}}" for cell, fmt in zip(cells, formats, strict=True))
        print(f"{name:10s}" + line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
