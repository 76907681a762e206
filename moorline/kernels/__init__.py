"""The compiled (numba) backend: loads, Jacobians, the block-tridiagonal LU and the Newton
iterations of the statics and the dynamics, held by the tests to the numpy reference of
:mod:`moorline.forces`.

``backend="auto"`` (the default of :class:`moorline.dynamics.LineSimulator` and
:func:`moorline.statics.solve_static`) is "numba" when numba imports and "numpy", with one
warning, when it does not. Kernels compile on first use and are cached on disk
(``cache=True``; numba's ``NUMBA_CACHE_DIR`` moves the cache).
"""
from __future__ import annotations

import logging
import shutil
import warnings
from functools import lru_cache
from pathlib import Path

from ..errors import ConfigError

#: The backends by name.
BACKENDS = ("auto", "numba", "numpy")
#: Folder (beside this file) of a kernel cache shipped with a copy of the package (an FMU's
#: resources, see :func:`moorline.kernels.cache.ship`).
SHIPPED_CACHE = "numba_cache"


def _unpack_shipped_cache() -> None:
    """Put a shipped cache where numba looks (``__pycache__`` beside the kernels), before the
    kernel modules are imported; an unwritable folder: one log message, the kernels compile
    on first use (into numba's user-wide cache where that is writable)."""
    here = Path(__file__).resolve().parent
    shipped = here / SHIPPED_CACHE
    if not shipped.is_dir():
        return
    target = here / "__pycache__"
    try:
        target.mkdir(exist_ok=True)
        for path in shipped.iterdir():
            if not (target / path.name).exists():
                shutil.copy2(path, target / path.name)
    except OSError as exc:
        logging.getLogger("moorline.kernels").warning(
            "the shipped kernel cache cannot be unpacked (%s); the kernels compile instead", exc)


_unpack_shipped_cache()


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
