"""moorline against MoorDyn on one deck and one prescribed surge: speed and peak tension.

Both tools read the same MoorDyn file and follow the same fairlead motion
``x = x0 + r(t) a sin(2 pi t / T)`` (one-period smooth ramp, then ``periods - 1`` more), with
the same coupling step. MoorDyn runs at dtM = 16, 8, 4, ... ms (``--coarsest``) down to ``--finest``; its
converged peak is the finest run's. The table gives, for each run, the wall-clock time
(initial conditions excluded), the real-time factor (simulated / wall seconds), and the
peak and mean fairlead tension over the last period. MoorDyn's "default" is its own dtM
when the deck gives none (CFL 0.5), run on a copy of the deck without its dtM row.

With ``--refine K`` both tools run the deck with every segment K times shorter, rewritten
by moorline's writer with the deck's OPTIONS; the axial damping keeps the deck's damping
ratio (MoorDyn's negative BA, ``c = zeta L sqrt(EA m)`` per segment), as MoorDyn itself
does when NumSegs is raised.

Run: python benchmarks/vs_moordyn.py [DECK] [--amplitude 6 --period 10 --refine 4 ...]
(needs ``pip install moordyn``; default deck: tests/data/xiong2016-D-zeta05.dat)
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))    # validation/ sits at the repository root, outside the package

from moorline import solve_static  # noqa: E402
from moorline.dynamics.simulator import DEFAULT_DT_MAX  # noqa: E402
from moorline.io.moordyn import MoorDynDeck, read_moordyn_deck, write_moordyn  # noqa: E402
from moorline.mesh import discretise, refined  # noqa: E402
from moorline.motions import Surge  # noqa: E402
from moorline.runs import TimeSeries, run_case  # noqa: E402
from validation.crosscheck import moordyn_surge, surge_case  # noqa: E402
KN = 1e3
#: moorline runs per deck (the fastest counts).
REPEATS = 5


def moordyn_or_none(path: Path, deck: MoorDynDeck, motion: Surge, args,
                    dtm: float | None) -> TimeSeries | None:
    """A MoorDyn run, None when it fails (NaN: dtM beyond its stability limit)."""
    try:
        return moordyn_surge(path, deck, motion, args.periods * args.period, args.dt, dtm=dtm)
    except RuntimeError:
        return None


def without_dtm(path: Path, folder: Path) -> Path:
    """A copy of the deck without its dtM row (MoorDyn then picks dtM from its CFL 0.5)."""
    copy = folder / f"{path.stem}-default.dat"
    text = path.read_text(encoding="utf-8")
    copy.write_text(re.sub(r"(?im)^\s*\S+\s+dtM\b.*\n", "", text), encoding="utf-8")
    return copy


def deck_options(path: Path) -> dict[str, str]:
    """The OPTIONS rows ``value name`` of a deck, by name."""
    section, options = "", {}
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.lstrip().startswith("---"):
            section = line.upper()
        elif "OPTIONS" in section and len(line.split()) >= 2:
            value, name = line.split()[:2]
            options[name] = value
    return options


def refined_deck(path: Path, factor: int, folder: Path) -> Path:
    """``path`` with every segment ``factor`` times shorter, at the same damping ratio."""
    model = refined(read_moordyn_deck(path).model, factor, keep_damping_ratio=True)
    options = {k: v for k, v in deck_options(path).items() if k.lower() != "dtm"}
    out = folder / f"{path.stem}-x{factor}.dat"
    write_moordyn(model, out, positions=solve_static(model).positions, options=options)
    return out


def last_period(run: TimeSeries, period: float) -> tuple[float, float]:
    """Max and mean fairlead tension over the last period [N]."""
    stats = run.last_period_stats(period)["fairlead_tension"]
    return stats["max"], stats["mean"]


def row(label: str, run: TimeSeries | None, period: float, reference: float | None) -> str:
    if run is None:
        return f"{label:<34}{'failed (NaN)':>12}"
    peak, mean = last_period(run, period)
    off = f"{(peak / reference - 1) * 100:+8.2f}%" if reference else ""
    return (f"{label:<34}{run.wall_time:10.2f} s{run.real_time_factor:10.1f}"
            f"{peak / KN:12.1f}{mean / KN:12.1f}{off}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("deck", nargs="?", default=ROOT / "tests/data/xiong2016-D-zeta05.dat",
                        type=Path)
    parser.add_argument("--amplitude", type=float, default=6.0, help="[m]")
    parser.add_argument("--period", type=float, default=10.0, help="[s]")
    parser.add_argument("--periods", type=int, default=3, help="periods, ramp included")
    parser.add_argument("--dt", type=float, default=0.1, help="coupling step [s]")
    parser.add_argument("--dt-max", type=float, default=DEFAULT_DT_MAX,
                        help="moorline dt_max [s] (default: the solver's)")
    parser.add_argument("--finest", type=float, default=1.25e-4, help="finest dtM [s]")
    parser.add_argument("--coarsest", type=float, default=0.016,
                        help="coarsest dtM tried [s] (halved down to --finest)")
    parser.add_argument("--refine", type=int, default=1,
                        help="divide every segment length by this (default 1: the deck)")
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        path = Path(shutil.copy(args.deck, folder))
        if args.refine > 1:
            path = refined_deck(path, args.refine, folder)
        deck = read_moordyn_deck(path)
        motion = Surge(args.amplitude, args.period)
        dtms = [args.coarsest]
        while dtms[-1] / 2 >= args.finest * (1 - 1e-9):
            dtms.append(dtms[-1] / 2)
        runs = {dtm: moordyn_or_none(path, deck, motion, args, dtm) for dtm in dtms}
        default_path = without_dtm(path, folder)
        default = moordyn_or_none(default_path, read_moordyn_deck(default_path), motion, args,
                                  None)
        case = surge_case(deck, motion, args.periods * args.period, args.dt,
                          dt_max=args.dt_max)
        # moorline's run lasts tens of ms: the best of REPEATS (a shared machine only
        # ever makes a run slower); MoorDyn's take seconds
        best = max((run_case(case) for _ in range(REPEATS)),
                   key=lambda result: result.series.real_time_factor)
        ours = best.series

    converged = last_period(runs[dtms[-1]], args.period)[0]
    coarsest = next(dtm for dtm in dtms if runs[dtm] is not None
                    and abs(last_period(runs[dtm], args.period)[0] / converged - 1) <= 0.005)
    print(f"{args.deck.name} x{args.refine} ({discretise(deck.model).n_segments} segments): "
          f"surge a = {args.amplitude:g} m, T = {args.period:g} s, "
          f"{args.periods} periods, coupling step {args.dt:g} s")
    print(f"{'run':<34}{'wall':>12}{'RTF':>10}{'peak kN':>12}{'mean kN':>12}{'vs conv.':>9}")
    for dtm in dtms:
        mark = "  <- coarsest within 0.5%" if dtm == coarsest else ""
        print(row(f"MoorDyn dtM {dtm * 1e3:g} ms", runs[dtm], args.period, converged) + mark)
    print(row("MoorDyn default dtM (CFL 0.5)", default, args.period, converged))
    print(row(f"moorline dt_max {args.dt_max:g} s", ours, args.period, converged))
    ratio = ours.real_time_factor / runs[coarsest].real_time_factor
    print(f"real-time factor moorline / MoorDyn at dtM {coarsest * 1e3:g} ms: {ratio:.2f}")
    print(f"moorline: {best.solver}; load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
