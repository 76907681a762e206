"""What a solution reports: end reactions, touchdown point, embedded length (docs/reference.md)."""
from __future__ import annotations

import math
from sys import modules as _modules
from dataclasses import dataclass, field, fields

import numpy as np

from .errors import equal_values


@dataclass(frozen=True, eq=False)
class LineResult:
    """A solved line state.

    Attributes
    ----------
    positions : ndarray (n_nodes, 3)  [m]  node positions, padeye first.
    segment_tension : ndarray (n_seg,)  [N]
    fairlead_force : ndarray (3,)  [N]  force of the line on the fairlead: the reaction at the
        fairlead node (end segment tension plus the loads lumped on that node).
    anchor_force : ndarray (3,)  [N]  force of the line on the padeye, likewise.
    tdp_position : ndarray (3,)  [m]  touchdown point: where the line crosses the mudline,
        nearest the fairlead; the padeye when it never reaches the mudline elsewhere.
    tdp_force : ndarray (3,)  [N]  internal force of the line at the TDP (toward the fairlead).
    embedded_length : float  [m]  stretched length of line below the mudline.
    embedded_unstretched_length : float  [m]
    iterations : int  Newton iterations of the solve (the last step's, in dynamics).
    residual : float  [N]  largest nodal force residual left.
    time : float  [s]
    velocities : ndarray (n_nodes, 3) or None  [m/s]
    fairlead_tension, anchor_tension, tdp_tension : float  [N]  the magnitudes of the
        three forces, ``sqrt((x x + z z) + y y)`` in IEEE doubles (:func:`_magnitude`: the
        same bits on every machine).

    A result made by :func:`line_result` computes the TDP and the embedded lengths when one
    of them is first read (from its own copies of the solution): a time loop that reads only
    the end forces does not pay for them, one that reads the TDP (an FMU) not for the
    embedded lengths. A result of the compiled advance (:func:`compiled_result`) makes even
    its arrays when the first is read. It pickles, compares and copies as any other.
    It is a frozen value: its fields cannot be rebound (``dataclasses.replace`` makes a
    changed copy).
    """

    positions: np.ndarray
    segment_tension: np.ndarray
    fairlead_force: np.ndarray
    anchor_force: np.ndarray
    tdp_position: np.ndarray
    tdp_force: np.ndarray
    embedded_length: float
    embedded_unstretched_length: float
    iterations: int = 0
    residual: float = 0.0
    time: float = 0.0
    velocities: np.ndarray | None = field(default=None, repr=False)

    def _derive(self, name: str):
        """A field still pending (read through :class:`_Pending`). A result of the
        compiled advance (:func:`compiled_result`) makes the views of its arrays when one
        of them is first read (a time loop reading only the tensions makes none), with
        the touchdown point and the segment lengths where its call computed them. Else the
        touchdown point is computed alone when it is asked for first (an FMU serves it
        after every step, never the embedded lengths); the embedded lengths use the
        segment lengths computed with it. The numpy reference gives all four at once."""
        own = self.__dict__
        views = own.pop("_views", None)
        if views is not None:
            given, own["_pending"] = views[0](*views[1:])
            own.update(given)
            if name in given:
                return own[name]
        pending = own.get("_pending")
        if pending is None:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        if name in _TOUCHDOWN and "_length" not in own:
            computed = _touchdown(*pending)
            if computed is not None:
                own["_length"], own["tdp_position"], own["tdp_force"] = computed
                return own[name]
        del own["_pending"]
        length = own.pop("_length", None)
        if length is None:
            own.update(zip(_DERIVED, _derived(*pending)))
        else:
            own.update(zip(_EMBEDDED, _embedded(length, pending[3], pending[4])))
        return own[name]

    def __getstate__(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def __eq__(self, other: object) -> bool:
        """Field by field, arrays element by element (NaN equal to NaN)."""
        if type(other) is not type(self):
            return NotImplemented
        return all(equal_values(getattr(self, f.name), getattr(other, f.name))
                   for f in fields(self))

    __hash__ = None                     # a value holding arrays: equal, not hashable

    def to_dict(self) -> dict:
        """JSON-ready summary in SI units."""
        out = {
            "fairlead": {"position": self.positions[-1].tolist(),
                         "force": self.fairlead_force.tolist(),
                         "tension": self.fairlead_tension},
            "anchor": {"position": self.positions[0].tolist(),
                       "force": self.anchor_force.tolist(), "tension": self.anchor_tension},
            "tdp": {"position": self.tdp_position.tolist(), "force": self.tdp_force.tolist(),
                    "tension": self.tdp_tension},
            "embedded_length": self.embedded_length,
            "embedded_unstretched_length": self.embedded_unstretched_length,
            "nodes": self.positions.tolist(),
            "segment_tension": self.segment_tension.tolist(),
            "iterations": self.iterations,
            "residual": self.residual,
            "time": self.time,
        }
        if self.velocities is not None:
            out["velocities"] = self.velocities.tolist()
        return out


class _Pending:
    """A field of :class:`LineResult` that a result may compute when first read, on the
    class: a non-data descriptor, so a value in the instance's ``__dict__`` (given, or
    computed once) is read directly and this is reached only while the field is pending
    (no failed lookup first, as a ``__getattr__`` would need: the results' fields are read
    after every step)."""

    __slots__ = ("name",)

    def __init__(self, name: str):
        self.name = name

    def __get__(self, result, owner=None):
        if result is None:
            raise AttributeError(self.name)      # on the class: no default
        return result._derive(self.name)


class _Tension:
    """The magnitude [N] of one of a :class:`LineResult`'s force fields, computed when
    first read and kept (a non-data descriptor, as :class:`_Pending`; a result of the
    compiled advance is given its end tensions, the kernel's :func:`_magnitude`)."""

    __slots__ = ("name", "force")

    def __init__(self, name: str, force: str):
        self.name, self.force = name, force

    def __get__(self, result, owner=None):
        if result is None:
            return self
        value = result.__dict__[self.name] = _magnitude(getattr(result, self.force))
        return value


def _magnitude(vector) -> float:
    """Euclidean norm [N] of a 3-vector, its squares summed as the kernels' ``dot3``
    (:mod:`moorline.kernels.loads`) sums them, ``(x x + z z) + y y``, in IEEE doubles: the
    compiled advance computes the end tensions with the same operations, bit for bit
    (numpy's ``dot`` would use the BLAS, whose fused multiply-adds depend on the CPU)."""
    x, y, z = (vector.tolist() if type(vector) is np.ndarray
               else np.asarray(vector, dtype=float).tolist())
    return math.sqrt((x * x + z * z) + y * y)


def _last_crossing(z: np.ndarray, mudline: float) -> int | None:
    """Index j of the last segment with z[j] <= mudline < z[j + 1] (None when none)."""
    zs = z.tolist()             # one conversion, then float compares (the hot path)
    for j in range(len(zs) - 2, -1, -1):
        if zs[j] <= mudline < zs[j + 1]:
            return j
    return None


def _interpolated(positions: np.ndarray, rows, j: int, mudline: float):
    """TDP position and ``rows[0]`` to ``rows[1]`` (the values at nodes j, j + 1)
    interpolated linearly to the mudline crossing of segment j."""
    z0, z1 = float(positions[j, 2]), float(positions[j + 1, 2])
    t = (mudline - z0) / (z1 - z0)
    return _blend(t, positions[j], positions[j + 1]), _blend(t, rows[0], rows[1])


def _blend(t: float, a, b) -> np.ndarray:
    """``(1 - t) a + t b`` of two 3-vectors, component by component in Python floats (the
    same IEEE arithmetic as the numpy expression, without its per-call overhead)."""
    s = 1 - t
    return np.array([s * x + t * y for x, y in zip(a.tolist(), b.tolist())])


def touchdown(positions: np.ndarray, node_tension: np.ndarray,
              mudline: float) -> tuple[np.ndarray, np.ndarray]:
    """TDP position and internal force, by linear interpolation along the crossing segment.

    ``node_tension`` (n_nodes, 3) is the internal force at every node, pointing toward the
    fairlead (the reactions at the two ends).
    """
    j = _last_crossing(positions[:, 2], mudline)
    if j is None:
        return positions[0].copy(), node_tension[0].copy()
    return _interpolated(positions, node_tension[j:j + 2], j, mudline)


def line_result(positions: np.ndarray, tension: np.ndarray, node_force: np.ndarray,
                fraction: np.ndarray, unstretched: np.ndarray, mudline: float, *,
                owned: bool = False, **extra) -> LineResult:
    """Build a :class:`LineResult` from a solved state (its TDP and embedded lengths are
    computed when first read, by :func:`_derived`).

    Parameters
    ----------
    node_force : ndarray (n_nodes, 3)  [N]  net force of the line model on every node
        (in dynamics less the node's inertia); its end rows are the reactions.
    fraction : ndarray (n_seg,)  embedded fraction of every segment.
    unstretched : ndarray (n_seg,)  [m]  unstretched segment lengths.
    owned : the caller hands ``positions``, ``tension``, ``node_force``, ``fraction`` and
        ``unstretched`` over, nobody writes into them later: the result keeps them for
        its derived fields and copies only what it shows (the dynamics' hot path; by
        default everything is copied).
    """
    result = LineResult.__new__(LineResult)
    result.__dict__.update(_DEFAULTS, positions=positions.copy(),
                           segment_tension=tension.copy(), fairlead_force=node_force[-1].copy(),
                           anchor_force=node_force[0].copy(), **extra)
    if owned:
        pending = (positions, tension, node_force, fraction, unstretched, mudline)
    else:
        pending = (positions.copy(), tension.copy(), node_force.copy(), fraction.copy(),
                   unstretched.copy(), mudline)
    result.__dict__["_pending"] = pending
    return result


def compiled_result(views: tuple, iterations: int, residual: float, time: float,
                    fairlead_tension: float, anchor_tension: float,
                    tdp_tension: float | None = None, embedded_length: float | None = None,
                    embedded_unstretched_length: float | None = None) -> LineResult:
    """The :class:`LineResult` of :func:`line_result` (``owned``) from the compiled
    advance's output arrays (:mod:`moorline.kernels.advance`: its copies are the result's
    own, written by nobody later), given its end tensions [N] and, where the call
    computed them, the tension at its touchdown point (:func:`_magnitude`'s arithmetic)
    and its embedded lengths [m] (:func:`_embedded`'s).

    ``views`` is a maker and its arguments, called when the first array is read: the
    maker gives a dict of the fields it makes (at least :data:`_SHOWN`; the touchdown
    point's too, with the segment lengths as ``_length``, where the call computed them)
    and the arguments of :func:`_derived` (positions, tension, node force, fraction,
    unstretched, mudline)."""
    result = LineResult.__new__(LineResult)
    own = result.__dict__
    own.update(iterations=iterations, residual=residual, time=time,
               fairlead_tension=fairlead_tension, anchor_tension=anchor_tension, _views=views)
    if tdp_tension is not None:
        own["tdp_tension"] = tdp_tension
    if embedded_length is not None:
        own["embedded_length"] = embedded_length
        own["embedded_unstretched_length"] = embedded_unstretched_length
    return result


#: The fields of a :class:`LineResult` that :func:`_derived` computes: the touchdown
#: point's (:func:`_touchdown`) and the embedded lengths (:func:`_embedded`).
_TOUCHDOWN = ("tdp_position", "tdp_force")
_EMBEDDED = ("embedded_length", "embedded_unstretched_length")
_DERIVED = _TOUCHDOWN + _EMBEDDED
#: The arrays a result of :func:`compiled_result` makes when one of them is first read.
_SHOWN = ("positions", "velocities", "segment_tension", "fairlead_force", "anchor_force")
for _name in _DERIVED + _SHOWN:
    setattr(LineResult, _name, _Pending(_name))
del _name
for _name, _force in (("fairlead_tension", "fairlead_force"),
                      ("anchor_tension", "anchor_force"), ("tdp_tension", "tdp_force")):
    setattr(LineResult, _name, _Tension(_name, _force))
del _name, _force
#: The module name of this copy's derived-fields kernel (an FMU loads the package under a
#: name of its own, and the host may have imported another moorline whose warm flag says
#: nothing about this one).
_KERNEL = __package__ + ".kernels.derived"
#: The defaults of its optional fields.
_DEFAULTS = {f.name: f.default for f in fields(LineResult) if f.name in
             ("iterations", "residual", "time", "velocities")}


def _derived(positions: np.ndarray, tension: np.ndarray, node_force: np.ndarray,
             fraction: np.ndarray, unstretched: np.ndarray, mudline: float):
    """The TDP position and force and the embedded stretched and unstretched lengths of a
    solved state (the arguments of :func:`line_result`), in :data:`_DERIVED`'s order.

    The segment lengths and the TDP come from the compiled kernel
    :func:`moorline.kernels.derived.line_tdp` once :func:`moorline.kernels.cache.warm` has
    compiled it (every simulator of the numba backend), else from :func:`_derived_numpy`
    (the reference, bit for bit the same); the embedded lengths are numpy's dot products.
    """
    computed = _touchdown(positions, tension, node_force, fraction, unstretched, mudline)
    if computed is None:
        return _derived_numpy(positions, tension, node_force, fraction, unstretched, mudline)
    length, tdp, tdp_force = computed
    return (tdp, tdp_force, *_embedded(length, fraction, unstretched))


def _touchdown(positions: np.ndarray, tension: np.ndarray, node_force: np.ndarray,
               fraction: np.ndarray, unstretched: np.ndarray, mudline: float):
    """The segment lengths, the TDP position and the force there from the compiled kernel
    :func:`moorline.kernels.derived.line_tdp` (the arguments of :func:`line_result`); None
    until :func:`moorline.kernels.cache.warm` has compiled it (then :func:`_derived_numpy`
    is the way)."""
    compiled = _modules.get(_KERNEL)
    if compiled is None or not compiled.WARM:
        return None
    return compiled.line_tdp(positions, tension, node_force, mudline)


def _embedded(length: np.ndarray, fraction: np.ndarray, unstretched: np.ndarray):
    """The embedded stretched and unstretched lengths [m]: the sums over the segments, in
    order, of each segment's length times its embedded fraction, every product and sum
    rounded in IEEE doubles, as the compiled advance sums them
    (:func:`moorline.kernels.derived.embedded_lengths`): the same bits on every machine
    (numpy's ``dot`` would use the BLAS, whose fused multiply-adds depend on the CPU)."""
    stretched = unstretched_sum = 0.0
    for ell, f, u in zip(length.tolist(), fraction.tolist(), unstretched.tolist()):
        stretched += ell * f
        unstretched_sum += u * f
    return stretched, unstretched_sum


def _derived_numpy(positions: np.ndarray, tension: np.ndarray, node_force: np.ndarray,
                   fraction: np.ndarray, unstretched: np.ndarray, mudline: float):
    """The TDP position and force and the embedded stretched and unstretched lengths of a
    solved state in numpy and Python floats (the reference of :func:`_derived`).

    The internal force at a node is its reaction at the two ends and the mean of its two
    segments' tension vectors inside; only the two nodes of the TDP's segment are needed
    (the same arithmetic as :func:`touchdown` over all nodes, at a fraction of the cost).
    The segment lengths and the embedded lengths are numpy's (one call each over all
    segments); the TDP is Python floats over the few numbers of its segment's neighbourhood
    (the same IEEE operations in the same order as the numpy expressions, without their
    per-call overhead: a result's derived fields are read after every output step).
    """
    delta = positions[1:] - positions[:-1]          # as SegmentGeometry.of
    length = np.sqrt(np.einsum("ij,ij->i", delta, delta))
    embedded = _embedded(length, fraction, unstretched)
    j = _last_crossing(positions[:, 2], mudline)
    if j is None:
        return (positions[0].copy(), node_force[0].copy(), *embedded)
    last = len(positions) - 1
    lo = j - 1 if j > 0 else 0                      # nodes lo .. j + 2 around segment j
    nodes = positions[lo:j + 3].tolist()
    seg_length, seg_tension = length[lo:j + 2].tolist(), tension[lo:j + 2].tolist()
    ends = []                                       # the internal force at nodes j, j + 1
    for k in (j, j + 1):
        if k == 0:
            ends.append(node_force[0].tolist())
        elif k == last:
            fx, fy, fz = node_force[last].tolist()
            ends.append((-fx, -fy, -fz))
        else:
            i = k - lo
            ends.append(_mean_tension(nodes[i - 1], nodes[i], nodes[i + 1], seg_tension[i - 1],
                                      seg_tension[i], seg_length[i - 1], seg_length[i]))
    tdp, tdp_force = _interpolated(positions, (np.array(ends[0]), np.array(ends[1])), j,
                                   mudline)
    return (tdp, tdp_force, *embedded)


def _mean_tension(a, b, c, ta: float, tb: float, la: float, lb: float) -> tuple:
    """The internal force at node b between nodes a and c, in Python floats: the mean of its
    two segments' tension vectors, ``0.5 (T_a (b - a) / l_a + T_b (c - b) / l_b)``."""
    (xa, ya, za), (xb, yb, zb), (xc, yc, zc) = a, b, c
    return (0.5 * (ta * ((xb - xa) / la) + tb * ((xc - xb) / lb)),
            0.5 * (ta * ((yb - ya) / la) + tb * ((yc - yb) / lb)),
            0.5 * (ta * ((zb - za) / la) + tb * ((zc - zb) / lb)))
