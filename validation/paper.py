"""The paper-reproduction report: ``python validation/paper.py [--out build/validation]``.

Regenerates Tables 1, 3 and 4 and Figs. 13-15 of Xiong, Yang & Zhao (2016) with moorline,
overlays the paper's values (validation/xiong2016.py) and gives each deviation; states which
of the paper's results the model does not reproduce and why; and shows the soil option
``Soil.dynamic_bearing = "without-nc"`` beside the paper's stated model. Writes
``paper.md`` and its PNG figures into the output folder (about a minute on a laptop).
Everything in the page is computed when it runs; only the paper's numbers are fixed.
"""
from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))    # validation/ sits at the repository root, outside the package

from moorline import solve_static, stiffness_curve  # noqa: E402
from moorline.io.config import load_config  # noqa: E402
from moorline.motions import Surge  # noqa: E402
from moorline.runs import CaseResult, LoadCase, SolverOptions, run_case  # noqa: E402
from validation import xiong2016 as paper  # noqa: E402
from validation.inverse_catenary import embedded_profile  # noqa: E402

KN = 1e3
#: The variants shown: the paper's stated soil model and the option without N_c.
VARIANTS = {"paper": "paper's model", "without-nc": "dynamic bearing without N_c"}
#: Fig. 13's fairlead x range [m] (Case A has no static solution below 164.5 m).
FIG13_X = np.linspace(180.0, 212.0, 33)
#: The fairlead's extreme in the 6 m / 10 s surge [m].
PEAK_X = 206.0


def model(letter: str, bearing: str = "paper"):
    line = load_config(f"xiong2016-{letter}")
    if line.soil is not None and bearing != "paper":
        line = replace(line, soil=replace(line.soil, dynamic_bearing=bearing))
    return line


def pct(ours: float, theirs: float) -> str:
    return f"{(ours / theirs - 1) * 100:+.2f} %"


def table(header: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def style(ax, fontsize: int = 8, **labels) -> None:
    """Axis labels/title, a light grid and the legend."""
    ax.set(**labels)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=fontsize)


def save(fig, title: str, path: Path, plt) -> None:
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


# ---------------------------------------------------------------------------------- statics
def table1(out: Path, plt) -> str:
    rows, fig, axes = [], *plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for t_star, theta in paper.TABLE1_CASES:
        p20 = embedded_profile(t_star, theta, paper.TABLE1_ELEMENTS)
        p40 = embedded_profile(t_star, theta, 2 * paper.TABLE1_ELEMENTS)
        rows.append([t_star, f"{theta}°", f"{p20.t_star:.3f}", f"{p20.theta_deg:.2f}°",
                     f"{p20.deviation:.4f}", f"{p40.deviation:.4f}"])
        ax = axes[0 if t_star == 2 else 1]
        line, = ax.plot(p20.x_exact, -p20.z_star, lw=1.0, label=f"θ0 = {theta}° analytic")
        ax.plot(p20.x_model, -p20.z_star, "o", ms=3, color=line.get_color(),
                label=f"θ0 = {theta}° moorline")
    for ax, t_star in zip(axes, (2, 20)):
        style(ax, 7, title=f"T* = {t_star}", xlabel="x* = x / H")
    axes[0].set_ylabel("-z* = -(depth / H)")
    save(fig, "Table 1 / Figs. 5-6: embedded chain against the inverse catenary",
         out / "table1_profiles.png", plt)
    return "\n\n".join([
        "## Table 1: the embedded chain against the inverse catenary",
        "Neubecker & Randolph's weightless chain with a bearing growing linearly with depth "
        "(Eq. 32-33, re-derived in `validation/inverse_catenary.py`), padeye 10 m deep. The "
        "paper shows the six profiles (Figs. 5-6) and calls the agreement good; it gives no "
        "number, so the deviation is the largest |x*| error along the chain against the "
        "analytic curve.",
        table(["T*", "θ0", "model T*", "model θ0", "max dev. x*, 20 elements",
               "40 elements"], rows),
        "At θ0 = 1° the chain runs about 6 H nearly flat under the mudline and a small "
        "horizontal error per element accumulates: 20 elements, as in the paper, give about "
        "0.02, converging with the mesh.",
        "![Table 1 profiles](table1_profiles.png)"])


def table3() -> str:
    rows = []
    for x, values in paper.TABLE3.items():
        res = solve_static(model("D"), [x, 0.0, 0.0])
        ours = (abs(res.fairlead_force[0]) / KN, abs(res.fairlead_force[2]) / KN,
                res.fairlead_tension / KN)
        present, orca = values["present"], values["OrcaFlex"]
        for k, name in enumerate(("Fx", "Fz", "total")):
            rows.append([f"{x:g} m", name, f"{present[k]:.1f}", f"{orca[k]:.1f}",
                         f"{ours[k]:.1f}", pct(ours[k], present[k]), pct(ours[k], orca[k])])
    return "\n\n".join([
        "## Table 3: fairlead tension without soil",
        "Padeye on the seabed, fairlead 310 m above it (Case D's geometry). The paper's x = 200 "
        "m row lies about 1 % above its own Case D of Table 4 (same geometry) and above "
        "MoorPy; moorline lands with those.",
        table(["fairlead x", "force", "paper kN", "OrcaFlex kN", "moorline kN", "vs paper",
               "vs OrcaFlex"], rows)])


def table4() -> str:
    rows = []
    for letter, values in paper.TABLE4.items():
        res = solve_static(model(letter))
        ours = (abs(res.fairlead_force[0]), abs(res.fairlead_force[2]), res.fairlead_tension,
                abs(res.tdp_force[0]), abs(res.tdp_force[2]), res.tdp_tension)
        for name, theirs, mine in zip(paper.TABLE4_COLUMNS, values, ours):
            rows.append([letter, name, f"{theirs:.1f}", f"{mine / KN:.1f}",
                         pct(mine / KN, theirs)])
    return "\n\n".join([
        "## Table 4: the four configurations of Section 5",
        "Fairlead at (200, 0, 0) m. A: padeye 10 m below the mudline in clay; B: padeye on "
        "the mudline; C: padeye at A's touchdown point, only the suspended line; D: as A "
        "without the soil above the padeye. The soil option changes nothing here (statics). "
        "Case B's TDP Fz is the fairlead Fz less the line's whole wet weight, a difference of "
        "two numbers 14 times larger: its percentage magnifies the rounding of the paper.",
        table(["case", "force", "paper kN", "moorline kN", "deviation"], rows)])


def fig13(out: Path, plt) -> str:
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    rows = []
    for letter in "ABCD":
        curve = stiffness_curve(model(letter), FIG13_X)
        fair = np.array([r.fairlead_tension for r in curve]) / KN
        anchor = np.array([r.anchor_tension for r in curve]) / KN
        line, = axes[0].plot(FIG13_X, fair, label=f"Case {letter}")
        axes[1].plot(FIG13_X, anchor, color=line.get_color(), label=f"Case {letter}")
        axes[2].plot(FIG13_X, fair - anchor, color=line.get_color(), label=f"Case {letter}")
        axes[0].plot([200.0], [paper.TABLE4[letter][2]], "x", ms=9, color=line.get_color())
        at200 = fair[np.argmin(np.abs(FIG13_X - 200.0))]
        rows.append([letter, f"{paper.TABLE4[letter][2]:.1f}", f"{at200:.1f}",
                     pct(at200, paper.TABLE4[letter][2]), f"{fair[0]:.0f} .. {fair[-1]:.0f}"])
    for ax, title in zip(axes, ("(a) fairlead tension", "(b) anchor tension",
                                "(c) fairlead minus anchor tension")):
        style(ax, title=title, xlabel="fairlead x [m]", ylabel="kN")
    save(fig, "Fig. 13: stiffness curves (x: the paper's Table 4 at x = 200 m)",
         out / "fig13_stiffness.png", plt)
    return "\n\n".join([
        "## Fig. 13: stiffness curves",
        "The paper gives the curves as a figure only; the overlaid points are its Table 4 "
        "fairlead tensions at x = 200 m.",
        table(["case", "paper at 200 m kN", "moorline at 200 m kN", "deviation",
               f"moorline {FIG13_X[0]:g} .. {FIG13_X[-1]:g} m kN"], rows),
        "![Fig. 13](fig13_stiffness.png)"])


# --------------------------------------------------------------------------------- dynamics
@dataclass
class Surges:
    """The runs of one surge: case letter (and 'A without-nc') -> result."""

    amplitude: float
    period: float
    periods: int
    results: dict


def surges(amplitude: float, period: float, periods: int, output_dt: float) -> Surges:
    results: dict[str, CaseResult] = {}
    for key, letter, bearing in (("A", "A", "paper"), ("C", "C", "paper"), ("D", "D", "paper"),
                                 ("A without-nc", "A", "without-nc")):
        result = run_case(LoadCase(line=model(letter, bearing),
                                   motion=Surge(amplitude, period),
                                   duration=periods * period, output_dt=output_dt))
        if not result.ok:
            raise SystemExit(f"{key}: {result.failure}")
        results[key] = result
    return Surges(amplitude, period, periods, results)


def surge_figure(runs: Surges, out: Path, name: str, title: str, overlay, plt) -> None:
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    for key, result in runs.results.items():
        s = result.series
        t = s.column("time")
        dash = "--" if "without" in key else "-"
        axes[0].plot(t, s.column("fairlead_tension") / KN, dash, lw=1.0, label=key)
        axes[1].plot(t, s.column("anchor_tension") / KN, dash, lw=1.0, label=key)
        if key.startswith("A"):
            axes[2].plot(t, s.column("tdp_x"), dash, lw=1.0, label=f"Case {key}")
    overlay(axes)
    for ax, label in zip(axes, ("fairlead tension [kN]", "anchor tension [kN]",
                                "TDP x [m]")):
        style(ax, ylabel=label)
    axes[-1].set_xlabel("time [s]")
    save(fig, title, out / name, plt)


def fig14(out: Path, plt) -> tuple[str, dict]:
    a, T = paper.SLOW_SURGE
    runs = surges(a, T, 2, 0.25)
    rows = []
    for key, result in runs.results.items():
        peak = result.statistics["fairlead_tension"]["max"] / KN
        letter = key[0]
        rows.append([key, f"{paper.SLOW_PEAK[letter]:.1f}", f"{peak:.1f}",
                     pct(peak, paper.SLOW_PEAK[letter])])
    half = {key: 0.5 * (r.statistics["tdp_x"]["max"] - r.statistics["tdp_x"]["min"])
            for key, r in runs.results.items() if key.startswith("A")}
    s = runs.results["A"].series
    last = s.column("time") >= s.column("time")[-1] - T - 1e-9
    corr = float(np.corrcoef(s.column("fairlead_x")[last], s.column("tdp_x")[last])[0, 1])

    def overlay(axes):
        for letter, peak in paper.SLOW_PEAK.items():
            axes[0].axhline(peak, ls=":", lw=0.8, color="k")
        axes[0].text(0.01, 0.92, "dotted: the paper's peaks (A, C, D)",
                     transform=axes[0].transAxes, fontsize=8)
        mean = s.column("tdp_x")[last].mean()
        axes[2].axhspan(mean - paper.SLOW_TDP_AMPLITUDE, mean + paper.SLOW_TDP_AMPLITUDE,
                        color="0.85", zorder=0, label="paper: amplitude 5.65 m")

    surge_figure(runs, out, "fig14_slow_surge.png",
                 f"Fig. 14: surge a = {a:g} m, T = {T:g} s", overlay, plt)
    text = "\n\n".join([
        f"## Fig. 14: slow surge, a = {a:g} m, T = {T:g} s",
        "x(t) = 200 + r(t) a sin(2πt/T) with a one-period smooth ramp r, two periods; "
        "statistics over the last one (the paper drops a start-up transient).",
        table(["run", "paper peak kN", "moorline peak kN", "deviation"], rows),
        table(["run", "paper TDP amplitude m", "moorline half-range m", "deviation"],
              [[f"Case {k}", f"{paper.SLOW_TDP_AMPLITUDE:.2f}", f"{v:.2f}",
                pct(v, paper.SLOW_TDP_AMPLITUDE)] for k, v in half.items()]),
        f"Case A's TDP moves against the fairlead, as in the paper: correlation of TDP x with "
        f"fairlead x over the last period {corr:+.3f}.",
        "![Fig. 14](fig14_slow_surge.png)"])
    return text, {"half": half, "runs": runs}


def fig15(out: Path, plt) -> tuple[str, dict]:
    a, T = paper.WAVE_SURGE
    runs = surges(a, T, 4, 0.05)
    stats = {k: r.statistics for k, r in runs.results.items()}
    peak_a = stats["A"]["fairlead_tension"]["max"] / KN
    rel_rows = []
    for (load, stat), (pc, pd) in paper.WAVE_RELATIVE.items():
        base = stats["A"][load][stat]
        oc, od = (100 * (stats[c][load][stat] / base - 1) for c in "CD")
        rel_rows.append([f"{load} {stat}", f"{pc:+.1f} %", f"{oc:+.1f} %", f"{pd:+.1f} %",
                         f"{od:+.1f} %"])
    tdp_rows = [[f"Case {k}", f"{paper.WAVE_TDP_RANGE[0]:.1f} .. {paper.WAVE_TDP_RANGE[1]:.1f}",
                 f"{stats[k]['tdp_x']['min']:.2f} .. {stats[k]['tdp_x']['max']:.2f}",
                 f"{stats[k]['tdp_x']['min'] - paper.WAVE_TDP_RANGE[0]:+.2f} / "
                 f"{stats[k]['tdp_x']['max'] - paper.WAVE_TDP_RANGE[1]:+.2f} m"]
                for k in ("A", "A without-nc")]
    peak_rows = [[key, f"{stats[key]['fairlead_tension']['max'] / KN:.1f}"]
                 for key in runs.results]

    def overlay(axes):
        axes[0].axhline(paper.WAVE_PEAK_A, ls=":", lw=0.8, color="k")
        axes[0].text(0.01, 0.92, "dotted: the paper's Case A peak",
                     transform=axes[0].transAxes, fontsize=8)
        axes[2].axhspan(*paper.WAVE_TDP_RANGE, color="0.85", zorder=0,
                        label="paper: TDP x 6.7 .. 15.4 m")

    surge_figure(runs, out, "fig15_wave_surge.png",
                 f"Fig. 15: surge a = {a:g} m, T = {T:g} s", overlay, plt)
    text = "\n\n".join([
        f"## Fig. 15: wave-frequency surge, a = {a:g} m, T = {T:g} s",
        "One-period ramp, four periods, statistics over the last one.",
        f"Case A's peak fairlead tension: paper {paper.WAVE_PEAK_A:.1f} kN, moorline "
        f"{peak_a:.1f} kN ({pct(peak_a, paper.WAVE_PEAK_A)}).",
        table(["run", "moorline peak kN"], peak_rows),
        "Cases C and D relative to A:",
        table(["statistic", "paper C", "moorline C", "paper D", "moorline D"], rel_rows),
        "Case A's TDP x range:",
        table(["run", "paper m", "moorline m", "deviation (low / high end)"], tdp_rows),
        "![Fig. 15](fig15_wave_surge.png)"])
    return text, {"stats": stats, "runs": runs}


def peak_d_vs_a(rho_inf: float) -> float:
    """Case D's peak fairlead tension relative to A's at 6 m / 10 s [%] at ``rho_inf``."""
    a, T = paper.WAVE_SURGE
    peaks = [run_case(LoadCase(line=model(letter), motion=Surge(a, T), duration=4 * T,
                               solver=SolverOptions(rho_inf=rho_inf))
                      ).statistics["fairlead_tension"]["max"] for letter in "AD"]
    return 100 * (peaks[1] / peaks[0] - 1)


def not_reproduced(slow: dict, wave: dict) -> str:
    half = slow["half"]
    tdp = sorted(r.tdp_position[0] for r in stiffness_curve(model("A"), [188.0, 212.0]))
    stats = wave["stats"]
    damped, less = peak_d_vs_a(0.0), peak_d_vs_a(0.5)
    means = {load: [100 * (stats[c][load]["mean"] / stats["A"][load]["mean"] - 1) for c in "CD"]
             for load in ("fairlead_tension", "anchor_tension")}
    variant = wave["runs"].results["A without-nc"].series
    static = [100 * (solve_static(model("D"), [x, 0.0, 0.0]).fairlead_tension
                     / solve_static(model("A"), [x, 0.0, 0.0]).fairlead_tension - 1)
              for x in (200.0, PEAK_X)]
    t = variant.column("time")
    return "\n\n".join([
        "## What this model does not reproduce, and why",
        "Three of the paper's results are not reached with the paper's stated model; the test "
        "suite keeps each as an expected failure (strict xfail in tests/test_section52.py) "
        "with these numbers:",
        f"1. **Case A's TDP amplitude at 12 m / 100 s**: paper {paper.SLOW_TDP_AMPLITUDE} m, "
        f"moorline {half['A']:.2f} m. Even statically, moving the fairlead over the whole "
        f"surge (x = 188 .. 212 m) moves the TDP only between {tdp[0]:.2f} and {tdp[1]:.2f} m "
        f"(a half-range of {0.5 * (tdp[1] - tdp[0]):.2f} m), and the slow surge is nearly "
        "quasi-static, so no time step or mesh reaches 5.65 m with the bearing capacity "
        "E_n N_c D S_u resisting the chain's motion through the soil.",
        f"2. **The top of Case A's TDP range at 6 m / 10 s**: paper "
        f"{paper.WAVE_TDP_RANGE[1]} m, moorline {stats['A']['tdp_x']['max']:.2f} m (the low "
        f"end, {stats['A']['tdp_x']['min']:.2f} m against {paper.WAVE_TDP_RANGE[0]} m, is "
        "reproduced). Same cause: the embedded chain is held by a bearing capacity N_c = 7.6 "
        "times larger than the soil's strength alone.",
        f"3. **Case A's peak below D's at 6 m / 10 s**: C is above A as in the paper, but "
        f"D's peak differs from A's by {damped:+.2f} % (paper +2.8 %), and the integrator's "
        f"numerical damping does not change that ({less:+.2f} % with ρ∞ = 0.5 instead of the "
        f"default 0). Statically D is {static[0]:+.1f} % above A at x = 200 m (Table 4; "
        f"paper +2.6 %) but only {static[1]:+.1f} % at x = {PEAK_X:g} m, the fairlead's "
        "extreme: in moorline the difference closes as the line is stretched. Why the "
        "paper's D stays 2.8 % above A at the peak is open.",
        f"Not kept as tests, and not reproduced either: the paper's mean tensions of C and D "
        f"below A's at 6 m / 10 s (fairlead -4.6 % / -3.9 %, anchor -3.1 % / -3.7 %); "
        f"moorline has fairlead {means['fairlead_tension'][0]:+.1f} % / "
        f"{means['fairlead_tension'][1]:+.1f} % and anchor {means['anchor_tension'][0]:+.1f} % "
        f"/ {means['anchor_tension'][1]:+.1f} %. The statics of A, C and D differ by under "
        "3 % (Table 4) and their mean tensions follow them; we have no explanation for the "
        "paper's 4 % lower means.",
        f"**The soil option `dynamic_bearing = \"without-nc\"`** (the dynamic bearing at "
        f"E_n D S_u, without N_c; statics, so Tables 1, 3, 4 and Fig. 13, unchanged) gives a "
        f"TDP half-range of {half['A without-nc']:.2f} m at 12 m / 100 s and a TDP x of "
        f"{stats['A without-nc']['tdp_x']['min']:.2f} .. "
        f"{stats['A without-nc']['tdp_x']['max']:.2f} m at 6 m / 10 s, i.e. the paper's "
        "numbers 1 and 2, with the same peak tensions. The paper does not describe this "
        "variant; that it matches suggests, but does not show, that the paper's dynamics "
        "applied the bearing without N_c. The default stays the paper's stated model.",
        f"A side effect of the variant: the line starts from the static equilibrium, whose "
        f"bearing (with N_c) exceeds the variant's dynamic capacity, so in the first step the "
        f"soil gives way and Case A's TDP moves from {variant.column('tdp_x')[0]:.2f} m to "
        f"{variant.column('tdp_x')[np.searchsorted(t, 1.0)]:.2f} m at t = 1 s before the "
        "surge has built up (Fig. 15).",
    ])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "build" / "validation",
                        help="output folder (default build/validation)")
    args = parser.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    slow_text, slow = fig14(out, plt)
    wave_text, wave = fig15(out, plt)
    sections = [
        "# moorline against Xiong, Yang & Zhao (2016)",
        "L. Xiong, J. Yang, W. Zhao, *Dynamics of a taut mooring line accounting for the "
        "embedded anchor chains*, Ocean Engineering 121 (2016) 403-413. The paper's numbers "
        "are in `validation/xiong2016.py` (read as in `docs/reference.md`); everything else "
        "on this page was computed by `python validation/paper.py` with the bundled cases "
        "`xiong2016-A` .. `-D`. Deviations are moorline relative to the paper.",
        not_reproduced(slow, wave),
        table1(out, plt), table3(), table4(), fig13(out, plt), slow_text, wave_text,
        f"*Generated in {time.perf_counter() - start:.0f} s.*"]
    (out / "paper.md").write_text("\n\n".join(sections) + "\n", encoding="utf-8")
    print(f"wrote {out / 'paper.md'} and {len(list(out.glob('*.png')))} figures")
    return 0


if __name__ == "__main__":
    sys.exit(main())
