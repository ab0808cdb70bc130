"""What a local cluster's workers have loaded before their first task: imported by the
process they are forked from (:mod:`hgvmodel.execution.cluster`), never by the study's own
process. The modelling and solver stack (Pyomo's core and DAE, cyipopt, PyNumero's NL
interface), SciPy's integrators (re-propagation), pandas (tables), matplotlib's Agg canvas
(figures) and every registered plugin. Then the garbage collector is told to leave all of
that alone (``gc.freeze``): every worker is forked with it, and a full collection in a
worker would otherwise walk those objects again each time (some 150,000 of them)."""

import gc

from hgvmodel import registry
from hgvmodel.analysis.verification import load_integrators
from hgvmodel.lean_imports import cyipopt_core, pyomo_core
from hgvmodel.study import products, tasks  # noqa: F401 -- the tasks' own modules
from hgvmodel.study.outputs import load_pandas

pyomo_core()
cyipopt_core()
load_integrators()
load_pandas()
products.load_matplotlib()
for _group in registry.GROUPS:
    _group.names()
gc.collect()
gc.freeze()
