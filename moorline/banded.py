"""Block-tridiagonal (3x3 blocks) Jacobians and their banded solve.

A lumped-mass line couples each node only to its two neighbours, so every Jacobian of the
nodal forces is block tridiagonal: ``diag[i] = dF_i/dy_i``, ``upper[j] = dF_j/dy_(j+1)``,
``lower[j] = dF_(j+1)/dy_j``. Stored as a banded matrix with 5 sub- and super-diagonals it is
solved by LAPACK's banded LU (dgbtrf/dgbtrs, as :func:`scipy.linalg.solve_banded`) at a cost linear in the
number of segments.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.linalg.lapack import dgbtrf, dgbtrs

BANDWIDTH = 5  # sub- and super-diagonals of a block tridiagonal matrix with 3x3 blocks


@dataclass
class BlockTridiagonal:
    """dF/dy of nodal forces F (n_nodes, 3) with respect to node positions y (n_nodes, 3)."""

    diag: np.ndarray   # (n_nodes, 3, 3)
    upper: np.ndarray  # (n_segments, 3, 3)
    lower: np.ndarray  # (n_segments, 3, 3)

    @classmethod
    def zeros(cls, n_nodes: int) -> "BlockTridiagonal":
        return cls(np.zeros((n_nodes, 3, 3)), np.zeros((n_nodes - 1, 3, 3)),
                   np.zeros((n_nodes - 1, 3, 3)))

    @classmethod
    def from_segments(cls, k_aa: np.ndarray, k_ab: np.ndarray, k_ba: np.ndarray,
                      k_bb: np.ndarray) -> "BlockTridiagonal":
        """Assemble per-segment blocks: ``k_ab[j] = dF_a/dy_b`` for segment j = (a, b)."""
        n = len(k_aa) + 1
        diag = np.zeros((n, 3, 3))
        diag[:-1] += k_aa
        diag[1:] += k_bb
        return cls(diag, k_ab.copy(), k_ba.copy())

    @classmethod
    def from_nodes(cls, diag: np.ndarray) -> "BlockTridiagonal":
        """A block-diagonal Jacobian (node-local forces such as seabed contact)."""
        n = len(diag)
        return cls(diag, np.zeros((n - 1, 3, 3)), np.zeros((n - 1, 3, 3)))

    @classmethod
    def sum(cls, terms: list["BlockTridiagonal | None"], n_nodes: int) -> "BlockTridiagonal":
        """The sum of ``terms``, None standing for zero."""
        present = [t for t in terms if t is not None]
        if not present:
            return cls.zeros(n_nodes)
        total = cls(present[0].diag.copy(), present[0].upper.copy(), present[0].lower.copy())
        for term in present[1:]:
            total += term
        return total

    def __iadd__(self, other: "BlockTridiagonal") -> "BlockTridiagonal":
        self.diag += other.diag
        self.upper += other.upper
        self.lower += other.lower
        return self

    def scaled(self, factor: float) -> "BlockTridiagonal":
        return BlockTridiagonal(self.diag * factor, self.upper * factor, self.lower * factor)

    def dense(self) -> np.ndarray:
        """The full (3n, 3n) matrix, for tests and small diagnostics only."""
        n = len(self.diag)
        out = np.zeros((3 * n, 3 * n))
        for i in range(n):
            out[3 * i:3 * i + 3, 3 * i:3 * i + 3] = self.diag[i]
        for j in range(n - 1):
            out[3 * j:3 * j + 3, 3 * j + 3:3 * j + 6] = self.upper[j]
            out[3 * j + 3:3 * j + 6, 3 * j:3 * j + 3] = self.lower[j]
        return out

    def banded_interior(self) -> np.ndarray:
        """LAPACK banded storage of the rows and columns of the interior nodes 1..n-2."""
        n_free = len(self.diag) - 2
        rows, cols = _band_index(n_free)
        ab = np.zeros((2 * BANDWIDTH + 1, 3 * n_free))
        ab[rows["diag"], cols["diag"]] = self.diag[1:-1].ravel()
        if n_free > 1:
            ab[rows["upper"], cols["upper"]] = self.upper[1:-1].ravel()
            ab[rows["lower"], cols["lower"]] = self.lower[1:-1].ravel()
        return ab


@lru_cache(maxsize=64)
def _band_index(n_free: int) -> tuple[dict, dict]:
    """Banded-storage positions ``ab[u + i - j, j]`` of the diag/upper/lower block entries."""
    q = np.arange(3)
    block = 3 * np.arange(n_free)
    rows, cols = {}, {}
    for key, n_blocks, row_off, col_off in (("diag", n_free, 0, 0), ("upper", n_free - 1, 0, 3),
                                            ("lower", n_free - 1, 3, 0)):
        i = (block[:n_blocks, None, None] + row_off + q[None, :, None]) * np.ones((1, 1, 3), int)
        j = (block[:n_blocks, None, None] + col_off + q[None, None, :]) * np.ones((1, 3, 1), int)
        rows[key] = (BANDWIDTH + i - j).ravel()
        cols[key] = j.ravel()
    return rows, cols


def banded_solver(jacobian: BlockTridiagonal):
    """Factorise J over the interior nodes (the two end nodes held) once, by LAPACK's banded
    LU (dgbtrf); return ``solve(rhs)`` for rhs of shape (n_nodes - 2, 3) (dgbtrs).

    Raises
    ------
    numpy.linalg.LinAlgError  if J is singular.
    """
    band = jacobian.banded_interior()
    n = band.shape[1]
    ab = np.zeros((3 * BANDWIDTH + 1, n))
    ab[BANDWIDTH:] = band
    lu, piv, info = dgbtrf(ab, BANDWIDTH, BANDWIDTH, overwrite_ab=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"singular Jacobian (dgbtrf info {info})")

    def solve(rhs: np.ndarray) -> np.ndarray:
        x, info_s = dgbtrs(lu, BANDWIDTH, BANDWIDTH, rhs.ravel(), piv)
        return x.reshape(-1, 3)

    return solve
