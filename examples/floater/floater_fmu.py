"""Floater.fmu: a rigid floating body (6 DOF, small angles) for coupled studies with
MooringSystem.fmu, and the same body as a plain Python model.

Equations of motion about the reference point (global axes, small angles)::

    (M + A) q'' + B1 q' + B2 |q'| q' + C q = F_0 + F_ext(t) + F_exc(t)

- ``M``: the rigid-body mass matrix of the listed point masses and inertias about the
  reference point (with the ``m z_G`` surge-pitch and sway-roll couplings);
- ``A``: constant (low-frequency) added mass, diagonal;
- ``B1``, ``B2``: linear and quadratic damping, diagonal;
- ``C``: hydrostatic restoring, ``C33`` and ``C44``, ``C55`` as given (without gravity) plus
  the gravity term ``-sum m g z_G`` in roll and pitch;
- ``F_0 = (0, 0, rho g V - sum m g, 0, 0, 0)``: buoyancy less weight at the neutral pose
  (what the mooring's vertical pull balances);
- ``F_ext``: the inputs, force and moment about the reference point (the mooring's);
- ``F_exc``: optional wave excitation, a table of components ``[omega, amplitude x 6,
  phase x 6]`` (``[excitation] components``; a regular wave is one row), or a JONSWAP sea
  (``[excitation.jonswap]``: ``hs``, ``tp``, optional ``gamma`` and ``seed``, ``n``
  components, and the force transfer table ``transfer`` of rows ``[omega, |X| x 6 (per m
  of wave amplitude), phase x 6]``), sampled into such components by
  :func:`jonswap_components`.

Each communication step integrates with classical RK4 in substeps of at most ``dt_max``,
the input force linear between its values at the step's ends (the adapter's input path).
The parameters come from a TOML file (``oc4.toml``, the OC4 semi). The FMU is built by
``python examples/floater/build.py``; this file is its slave module and is also imported
by path by the coupled study, so the FMU and the in-process model are one implementation.
"""
from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np

from pythonfmu import Fmi2Slave

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

POSE = ("x", "y", "z", "roll", "pitch", "yaw")
UNITS = ("m", "m", "m", "rad", "rad", "rad")
LOADS = ("force_x", "force_y", "force_z", "moment_x", "moment_y", "moment_z")


def _skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


class FloaterModel:
    """The parameters of a floater (see the module), read from a TOML mapping.

    Attributes
    ----------
    mass : (6, 6)  rigid-body mass matrix about the reference point [kg, kg m, kg m^2].
    added_mass, linear, quadratic, restoring : (6, 6)  A, B1, B2, C.
    preload : (6,)  F_0 [N].
    excitation : (k, 13)  rows [omega, amplitude x 6, phase x 6] or empty.
    """

    def __init__(self, data: dict, name: str = ""):
        g = float(data.get("gravity", 9.80665))
        rho = float(data.get("water_density", 1025.0))
        masses = data["masses"]
        total = sum(float(m["mass"]) for m in masses)
        z_g = sum(float(m["mass"]) * float(m["z"]) for m in masses) / total
        mass = np.zeros((6, 6))
        mass[:3, :3] = total * np.eye(3)
        for m in masses:
            r = np.array([0.0, 0.0, float(m["z"])])
            own = np.diag(m.get("inertia", [0.0, 0.0, 0.0])).astype(float)
            mass[3:, 3:] += own + float(m["mass"]) * (r @ r * np.eye(3) - np.outer(r, r))
        coupling = total * _skew(np.array([0.0, 0.0, z_g]))
        mass[:3, 3:] = -coupling
        mass[3:, :3] = coupling
        hydro = data["hydrostatics"]
        restoring = np.zeros((6, 6))
        restoring[2, 2] = float(hydro["c33"])
        restoring[3, 3] = float(hydro["c44"]) - total * g * z_g
        restoring[4, 4] = float(hydro["c55"]) - total * g * z_g
        self.name = str(data.get("name", name))
        self.total_mass, self.z_g = total, z_g
        self.mass = mass
        self.added_mass = np.diag(np.asarray(data["added_mass"]["diagonal"], float))
        damping = data.get("damping", {})
        self.linear = np.diag(np.asarray(damping.get("linear", [0.0] * 6), float))
        self.quadratic = np.diag(np.asarray(damping.get("quadratic", [0.0] * 6), float))
        self.restoring = restoring
        self.preload = np.array([0.0, 0.0, rho * g * float(hydro["displaced_volume"])
                                 - total * g, 0.0, 0.0, 0.0])
        excitation = data.get("excitation", {})
        rows = excitation.get("components", [])
        if "jonswap" in excitation:
            sea = excitation["jonswap"]
            rows = jonswap_components(float(sea["hs"]), float(sea["tp"]),
                                      np.asarray(sea["transfer"], float),
                                      gamma=sea.get("gamma"), n=int(sea.get("n", 200)),
                                      seed=int(sea.get("seed", 1)))
        self.excitation = np.asarray(rows, float).reshape(-1, 13)
        self.inverse_inertia = np.linalg.inv(self.mass + self.added_mass)

    @classmethod
    def load(cls, path) -> "FloaterModel":
        path = Path(path)
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
            return cls(data, path.stem)
        except (OSError, KeyError, TypeError, ValueError, tomllib.TOMLDecodeError) as exc:
            raise ValueError(f"floater config {path}: {type(exc).__name__}: {exc}") from None

    def natural_period(self, dof: int, extra_stiffness: float = 0.0) -> float:
        """``2 pi sqrt((M + A)_kk / (C_kk + extra))`` [s] of one DOF alone."""
        inertia = self.mass[dof, dof] + self.added_mass[dof, dof]
        return 2 * math.pi * math.sqrt(inertia / (self.restoring[dof, dof] + extra_stiffness))

    def wave_force(self, t: float) -> np.ndarray:
        if not len(self.excitation):
            return np.zeros(6)
        omega = self.excitation[:, :1]
        return np.sum(self.excitation[:, 1:7] * np.sin(omega * t + self.excitation[:, 7:]),
                      axis=0)

    def acceleration(self, t: float, q, v, load) -> np.ndarray:
        force = (self.preload + load + self.wave_force(t) - self.linear @ v
                 - self.quadratic @ (np.abs(v) * v) - self.restoring @ q)
        return self.inverse_inertia @ force


def jonswap_gamma(hs: float, tp: float) -> float:
    """The peak enhancement factor of IEC 61400-3 from Tp / sqrt(Hs)."""
    ratio = tp / math.sqrt(hs)
    if ratio <= 3.6:
        return 5.0
    if ratio >= 5.0:
        return 1.0
    return math.exp(5.75 - 1.15 * ratio)


def jonswap_spectrum(omega, hs: float, tp: float, gamma: float | None = None) -> np.ndarray:
    """JONSWAP wave spectrum S(omega) [m^2 s/rad] (IEC 61400-3, as OpenFAST):
    ``S = 1/(2 pi) C 5/16 Hs^2 fp^4 / f^5 exp(-5/4 (fp/f)^4) gamma^alpha`` with
    ``f = omega / 2 pi``, ``C = 1 - 0.287 ln gamma``, ``alpha = exp(-(f Tp - 1)^2 /
    (2 sigma^2))``, sigma 0.07 below the peak and 0.09 above."""
    gamma = jonswap_gamma(hs, tp) if gamma is None else float(gamma)
    f = np.asarray(omega, float) / (2 * math.pi)
    fp = 1.0 / tp
    sigma = np.where(f <= fp, 0.07, 0.09)
    alpha = np.exp(-0.5 * ((f * tp - 1.0) / sigma) ** 2)
    return (1 / (2 * math.pi) * (1 - 0.287 * math.log(gamma)) * 5 / 16 * hs**2 * fp**4
            / f**5 * np.exp(-1.25 * (fp / f) ** 4) * gamma**alpha)


def jonswap_components(hs: float, tp: float, transfer: np.ndarray, *, gamma=None,
                       n: int = 200, seed: int = 1) -> np.ndarray:
    """Excitation components ``[omega, amplitude x 6, phase x 6]`` of a JONSWAP sea: ``n``
    frequencies evenly over the transfer table's range, wave amplitudes
    ``sqrt(2 S(omega) d omega)`` with random phases (``seed``), times the force transfer
    ``|X|`` [N/m, N m/m] and plus its phase, both interpolated in the table."""
    transfer = np.asarray(transfer, float).reshape(-1, 13)
    lo, hi = transfer[0, 0], transfer[-1, 0]
    d_omega = (hi - lo) / n
    omega = lo + d_omega * (np.arange(n) + 0.5)
    wave = np.sqrt(2 * jonswap_spectrum(omega, hs, tp, gamma) * d_omega)
    phase = np.random.default_rng(seed).uniform(0.0, 2 * math.pi, n)
    columns = [omega]
    columns += [wave * np.interp(omega, transfer[:, 0], transfer[:, 1 + k]) for k in range(6)]
    columns += [phase + np.interp(omega, transfer[:, 0], transfer[:, 7 + k]) for k in range(6)]
    return np.column_stack(columns)


class FloaterState:
    """Time, pose q (6) and rates v (6) of a floater."""

    def __init__(self, time: float, q, v):
        self.time, self.q, self.v = float(time), np.array(q, float), np.array(v, float)

    def copy(self) -> "FloaterState":
        return FloaterState(self.time, self.q, self.v)

    def to_bytes(self) -> bytes:
        return np.concatenate([[self.time], self.q, self.v]).astype("<f8").tobytes()

    @classmethod
    def from_bytes(cls, data: bytes) -> "FloaterState":
        values = np.frombuffer(data, dtype="<f8")
        if values.shape != (13,):
            raise ValueError("not a floater state")
        return cls(values[0], values[1:7], values[7:])


def integrate(model: FloaterModel, state: FloaterState, t1: float, load0, load1,
              dt_max: float = 0.01) -> FloaterState:
    """Advance ``state`` to ``t1`` with the external load linear from ``load0`` (at the
    state's time) to ``load1`` (at ``t1``), classical RK4 in substeps <= ``dt_max``."""
    t0 = state.time
    span = t1 - t0
    n = max(1, math.ceil(span / dt_max - 1e-9))
    h = span / n
    q, v = state.q.copy(), state.v.copy()
    load0, load1 = np.asarray(load0, float), np.asarray(load1, float)

    def f(t, q, v):
        s = (t - t0) / span
        return v, model.acceleration(t, q, v, (1.0 - s) * load0 + s * load1)

    t = t0
    for _ in range(n):
        k1q, k1v = f(t, q, v)
        k2q, k2v = f(t + h / 2, q + h / 2 * k1q, v + h / 2 * k1v)
        k3q, k3v = f(t + h / 2, q + h / 2 * k2q, v + h / 2 * k2v)
        k4q, k4v = f(t + h, q + h * k3q, v + h * k3v)
        q = q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
        v = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        t += h
    return FloaterState(t1, q, v)


def make_engine(moorline):
    """The floater's engine for ``moorline.fmu.adapter.declare`` (channels from the given
    moorline package: the FMU's bundled copy, or the host's in-process)."""
    channels = moorline.fmu.channels

    table = channels.ChannelTable(
        [channels.Channel(name, "N" if k < 3 else "N.m", f"external load on the floater "
                          f"(the mooring's), {name}, global axes about the reference point",
                          channels.INPUT, (lambda r, k=k: r.load[k]))
         for k, name in enumerate(LOADS)]
        + [channels.Channel(name, unit, f"pose of the reference point: {name}",
                            read=(lambda r, k=k: r.q[k]))
           for k, (name, unit) in enumerate(zip(POSE, UNITS))]
        + [channels.Channel(f"{name}_rate", f"{unit}/s", f"time derivative of {name}",
                            read=(lambda r, k=k: r.v[k]))
           for k, (name, unit) in enumerate(zip(POSE, UNITS))])

    class FloaterEngine:
        """A floater behind the adapter: inputs the load, outputs pose and rates."""

        parameters = staticmethod(lambda: (
            channels.Parameter("config", str, "floater parameters (TOML)", "oc4.toml"),
            channels.Parameter("dt_max", float, "longest RK4 substep", 0.01, "s"),
            *(channels.Parameter(f"{name}0", float, f"initial {name}", 0.0, unit)
              for name, unit in zip(POSE, UNITS))))

        def __init__(self, params: dict, model: FloaterModel):
            self.model, self.dt_max = model, float(params["dt_max"])
            if not self.dt_max > 0:
                raise ValueError(f"dt_max = {self.dt_max!r}: must be > 0 s")
            self.start = np.array([float(params[f"{name}0"]) for name in POSE])
            self.state: FloaterState | None = None
            self.load = np.zeros(6)

        load_model = staticmethod(FloaterModel.load)

        @staticmethod
        def default_inputs(model) -> np.ndarray:
            return np.zeros(6)

        @property
        def time(self) -> float:
            return self.state.time

        def _result(self):
            result = self.state.copy()
            result.load = self.load.copy()
            return result

        def initialise(self, positions, time: float):
            self.state = FloaterState(time, self.start, np.zeros(6))
            self.load = np.array(positions, float)
            return self._result()

        def advance(self, time: float, positions, velocities):
            self.state = integrate(self.model, self.state, time, self.load, positions,
                                   self.dt_max)
            self.load = np.array(positions, float)
            return self._result()

        def retime(self, time: float) -> None:
            self.state.time = float(time)

        def get_state(self):
            return (self.state.copy(), self.load.copy())

        def set_state(self, state):
            self.state, self.load = state[0].copy(), state[1].copy()
            return self._result()

        @staticmethod
        def state_to_bytes(state) -> bytes:
            return state[0].to_bytes() + np.asarray(state[1], "<f8").tobytes()

        @staticmethod
        def state_from_bytes(data: bytes):
            return (FloaterState.from_bytes(data[:104]), np.frombuffer(data[104:], "<f8"))

    FloaterEngine.channels = table
    return FloaterEngine


def _bundled(resources):
    """The moorline package in ``resources``, loaded by path under a name of its own."""
    loader = Path(resources) / "moorline" / "fmu" / "bundle.py"
    spec = importlib.util.spec_from_file_location("moorline_fmu_bundle_loader", loader)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.load(resources)


_ENGINES: dict = {}


class Floater(Fmi2Slave):
    """Rigid floater, 6 DOF, small angles: load in, pose and rates out."""

    def __new__(cls, **kwargs):
        moorline = _bundled(kwargs["resources"])
        engine = _ENGINES.setdefault(id(moorline), make_engine(moorline))
        return moorline.fmu.adapter.declare(
            "Floater", engine, version="0.1.0",
            description="Rigid floater (6 DOF, small angles): mass, added mass, hydrostatic "
                        "restoring with the gravity term, linear and quadratic damping, "
                        "optional wave excitation; inputs the external load, outputs the "
                        "pose and rates (moorline example).")(**kwargs)

    def do_step(self, current_time, step_size):    # never called: __new__ returns the
        return False                               # declared class's instance

    @staticmethod
    def _fmu_state_to_bytes(state):
        return state.to_bytes()

    @staticmethod
    def _fmu_state_from_bytes(data):
        return bytes(data)
