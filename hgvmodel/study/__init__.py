"""Studies: named sequences of continuation steps (:mod:`.definition`), cut into segments of
steps (:mod:`.plan`) that run as tasks (:mod:`.tasks`) of the run's executor
(:mod:`hgvmodel.execution`) with their analyses (:mod:`.runner`), written as tables and
manifest (:mod:`.outputs`) and as figures and report, drawn as tasks too (:mod:`.products`)."""

from hgvmodel.study.definition import FigurePlan, Study, StudyResult, TwoPartReport, select_steps
from hgvmodel.study.runner import run_study

__all__ = ["FigurePlan", "Study", "StudyResult", "TwoPartReport", "run_study", "select_steps"]
