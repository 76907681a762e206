"""The statistics window of a recorded time series: the samples of its last ``window``
seconds, both ends included (the tables of ``moorline simulate``, ``moorline system
simulate`` and the sweeps' rows all use it)."""
from __future__ import annotations

import numpy as np

#: Slack on the window's start [s], so that a sample exactly one window before the last is
#: kept although the times are sums of floating-point steps.
TIME_SLACK = 1e-9


def last_window(time: np.ndarray, window: float) -> np.ndarray:
    """Boolean mask of the samples of ``time`` [s] (increasing) within ``window`` [s] of
    the last sample, both ends included."""
    time = np.asarray(time)
    return time >= time[-1] - window - TIME_SLACK
