"""numba kernels of the absorber coupling (NumPy twins: tests/twins/naive_coupling.py).

Every kernel loops over fixed-frame frequencies. The coupled and realisation kernels solve a small dense system
per frequency (n_a ≤ a few tens of absorbers), where an in-register Gaussian elimination beats a LAPACK call per
frequency; the modal kernel evaluates identical absorbers in the eigenbasis of H (dva_coupling/row_modes.py)
without a solve.
"""
from __future__ import annotations

import numpy as np

from pip_tunnel.config import njit
from pip_tunnel.linalg import solve_inplace as _lu_solve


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


@njit
def _energy_realisation_kernel(h, ksolve, kstar, z0, c0, b, p, out, status):
    """Energy per frequency of the strip with absorbers, one realisation.

    e[w] = c0[w] + 2 Re(b[w]ᴴ f) + fᴴ p[w] f,  f = kstar[w] ⊙ (I − h[w] diag(ksolve[w]))⁻¹ z0[w]
    (ksolve = kstar: seed Eq. 29 with K_d*; ksolve = k_d reproduces the equation as printed).

    h, p : complex128 (n_w, n_a, n_a); ksolve, kstar, z0, b : complex128 (n_w, n_a); c0 : float64 (n_w,);
    out : float64 (n_w,); status : int64 (n_w,) (1: singular).
    """
    n_w, n_a = kstar.shape
    a = np.empty((n_a, n_a), np.complex128)
    x = np.empty((n_a, 1), np.complex128)
    for w in range(n_w):
        for i in range(n_a):
            for j in range(n_a):
                a[i, j] = -h[w, i, j] * ksolve[w, j]
            a[i, i] += 1.0
            x[i, 0] = z0[w, i]
        status[w] = _lu_solve(a, x)
        e = c0[w]
        if status[w] == 0:
            for i in range(n_a):
                x[i, 0] *= kstar[w, i]
            cross = 0j
            quad = 0j
            for i in range(n_a):
                cross += np.conj(b[w, i]) * x[i, 0]
                s = 0j
                for j in range(n_a):
                    s += p[w, i, j] * x[j, 0]
                quad += np.conj(x[i, 0]) * s
            e += 2.0 * cross.real + quad.real
        out[w] = e


@njit
def _energy_modal_kernel(lam, ksolve, kstar, c0, beta, t, ok, out, status):
    """Energy per frequency of identical absorbers in the eigenbasis of H (dva_coupling/row_modes.py, Eq. 1).

    e[w] = c0[w] + 2 Re Σ_i beta[w, i] g_i + gᴴ t[w] g,  g_i = kstar[w] / (1 − ksolve[w] lam[w, i]),
    t[w] Hermitian, so gᴴtg = Σ_i t_ii |g_i|² + 2 Re Σ_{i<j} conj(g_i) t_ij g_j (half the products).

    lam, beta : complex128 (n_w, n); ksolve, kstar : complex128 (n_w,); c0 : float64 (n_w,);
    t : complex128 (n_w, n, n); ok : bool (n_w,), only these frequencies are evaluated (out = NaN elsewhere, for
    the solve); out : float64 (n_w,); status : int64 (n_w,) (1: singular, 1 − k_s λ_i = 0).
    """
    n_w, n = lam.shape
    g = np.empty(n, np.complex128)
    for w in range(n_w):
        if not ok[w]:
            out[w] = np.nan
            continue
        singular = False
        for i in range(n):
            den = 1.0 - ksolve[w] * lam[w, i]
            if den == 0.0:
                singular = True
                break
            g[i] = kstar[w] / den
        if singular:
            status[w] = 1
            out[w] = np.nan
            continue
        cross = 0j
        diag = 0.0
        off = 0j
        for i in range(n):
            gi = g[i]
            cross += beta[w, i] * gi
            diag += t[w, i, i].real * (gi.real * gi.real + gi.imag * gi.imag)
            s = 0j
            for j in range(i + 1, n):
                s += t[w, i, j] * g[j]
            off += np.conj(gi) * s
        out[w] = c0[w] + 2.0 * cross.real + diag + 2.0 * off.real



# ---- strong coupling (dva_coupling/strong.py): the two anti-diagonal sums of each GMRES product -----------------
# NumPy twins: tests/twins/naive_strong.py (tested in tests/dva_coupling/test_strong_kernels.py). Each replaces a
# gather through a strided "skew" view of a zero-padded buffer, an elementwise product with a complex128 copy of
# a table and a skinny matrix product (one dimension n_axles = 8) by one pass along the contiguous axis over the
# live bins only: the complex64 tables are read as stored (half the memory traffic; the product with Δk/2π is the
# same float64 operation), no padded buffers nor (n_p, n_q) temporaries, and no BLAS call, whose threads stall on
# such small products on a shared machine. All floor positions of a layout are summed in one pass.


@njit
def _floor_load_kernel(phase, forces, tab, scale, c0, c_lo, c_hi, acc):
    """acc[i, p, m] = scale Σ_r tab[i, r, p, m] Σ_n phase[p, n] forces[r, n, c0 + m − p], and 0 where the column
    c0 + m − p is outside [c_lo, c_hi] (bins outside the moving-frame band).

    The axle forces as one moving line load on the bins of the floor response, times the receptance of each floor
    position i: with c0 = 1 + J + N/2, column c0 + m − p of the force spectra is q = m − p (p = −J..J the
    wavenumber, m = 1..M the fixed-frame bin; row index p + J, column index m − 1).

    phase : complex128 (n_p, n_axles), e^{ik_p x_n} [-]; forces : complex128 (2, n_axles, N) [N s];
    tab : complex64 or complex128 (n_y, 2, n_p, M), H̄_{y_i, r}(k_p, ω_m) [m²/N]; scale : float, Δk/2π [1/m];
    c0, c_lo, c_hi : int, 0 ≤ c_lo, c_hi < N; acc : complex128 (n_y, n_p, M), written [m s].
    """
    n_y = tab.shape[0]
    n_p, n_ax = phase.shape
    M = tab.shape[3]
    if c_lo < 0 or c_hi >= forces.shape[2]:
        raise ValueError("_floor_load_kernel: the columns [c_lo, c_hi] are outside the force spectra")
    s0 = np.empty(M, np.complex128)
    s1 = np.empty(M, np.complex128)
    for p in range(n_p):
        lo = max(0, c_lo - c0 + p)                  # the m whose column c0 + m − p is in [c_lo, c_hi]
        hi = min(M - 1, c_hi - c0 + p)
        acc[:, p, :] = 0.0
        if hi < lo:
            continue
        # inner loops over contiguous 1-D slices from index 0: numba then drops the negative-index wraparound
        # and LLVM vectorises them (3x faster than indexing the full arrays with bin indices, measured)
        a0 = s0[:hi + 1 - lo]
        a1 = s1[:hi + 1 - lo]
        a0[:] = 0.0
        a1[:] = 0.0
        for n in range(n_ax):                       # axle outer, bin inner: contiguous reads of the spectra
            a = phase[p, n]
            f0 = forces[0, n, c0 - p + lo:c0 - p + hi + 1]
            f1 = forces[1, n, c0 - p + lo:c0 - p + hi + 1]
            for k in range(a0.size):
                a0[k] += a * f0[k]
                a1[k] += a * f1[k]
        for i in range(n_y):                        # the line load's bins are shared by every floor position
            t0 = tab[i, 0, p, lo:hi + 1]
            t1 = tab[i, 1, p, lo:hi + 1]
            out = acc[i, p, lo:hi + 1]
            for k in range(out.size):
                out[k] = scale * (t0[k] * a0[k] + t1[k] * a1[k])


@njit
def _axle_field_kernel(ph, hy, scale, tp, j0, out):
    """out[r, n, q] += scale Σ_p ph[n, p] Σ_i hy[i, r, p, q] t_i(p, j0 + q + p): the rail displacement under the
    axles from the absorbers of every floor position i, both rails.

    t_i(p, m) = Σ_d f_d(ω_m) e^{ik_p x_d} over the absorbers at floor position i is tp[i, p, m − 1] for
    1 ≤ m ≤ M, conj(tp[i, −p, −m − 1]) for −M ≤ m ≤ −1 (f(−ω) = f(ω)*, k_−p = −k_p) and 0 at m = 0 and beyond
    ±M; m = j0 + q + p is the fixed-frame bin of moving-frame bin q (ω̃ = ω − kv). p = −J..J is row p + J.

    ph : complex128 (n_axles, n_p), e^{−ik_p x_n} [-]; hy : complex64 or complex128 (n_y, 2, n_p, n_q),
    H̄_{r, y_i}(k_p, ω_{p+q}) [m²/N]; scale : float, Δk/2π [1/m]; tp : complex128 (n_y, n_p, M) [N s];
    j0 : int, the first moving-frame bin; out : complex128 (2, n_axles, n_q), accumulated [m s].
    """
    n_y = hy.shape[0]
    n_ax, n_p = ph.shape
    n_q = hy.shape[3]
    M = tp.shape[2]
    J = (n_p - 1) // 2
    w = np.empty(n_q, np.complex128)
    for r in range(2):
        for p in range(n_p):
            d = j0 + p - J                          # m = d + q
            qa, qb = max(0, -M - d), min(n_q - 1, M - d)            # the q with |m| <= M
            if qb < qa:
                continue
            ws = w[qa:qb + 1]                       # 1-D slices from 0, as in _floor_load_kernel
            ws[:] = 0.0
            q1, q2 = max(qa, 1 - d), min(qb, -1 - d)                # m ≥ 1 from q1, m ≤ −1 up to q2
            for i in range(n_y):
                if q1 <= qb:
                    h = hy[i, r, p, q1:qb + 1]
                    t = tp[i, p, d + q1 - 1:d + qb]
                    wp = w[q1:qb + 1]
                    for k in range(h.size):
                        wp[k] += h[k] * t[k]
                if qa <= q2:                        # row −p, read backwards from m = −(d + qa)
                    h = hy[i, r, p, qa:q2 + 1]
                    t = tp[i, n_p - 1 - p, -d - q2 - 1:-d - qa][::-1]
                    wn = w[qa:q2 + 1]
                    for k in range(h.size):
                        wn[k] += h[k] * np.conj(t[k])
            for n in range(n_ax):
                a = scale * ph[n, p]
                o = out[r, n, qa:qb + 1]
                for k in range(ws.size):
                    o[k] += a * ws[k]
