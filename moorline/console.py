"""The command line's one-line error reports, shared by :mod:`moorline.cli` and the
subcommand modules it registers (``moorline.system.cli``), which therefore need not import
the command line back."""
from __future__ import annotations

import sys


def fail(message: str, status: int) -> int:
    """Print ``moorline: error: message`` on one line of stderr; return ``status``."""
    print(f"moorline: error: {' '.join(message.split())}", file=sys.stderr)
    return status


def progress_bar(total: int, enabled: bool, unit: str):
    """A tqdm bar on stderr when ``enabled`` (a terminal) and tqdm is installed; else None."""
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, unit=unit, file=sys.stderr, leave=False)


def run_stopped(failure_time: float, failure: Exception, csv: str | None) -> int:
    """Report a run that stopped early (a solver failure or a fairlead out of reach): exit 1,
    naming the time, the reason and the CSV kept up to the failure."""
    return fail(f"run stopped at t = {failure_time:.6g} s: {failure}"
                + (f" (CSV written up to the failure: {csv})" if csv else ""), 1)
