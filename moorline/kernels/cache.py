"""Compile the kernels ahead of the first step, and ship their on-disk cache.

:func:`warm` compiles (or loads from numba's cache) every kernel by calling it once on a
three-segment line, so that a simulator compiles when it is made (an FMU: at
initialisation), never inside a step. :func:`ship` copies the cache files of this
package's kernels into another copy of the package (an FMU's resources): numba keys its
cache by the source file's content and by the CPU, so a copy extracted elsewhere on the
same CPU model loads them instead of compiling.

Where numba keeps a kernel's cache is its choice, made when the kernel is declared: the
user's ``NUMBA_CACHE_DIR`` if set and writable, else ``__pycache__`` beside the source if
writable, else its user-wide folder (``~/.cache/numba``), else none (the kernels then
compile without a cache, :mod:`moorline.kernels.jit`). Before compiling, :func:`warm` puts
the shipped files where numba looks (:func:`place_shipped`), so a read-only FMU folder or a
``NUMBA_CACHE_DIR`` loads them too; each fallback is said in one log message
(``moorline.kernels``), never raised.
"""
from __future__ import annotations

import logging
import os
import shutil
import time
from pathlib import Path

import numpy as np

from . import layout as K

_warmed: list[float] = []
LOG = logging.getLogger("moorline.kernels")
#: Folder (beside the kernels of a copy of the package, e.g. an FMU's) of the shipped cache:
#: read by :func:`place_shipped` only (the package's own import leaves it alone).
SHIPPED = "shipped_cache"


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
    from . import adaptive, advance, derived, paths
    from .kinematics import body_point_motion
    from .loads import dynamic_loads, static_loads
    from .statics import solve_static
    from .step import advance_steps, workspace
    t0 = time.perf_counter()
    place_shipped()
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
    state = np.zeros((15, 3))
    state[:4] = y
    advance_steps(state, np.zeros(1), np.zeros((1, 3, 3)), np.zeros(4), np.zeros(4), seg,
                  node, par, cz, cvel, state.copy(), np.zeros((4, 3)), np.zeros(3),
                  np.zeros(3), *workspace(4))           # no steps: returns at once
    control = np.array([1e-2, 1.0, 1e-4, 0.9, 4.0, 0.2, 0.1, 0.1, 1e-3, 1.0 / 12.0, 1.0,
                        -1.0 / 3.0])
    path = paths.hermite_template()            # the fairlead held at (3, 0, 0) for 1 ms
    path[[paths.T1, paths.P0, paths.P1]] = 1e-3, 3.0, 3.0
    adaptive.controlled_steps(state, 0.0, 1e-3, 0.0, 1.0, 1e-3, path,
                              control, np.ones(3), np.array([0.0, 0.0, 0.25, 0.5]),
                              np.array([1e-6, 0.0, 1.0, -1.0]), seg, node, par, cz, cvel,
                              np.zeros((2, 15, 3)), v.copy(), np.zeros(3), np.zeros(3),
                              np.zeros(3), s3(), *workspace(4))
    advance.warm((seg, node, par, cz, cvel), workspace(4))
    z6 = np.zeros(6)
    body_point_motion(z6, z6.copy(), z6.copy(), np.zeros((2, 3)),
                      np.array([2, 1, 0], dtype=np.int64), np.empty((3, 2, 3)))
    derived.line_tdp(y, np.ones(3), f, -0.5)
    derived.WARM.append(True)           # results use it from now on (moorline.results)
    _warmed.append(time.perf_counter() - t0)
    return _warmed[0]


def _cached_kernels(extra=()):
    """(kernel, its numba cache) of every cached kernel of this package (and of the
    kernel modules ``extra``)."""
    from . import adaptive, advance, derived, kinematics, loads, lu, paths, statics, step
    for module in (loads, lu, step, statics, kinematics, derived, paths, adaptive, advance,
                   *extra):
        for value in vars(module).values():
            cache = getattr(value, "_cache", None)
            if (getattr(cache, "_cache_path", None) is not None
                    and getattr(value, "__module__", None) == module.__name__):
                yield value, cache


def cache_files(extra=()) -> list[Path]:
    """The cache files (index and data) of this package's kernels after :func:`warm` (and
    of the kernel modules ``extra``, warmed by the caller)."""
    files = []
    for _, cache in _cached_kernels(extra):
        folder, base = Path(cache._cache_path), cache._impl.filename_base
        files += sorted(folder.glob(f"{base}.nbi"))
        files += sorted(folder.glob(f"{base}.*.nbc"))
    return files


def place_shipped() -> list[Path]:
    """Copy the shipped cache (:data:`SHIPPED` beside the kernels, see :func:`ship`) into
    each folder numba caches these kernels in, where the files are not there yet; the
    folders written. Says in one log message when numba caches them elsewhere than the
    user's ``NUMBA_CACHE_DIR`` or, without one, than beside the kernels (a read-only
    folder), and when a copy fails (the kernels then compile, into that folder)."""
    shipped = Path(__file__).resolve().parent / SHIPPED
    if not shipped.is_dir():
        return []
    folders = {Path(cache._cache_path) for _, cache in _cached_kernels()}
    user = os.environ.get("NUMBA_CACHE_DIR")
    beside = shipped.parent / "__pycache__"

    def first_choice(folder: Path) -> bool:    # numba's own order, before any fallback
        return Path(user) in folder.parents if user else folder == beside

    if folders and not all(map(first_choice, folders)):
        unwritable = ([f"NUMBA_CACHE_DIR={user}"] if user else []) + (
            [f"the kernels' folder {shipped.parent}"] if beside not in folders else [])
        LOG.warning("%s not writable: numba caches the moorline kernels in %s instead",
                    " and ".join(unwritable) + (" are" if len(unwritable) > 1 else " is"),
                    ", ".join(sorted(map(str, folders))))
    written = []
    for folder in sorted(folders):
        try:
            for path in shipped.iterdir():
                if not (folder / path.name).exists():
                    shutil.copy2(path, folder / path.name)
            written.append(folder)
        except OSError as exc:
            LOG.warning("the shipped kernel cache cannot be copied to %s (%s); the kernels "
                        "compile there instead", folder, exc)
    return written


def ship(kernels_copy: str | Path, extra=()) -> int:
    """Warm this package's kernels and copy their cache into ``kernels_copy/``:data:`SHIPPED`
    (the ``kernels`` folder of a copy of this package, e.g. staged for an FMU, whose
    builder leaves ``__pycache__`` folders out); the copy's :func:`warm` puts them where
    its numba looks; ``extra``: kernel modules besides :func:`warm`'s, warmed by the
    caller (a system's, :mod:`moorline.kernels.system`). The number of files copied."""
    warm()
    dest = Path(kernels_copy) / SHIPPED
    dest.mkdir(parents=True, exist_ok=True)
    files = cache_files(extra)
    for path in files:
        shutil.copy2(path, dest / path.name)
    return len(files)
