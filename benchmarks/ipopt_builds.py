"""Item 3's diagnostic: the CasADi peer's own NLP solved from the same point by hgvmodel's
IPOPT (cyipopt, casadi-linked or cyipopt-wheels, fed CasADi's functions) and by CasADi's
bundled IPOPT (``nlpsol``).
Same iterates, so the IPOPT + MUMPS time per iteration (outside the evaluations) compares
the two solver builds alone.

CasADi, NumPy and cyipopt are imported inside the functions: this module is imported by the
launcher too (see ``processes``).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass

from report import Report
from timing import Stopwatch, interleave, median, round_ratios


@dataclass
class PeerNLP:
    """The peer's NLP as CasADi functions: variables, constraints' bounds, start, and the
    callbacks IPOPT needs with their sparsity (row and column indices)."""

    variables: int
    constraints: int
    x0: object
    lbg: object
    ubg: object
    objective: object
    gradient: object
    constraint_values: object
    jacobian: object
    hessian: object
    jacobian_structure: tuple
    hessian_structure: tuple


def peer_nlp(opti) -> PeerNLP:
    """The NLP a ``casadi.Opti`` problem passes to IPOPT, from its initial point."""
    import casadi as ca
    import numpy as np

    x, f, g = opti.x, opti.f, opti.g
    lam, sigma = ca.MX.sym("lam", g.shape[0]), ca.MX.sym("sigma")
    jacobian = ca.Function("jac_g", [x], [ca.jacobian(g, x)])
    hessian = ca.Function(
        "hess_l", [x, lam, sigma], [ca.tril(ca.hessian(sigma * f + ca.dot(lam, g), x)[0])]
    )
    return PeerNLP(
        variables=x.shape[0],
        constraints=g.shape[0],
        x0=np.array(opti.value(x, opti.initial()), dtype=float).ravel(),
        lbg=np.array(ca.evalf(opti.lbg), dtype=float).ravel(),
        ubg=np.array(ca.evalf(opti.ubg), dtype=float).ravel(),
        objective=ca.Function("f", [x], [f]),
        gradient=ca.Function("grad_f", [x], [ca.gradient(f, x)]),
        constraint_values=ca.Function("g", [x], [g]),
        jacobian=jacobian,
        hessian=hessian,
        jacobian_structure=jacobian.sparsity_out(0).get_triplet(),
        hessian_structure=hessian.sparsity_out(0).get_triplet(),
    )


class Callbacks:
    """cyipopt's problem object: the peer's CasADi functions, with the time spent in them
    (``evaluation_s``) and the last iteration IPOPT reported."""

    def __init__(self, nlp: PeerNLP) -> None:
        import numpy as np

        self._nlp, self._array = nlp, np.array
        self.evaluation_s = 0.0
        self.iterations = 0

    def _timed(self, function):
        started = time.perf_counter()
        value = function()
        self.evaluation_s += time.perf_counter() - started
        return value

    def objective(self, v):
        return self._timed(lambda: float(self._nlp.objective(v)))

    def gradient(self, v):
        return self._timed(lambda: self._array(self._nlp.gradient(v)).ravel())

    def constraints(self, v):
        return self._timed(lambda: self._array(self._nlp.constraint_values(v)).ravel())

    def jacobian(self, v):
        return self._timed(lambda: self._array(self._nlp.jacobian(v).nonzeros()))

    def jacobianstructure(self):
        rows, columns = self._nlp.jacobian_structure
        return self._array(rows), self._array(columns)

    def hessian(self, v, multipliers, factor):
        return self._timed(
            lambda: self._array(self._nlp.hessian(v, multipliers, factor).nonzeros())
        )

    def hessianstructure(self):
        rows, columns = self._nlp.hessian_structure
        return self._array(rows), self._array(columns)

    def intermediate(self, alg_mod, iter_count, *args):
        self.iterations = iter_count
        return True


def _run(total: float, evaluation_s: float, iterations: int, status) -> dict:
    return {
        "total_s": total,
        "la_s": total - evaluation_s,
        "iterations": iterations,
        "status": status,
    }


def with_cyipopt(nlp: PeerNLP) -> dict:
    """One solve with hgvmodel's IPOPT (cyipopt), CasADi's functions as callbacks."""
    import casadi_shuttle as peer
    import cyipopt
    import numpy as np

    n = nlp.variables
    callbacks = Callbacks(nlp)
    problem = cyipopt.Problem(
        n=n,
        m=nlp.constraints,
        problem_obj=callbacks,
        lb=np.full(n, -1e20),
        ub=np.full(n, 1e20),
        cl=nlp.lbg,
        cu=nlp.ubg,
    )
    for key, value in peer.IPOPT_OPTIONS.items():
        problem.add_option(key, value)
    clock = Stopwatch()
    _, info = problem.solve(nlp.x0)
    total = clock.wall()
    return _run(total, callbacks.evaluation_s, callbacks.iterations, int(info["status"]))


def with_casadi(solver, nlp: PeerNLP) -> dict:
    """One solve with CasADi's bundled IPOPT (``solver``: its ``nlpsol``)."""
    import casadi_shuttle as peer

    clock = Stopwatch()
    solver(x0=nlp.x0, lbg=nlp.lbg, ubg=nlp.ubg)
    total = clock.wall()
    stats = solver.stats()
    return _run(
        total, peer.evaluation_time_s(stats), int(stats["iter_count"]), stats["return_status"]
    )


def per_iteration(run: dict) -> float:
    return run["la_s"] / max(run["iterations"], 1)


def item_ipopt_builds(report: Report, rounds: int, guess: dict) -> None:
    """Diagnostic: the peer's NLP solved by both IPOPT builds from the same point
    (``guess``: hgvmodel's straight line at the peer's points), ``rounds`` interleaved
    rounds; the median per-round ratio of the time per iteration against its target."""
    import casadi as ca
    import casadi_shuttle as peer

    opti = peer.build(50, "unconstrained", guess).opti
    nlp = peer_nlp(opti)
    solver = ca.nlpsol(
        "peer",
        "ipopt",
        {"x": opti.x, "f": opti.f, "g": opti.g},
        {"print_time": False, "ipopt": peer.IPOPT_OPTIONS},
    )
    ours, theirs = interleave([lambda: with_cyipopt(nlp), lambda: with_casadi(solver, nlp)], rounds)
    for run in (*ours, *theirs):
        run["per_iteration_s"] = per_iteration(run)
    from hgvmodel.solver.stack import check_stack

    build = (check_stack().build or "cyipopt").split(":")[0]
    ratios = round_ratios(ours, theirs, "per_iteration_s")
    mine = median([run["per_iteration_s"] for run in ours])
    peers = median([run["per_iteration_s"] for run in theirs])
    report.check(
        "3",
        f"the peer's NLP on hgvmodel's IPOPT ({build}) vs CasADi's IPOPT, same start: IPOPT "
        f"+ MUMPS time per iteration (outside the evaluations), median of {len(ratios)} "
        f"interleaved rounds: {1e3 * mine:.2f} ms vs {1e3 * peers:.2f} ms "
        f"({ours[0]['iterations']} vs {theirs[0]['iterations']} iterations; per-round "
        f"ratios {min(ratios):.2f}–{max(ratios):.2f}; load average {os.getloadavg()[0]:.1f})",
        median(ratios),
        1.05,
        ".2f",
        "×",
        target_text="≤ 1.05×",
    )
