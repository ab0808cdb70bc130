"""The thesis continuation study (Khan 2023): its steps, analyses, figures and report.

``study()`` is the study's entry point (``hgv study thesis``, or
``python -m hgvmodel_studies.thesis --out OUT``). What is where:

- :mod:`.definition`: the continuation steps, our constants, derived and fixed limits;
- :mod:`.reference`: the thesis' own numbers (Tables 3-9, §4), typed in once;
- :mod:`.analyses`: Tables 8-9, the lowest-limit search and the cold starts;
- :mod:`.results`: reading a study result (rows, frames, tables, limit series);
- :mod:`.evidence`: the computed facts behind the report's explanations;
- :mod:`.claims`: the thesis' claims tested on our numbers;
- :mod:`.figures`: Figs 25-42 and the lowest-limit frontier;
- :mod:`.report`: ``report.md`` and ``tables/table8.md``, ``table9.md``, from the prose in
  ``templates/*.md`` (:mod:`.prose`) filled with the facts; :mod:`.tables`, :mod:`.limits`
  and :mod:`.differences` build its tables and longer sections,
  :mod:`hgvmodel_studies.markdown` formats.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .definition import HEATING_MODELS, STEP3, steps

if TYPE_CHECKING:
    from hgvmodel.problem import Mesh

__all__ = ["HEATING_MODELS", "STEP3", "steps", "study"]


def study(mesh: Mesh | None = None):
    """The thesis continuation study as a :class:`hgvmodel.study.Study` (``mesh``: every
    step's mesh, default 50 elements x 3 Radau points)."""
    from hgvmodel.solver import SolverOptions
    from hgvmodel.study import Study, TwoPartReport

    from .analyses import analyses
    from .definition import (
        COLD_MU_INIT,
        STEP0_STATE,
        STEP1,
        STEP2,
        TARGET_LATITUDE,
        TARGET_LONGITUDE,
        derived_name,
    )
    from .figures import figure_plan
    from .report import report_draft, report_finish

    return Study(
        name="thesis",
        description="Khan (2023) continuation study: CAV propagation, max longitudinal range, "
        "max Euclidean range, HARV",
        steps=tuple(steps(mesh)),
        solver=SolverOptions(mu_init=COLD_MU_INIT),
        # a figure each for Steps 1-3 and each model's tightest step (every step's errors
        # are in summary.csv; a figure for every step would add noticeably to the run)
        verification_figures=(
            STEP1,
            STEP2,
            STEP3,
            *(derived_name(model, 7) for model in HEATING_MODELS),
        ),
        figure_plan=figure_plan,  # each figure a task on the cores, beside the report's draft
        report=TwoPartReport(draft=report_draft, finish=report_finish),
        analyses=(analyses,),
        configuration={
            "step0_state": STEP0_STATE,
            "target_longitude_rad": TARGET_LONGITUDE,
            "target_latitude_rad": TARGET_LATITUDE,
        },
    )
