"""``moorline sweep report DIR``: a sweep's table (``DIR/results.csv``) as pictures and a
list of its worst cases.

The figure has one panel per tension extreme (max/min fairlead and anchor tension, kN)
against the first swept parameter that is a number, one curve per combination of the
others (parameters of one value in every case are left out); without a numeric parameter the cases are in table order. matplotlib is imported
only to draw (Agg, pyplot untouched, :func:`moorline.plots._figure`).
"""
from __future__ import annotations

import csv
from pathlib import Path

from .errors import ConfigError

#: The panels: (column, label).
PANELS = (("fairlead_tension_max", "max fairlead tension [kN]"),
          ("fairlead_tension_min", "min fairlead tension [kN]"),
          ("anchor_tension_max", "max anchor tension [kN]"),
          ("anchor_tension_min", "min anchor tension [kN]"))


def read_table(folder: str | Path) -> tuple[list[str], list[dict]]:
    """The swept parameters' names and the rows of ``folder/results.csv`` (numbers as
    floats, empty cells as None).

    Raises
    ------
    ConfigError  when the folder holds no sweep table.
    """
    path = Path(folder) / "results.csv"
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            rows = list(reader)
            header = reader.fieldnames or []
    except OSError:
        raise ConfigError("DIR", str(folder), "a sweep's output folder (with results.csv): "
                                              "run moorline sweep SPEC --out DIR first") \
            from None
    if "case_id" not in header or "status" not in header:
        raise ConfigError("DIR", str(folder), "results.csv is not a sweep table")
    names = header[header.index("case_id") + 1:header.index("status")]
    return names, [{k: _number(v) for k, v in row.items()} for row in rows]


def _number(text: str):
    if text == "":
        return None
    try:
        return float(text)
    except ValueError:
        return text


def worst_cases(rows: list[dict], count: int = 5) -> list[dict]:
    """The ``count`` finished cases of the largest fairlead tension, largest first."""
    ok = [r for r in rows if r["status"] == "ok" and r["fairlead_tension_max"] is not None]
    return sorted(ok, key=lambda r: -r["fairlead_tension_max"])[:count]


def plot_extremes(names: list[str], rows: list[dict], path: str | Path) -> None:
    """Draw the tension extremes against the swept parameters (see the module docstring)."""
    from .plots import _figure

    ok = [r for r in rows if r["status"] == "ok"]
    swept = [n for n in names if len({r[n] for r in ok}) > 1]     # constants: no curves
    numeric = [n for n in swept if all(isinstance(r[n], float) for r in ok)]
    x_name = numeric[0] if numeric else None
    others = [n for n in swept if n != x_name]
    curves: dict[tuple, list[tuple[float, dict]]] = {}
    for index, row in enumerate(ok):
        key = tuple(row[n] for n in others)
        curves.setdefault(key, []).append((row[x_name] if x_name else index, row))
    fig = _figure()
    fig.set_size_inches(9.0, 7.0)
    axes = fig.subplots(2, 2, sharex=True).ravel()
    for ax, (column, label) in zip(axes, PANELS):
        for key, points in curves.items():
            points.sort(key=lambda p: p[0])
            tag = ", ".join(f"{n} = {v:g}" if isinstance(v, float) else f"{n} = {v}"
                            for n, v in zip(others, key))
            ax.plot([p[0] for p in points], [p[1][column] / 1e3 for p in points], "-o",
                    ms=3, lw=1.0, label=tag or None)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    for ax in axes[2:]:
        ax.set_xlabel(x_name or "case (table order)")
    if others and len(curves) <= 12:
        axes[0].legend(fontsize=7)
    fig.savefig(path, dpi=120)


def main(folder: str, plot: str | None = None, count: int = 5) -> int:
    """Print the worst cases and the failures, draw ``DIR/report.png`` (or ``plot``)."""
    names, rows = read_table(folder)
    failed = [r for r in rows if r["status"] != "ok"]
    print(f"{len(rows)} cases, {len(failed)} failed; worst by max fairlead tension:")
    for row in worst_cases(rows, count):
        use = row.get("utilisation_max")
        print(f"  {row['case_id']}  {row['fairlead_tension_max'] / 1e3:10.1f} kN"
              + (f"  utilisation {use:.3f}" if use is not None else "") + "  "
              + ", ".join(f"{n} = {row[n]}" for n in names))
    for row in failed:
        print(f"  failed {row['case_id']}: {row['error']}: {row['message']}")
    path = Path(plot) if plot else Path(folder) / "report.png"
    if any(r["status"] == "ok" for r in rows):
        plot_extremes(names, rows, path)
        print(f"figure: {path}")
    return 0
