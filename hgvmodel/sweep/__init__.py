"""Sweeps: many related solves of one problem as tasks (serial or on Dask), with warm starts,
resume and one result table.

=================  ==========================================================================
module             what is there
=================  ==========================================================================
``definition``     :class:`Sweep`, :class:`Parameter` (:func:`grid`), :class:`RandomParameter`,
                   :class:`Chain`, :class:`StudyStep`; the points a sweep expands to
``paths``          parameters named by path into a problem (``vehicle.mass_kg``, ...)
``spec``           the TOML sweep file (:func:`load_sweep`)
``base``           the base problem and the solution that seeds the chains
``tasks``          what a chain task does where it runs: one chain of points
``outputs``        the stored points, ``sweep.parquet``/``sweep.csv``, the manifest
``runner``         :func:`run_sweep`
=================  ==========================================================================
"""

from hgvmodel.sweep.definition import (
    Chain,
    Parameter,
    Point,
    RandomParameter,
    StudyStep,
    Sweep,
    expand,
    grid,
)
from hgvmodel.sweep.runner import SweepResult, run_sweep
from hgvmodel.sweep.spec import load_sweep, parse_sweep

__all__ = [
    "Chain",
    "Parameter",
    "Point",
    "RandomParameter",
    "StudyStep",
    "Sweep",
    "SweepResult",
    "expand",
    "grid",
    "load_sweep",
    "parse_sweep",
    "run_sweep",
]
