"""The compiled (numba) backend: loads, Jacobians, the block-tridiagonal LU and the Newton
iterations of the statics and the dynamics, held by the tests to the numpy reference of
:mod:`moorline.forces`.

``backend="auto"`` (the default of :class:`moorline.dynamics.LineSimulator` and
:func:`moorline.statics.solve_static`) is "numba" when numba imports and "numpy", with one
warning, when it does not. Kernels compile on first use and are cached on disk
(``cache=True``; numba's ``NUMBA_CACHE_DIR`` moves the cache); a copy of the package in
an FMU ships its cache, placed by :func:`moorline.kernels.cache.place_shipped`.
"""
from __future__ import annotations

import warnings
from functools import lru_cache

from ..errors import ConfigError

#: The backends by name.
BACKENDS = ("auto", "numba", "numpy")


@lru_cache(maxsize=1)
def numba_available() -> bool:
    """Whether numba imports (warns once when it does not)."""
    try:
        import numba  # noqa: F401
    except ImportError as exc:             # pragma: no cover - numba is a core dependency
        warnings.warn(f"numba is not available ({exc}); moorline runs on its numpy "
                      "reference backend, 20-60 times slower", RuntimeWarning, stacklevel=3)
        return False
    return True


def resolve_backend(backend: str) -> str:
    """"numba" or "numpy" for a backend name of :data:`BACKENDS`.

    Raises
    ------
    ConfigError  for an unknown name, or "numba" when numba does not import.
    """
    if backend not in BACKENDS:
        raise ConfigError("backend", backend, f"must be one of {list(BACKENDS)}")
    if backend == "numpy":
        return "numpy"
    if numba_available():
        return "numba"
    if backend == "numba":
        raise ConfigError("backend", backend, "needs numba, which does not import here")
    return "numpy"
