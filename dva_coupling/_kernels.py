"""numba kernels of the absorber coupling (NumPy twins: tests/naive_coupling.py).

Every kernel loops over fixed-frame frequencies and solves a small dense system per frequency (n_a ≤ a few
tens of absorbers), where an in-register Gaussian elimination beats a LAPACK call per frequency.
"""
from __future__ import annotations

from pip_tunnel.config import njit


@njit
def _lu_solve(a, b):
    """Solve a x = b in place (a (n, n) destroyed, b (n, m) overwritten); 0 on success, 1 if singular."""
    n = a.shape[0]
    m = b.shape[1]
    for col in range(n):
        piv = col
        big = abs(a[col, col])
        for r in range(col + 1, n):
            v = abs(a[r, col])
            if v > big:
                big = v
                piv = r
        if big == 0.0:
            return 1
        if piv != col:
            for c in range(n):
                t = a[col, c]
                a[col, c] = a[piv, c]
                a[piv, c] = t
            for c in range(m):
                t = b[col, c]
                b[col, c] = b[piv, c]
                b[piv, c] = t
        inv = 1.0 / a[col, col]
        for r in range(col + 1, n):
            f = a[r, col] * inv
            if f != 0.0:
                for c in range(col + 1, n):
                    a[r, c] -= f * a[col, c]
                for c in range(m):
                    b[r, c] -= f * b[col, c]
    for col in range(n - 1, -1, -1):
        inv = 1.0 / a[col, col]
        for c in range(m):
            s = b[col, c]
            for k in range(col + 1, n):
                s -= a[col, k] * b[k, c]
            b[col, c] = s * inv
    return 0


@njit
def _coupled_kernel(h, kstar, z0, z, status):
    """z[w] = (I − h[w] diag(kstar[w]))⁻¹ z0[w] for every frequency w (seed Eq. 29 with K_d*).

    h : complex128 (n_w, n_a, n_a); kstar : complex128 (n_w, n_a); z0, z : complex128 (n_w, n_a, n_rhs);
    status : int64 (n_w,), 1 where the system is singular (z left at 0 there).
    """
    n_w, n_a = kstar.shape
    n_rhs = z0.shape[2]
    a = h[0].copy()
    b = z0[0].copy()
    for w in range(n_w):
        for i in range(n_a):
            for j in range(n_a):
                a[i, j] = -h[w, i, j] * kstar[w, j]
            a[i, i] += 1.0
            for c in range(n_rhs):
                b[i, c] = z0[w, i, c]
        status[w] = _lu_solve(a, b)
        for i in range(n_a):
            for c in range(n_rhs):
                z[w, i, c] = b[i, c] if status[w] == 0 else 0.0
