"""The one decorator of the compiled kernels: numba's ``njit`` with an on-disk cache, no
fastmath (deterministic results, bit-for-bit replay) and numpy's floating-point error model
(a division by zero gives inf or nan, as in the numpy reference, instead of raising).

Where no cache location is writable (numba raises when it finds none), the kernels compile
without a cache, with one log message.

numba checks a cached kernel against its own source file only, not against the kernels it
calls in other files nor the constants it imports: after an edit of ``loads.py`` the cached
``step.py`` kernels would still run the old loads. So each cache folder holds a digest of
every source the kernels are compiled from (:func:`sources_digest`); where it differs, the
folder's cache files are removed before the first kernel loads (:func:`fresh_cache`).
"""
from __future__ import annotations

import hashlib
import logging
import re
from pathlib import Path

from numba import njit

LOG = logging.getLogger("moorline.kernels")
_warned = []
_checked: set[Path] = set()
#: The file in each cache folder that names the sources its cache files were compiled from.
DIGEST_FILE = "moorline-kernels.sha256"
_IMPORT = re.compile(r"^\s*from \.\.([\w.]+) import", re.MULTILINE)
#: What marks a module with compiled functions (one decorator of this module).
_COMPILED = ("@kernel", "@unmanaged", "@inlined")


def sources_digest(kernels: Path = Path(__file__).resolve().parent) -> str:
    """SHA-256 of the modules in ``kernels`` and of the package modules that those with
    compiled functions import from (their constants are compiled in)."""
    files = sorted(kernels.glob("*.py"))
    package = kernels.parent
    texts = [f.read_text(encoding="utf-8") for f in files]
    imported = {package.joinpath(*name.split(".")) for text in texts
                if any(mark in text for mark in _COMPILED) for name in _IMPORT.findall(text)}
    for module in sorted(imported):
        files.append(module / "__init__.py" if module.is_dir() else module.with_suffix(".py"))
    digest = hashlib.sha256()
    for path in files:
        if path.is_file():
            digest.update(path.relative_to(package).as_posix().encode() + b"\0")
            digest.update(path.read_bytes())
    return digest.hexdigest()


def fresh_cache(folder: Path, digest: str) -> bool:
    """Remove the numba cache files (``*.nbi``, ``*.nbc``) of ``folder`` unless its
    :data:`DIGEST_FILE` says ``digest``, then write it; whether the folder was cleared.
    A folder that cannot be read or written is left alone (numba then recompiles only what
    it finds stale, or compiles without a cache), with one log message."""
    marker = folder / DIGEST_FILE
    try:
        if marker.is_file() and marker.read_text().strip() == digest:
            return False
        stale = [p for p in folder.glob("*.nb[ic]") if p.is_file()]
        for path in stale:
            path.unlink()
        folder.mkdir(parents=True, exist_ok=True)
        marker.write_text(digest + "\n")
        return bool(stale)
    except OSError as exc:
        LOG.warning("the moorline kernel cache in %s cannot be checked against the sources "
                    "(%s); a kernel whose callee changed may load stale", folder, exc)
        return False


def kernel(func, **options):
    """Compile ``func`` lazily with ``cache=True`` (or without a cache, see the module)."""
    try:
        compiled = njit(cache=True, error_model="numpy", **options)(func)
    except RuntimeError as exc:          # "cannot cache function ...: no locator available"
        if not _warned:
            _warned.append(True)
            LOG.warning("moorline kernels compile without a disk cache (%s); set "
                        "NUMBA_CACHE_DIR to a writable folder to keep them", exc)
        return njit(cache=False, error_model="numpy", **options)(func)
    folder = getattr(getattr(compiled, "_cache", None), "_cache_path", None)
    if folder is not None and Path(folder) not in _checked:
        _checked.add(Path(folder))
        fresh_cache(Path(folder), sources_digest())
    return compiled


def unmanaged(func):
    """A kernel that allocates nothing, compiled without numba's reference counting of
    arrays (``_nrt=False``): with it, every array argument and every view (``a[i]``) made
    in a loop cost an atomic increment and decrement, a fifth of a time step's compiled
    time. Its arrays are kept alive by its caller, who owns them for the call."""
    return kernel(func, _nrt=False)


def inlined(func):
    """A small kernel inlined into its callers by LLVM: compiled once per signature (its
    literal switches each a signature) with ``forceinline`` (LLVM's ``alwaysinline``: no
    call, the same machine code as its body written in the caller) and, like the kernels it
    is inlined into, without reference counting (it allocates nothing and returns no
    array). Not numba's ``inline="always"``, which copies the body's numba IR into every
    call site and types it again there: its copy grows with the square of the body's size
    (a deep copy of the body's whole variable scope per block), two fifths of the cold
    compile (86 -> 50 s)."""
    return kernel(func, forceinline=True, _nrt=False)


def spliced(func):
    """A thin layer between compiled entries and the steps, spliced into each caller as
    numba IR (numba's ``inline="always"``), so that it makes no library of its own: numba
    links into a kernel's library all the code it calls, then optimises it and generates
    its machine code again there (the whole step: 1.5 s of a cold compile per library).
    Its body is small, so its IR copy costs little (unlike a large one's, see
    :func:`inlined`)."""
    return kernel(func, inline="always")
