"""Ending a Python process that has loaded an FMU, around pythonfmu 0.7.0's exit-time bug.

The wrapper library pythonfmu builds into every FMU (both moorline FMUs) keeps its
interpreter handle in a static ``std::shared_ptr``, and a destructor function of the library
resets that pointer. The library is never unloaded before the process ends (``dlclose`` is a
no-op for it), so at exit the C library runs the pointer's destructor first (from the
``atexit`` list) and the library's destructor function afterwards (from ``_dl_fini``),
which releases the freed block a second time. Depending on the heap, glibc then aborts the
finished process with "corrupted double-linked list" (rc 134), after all its output: its
exit code is lost. README, FMU, "Known issue".

:func:`exit_process` ends a process of ours that ran an FMU (the ``moorline`` command, the
demo, the test suite's master scripts) after Python's own exit work, without the C
library's exit handlers. It changes nothing in a process that loaded no FMU library.
"""
from __future__ import annotations

import atexit
import os
import sys
from typing import NoReturn


def fmu_libraries_loaded() -> bool:
    """Whether this process has mapped an FMU's binary (``binaries/<platform>/*.so``)."""
    try:
        with open("/proc/self/maps", encoding="utf-8", errors="replace") as maps:
            return any("/binaries/linux" in line and line.rstrip().endswith(".so")
                       for line in maps)
    except OSError:
        return False            # not Linux: the workaround is for glibc's exit only


def exit_process(code: int) -> NoReturn:
    """Exit with ``code``: when an FMU's library is loaded, after the ``atexit`` functions
    (temporary folders removed, logs closed) and flushed standard streams, by
    ``os._exit``, so that pythonfmu's destructor never runs; otherwise by ``SystemExit``."""
    if not fmu_libraries_loaded():
        raise SystemExit(code)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (AttributeError, OSError, ValueError):
            pass
    os._exit(code if isinstance(code, int) else 1)
