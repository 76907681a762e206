"""Compiled block-tridiagonal LU of the interior nodes (3x3 blocks, pivoted within each
block), the compiled counterpart of :func:`moorline.banded.banded_solver`.

For ``J`` with diagonal blocks ``D_i``, upper ``U_i`` and lower ``L_i``, the block LU

    D'_0 = D_0,   W_i = D'_i^-1 U_i,   D'_(i+1) = D_(i+1) - L_i W_i

costs a fixed number of 3x3 operations per node: the Newton matrix of the dynamics is
dominated by its (block-diagonal) mass term and the static stiffness is a sum of segment
springs, so no pivoting across blocks is needed; each ``D'_i`` is factorised with partial
pivoting. A zero pivot (an exactly singular block) reports failure, as LAPACK's dgbtrf
reports a singular matrix.
"""
from __future__ import annotations

import numpy as np

from .jit import inlined, kernel


@inlined
def _factor3(a, piv):
    """LU of the 3x3 block ``a`` in place with partial pivoting; False if singular."""
    for c in range(3):
        best = c
        big = abs(a[c, c])
        for r in range(c + 1, 3):
            if abs(a[r, c]) > big:
                big = abs(a[r, c])
                best = r
        piv[c] = best
        if a[best, c] == 0.0:
            return False
        if best != c:
            for q in range(3):
                tmp = a[c, q]
                a[c, q] = a[best, q]
                a[best, q] = tmp
        inv = 1.0 / a[c, c]
        for r in range(c + 1, 3):
            a[r, c] *= inv
            f = a[r, c]
            for q in range(c + 1, 3):
                a[r, q] -= f * a[c, q]
    return True


@inlined
def _solve3(a, piv, b):
    """Solve with a block factorised by :func:`_factor3`, ``b`` (3,) in place."""
    for c in range(3):
        p = piv[c]
        if p != c:
            tmp = b[c]
            b[c] = b[p]
            b[p] = tmp
    for r in range(1, 3):
        for q in range(r):
            b[r] -= a[r, q] * b[q]
    for r in range(2, -1, -1):
        for q in range(r + 1, 3):
            b[r] -= a[r, q] * b[q]
        b[r] /= a[r, r]


@kernel
def factor(diag, upper, lower, lu, piv, w):
    """Factorise J over the interior nodes 1..n-2 of a whole-line block-tridiagonal matrix
    (``diag`` (n, 3, 3), ``upper``/``lower`` (n-1, 3, 3)) into ``lu`` (n-2, 3, 3), ``piv``
    (n-2, 3) and ``w`` (n-2, 3, 3). Returns False if a pivot is zero (J singular)."""
    m = len(diag) - 2
    col = np.empty(3)
    for i in range(m):
        for p in range(3):
            for q in range(3):
                lu[i, p, q] = diag[i + 1, p, q]
        if i > 0:
            for p in range(3):
                for q in range(3):
                    lu[i, p, q] -= (lower[i, p, 0] * w[i - 1, 0, q]
                                    + lower[i, p, 1] * w[i - 1, 1, q]
                                    + lower[i, p, 2] * w[i - 1, 2, q])
        if not _factor3(lu[i], piv[i]):
            return False
        if i < m - 1:
            for q in range(3):
                for p in range(3):
                    col[p] = upper[i + 1, p, q]
                _solve3(lu[i], piv[i], col)
                for p in range(3):
                    w[i, p, q] = col[p]
    return True


@kernel
def solve(lower, lu, piv, w, rhs, x):
    """``x = J^-1 rhs`` for rhs (n-2, 3) with the factors of :func:`factor`."""
    m = len(rhs)
    b = np.empty(3)
    for i in range(m):
        for p in range(3):
            b[p] = rhs[i, p]
        if i > 0:
            for p in range(3):
                b[p] -= (lower[i, p, 0] * x[i - 1, 0] + lower[i, p, 1] * x[i - 1, 1]
                         + lower[i, p, 2] * x[i - 1, 2])
        _solve3(lu[i], piv[i], b)
        for p in range(3):
            x[i, p] = b[p]
    for i in range(m - 2, -1, -1):
        for p in range(3):
            x[i, p] -= (w[i, p, 0] * x[i + 1, 0] + w[i, p, 1] * x[i + 1, 1]
                        + w[i, p, 2] * x[i + 1, 2])
