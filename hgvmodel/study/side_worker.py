"""Post-process the steps this process solves on the core its solves leave idle.

The steps that run in the study's own process -- a serial run's, or the trunk before the
chains (:mod:`~hgvmodel.study.branches`) -- solve one at a time on one core. A
:class:`SideWorker` is one worker forked before the first of them (it imports SciPy's
integrators, pandas and, when it will draw, matplotlib while the steps solve); each step
recorded while more follow is sent to it as it is recorded, its outcome without the Pyomo
model: the worker post-processes it (the runner's ``finish``: the re-propagation check and
the trajectory table) and draws its verification figure, if the study draws one for it,
while this process solves the next step. A serial run's last step, with nothing left to
overlap, is post-processed as before (its check on this worker, its table here).

:meth:`SideWorker.collect` takes back, once the steps end, what the worker has not started
(it is post-processed as the last step is, and its figure drawn with the others), waits for
the rest and returns it: the same checks and tables a post-processing after the run gives,
and the verification figures already on disk, which the products then leave out.

Measured on the thesis study (the trunk, Steps 0-3, solves ~3 s on one core): the trunk's
post-processing (0.4 s, a task beside the chains before) and its three verification figures
(0.5 s each, product tasks before) move into that idle time.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import replace
from functools import partial
from pathlib import Path

import cloudpickle

from hgvmodel.analysis.verification import load_integrators
from hgvmodel.continuation import StepOutcome
from hgvmodel.study import products
from hgvmodel.study.outputs import load_pandas
from hgvmodel.study.parallel import abandon, fork_pool

#: ``(verification or None, trajectory table or None, its CSV or None)`` of a step.
Finished = tuple


class SideWorker:
    """One forked worker that post-processes steps while this process solves others.

    ``finish(outcome)`` post-processes a step (picklable: it is sent with the outcome);
    ``figure_target(outcome)`` is ``(path, title)`` of the step's verification figure, or
    None when no figure is drawn for it (``figure_target=None``: no figures at all).
    """

    def __init__(
        self,
        finish: Callable[[StepOutcome], Finished],
        figure_target: Callable[[StepOutcome], tuple[Path, str] | None] | None,
        *,
        ahead: bool,
    ):
        """``ahead``: steps will be sent before the last one (its worker then imports pandas
        too, and matplotlib if it draws figures: else it only checks the last step)."""
        draws = ahead and figure_target is not None
        self.pool = fork_pool(workers=1, preload=partial(_preload, ahead, draws))
        self._finish, self._figure_target = finish, figure_target
        self._futures: dict[str, Future] = {}

    @property
    def running(self) -> bool:
        """Whether there is a worker (the machine can fork)."""
        return self.pool is not None

    def submit(self, outcome: StepOutcome) -> None:
        """Post-process ``outcome`` on the worker (and draw its verification figure)."""
        target = self._figure_target(outcome) if self._figure_target is not None else None
        payload = cloudpickle.dumps((self._finish, replace(outcome, model=None), target))
        self._futures[outcome.name] = self.pool.submit(_post_process, payload)

    def collect(self) -> tuple[dict[str, Finished], set[Path]]:
        """``({name: finish(outcome)}, verification figures drawn)`` of the steps the worker
        post-processed; those it had not started are dropped from it (the caller
        post-processes them). A failed post-processing raises here."""
        for future in self._futures.values():
            future.cancel()  # only what has not started
        finished, drawn = {}, set()
        for name, future in self._futures.items():
            if future.cancelled():
                continue
            done, path = future.result()
            finished[name] = done
            if path is not None:
                drawn.add(path)
        self._futures = {}
        return finished, drawn

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown()

    def abandon(self) -> None:
        """Stop the worker now (the run is raising)."""
        if self.pool is not None:
            abandon(self.pool)


def _preload(tables: bool, figures: bool) -> None:
    load_integrators()
    if tables:
        load_pandas()
    if figures:
        products.load_matplotlib()


def _post_process(payload: bytes) -> tuple[Finished, Path | None]:
    """In the worker: ``(finish(outcome), the verification figure drawn or None)``."""
    finish, outcome, target = cloudpickle.loads(payload)
    done = finish(outcome)
    check = done[0]
    if target is None or check is None:
        return done, None
    path, title = target
    return done, products.draw_verification(outcome.trajectory, check.propagated, path, title)
