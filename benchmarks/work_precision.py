"""Work-precision of moorline (fixed and error-controlled steps) against MoorDyn.

Three decks that both tools run, each along one prescribed fairlead motion with a smooth
one-period ramp, both told the motion at every coupling step (0.05 s; moorline by the
cubic Hermite path, MoorDyn by its linear interpolation):

- the paper's line, Case D with axial damping ratio 0.5 (tests/data/xiong2016-D-zeta05.dat,
  Case A's line without the soil, which MoorDyn does not model), 6 m / 10 s surge;
- the three-chain catenary of tests/data (4 m / 14 s surge);
- the shallow slack chain of tests/data (60 m water, 300 m of chain), 5 m / 10 s heave.

For each run: the wall time of the time loop (initial conditions excluded), and the error of
the largest and smallest fairlead tension over the last period and of the whole fairlead
tension series (RMS over the coupling points, over the reference's RMS), each against the
tool's own dt -> 0 reference: moorline at fixed steps of the deck's reference step (0.625
ms on the catenary, whose trough moves by 0.02 % from there to 0.3125 ms; 0.156 ms for the
slack chain, whose snap peak moves by 4 % from 0.625 to 0.3125 ms and by 0.06 % from there
to 0.156 ms, but is itself a draw: runs perturbed by k * 1e-12 spread by about 1 % at
0.3125 ms (323.8 +- 3.0 kN over 4, benchmarks/snap_sensitivity.py), so its 1 % target
sits at the reference's own sensitivity; 0.078 ms for Case D, whose trough is 217.9,
221.2, 220.6, 219.3, 219.0 kN from 1.25 ms down, each deterministic: no spread over runs
perturbed by 1e-12), MoorDyn at dtM = 0.125 ms. Against its own reference so that the difference of
the two models (a few tenths of a percent, tests/test_moordyn.py) is not counted as error.
On the slack chain the two models differ by more: MoorDyn damps slack segments too, moorline
only taut ones (README "Modelling choices"), and the converged snap peaks are 416 and 325
kN. The deck keeps its damping all the same: with BA = 0 neither tool has a reference (the
snap peak of single runs is a draw from a spread of +-50 kN in both,
benchmarks/snap_sensitivity.py).

The summary line: for each tool the cheapest run whose extremes are within 1 % (max) and
3 % (min) of its reference, and the ratio of their wall times. A PNG of error against wall
time goes to build/work_precision.png (with matplotlib).

Run: python benchmarks/work_precision.py [--decks catenary,slack,caseD] [--no-moordyn]
(MoorDyn needs ``pip install moordyn``; a few minutes on one core).
"""
from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))    # validation/ sits at the repository root, outside the package

from moorline.io.moordyn import read_moordyn_deck  # noqa: E402
from moorline.motions import Surge  # noqa: E402
from moorline.runs import TimeSeries, run_case  # noqa: E402
from validation.crosscheck import moordyn_surge, surge_case  # noqa: E402

KN = 1e3
DATA = ROOT / "tests" / "data"
#: deck name -> (file, motion, periods, moorline's reference step [s])
DECKS = {
    "caseD": ("xiong2016-D-zeta05.dat", Surge(6.0, 10.0), 3, 0.000078125),
    "catenary": ("catenary-3chain.dat", Surge(4.0, 14.0), 3, 0.000625),
    "slack": ("slack-chain-60m.dat", Surge(5.0, 10.0, direction=(0.0, 0.0, 1.0)), 3,
              0.00015625),
}
COUPLING = 0.05
FIXED = (0.05, 0.02, 0.01, 0.005)
RTOLS = (1e-1, 1e-2, 1e-3)
DTMS = (0.004, 0.002, 0.001, 0.0005)
MOORDYN_REFERENCE = 0.000125
TARGETS = (0.01, 0.03)          # max, min


def measures(run: TimeSeries, period: float) -> tuple[float, float, np.ndarray]:
    """Max and min fairlead tension over the last period [N], and the tension series."""
    stats = run.last_period_stats(period)["fairlead_tension"]
    return stats["max"], stats["min"], np.asarray(run.column("fairlead_tension"))


def errors(run: TimeSeries, reference: TimeSeries, period: float) -> tuple[float, float, float]:
    """Relative errors of the max, the min and the series (RMS) against the reference."""
    mx, mn, series = measures(run, period)
    rmx, rmn, rseries = measures(reference, period)
    n = min(len(series), len(rseries))
    rms = float(np.sqrt(np.mean((series[:n] - rseries[:n]) ** 2)
                        / np.mean(rseries[:n] ** 2)))
    return abs(mx / rmx - 1), abs(mn / rmn - 1), rms


def moorline_run(deck, motion, duration, **solver) -> TimeSeries:
    return run_case(surge_case(deck, motion, duration, COUPLING, **solver)).series


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--decks", default=",".join(DECKS))
    parser.add_argument("--no-moordyn", action="store_true")
    args = parser.parse_args()
    points = {}
    folder = Path(tempfile.mkdtemp())      # MoorDyn writes its .out files beside the deck
    for name in args.decks.split(","):
        file, motion, periods, reference_dt = DECKS[name]
        path = Path(shutil.copy(DATA / file, folder))
        deck = read_moordyn_deck(path)
        duration = periods * motion.period
        runs = []
        reference = moorline_run(deck, motion, duration, dt_max=reference_dt)
        for dt in FIXED:
            runs.append(("moorline", f"fixed dt {dt:g} s", moorline_run(deck, motion, duration,
                                                                     dt_max=dt), reference))
        for rtol in RTOLS:
            runs.append(("moorline", f"adaptive rtol {rtol:g}",
                         moorline_run(deck, motion, duration, adaptive=True, rtol=rtol),
                         reference))
        md_reference = None
        if not args.no_moordyn:
            md_reference = moordyn_surge(path, deck, motion, duration, COUPLING,
                                         dtm=MOORDYN_REFERENCE)
            for dtm in DTMS:
                try:
                    run = moordyn_surge(path, deck, motion, duration, COUPLING, dtm=dtm)
                except RuntimeError:
                    continue            # beyond its stability limit (NaN)
                runs.append(("MoorDyn", f"dtM {dtm * 1e3:g} ms", run, md_reference))
        print(f"\n{name}: {file}, {type(motion).__name__} a = {motion.amplitude:g} m "
              f"along {motion.direction}, T = {motion.period:g} s, {duration:g} s, coupling "
              f"{COUPLING:g} s")
        rmx, rmn, _ = measures(reference, motion.period)
        print(f"  moorline reference (fixed {reference_dt * 1e3:g} ms): max "
              f"{rmx / KN:.1f} kN, min {rmn / KN:.1f} kN, wall {reference.wall_time:.2f} s")
        if md_reference is not None:
            mmx, mmn, _ = measures(md_reference, motion.period)
            print(f"  MoorDyn reference (dtM {MOORDYN_REFERENCE * 1e3:g} ms): max "
                  f"{mmx / KN:.1f} kN, min {mmn / KN:.1f} kN, wall {md_reference.wall_time:.2f} s")
        print(f"  {'tool':<9}{'run':<22}{'wall s':>8}{'max kN':>9}{'min kN':>9}"
              f"{'err max':>9}{'err min':>9}{'err rms':>9}")
        rows = []
        for tool, label, run, ref in runs:
            mx, mn, _ = measures(run, motion.period)
            e = errors(run, ref, motion.period)
            rows.append((tool, label, run.wall_time, e))
            print(f"  {tool:<9}{label:<22}{run.wall_time:8.2f}{mx / KN:9.1f}{mn / KN:9.1f}"
                  + "".join(f"{v * 100:8.2f}%" for v in e))
        best = {}
        for tool, label, wall, e in rows:
            if e[0] <= TARGETS[0] and e[1] <= TARGETS[1] and wall < best.get(tool, (0, 1e99))[1]:
                best[tool] = (label, wall)
        for tool, (label, wall) in best.items():
            print(f"  cheapest {tool} run within 1 % (max) and 3 % (min): {label}, {wall:.2f} s")
        if len(best) == 2:
            print(f"  wall time moorline / MoorDyn at that accuracy: "
                  f"{best['moorline'][1] / best['MoorDyn'][1]:.3f}")
        points[name] = rows
    shutil.rmtree(folder, ignore_errors=True)
    plot(points)


def plot(points: dict) -> None:
    """Error of the extremes against wall time, one panel per deck (build/…png)."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot")
        return
    fig, axes = plt.subplots(1, len(points), figsize=(5 * len(points), 4), squeeze=False)
    for ax, (name, rows) in zip(axes[0], points.items()):
        for tool, kind, marker in (("moorline", "fixed", "o"), ("moorline", "adaptive", "s"),
                                   ("MoorDyn", "dtM", "^")):
            sel = [r for r in rows if r[0] == tool and r[1].startswith(kind)]
            if not sel:
                continue
            wall = [r[2] for r in sel]
            worst = [max(r[3][0], r[3][1]) * 100 for r in sel]
            ax.loglog(wall, worst, marker=marker, label=f"{tool} {kind}")
        ax.set_title(name)
        ax.set_xlabel("wall time [s]")
        ax.set_ylabel("larger error of max / min tension [%]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    out = ROOT / "build" / "work_precision.png"
    out.parent.mkdir(exist_ok=True)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    print(f"\nplot: {out}")


if __name__ == "__main__":
    main()
