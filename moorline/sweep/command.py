"""``moorline sweep SPEC --out DIR``: the command (a progress bar, the exit status)."""
from __future__ import annotations

import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from ..console import progress_bar
from ..errors import ConfigError
from .runner import run
from .spec import load_spec

#: Exit status of ``moorline sweep`` when some cases failed.
SOME_FAILED = 3


class _Bar:
    """A tqdm bar (cases done / failed / remaining, ETA) on a terminal when tqdm is there."""

    def __init__(self, total: int, enabled: bool):
        self.bar = progress_bar(total, enabled, "case")

    def __call__(self, done: int, failed: int, remaining: int) -> None:
        if self.bar is not None:
            self.bar.set_postfix(failed=failed, remaining=remaining, refresh=False)
            self.bar.update(done - self.bar.n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def main(spec: str, out: str, *, workers: int | None = None, scheduler: str | None = None,
         resume: bool = False) -> int:
    """``moorline sweep SPEC --out DIR``: 0 when every case ran, :data:`SOME_FAILED` when
    some failed (their rows say why)."""
    import signal

    cases = load_spec(spec)
    # a terminated sweep closes its cluster (the finished cases are on disk: --resume)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(128 + signal.SIGTERM))
    client = None
    if scheduler is not None:
        try:
            from distributed import Client
        except ImportError:
            raise ConfigError("scheduler", scheduler, "needs dask[distributed]: "
                                                      "pip install 'moorline[sweep]'") from None
        client = Client(scheduler)
    if workers is not None and workers < 0:
        raise ConfigError("workers", workers, "must be >= 0 (0: in this process)")
    executor = ThreadPoolExecutor(max_workers=1) if workers == 0 else None
    bar = _Bar(len(cases), sys.stderr.isatty())
    try:
        rows = run(cases, out, executor=executor, client=client, workers=workers,
                   resume=resume, progress=bar)
    finally:
        bar.close()
        if client is not None:
            client.close()
    failed = [r for r in rows if r["status"] != "ok"]
    print(f"{len(rows)} cases, {len(failed)} failed: {Path(out) / 'results.csv'}")
    return SOME_FAILED if failed else 0
