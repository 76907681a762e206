"""Figures: the line profile (the paper's Fig. 7/12) and the stiffness curve (Fig. 13).

matplotlib is optional (``pip install moorline[plots]``); it is imported only when a figure
is drawn, and figures are rendered with the Agg backend without touching pyplot's state.
"""
from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import numpy as np

from .model import LineModel
from .results import LineResult

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: Message of the ImportError raised when matplotlib is missing.
MISSING_MATPLOTLIB = "plotting needs matplotlib: pip install moorline[plots]"


def _figure() -> Figure:
    """A new Agg-rendered figure; ImportError with an install hint without matplotlib."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        raise ImportError(MISSING_MATPLOTLIB, name="matplotlib") from None
    fig = Figure(figsize=(7.0, 4.5), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def plot_profile(result: LineResult, model: LineModel, path: str | Path) -> None:
    """Draw the line profile, horizontal distance from the padeye vs z, to ``path``.

    The part of the line below the mudline up to the touchdown point (embedded in the soil,
    or resting on a rigid seabed) is drawn in another colour; the TDP is marked.

    Parameters
    ----------
    result : LineResult  a solved state of ``model``.
    model : LineModel
    path : str or Path  image file; the format follows its suffix (e.g. ``.png``).
    """
    pos = result.positions
    mudline = model.environment.mudline
    horizontal = np.hypot(pos[:, 0] - model.anchor[0], pos[:, 1] - model.anchor[1])
    tdp = result.tdp_position
    tdp_h = float(np.hypot(tdp[0] - model.anchor[0], tdp[1] - model.anchor[1]))
    z = pos[:, 2]
    crossing = np.flatnonzero((z[:-1] <= mudline) & (z[1:] > mudline))
    split = crossing[-1] + 1 if len(crossing) else 0
    fig = _figure()
    ax = fig.add_subplot()
    ax.axhline(mudline, color="saddlebrown", lw=1.0, label=f"mudline (z = {mudline:g} m)")
    ax.plot(np.r_[tdp_h, horizontal[split:]], np.r_[tdp[2], z[split:]], "-o", ms=2.5,
            color="tab:blue", label="suspended")
    if split:
        below = "embedded" if model.soil is not None else "on the seabed"
        ax.plot(np.r_[horizontal[:split], tdp_h], np.r_[z[:split], tdp[2]], "-o", ms=2.5,
                color="tab:orange", label=below)
    ax.plot([tdp_h], [tdp[2]], "kx", ms=8, label=f"TDP ({tdp_h:.2f} m)")
    ax.set_xlabel("horizontal distance from the padeye [m]")
    ax.set_ylabel("z [m]")
    ax.set_title(f"{model.name or 'line'}: fairlead tension {result.fairlead_tension / 1e3:.1f} kN")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.savefig(path, dpi=150)


def plot_stiffness(xs: Sequence[float], results: Sequence[LineResult], path: str | Path) -> None:
    """Draw fairlead and anchor tension [kN] against the fairlead x [m] to ``path``.

    Parameters
    ----------
    xs : sequence of float  [m]  fairlead x of each solution.
    results : sequence of LineResult  from :func:`moorline.statics.stiffness_curve`.
    path : str or Path  image file; the format follows its suffix.
    """
    fig = _figure()
    ax = fig.add_subplot()
    ax.plot(xs, [r.fairlead_tension / 1e3 for r in results], "-o", ms=3, label="fairlead")
    ax.plot(xs, [r.anchor_tension / 1e3 for r in results], "-s", ms=3, label="anchor")
    ax.set_xlabel("fairlead x [m]")
    ax.set_ylabel("tension [kN]")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.savefig(path, dpi=150)


def plot_time_series(series, path: str | Path, title: str = "") -> None:
    """The paper's Fig. 14/15 panels against time: fairlead (top) tension, anchor tension,
    TDP tension and TDP x.

    Parameters
    ----------
    series : moorline.runs.TimeSeries
    path : str or Path  image file; the format follows its suffix.
    """
    fig = _figure()
    fig.set_size_inches(7.0, 8.0)
    t = series.column("time")
    panels = (("fairlead_tension", "top tension [kN]", 1e-3),
              ("anchor_tension", "anchor tension [kN]", 1e-3),
              ("tdp_tension", "TDP tension [kN]", 1e-3), ("tdp_x", "TDP x [m]", 1.0))
    axes = fig.subplots(len(panels), 1, sharex=True)
    for ax, (name, label, scale) in zip(axes, panels):
        ax.plot(t, series.column(name) * scale, lw=1.0)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    if title:
        axes[0].set_title(title)
    fig.savefig(path, dpi=150)
