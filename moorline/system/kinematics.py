"""Rigid-body kinematics of the vessel: pose, rotation matrix and its derivatives.

A pose is ``(x, y, z, roll, pitch, yaw)`` [m, m, m, rad, rad, rad]: the position of the
vessel's reference point in the global frame (z up, z = 0 at still water) and three Euler
angles. A point fixed in the body at body coordinates ``b`` (relative to the reference
point) is at ``p = r + R(roll, pitch, yaw) b``. Two Euler sequences are offered:

- ``"zyx"`` (default, the marine yaw-pitch-roll sequence): ``R = Rz(yaw) Ry(pitch)
  Rx(roll)``, i.e. yaw about the global z, then pitch about the once-rotated y, then roll
  about the body x (MoorPy's ``rotationMatrix``, OrcaFlex, SIMA);
- ``"xyz"`` (MoorDyn v2's body orientation): ``R = Rx(roll) Ry(pitch) Rz(yaw)``.

Both agree to first order in the angles. The 6x6 stiffness is taken with respect to these
angles, so at a pose with large angles it depends on the sequence.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from ..errors import ConfigError

#: Euler sequences: the axis (0 = x roll, 1 = y pitch, 2 = z yaw) of each factor of R, left
#: to right.
EULER_ORDERS = {"zyx": (2, 1, 0), "xyz": (0, 1, 2)}
DEFAULT_ORDER = "zyx"


def check_order(order: str) -> str:
    """Validate an Euler sequence name (``"zyx"`` or ``"xyz"``)."""
    if order not in EULER_ORDERS:
        raise ConfigError("euler_order", order, f"must be one of {', '.join(EULER_ORDERS)}")
    return order


def check_pose(pose, name: str = "pose") -> np.ndarray:
    """A pose as a float array (6,) [m, rad]; ConfigError unless six finite numbers."""
    if type(pose) is np.ndarray and pose.dtype == np.float64 and pose.shape == (6,) \
            and all(map(math.isfinite, pose.tolist())):
        return pose                    # the common case, checked in plain floats
    try:
        arr = np.asarray(pose, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(name, pose, "must be six numbers x y z [m] roll pitch yaw [rad]") \
            from None
    if arr.shape != (6,) or not np.all(np.isfinite(arr)):
        raise ConfigError(name, pose if arr.shape != (6,) else arr.tolist(),
                          "must be six finite numbers x y z [m] roll pitch yaw [rad]")
    return arr


def skew(v: np.ndarray) -> np.ndarray:
    """The cross-product matrix: ``skew(a) @ b == np.cross(a, b)``."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _elementary(axis: int, angle: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rotation about one axis and its first and second derivatives in the angle."""
    c, s = np.cos(angle), np.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    rot, d1, d2 = np.zeros((3, 3)), np.zeros((3, 3)), np.zeros((3, 3))
    rot[axis, axis] = 1.0
    rot[i, i], rot[i, j], rot[j, i], rot[j, j] = c, -s, s, c
    d1[i, i], d1[i, j], d1[j, i], d1[j, j] = -s, -c, c, -s
    d2[i, i], d2[i, j], d2[j, i], d2[j, j] = -c, s, -s, -c
    return rot, d1, d2


def rotation(angles, order: str = DEFAULT_ORDER) -> np.ndarray:
    """Rotation matrix R (3, 3) of ``angles`` = (roll, pitch, yaw) [rad] (body to global)."""
    return rotation_derivatives(angles, order, second=False)[0]


def rotation_derivatives(angles, order: str = DEFAULT_ORDER, *, second: bool = True
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """R, its derivatives ``dR[k] = dR/d angle_k`` (3, 3, 3) and, when ``second``, the
    second derivatives ``d2R[j, k]`` (3, 3, 3, 3); angles are (roll, pitch, yaw) [rad]."""
    angles = np.asarray(angles, dtype=float)
    axes = EULER_ORDERS[check_order(order)]
    (r1, g1, h1), (r2, g2, h2), (r3, g3, h3) = (_elementary(axis, angles[axis])
                                                for axis in axes)
    # slot k of the product is rotated about axis axes[k]; derivatives by the product rule
    r12, r23 = r1 @ r2, r2 @ r3
    rot = r12 @ r3
    by_slot = [g1 @ r23, r1 @ g2 @ r3, r12 @ g3]
    d1 = np.empty((3, 3, 3))
    for slot, axis in enumerate(axes):
        d1[axis] = by_slot[slot]
    d2 = None
    if second:
        pair = {(0, 0): h1 @ r23, (1, 1): r1 @ h2 @ r3, (2, 2): r12 @ h3,
                (0, 1): g1 @ g2 @ r3, (0, 2): g1 @ r2 @ g3, (1, 2): r1 @ g2 @ g3}
        d2 = np.empty((3, 3, 3, 3))
        for (i, j), value in pair.items():
            d2[axes[i], axes[j]] = value
            d2[axes[j], axes[i]] = value
    return rot, d1, d2


def body_points(pose, points: np.ndarray, order: str = DEFAULT_ORDER) -> np.ndarray:
    """Global positions (n, 3) [m] of body points ``points`` (n, 3) at ``pose``."""
    pose = np.asarray(pose, dtype=float)
    return pose[:3] + points @ rotation(pose[3:], order).T


def body_point_motion(pose, rate, acceleration, points: np.ndarray,
                      order: str = DEFAULT_ORDER
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions, velocities and accelerations (n, 3) of body points at ``pose`` given the
    pose's time derivatives ``rate`` and ``acceleration`` (6,) [m/s, rad/s; m/s^2, rad/s^2].

    ``p = r + R b``, ``dp/dt = dr/dt + sum_k (dR/dtheta_k b) dtheta_k/dt``, and the second
    derivative with the second derivatives of R (exact for the Euler-angle rates).
    Compiled (:func:`moorline.kernels.kinematics.body_point_motion`, the same matrices)
    where numba imports, else :func:`body_point_motion_reference`.
    """
    return body_point_motion_of(points, order)(pose, rate, acceleration)


def body_point_motion_of(points: np.ndarray, order: str = DEFAULT_ORDER):
    """:func:`body_point_motion` of fixed body ``points`` (n, 3) and Euler ``order``: a
    function ``(pose, rate, acceleration) -> (positions, velocities, accelerations)``, the
    points converted and the order checked here, once, not in every call (the kernel
    never writes into them)."""
    order = check_order(order)
    compiled = _compiled()
    if compiled is None:
        return lambda pose, rate, acceleration: body_point_motion_reference(
            pose, rate, acceleration, points, order)
    points, axes = np.array(points, dtype=float), _AXES[order]
    shape = (3, len(points), 3)

    def motion(pose, rate, acceleration):
        out = np.empty(shape)
        compiled(_vector(pose), _vector(rate), _vector(acceleration), points, axes, out)
        return out[0], out[1], out[2]
    return motion


#: The axes of each Euler sequence as the kernel takes them.
_AXES = {name: np.array(axes, dtype=np.int64) for name, axes in EULER_ORDERS.items()}


def _vector(value) -> np.ndarray:
    """``value`` as a C-contiguous, writeable float array (the type the kernel is compiled
    for), copied only where needed."""
    if type(value) is np.ndarray and value.dtype == np.float64:
        flags = value.flags
        if flags.c_contiguous and flags.writeable:
            return value
    return np.array(value, dtype=float)


@lru_cache(maxsize=1)
def _compiled():
    """The compiled kernel, or None where numba does not import."""
    from ..kernels import numba_available
    if not numba_available():
        return None
    from ..kernels.kinematics import body_point_motion as kernel
    return kernel


def body_point_motion_reference(pose, rate, acceleration, points: np.ndarray,
                                order: str = DEFAULT_ORDER
                                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`body_point_motion` in numpy (the reference of its kernel)."""
    pose, rate, acc = (np.asarray(v, dtype=float) for v in (pose, rate, acceleration))
    rot, d1, d2 = rotation_derivatives(pose[3:], order)
    omega, alpha = rate[3:], acc[3:]
    r_dot = np.einsum("k,kij->ij", omega, d1)
    r_ddot = np.einsum("k,kij->ij", alpha, d1) + np.einsum("j,k,jkab->ab", omega, omega, d2)
    return (pose[:3] + points @ rot.T, rate[:3] + points @ r_dot.T,
            acc[:3] + points @ r_ddot.T)
