"""Mutation check: would the test suite notice a wrong physics?

Each mutation below is a small source edit (search and replace on one or more files) that
makes one piece of the physics wrong in a way a real bug could, applied consistently to
the force and its Jacobian, so that the solvers still converge and only a comparison with
an independent reference can tell. For each mutation this script copies the repository (the
files git tracks or would track) to a temporary folder, applies the edit there, runs the
fast loop (``pytest -m "not slow"``) and, if no reference test failed, the slow reference
tests (``-m "slow and validation"``), and prints one line: the reference tests (marked
``validation``: the paper, an analytic solution, a hand computation, a peer tool) that
failed, and how many other tests failed beside them. A mutation counts as caught only when
a reference test fails. The last line is ``caught K/N``. The copy runs on the numpy
reference backend (:data:`HARNESS`).

A mutation whose target text is no longer in its file is an error, not a skip: the source
moved, and the mutation must be rewritten to follow it.

Usage::

    python validation/mutations.py              # every mutation (10-15 minutes here)
    python validation/mutations.py --list
    python validation/mutations.py --only soil-friction-sign added-mass-removed

Exit status 0 when every mutation is caught, 1 otherwise.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: Written into the copy: a pytest plugin that records the failed tests, whether each is a
#: reference test, and which moorline the run imported.
PLUGIN = '''
import json, os
import pytest

_failed = {}


def pytest_runtest_logreport(report):
    if report.failed:
        _failed[report.nodeid] = "validation" in report.keywords


def pytest_collectreport(report):
    if report.failed:
        _failed["collection error: " + str(report.nodeid)] = False


def pytest_sessionfinish(session):
    import moorline
    with open(os.environ["MUTATION_REPORT"], "w") as out:
        json.dump({"failed": _failed, "moorline": moorline.__file__}, out)
'''


class MutationError(Exception):
    """A mutation that cannot be applied (its target text moved)."""


@dataclass(frozen=True)
class Edit:
    """Replace ``old`` by ``new`` in ``path``, which must hold ``old`` exactly ``count``
    times."""

    path: str
    old: str
    new: str
    count: int = 1


@dataclass(frozen=True)
class Mutation:
    """A named physics change; ``reference`` says which reference is meant to catch it."""

    name: str
    what: str
    edits: tuple[Edit, ...]
    reference: str


MUTATIONS = (
    Mutation("added-mass-removed", "no added mass (Eq. 7) on the nodes",
             (Edit("moorline/forces/morison.py",
                   "    half_vol = 0.5 * rho * np.pi * mesh.diameter**2 / 4.0 * mesh.length * wet\n",
                   "    half_vol = 0.0 * rho * np.pi * mesh.diameter**2 / 4.0 * mesh.length * wet\n"),),
             "taut string's frequency with added mass; Eq. 7 by hand"),
    Mutation("tdp-farthest-crossing", "TDP taken at the mudline crossing farthest from the "
             "fairlead",
             (Edit("moorline/results.py", "    for j in range(len(zs) - 2, -1, -1):\n",
                   "    for j in range(len(zs) - 1):\n"),
              Edit("moorline/kernels/derived.py", "    for i in range(n - 2, -1, -1):\n",
                   "    for i in range(n - 1):\n")),
             "touchdown of a profile with several crossings, by hand"),
    Mutation("soil-friction-sign", "static soil friction toward the fairlead instead of the "
             "padeye (force and stiffness)",
             (Edit("moorline/forces/soil.py",
                   "    segment_force = -friction[:, None] * tau + bearing[:, None] * n\n"
                   "    dtau_db = geom.projector / geom.length[:, None, None]\n"
                   "    d_dir = (-friction[:, None, None] * dtau_db\n",
                   "    segment_force = friction[:, None] * tau + bearing[:, None] * n\n"
                   "    dtau_db = geom.projector / geom.length[:, None, None]\n"
                   "    d_dir = (friction[:, None, None] * dtau_db\n"),
              Edit("moorline/forces/soil.py",
                   "    d_strength = -(a * df_dcap)[:, None] * tau + b[:, None] * n\n"
                   "    d_tension = -df_dt[:, None] * tau\n",
                   "    d_strength = (a * df_dcap)[:, None] * tau + b[:, None] * n\n"
                   "    d_tension = df_dt[:, None] * tau\n")),
             "Neubecker & Randolph with friction; Case A's anchor from the paper's TDP; "
             "global equilibrium"),
    Mutation("soil-friction-quarter", "soil friction capacity x 0.25 (statics and dynamics)",
             (Edit("moorline/forces/soil.py",
                   "    a = soil.e_tangential * mesh.diameter\n",
                   "    a = 0.25 * soil.e_tangential * mesh.diameter\n"),
              Edit("moorline/forces/soil.py",
                   "    friction = soil.e_tangential * mesh.diameter * emb.strength\n",
                   "    friction = 0.25 * soil.e_tangential * mesh.diameter * emb.strength\n")),
             "Neubecker & Randolph with friction; Case A's anchor from the paper's TDP"),
    Mutation("soil-bearing-factor", "bearing capacity without N_c (statics and dynamics)",
             (Edit("moorline/forces/soil.py",
                   "    b = soil.e_normal * soil.nc * mesh.diameter\n",
                   "    b = soil.e_normal * mesh.diameter\n"),
              Edit("moorline/forces/soil.py",
                   "    bearing = soil.e_normal * soil.dynamic_bearing_factor * mesh.diameter"
                   " * emb.strength\n",
                   "    bearing = soil.e_normal * mesh.diameter * emb.strength\n")),
             "Table 1 (inverse catenary); Neubecker & Randolph; global equilibrium"),
    Mutation("normal-drag-half", "normal drag coefficient halved (force and damping)",
             (Edit("moorline/forces/morison.py",
                   "    cn, ct = q * mesh.cdn, q * mesh.cdt\n",
                   "    cn, ct = 0.5 * q * mesh.cdn, q * mesh.cdt\n"),),
             "side current balanced by Eq. 5's drag; MoorDyn surge"),
    Mutation("seabed-stiffness-tenth", "seabed contact stiffness x 0.1",
             (Edit("moorline/forces/seabed.py",
                   "    stiffness = np.where(contact, seabed.stiffness * area, 0.0)\n",
                   "    stiffness = np.where(contact, 0.1 * seabed.stiffness * area, 0.0)\n"),),
             "global equilibrium (seabed reaction k D L p)"),
    Mutation("axial-stiffness-half", "axial stiffness EA halved in the mesh",
             (Edit("moorline/mesh.py",
                   "rows.append((length, sec.axial_stiffness,",
                   "rows.append((length, 0.5 * sec.axial_stiffness,"),),
             "Tables 3 and 4; MoorDyn statics; elastic catenary"),
    Mutation("fluid-density-1000", "Morison loads with rho = 1000 kg/m^3 instead of the "
             "configured density",
             (Edit("moorline/forces/assembly.py", "env.water_density", "1000.0", count=3),
              Edit("moorline/forces/assembly.py", "model.environment.water_density", "1000.0")),
             "taut string's frequency with added mass; MoorDyn surge"),
    Mutation("tension-pushes", "segments shorter than their length push (no tension-only "
             "rule), force and stiffness",
             (Edit("moorline/forces/tension.py",
                   "    tension = mesh.axial_stiffness * np.maximum(strain, 0.0)\n",
                   "    tension = mesh.axial_stiffness * strain\n"),
              Edit("moorline/forces/tension.py",
                   "    taut = geom.length > mesh.length\n",
                   "    taut = geom.length > 0.0\n"),
              Edit("moorline/forces/tension.py",
                   "    active = (strain > 0.0) & (tension > 0.0)\n",
                   "    active = np.ones_like(strain, dtype=bool)\n")),
             "tension law by hand (REFERENCE.md 1)"),
    Mutation("fmu-path-chord", "FMU input path first order: the end point and velocity of "
             "each step from the last two inputs (chord) instead of the last three",
             (Edit("moorline/fmu/timing.py", "HISTORY = 3\n", "HISTORY = 2\n"),),
             "FMU timing against the exact motion; quadratic exactness"),
    Mutation("fmu-input-one-step-late", "standard FMU timing aims each step at the inputs' "
             "value at its start instead of its end (the line one step behind the master)",
             (Edit("moorline/fmu/timing.py",
                   "            target, end_velocity = _lagrange_floats(*_times_and_points("
                   "entries), t1)\n",
                   "            target, end_velocity = _lagrange_floats(*_times_and_points("
                   "entries), t0)\n"),),
             "FMU timing against the exact motion"),
)


#: Applied to every copy: the compiled kernels (moorline.kernels) duplicate the force code of
#: the numpy reference that the mutations edit, so every backend request runs on numpy.
HARNESS = (Edit("moorline/kernels/__init__.py", "    if backend not in BACKENDS:\n",
                "    return \"numpy\"          # mutation check: the numpy reference only\n"
                "    if backend not in BACKENDS:\n"),)


def repository_files(root: Path) -> list[str]:
    """The files git tracks or would track (not ignored), relative to ``root``."""
    out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                         cwd=root, check=True, capture_output=True).stdout
    return [p for p in out.decode().split("\0") if p and (root / p).is_file()]


def copy_repository(root: Path, dest: Path) -> None:
    for rel in repository_files(root):
        target = dest / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(root / rel, target)


def apply(edits: tuple[Edit, ...], copy: Path) -> None:
    """Apply ``edits`` in ``copy``; MutationError if a target moved."""
    for edit in edits:
        path = copy / edit.path
        if not path.is_file():
            raise MutationError(f"{edit.path} does not exist")
        text = path.read_text(encoding="utf-8")
        found = text.count(edit.old)
        if found != edit.count:
            raise MutationError(f"{edit.path}: target text found {found} times, expected "
                                f"{edit.count}: {edit.old.strip()[:70]!r}")
        path.write_text(text.replace(edit.old, edit.new), encoding="utf-8")


def run_tests(copy: Path, marker: str, timeout: float) -> dict:
    """Run ``pytest -m marker`` in ``copy`` (importing the copy's moorline)."""
    report = copy / "mutation-report.json"
    report.unlink(missing_ok=True)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(copy), str(copy / "validation")]),
               MUTATION_REPORT=str(report), PYTHONDONTWRITEBYTECODE="1")
    env.pop("CI", None)
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p",
           "_mutation_plugin", "-m", marker, "--continue-on-collection-errors"]
    try:
        subprocess.run(cmd, cwd=copy, env=env, capture_output=True, text=True,
                       timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"failed": {f"timed out after {timeout:.0f} s": False}, "moorline": ""}
    if not report.is_file():
        return {"failed": {"pytest wrote no report": False}, "moorline": ""}
    result = json.loads(report.read_text())
    if not Path(result["moorline"]).resolve().is_relative_to(copy.resolve()):
        raise RuntimeError(f"the tests imported {result['moorline']}, not the mutated copy")
    return result


def check(mutation: Mutation, *, fast_only: bool = False, timeout: float = 900.0) -> dict:
    """Apply ``mutation`` to a fresh copy and run the tests; returns what failed."""
    with tempfile.TemporaryDirectory(prefix="moorline-mutation-") as tmp:
        copy = Path(tmp) / "repo"
        copy_repository(ROOT, copy)
        (copy / "validation").mkdir(exist_ok=True)
        (copy / "validation" / "_mutation_plugin.py").write_text(PLUGIN)
        apply(HARNESS + mutation.edits, copy)
        failed: dict = {}
        for marker in ("not slow", "slow and validation"):
            failed.update(run_tests(copy, marker, timeout)["failed"])
            if any(failed.values()) or fast_only:
                break
        return failed


def grouped(nodeids: list[str]) -> str:
    """``file::test`` names, parametrisations counted: ``test_x.py::test_y [3 cases]``."""
    counts: dict[str, int] = {}
    for nodeid in nodeids:
        name = nodeid.split("[")[0].removeprefix("tests/")
        counts[name] = counts.get(name, 0) + 1
    return ", ".join(name + (f" [{n} cases]" if n > 1 else "") for name, n in counts.items())


def summary(mutation: Mutation, failed: dict) -> tuple[bool, str]:
    references = sorted(nodeid for nodeid, ref in failed.items() if ref)
    others = len(failed) - len(references)
    if references:
        return True, f"caught by {grouped(references)}" + (
            f" (+{others} other tests)" if others else "")
    if failed:
        return False, (f"NOT CAUGHT by a reference test ({others} other tests failed: "
                       f"{grouped(sorted(failed))})")
    return False, "NOT CAUGHT (every test passed)"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--list", action="store_true", help="list the mutations and exit")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="run only these mutations")
    parser.add_argument("--fast-only", action="store_true",
                        help='run only the fast loop (pytest -m "not slow")')
    args = parser.parse_args(argv)
    chosen = MUTATIONS
    if args.only:
        unknown = set(args.only) - {m.name for m in MUTATIONS}
        if unknown:
            parser.error(f"unknown mutation(s) {sorted(unknown)}; see --list")
        chosen = tuple(m for m in MUTATIONS if m.name in args.only)
    width = max(len(m.name) for m in chosen)
    if args.list:
        for m in chosen:
            print(f"{m.name:{width}s}  {m.what}; meant to be caught by: {m.reference}")
        return 0
    caught = 0
    for m in chosen:
        start = time.perf_counter()
        try:
            ok, line = summary(m, check(m, fast_only=args.fast_only))
        except MutationError as exc:
            ok, line = False, f"ERROR: cannot apply: {exc}"
        caught += ok
        print(f"{m.name:{width}s}  {line}  [{time.perf_counter() - start:.0f} s]", flush=True)
    print(f"caught {caught}/{len(chosen)}")
    return 0 if caught == len(chosen) else 1


if __name__ == "__main__":
    sys.exit(main())
