"""Compile the kernels ahead of the first step, and ship their on-disk cache.

:func:`warm` compiles (or loads from numba's cache) every kernel by calling it once on a
three-segment line, so that a simulator compiles when it is made (an FMU: at
instantiation), never inside a step. :func:`ship` copies the cache files of this package's
kernels into another copy of the package (an FMU's resources): numba keys its cache by the
source file's content and by the CPU, so a copy extracted elsewhere on the same CPU model
loads them instead of compiling; where the copy's folder is read-only, numba looks in its
user-wide cache instead, and compiles there once.
"""
from __future__ import annotations

import shutil
import time
from pathlib import Path

import numpy as np

from . import SHIPPED_CACHE
from . import layout as K

_warmed: list[float] = []


def _toy_line():
    """Packed arrays of a straight three-segment line (values irrelevant, types exact)."""
    seg = np.ones((3, 8))
    node = np.ones((4, 3))
    par = np.zeros(K.N_PAR)
    par[K.HEAVIEST] = 1.0
    return seg, node, par, np.zeros(1), np.zeros((1, 3))


def warm() -> float:
    """Compile or load every kernel once per process; the seconds it took (0 if done)."""
    if _warmed:
        return 0.0
    from .loads import dynamic_loads, static_loads
    from .statics import solve_static
    from .step import newton_step
    t0 = time.perf_counter()
    seg, node, par, cz, cvel = _toy_line()
    y = np.zeros((4, 3))
    y[:, 0] = np.arange(4.0)
    v, f = np.zeros((4, 3)), np.zeros((4, 3))
    s3, s33 = (lambda: np.zeros((3, 3))), (lambda: np.zeros((3, 3, 3)))
    n33 = lambda: np.zeros((4, 3, 3))  # noqa: E731
    geometry = [s3(), np.zeros(3), s3(), np.zeros(3), np.zeros(3), np.zeros((3, 2)),
                np.zeros(3), np.zeros((5, 4, 3)), f]
    static_loads(y, seg, node, par, cz, cvel, *geometry, n33(), s33(), s33(), s3())
    dynamic_loads(y, v, s3(), s3(), seg, node, par, cz, cvel, *geometry, n33(), s33(), s33(),
                  n33(), s33(), s33(), n33(), s3())
    solve_static(y.copy(), 1e-6, 0, 1.0, seg, node, par, cz, cvel, np.zeros(3),
                 np.zeros((4, 3)), np.zeros(3), s3())
    newton_step(y, v, v, s3(), 0.1, np.zeros((3, 3)), np.array([0.0, 0.0, 0.25, 0.5]),
                np.array([1e-6, 0.0, 1.0, -1.0]), seg, node, par, cz, cvel, y.copy(), v.copy(),
                v.copy(), s3(), v.copy(), np.zeros(3), np.zeros(3))
    _warmed.append(time.perf_counter() - t0)
    return _warmed[0]


def cache_files() -> list[Path]:
    """The cache files (index and data) of this package's kernels after :func:`warm`."""
    from . import loads, lu, statics, step
    files = []
    for module in (loads, lu, step, statics):
        for value in vars(module).values():
            cache = getattr(value, "_cache", None)
            folder = getattr(cache, "_cache_path", None)
            if folder is None or getattr(value, "__module__", None) != module.__name__:
                continue
            base = cache._impl.filename_base
            files += sorted(Path(folder).glob(f"{base}.nbi"))
            files += sorted(Path(folder).glob(f"{base}.*.nbc"))
    return files


def ship(kernels_copy: str | Path) -> int:
    """Warm this package's kernels and copy their cache into ``kernels_copy/numba_cache``
    (the ``kernels`` folder of a copy of this package, e.g. staged for an FMU, whose
    builder leaves ``__pycache__`` folders out); the copy's ``kernels/__init__`` moves them
    into its ``__pycache__`` on import. The number of files copied."""
    warm()
    dest = Path(kernels_copy) / SHIPPED_CACHE
    dest.mkdir(parents=True, exist_ok=True)
    files = cache_files()
    for path in files:
        shutil.copy2(path, dest / path.name)
    return len(files)
