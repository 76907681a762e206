"""The one decorator of the compiled kernels: numba's ``njit`` with an on-disk cache, no
fastmath (deterministic results, bit-for-bit replay) and numpy's floating-point error model
(a division by zero gives inf or nan, as in the numpy reference, instead of raising).

Where no cache location is writable (numba raises when it finds none), the kernels compile
without a cache, with one log message.
"""
from __future__ import annotations

import logging

from numba import njit

LOG = logging.getLogger("moorline.kernels")
_warned = []


def kernel(func, **options):
    """Compile ``func`` lazily with ``cache=True`` (or without a cache, see the module)."""
    try:
        return njit(cache=True, error_model="numpy", **options)(func)
    except RuntimeError as exc:          # "cannot cache function ...: no locator available"
        if not _warned:
            _warned.append(True)
            LOG.warning("moorline kernels compile without a disk cache (%s); set "
                        "NUMBA_CACHE_DIR to a writable folder to keep them", exc)
        return njit(cache=False, error_model="numpy", **options)(func)


def inlined(func):
    """A small kernel inlined into its callers (numba's ``inline="always"``: no call, no
    reference counting of the arrays it is given, per segment)."""
    return kernel(func, inline="always")
