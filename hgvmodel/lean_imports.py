"""Keep Pyomo from importing SciPy modules that hgvmodel does not use.

When SciPy is imported (by hgvmodel's propagation, or by PyNumero), Pyomo's import hook for
``scipy`` also imports ``scipy.stats``, ``scipy.spatial`` and ``scipy.integrate``
(``pyomo.common.dependencies._finalize_scipy``); ``scipy.stats`` alone costs ~0.3 s of every
process here. :func:`skip_pyomo_scipy_extras` replaces that hook's callback by one that
imports only ``scipy.sparse`` (what PyNumero needs); the other modules still load on first use
(SciPy loads its submodules lazily). It touches Pyomo internals, so any surprise leaves
Pyomo's behaviour as it is.
"""

from __future__ import annotations

import sys


def _only_sparse(module, available) -> None:
    if available:
        import scipy.sparse  # noqa: F401


def skip_pyomo_scipy_extras() -> bool:
    """True if Pyomo's scipy hook now imports only ``scipy.sparse``."""
    if "scipy" in sys.modules:  # too late: Pyomo finalizes an already-imported SciPy at once
        return False
    try:
        from pyomo.common import dependencies

        indicators = dependencies.DeferredImportCallbackFinder._callbacks.get("scipy", [])
        for indicator in indicators:
            if getattr(indicator, "_callback", None) is dependencies._finalize_scipy:
                indicator._callback = _only_sparse
        return bool(indicators)
    except (ImportError, AttributeError):
        return False
