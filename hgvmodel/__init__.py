"""hgvmodel: hypersonic glide trajectory optimization by collocation and continuation.

The package imports nothing heavy at start-up; import submodules or use the names below.
"""

__version__ = "0.1.0"

from .lean_imports import skip_pyomo_scipy_extras as _skip_pyomo_scipy_extras

_skip_pyomo_scipy_extras()
