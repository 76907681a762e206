"""Whether a dt -> 0 reference exists for a run's extremes: ensembles of runs whose motion
amplitude differs by k * eps of itself (k = 0 .. n-1), at fixed steps.

A deterministic run has no spread at any eps. Where the spread at eps = 1e-14 (below the
rounding of the inputs) is of the order of the differences between step halvings, the
extremes of a single run have no dt -> 0 limit: the reference is a statement about the
ensemble (its mean and standard deviation). Measured so (README "Performance"):

- the paper's Case A (no structural damping, as the paper) at 6 m / 10 s: no spread at
  steps >= 1 ms, where the generalised-alpha scheme's numerical damping (rho_inf = 0)
  removes the axial modes of the 2 m embedded chain segments; a spread of the trough of
  several percent below, growing as dt shrinks;
- the same line with a structural damping ratio of 0.5 (MoorDyn's BA = -0.5 per section):
  no spread at 0.25 ms, the trough settled;
- the slack chain of tests/data without axial damping, in moorline and in MoorDyn;
- the slack chain as in tests/data (damping ratio 0.5, the work-precision deck): a spread
  of the snap peak of about 1 % at 0.3125 ms and a lower, wider one at 1 ms, and the
  error-controlled runs at rtol 1e-2 (a draw from the same kind of spread, not the peak).

Run: python benchmarks/snap_sensitivity.py [--only caseA,caseA-damped,slack0,slack]
[--n 8] [--eps 1e-14] [--no-moordyn]  (about 15 minutes on one core).
"""
from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))    # validation/ sits at the repository root, outside the package

from moorline.io.config import load_config  # noqa: E402
from moorline.io.moordyn import read_moordyn_deck  # noqa: E402
from moorline.motions import Surge  # noqa: E402
from moorline.runs import LoadCase, SolverOptions, run_case  # noqa: E402
from validation.crosscheck import moordyn_surge  # noqa: E402
from validation.damped_case import damped_case_a  # noqa: E402

KN = 1e3
DATA = ROOT / "tests" / "data"
#: name -> (fixed steps [s] to run)
STEPS = {"caseA": (0.001, 0.0005, 0.00025, 0.000125),
         "caseA-damped": (0.0005, 0.00025),
         "slack0": (0.000625, 0.0003125),
         "slack": (0.001, 0.0003125)}
#: relative tolerances of the error-controlled ensembles (the damped slack chain)
RTOLS = {"slack": (1e-2,)}
MOORDYN_STEPS = (0.0005, 0.00025)


def undamped_slack_deck(folder: Path) -> Path:
    """tests/data/slack-chain-60m.dat with BA = 0 (written to ``folder``)."""
    text = (DATA / "slack-chain-60m.dat").read_text()
    assert " -0.5 0.0 2.4" in text
    path = folder / "slack-chain-60m-ba0.dat"
    path.write_text(text.replace(" -0.5 0.0 2.4", " 0.0 0.0 2.4"))
    return path


def extremes(line, motion: Surge, periods: int, dt: float, path: str,
             rtol: float | None = None) -> tuple[float, float]:
    """Max and min fairlead tension of the last period, fixed steps ``dt`` [s] or (with
    ``rtol``) error-controlled ones."""
    solver = (SolverOptions(dt_max=dt, adaptive=False) if rtol is None
              else SolverOptions(adaptive=True, rtol=rtol))
    case = LoadCase(line=line, motion=motion, duration=periods * motion.period, output_dt=0.05,
                    solver=solver, fairlead_path=path)
    stats = run_case(case).statistics["fairlead_tension"]
    return stats["max"], stats["min"]


def report(label: str, values: list[tuple[float, float]]) -> None:
    mx, mn = (np.array(v) / KN for v in zip(*values))
    sd = (lambda a: a.std(ddof=1)) if len(mx) > 1 else (lambda a: 0.0)
    print(f"  {label:<28} max {mx.mean():8.1f} +- {sd(mx):5.1f} kN   min {mn.mean():7.1f} "
          f"+- {sd(mn):5.1f} kN   (range {mn.min():.1f}-{mn.max():.1f})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", default=",".join(STEPS))
    parser.add_argument("--n", type=int, default=8, help="members of each ensemble")
    parser.add_argument("--eps", type=float, default=1e-14)
    parser.add_argument("--no-moordyn", action="store_true")
    args = parser.parse_args()
    folder = Path(tempfile.mkdtemp())
    print(f"ensembles of {args.n} runs, amplitude (1 + k {args.eps:g}); fairlead tension "
          f"over the last period, sampled every 0.05 s; load {os.getloadavg()[0]:.1f}")
    for name in args.only.split(","):
        if name.startswith("caseA"):
            line = damped_case_a() if name == "caseA-damped" else load_config("xiong2016-A")
            periods, path = 3, "exact"
            motion = lambda f: Surge(6.0 * f, 10.0)   # noqa: E731
        else:
            deck_path = undamped_slack_deck(folder) if name == "slack0" else \
                DATA / "slack-chain-60m.dat"
            line, periods, path = read_moordyn_deck(deck_path).model, 3, "hermite"
            motion = lambda f: Surge(5.0 * f, 10.0, direction=(0.0, 0.0, 1.0))  # noqa: E731
        print(f"\n{name}:")
        for dt in STEPS[name]:
            values = [extremes(line, motion(1 + k * args.eps), periods, dt, path)
                      for k in range(args.n)]
            report(f"moorline fixed {dt * 1e3:g} ms", values)
        for rtol in RTOLS.get(name, ()):
            values = [extremes(line, motion(1 + k * args.eps), periods, 0.0, path, rtol)
                      for k in range(args.n)]
            report(f"moorline adaptive rtol {rtol:g}", values)
        if name == "slack0" and not args.no_moordyn:
            deck = read_moordyn_deck(deck_path)
            for dtm in MOORDYN_STEPS:
                values = []
                for k in range(args.n):
                    m = motion(1 + k * args.eps)
                    run = moordyn_surge(deck_path, deck, m, periods * m.period, 0.05, dtm=dtm)
                    s = run.last_period_stats(m.period)["fairlead_tension"]
                    values.append((s["max"], s["min"]))
                report(f"MoorDyn dtM {dtm * 1e3:g} ms", values)
    shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
