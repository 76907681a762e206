"""Compiled block-tridiagonal LU of the interior nodes (3x3 blocks, pivoted within each
block), the compiled counterpart of :func:`moorline.banded.banded_solver`.

For ``J`` with diagonal blocks ``D_i``, upper ``U_i`` and lower ``L_i``, the block LU

    D'_0 = D_0,   W_i = D'_i^-1 U_i,   D'_(i+1) = D_(i+1) - L_i W_i

costs a fixed number of 3x3 operations per node: the Newton matrix of the dynamics is
dominated by its (block-diagonal) mass term and the static stiffness is a sum of segment
springs, so no pivoting across blocks is needed; each ``D'_i`` is factorised with partial
pivoting. A zero pivot (an exactly singular block) reports failure, as LAPACK's dgbtrf
reports a singular matrix.

The 3x3 blocks are held in scalars (registers) rather than small arrays: the compiler
cannot keep array entries in registers across the stores into the output arrays, which
may alias them. Each factored block keeps the reciprocals of its pivots on its diagonal,
so that the substitutions multiply instead of divide (the factorisation and every solve
are chains of dependent operations, and a division takes three times a multiplication's
latency). This rounds differently from dividing (by half an ulp per operation): whole runs
agree with the numpy reference (LAPACK's banded LU) as before, to 4e-12 of the peak
tension on Cases A and D and 1.4e-11 on the catenary deck, with the same solver counts.
"""
from __future__ import annotations

from .jit import inlined, kernel, unmanaged


@inlined
def _factor3(a00, a01, a02, a10, a11, a12, a20, a21, a22):
    """LU of a 3x3 block with partial pivoting (rows swapped whole, LAPACK's dgetf2: the
    pivot is the first of the largest magnitudes in its column; multipliers below the
    diagonal). Returns (ok, p0, p1, the 9 factored entries, the diagonal ones the
    pivots' reciprocals); ok False if a pivot is 0."""
    # column 0
    p0 = 0
    big = abs(a00)
    if abs(a10) > big:
        big = abs(a10)
        p0 = 1
    if abs(a20) > big:
        p0 = 2
    if p0 == 1:
        a00, a01, a02, a10, a11, a12 = a10, a11, a12, a00, a01, a02
    elif p0 == 2:
        a00, a01, a02, a20, a21, a22 = a20, a21, a22, a00, a01, a02
    if a00 == 0.0:
        return False, p0, 1, a00, a01, a02, a10, a11, a12, a20, a21, a22
    inv = 1.0 / a00
    a10 *= inv
    a11 -= a10 * a01
    a12 -= a10 * a02
    a20 *= inv
    a21 -= a20 * a01
    a22 -= a20 * a02
    # column 1
    p1 = 1
    if abs(a21) > abs(a11):
        p1 = 2
        a10, a11, a12, a20, a21, a22 = a20, a21, a22, a10, a11, a12
    if a11 == 0.0:
        return False, p0, p1, a00, a01, a02, a10, a11, a12, a20, a21, a22
    inv11 = 1.0 / a11
    a21 *= inv11
    a22 -= a21 * a12
    return a22 != 0.0, p0, p1, inv, a01, a02, a10, inv11, a12, a20, a21, 1.0 / a22


@inlined
def _solve3(p0, p1, a00, a01, a02, a10, a11, a12, a20, a21, a22, b0, b1, b2):
    """Solve with a block factorised by :func:`_factor3` (pivots p0, p1): the row swaps,
    forward substitution with the unit lower factor, back substitution multiplying by the
    pivots' reciprocals. Returns the solution's three entries."""
    if p0 == 1:
        b0, b1 = b1, b0
    elif p0 == 2:
        b0, b2 = b2, b0
    if p1 == 2:
        b1, b2 = b2, b1
    b1 -= a10 * b0
    b2 -= a20 * b0
    b2 -= a21 * b1
    b2 *= a22
    b1 -= a12 * b2
    b1 *= a11
    b0 -= a01 * b1
    b0 -= a02 * b2
    b0 *= a00
    return b0, b1, b2


@unmanaged
def factor(diag, upper, lower, lu, piv, w):
    """Factorise J over the interior nodes 1..n-2 of a whole-line block-tridiagonal matrix
    (``diag`` (n, 3, 3), ``upper``/``lower`` (n-1, 3, 3)) into ``lu`` (n-2, 3, 3), ``piv``
    (n-2, 3) and ``w`` (n-2, 3, 3). Returns False if a pivot is zero (J singular)."""
    return _factor(diag, upper, lower, lu, piv, w, lu[0], lu[0], False, True)


@unmanaged
def factor_solve(diag, upper, lower, lu, piv, w, rhs, x, keep):
    """:func:`factor`, then ``x = J^-1 rhs`` as :func:`solve` gives it, the forward
    substitution done block by block with the factorisation (its chain of dependent
    operations runs beside the factorisation's instead of after it; the same operations,
    bit for bit). Returns False if a pivot is zero (``x`` is then not the solution).

    Unless ``keep``, only ``w`` of the factors is written (all the back substitution
    needs): for a matrix solved once."""
    if keep:
        ok = _factor(diag, upper, lower, lu, piv, w, rhs, x, True, True)
    else:
        ok = _factor(diag, upper, lower, lu, piv, w, rhs, x, True, False)
    if not ok:
        return False
    _back(w, x)
    return True


@inlined
def _factor(diag, upper, lower, lu, piv, w, rhs, x, forward, keep):
    """The body of :func:`factor` and :func:`factor_solve` (``forward``: also the forward
    substitution of ``rhs`` into ``x``; ``keep``: write ``lu`` and ``piv``)."""
    m = len(diag) - 2
    # W of the block before (zero before the first: D'_0 = D_0 exactly, see below)
    w00 = w01 = w02 = w10 = w11 = w12 = w20 = w21 = w22 = 0.0
    x0 = x1 = x2 = 0.0
    for i in range(m):
        ok, w00, w01, w02, w10, w11, w12, w20, w21, w22, x0, x1, x2 = factor_block(
            i, m, diag, upper, lower, lu, piv, w, rhs, x, forward, keep,
            w00, w01, w02, w10, w11, w12, w20, w21, w22, x0, x1, x2)
        if not ok:
            return False
    return True


@inlined
def factor_block(i, m, diag, upper, lower, lu, piv, w, rhs, x, forward, keep,
                 w00, w01, w02, w10, w11, w12, w20, w21, w22, x0, x1, x2):
    """Block i of :func:`_factor`, given W and the solution of block i - 1 (zeros before
    the first): its factors (into ``lu``, ``piv`` when ``keep``), its W (into ``w``) and
    (``forward``) its forward substitution (into ``x``). Returns (ok, its W, its
    solution's three entries)."""
    d = diag[i + 1]
    a00, a01, a02 = d[0, 0], d[0, 1], d[0, 2]
    a10, a11, a12 = d[1, 0], d[1, 1], d[1, 2]
    a20, a21, a22 = d[2, 0], d[2, 1], d[2, 2]
    b0 = b1 = b2 = 0.0
    if forward:
        b0, b1, b2 = rhs[i, 0], rhs[i, 1], rhs[i, 2]
    if i > 0:
        lo = lower[i]
        l0, l1, l2 = lo[0, 0], lo[0, 1], lo[0, 2]
        a00 -= (l0 * w00 + l1 * w10) + l2 * w20
        a01 -= (l0 * w01 + l1 * w11) + l2 * w21
        a02 -= (l0 * w02 + l1 * w12) + l2 * w22
        if forward:
            b0 -= (l0 * x0 + l1 * x1) + l2 * x2
        l0, l1, l2 = lo[1, 0], lo[1, 1], lo[1, 2]
        a10 -= (l0 * w00 + l1 * w10) + l2 * w20
        a11 -= (l0 * w01 + l1 * w11) + l2 * w21
        a12 -= (l0 * w02 + l1 * w12) + l2 * w22
        if forward:
            b1 -= (l0 * x0 + l1 * x1) + l2 * x2
        l0, l1, l2 = lo[2, 0], lo[2, 1], lo[2, 2]
        a20 -= (l0 * w00 + l1 * w10) + l2 * w20
        a21 -= (l0 * w01 + l1 * w11) + l2 * w21
        a22 -= (l0 * w02 + l1 * w12) + l2 * w22
        if forward:
            b2 -= (l0 * x0 + l1 * x1) + l2 * x2
    ok, p0, p1, a00, a01, a02, a10, a11, a12, a20, a21, a22 = _factor3(
        a00, a01, a02, a10, a11, a12, a20, a21, a22)
    if keep:
        f = lu[i]
        f[0, 0], f[0, 1], f[0, 2] = a00, a01, a02
        f[1, 0], f[1, 1], f[1, 2] = a10, a11, a12
        f[2, 0], f[2, 1], f[2, 2] = a20, a21, a22
        piv[i, 0], piv[i, 1], piv[i, 2] = p0, p1, 2
    if not ok:
        return False, w00, w01, w02, w10, w11, w12, w20, w21, w22, x0, x1, x2
    if forward:
        x0, x1, x2 = _solve3(p0, p1, a00, a01, a02, a10, a11, a12, a20, a21, a22, b0, b1, b2)
        x[i, 0], x[i, 1], x[i, 2] = x0, x1, x2
    if i < m - 1:
        u = upper[i + 1]
        w00, w10, w20 = _solve3(p0, p1, a00, a01, a02, a10, a11, a12, a20, a21, a22,
                                u[0, 0], u[1, 0], u[2, 0])
        w01, w11, w21 = _solve3(p0, p1, a00, a01, a02, a10, a11, a12, a20, a21, a22,
                                u[0, 1], u[1, 1], u[2, 1])
        w02, w12, w22 = _solve3(p0, p1, a00, a01, a02, a10, a11, a12, a20, a21, a22,
                                u[0, 2], u[1, 2], u[2, 2])
        g = w[i]
        g[0, 0], g[0, 1], g[0, 2] = w00, w01, w02
        g[1, 0], g[1, 1], g[1, 2] = w10, w11, w12
        g[2, 0], g[2, 1], g[2, 2] = w20, w21, w22
    return True, w00, w01, w02, w10, w11, w12, w20, w21, w22, x0, x1, x2


@unmanaged
def solve(lower, lu, piv, w, rhs, x):
    """``x = J^-1 rhs`` for rhs (n-2, 3) with the factors of :func:`factor`."""
    m = len(rhs)
    x0 = x1 = x2 = 0.0
    for i in range(m):
        b0, b1, b2 = rhs[i, 0], rhs[i, 1], rhs[i, 2]
        if i > 0:
            lo = lower[i]
            b0 -= (lo[0, 0] * x0 + lo[0, 1] * x1) + lo[0, 2] * x2
            b1 -= (lo[1, 0] * x0 + lo[1, 1] * x1) + lo[1, 2] * x2
            b2 -= (lo[2, 0] * x0 + lo[2, 1] * x1) + lo[2, 2] * x2
        f = lu[i]
        x0, x1, x2 = _solve3(piv[i, 0], piv[i, 1], f[0, 0], f[0, 1], f[0, 2], f[1, 0],
                             f[1, 1], f[1, 2], f[2, 0], f[2, 1], f[2, 2], b0, b1, b2)
        x[i, 0], x[i, 1], x[i, 2] = x0, x1, x2
    _back(w, x)


@inlined
def _back(w, x):
    """The back substitution ``x_i -= W_i x_(i+1)`` of :func:`solve`."""
    for i in range(len(x) - 2, -1, -1):
        g = w[i]
        x0 = x[i, 0] - ((g[0, 0] * x[i + 1, 0] + g[0, 1] * x[i + 1, 1]) + g[0, 2] * x[i + 1, 2])
        x1 = x[i, 1] - ((g[1, 0] * x[i + 1, 0] + g[1, 1] * x[i + 1, 1]) + g[1, 2] * x[i + 1, 2])
        x2 = x[i, 2] - ((g[2, 0] * x[i + 1, 0] + g[2, 1] * x[i + 1, 1]) + g[2, 2] * x[i + 1, 2])
        x[i, 0], x[i, 1], x[i, 2] = x0, x1, x2
