"""Studies: named sequences of continuation steps (:mod:`.definition`), run with their
analyses (:mod:`.runner`), written as tables and manifest (:mod:`.outputs`) and as figures
and report, on every core (:mod:`.products`), post-processing on the spare cores
(:mod:`.parallel`)."""

from hgvmodel.study.definition import FigurePlan, Study, StudyResult, TwoPartReport, select_steps
from hgvmodel.study.runner import run_study

__all__ = ["FigurePlan", "Study", "StudyResult", "TwoPartReport", "run_study", "select_steps"]
