"""Math namespaces that let one physics function run on NumPy arrays and inside Pyomo.

Physics functions take ``xp`` (the math namespace) as a keyword argument: ``NUMPY`` for
arrays and floats (propagation, post-processing) or ``PYOMO`` for Pyomo expressions (the
transcribed model), ``SCALAR`` for plain floats (ODE right-hand sides). All expose
``exp, log, sin, cos, tan, sqrt, atan, asin`` and ``where(condition, if_true, if_false)``
(an if-then-else that Pyomo writes as such into the NL file).
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from hgvmodel.lean_imports import pyomo_core

#: NumPy's functions: for floats and arrays (propagation, post-processing, tables).
NUMPY = SimpleNamespace(
    exp=np.exp,
    log=np.log,
    sin=np.sin,
    cos=np.cos,
    tan=np.tan,
    sqrt=np.sqrt,
    atan=np.arctan,
    asin=np.arcsin,
    where=np.where,
)
#: Python floats only: several times faster than NumPy on scalars (ODE right-hand sides).
SCALAR = SimpleNamespace(
    exp=math.exp,
    log=math.log,
    sin=math.sin,
    cos=math.cos,
    tan=math.tan,
    sqrt=math.sqrt,
    atan=math.atan,
    asin=math.asin,
    where=lambda condition, if_true, if_false: if_true if condition else if_false,
)


def _pyomo_namespace() -> SimpleNamespace:
    pyo = pyomo_core()

    def where(condition, if_true, if_false):
        # an if-then-else node of the NL file: IPOPT sees the derivatives of the branch taken,
        # so it is smooth wherever the two branches join smoothly
        return pyo.Expr_if(IF=condition, THEN=if_true, ELSE=if_false)

    return SimpleNamespace(
        exp=pyo.exp,
        log=pyo.log,
        sin=pyo.sin,
        cos=pyo.cos,
        tan=pyo.tan,
        sqrt=pyo.sqrt,
        atan=pyo.atan,
        asin=pyo.asin,
        where=where,
    )


class _LazyPyomo:
    """Imports Pyomo only on first use, so NumPy-only callers stay fast to start."""

    _ns: SimpleNamespace | None = None

    def __getattr__(self, name: str):
        if _LazyPyomo._ns is None:
            _LazyPyomo._ns = _pyomo_namespace()
        return getattr(_LazyPyomo._ns, name)


#: Pyomo's functions: for expressions of the transcribed model (Pyomo is imported on first
#: use).
PYOMO = _LazyPyomo()
