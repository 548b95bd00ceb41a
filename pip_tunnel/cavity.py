"""Soil around a cylindrical cavity (outer pipe of the Pipe-in-Pipe model), per ring mode.

Physics: PHYSICS.md §2.2. Displacements u = ∇φ + ∇×(ψ e_x) + ∇×∇×(χ e_x) with
φ = A Z_n(α r), ψ = B Z_n(β r), χ = C Z_n(β r) (angular factors per family), α² = k² − k_p²,
β² = k² − k_s², Re α, Re β ≥ 0, fields ∝ exp(i(ωt − kx)). Z_n = K_n outside a cavity, I_n inside a solid
cylinder. ``U(r)`` maps (A, B, C) to (u_r, u_θ, u_x) and ``T(r)`` to the traction t = σ·e_r.

Ring-mode families (components ordered (r, θ, x)):

* family S (index 0): u_r, u_x, t_r, t_x ∝ cos nθ; u_θ, t_θ ∝ sin nθ;
* family A (index 1): u_r, u_x, t_r, t_x ∝ sin nθ; u_θ, t_θ ∝ cos nθ (amplitudes with a plus sign), which is
  family S with m = −n in the formulas, Bessel order kept n.
* n = 0: the (r, x) block decouples from θ. Family S returns the axisymmetric P-SV block and, in its θθ
  entry, the torsional term (as the anchor table does); family A returns only the torsional θθ entry and
  zeros elsewhere (its r and x motions vanish identically).

Sign conventions (anchor README §1 item 3): the traction applied TO the soil on the cavity wall is
T = −σ·e_r (the soil's outward normal is −e_r). The cavity stiffness K_cav = −T(a) U(a)⁻¹ maps wall
displacement to that traction [N/m³]; the compliance C = K_cav⁻¹ [m³/N]. The soil pushes on the shell with
+σ·e_r = −K_cav u, so the shell ring-mode equation is (D_sh + K_cav) u = q_ext. For a solid cylinder the
stiffness is +T(a) U(a)⁻¹ (traction σ·e_r applied to its own outer face). In the field functions the
bottom block is t = σ·e_r itself, so at r = radius it equals −K_cav (cavity) or +K_cyl (cylinder).

Families are related by a rotation of π/(2n): K_A = D K_S D with D = diag(1, −1, 1) for n ≥ 1 (the kernels
compute family S and obtain A by sign flips of the rθ, θr, θx, xθ entries; the NumPy twin builds A from
m = −n independently). The same holds for the shell, so a coupled PiP solve needs family S only.

Accuracy and ω → 0. The potential basis degenerates as α → β: the P and SV columns of U become parallel as
ω → 0 at fixed k, and the P and SH columns when n ≫ |β| a. Results stay finite for k ≠ 0 but lose digits
(:func:`rounding_estimate`, an upper bound; a warning is raised above 1e-6). At ω = 0 exactly (which a
moving-frame grid ω = ω̃ + k v hits on its anti-diagonal) the undamped static limit (sgn 0 = 0) is returned,
extrapolated from ω² = h and 2h (Richardson on the analytic dependence on ω²; 1e-10 to 8e-10 against
60-digit mpmath). k = 0 with ω = 0 is rejected (the 2D static cavity has no finite stiffness for n ≤ 1).

Kernel interface (for the coupled PiP solve)
-------------------------------------------
``_mode_kernel(n, k, alpha, beta, kp2, lam, mu, radius, za0, za1, zb0, zb1, kind, compliance, out)``
fills ``out[2, 3, 3]`` (family, displacement/traction row (r,θ,x), column (r,θ,x)) for one (k, ω, n):

* ``n`` int ≥ 0; ``k`` float [rad/m]; ``alpha``, ``beta`` complex [1/m] with Re ≥ 0 (see
  :func:`radial_wavenumbers`); ``kp2`` = ρω²/(λ*+2μ*) complex [1/m²]; ``lam``, ``mu`` = λ*, μ* complex [Pa];
  ``radius`` float [m];
* ``za0, za1`` = Z_n(α a), Z_{n+1}(α a) and ``zb0, zb1`` the same at β a, each pair up to a common factor
  (scaled values, or simply 1 and the ratio Z_{n+1}/Z_n from :func:`pip_tunnel.bessel.kv_ratio_orders`);
* ``kind`` = −1 for the cavity (K_n outside, result K_cav = −T U⁻¹) or +1 for the solid cylinder (I_n,
  result +T U⁻¹); ``compliance`` False for the stiffness, True for its inverse.

``_mode_grid_kernel(n, k, alpha, beta, kp2, lam, mu, radius, ra, rb, kind, compliance, out)`` loops it over
flat (k, ω) points × modes: ``k, alpha, beta, kp2, lam, mu`` shape (P,), ``n`` shape (M,),
``ra, rb`` = ratios Z_{n+1}/Z_n at α a, β a of shape (P, n_max+1), ``out`` shape (P, M, 2, 3, 3).
No allocation and no np.linalg inside: explicit 3×3 pivoted elimination in scalar complex arithmetic;
~130 ns per (k, ω, n), both families, on one core (plus ~1 µs per (k, ω) point for the two ratio tables of
41 orders). These kernels handle ω ≠ 0 only; for ω = 0 combine two calls as :func:`_evaluate` does.
"""
from __future__ import annotations

import warnings

import numpy as np
from scipy import special

from . import _checks as chk
from .bessel import kv_ratio_orders
from .config import njit

__all__ = [
    "cavity_compliance",
    "cavity_stiffness",
    "cavity_field",
    "solid_cylinder_stiffness",
    "solid_cylinder_field",
    "radial_wavenumbers",
    "rounding_estimate",
]

# --------------------------------------------------------------------------------------------------
# kernels
# --------------------------------------------------------------------------------------------------


@njit
def _radial(n, q, r, z0, z1, kind):
    """f = Z_n(q r), f' and f'' (d/dr), from Z_n and Z_{n+1} at q r.

    Z_n' = kind·Z_{n+1} + (n/z) Z_n (kind −1 for K_n, +1 for I_n); f'' from the modified Bessel equation.
    """
    fp = kind * q * z1 + (n / r) * z0
    fpp = (q * q + (n * n) / (r * r)) * z0 - fp / r
    return z0, fp, fpp


@njit
def _ut(m, k, beta, kp2, lam, mu, r, a0, a1, a2, b0, b1, b2):
    """Rows of U (u_r, u_θ, u_x) and T (σ_rr, σ_rθ, σ_rx) on columns (A, B, C), PHYSICS.md §2.2.

    m = +n (family S) or −n (family A). Returns 18 complex scalars, row-major U then T.
    """
    ik = 1j * k
    mr = m / r
    mr2 = m / (r * r)
    b2sq = beta * beta
    # displacements
    ur_a, ur_b, ur_c = a1, mr * b0, -ik * b1
    ut_a, ut_b, ut_c = -mr * a0, -b1, ik * mr * b0
    ux_a, ux_b, ux_c = -ik * a0, 0.0j, -b2sq * b0
    # radial derivatives
    dur_a, dur_b, dur_c = a2, mr * b1 - mr2 * b0, -ik * b2
    dut_a, dut_b, dut_c = -(mr * a1 - mr2 * a0), -b2, ik * (mr * b1 - mr2 * b0)
    dux_a, dux_b, dux_c = -ik * a1, 0.0j, -b2sq * b1
    # σ_rr = λ ∇·u + 2μ ∂_r u_r with ∇·u = −k_p² φ (not α² φ)
    srr_a = -lam * kp2 * a0 + 2.0 * mu * dur_a
    srr_b = 2.0 * mu * dur_b
    srr_c = 2.0 * mu * dur_c
    srt_a = mu * (-mr * ur_a + dut_a - ut_a / r)
    srt_b = mu * (-mr * ur_b + dut_b - ut_b / r)
    srt_c = mu * (-mr * ur_c + dut_c - ut_c / r)
    srx_a = mu * (-ik * ur_a + dux_a)
    srx_b = mu * (-ik * ur_b + dux_b)
    srx_c = mu * (-ik * ur_c + dux_c)
    return (ur_a, ur_b, ur_c, ut_a, ut_b, ut_c, ux_a, ux_b, ux_c,
            srr_a, srr_b, srr_c, srt_a, srt_b, srt_c, srx_a, srx_b, srx_c)


@njit
def _abs1(z):
    """|Re| + |Im|: a cheap pivot size."""
    return abs(z.real) + abs(z.imag)


@njit
def _eliminate(piv, row, col):
    """row − (row[col]/piv[col]) piv for 6-tuples (3 matrix entries, 3 right-hand sides)."""
    f = row[col] / piv[col]
    return (row[0] - f * piv[0], row[1] - f * piv[1], row[2] - f * piv[2],
            row[3] - f * piv[3], row[4] - f * piv[4], row[5] - f * piv[5])


@njit
def _right_divide(p, q, scale):
    """scale · P Q⁻¹ for row-major 9-tuples P, Q (returned as a row-major 9-tuple).

    Solves Qᵀ Xᵀ = Pᵀ by Gaussian elimination with partial pivoting in scalar arithmetic: several times more
    accurate than the adjugate when Q is ill conditioned (ω → 0, large n), and allocation-free.
    """
    # rows of the augmented system: column c of Q, then column c of P (one right-hand side per row of P)
    r0 = (q[0], q[3], q[6], p[0], p[3], p[6])
    r1 = (q[1], q[4], q[7], p[1], p[4], p[7])
    r2 = (q[2], q[5], q[8], p[2], p[5], p[8])
    if _abs1(r1[0]) > _abs1(r0[0]) and _abs1(r1[0]) >= _abs1(r2[0]):
        r0, r1 = r1, r0
    elif _abs1(r2[0]) > _abs1(r0[0]):
        r0, r2 = r2, r0
    r1 = _eliminate(r0, r1, 0)
    r2 = _eliminate(r0, r2, 0)
    if _abs1(r2[1]) > _abs1(r1[1]):
        r1, r2 = r2, r1
    r2 = _eliminate(r1, r2, 1)
    # back substitution for the three right-hand sides j (row j of X)
    x2 = (r2[3] / r2[2], r2[4] / r2[2], r2[5] / r2[2])
    x1 = ((r1[3] - r1[2] * x2[0]) / r1[1], (r1[4] - r1[2] * x2[1]) / r1[1], (r1[5] - r1[2] * x2[2]) / r1[1])
    x0 = ((r0[3] - r0[1] * x1[0] - r0[2] * x2[0]) / r0[0],
          (r0[4] - r0[1] * x1[1] - r0[2] * x2[1]) / r0[0],
          (r0[5] - r0[1] * x1[2] - r0[2] * x2[2]) / r0[0])
    return (scale * x0[0], scale * x1[0], scale * x2[0],
            scale * x0[1], scale * x1[1], scale * x2[1],
            scale * x0[2], scale * x1[2], scale * x2[2])


@njit
def _right_divide_n0(p, q, scale):
    """scale · P Q⁻¹ at n = 0, block by block: P-SV (rows/columns r, x; potentials A, C) and torsion (θ; B).

    The blocks are decoupled exactly; dividing them separately keeps the rounding of the P-SV block (ill
    conditioned as ω → 0) out of the torsional entry.
    """
    det = q[0] * q[8] - q[2] * q[6]
    s = scale / det
    rr = s * (p[0] * q[8] - p[2] * q[6])
    rx = s * (p[2] * q[0] - p[0] * q[2])
    xr = s * (p[6] * q[8] - p[8] * q[6])
    xx = s * (p[8] * q[0] - p[6] * q[2])
    z = 0.0j
    return (rr, z, rx, z, scale * p[4] / q[4], z, xr, z, xx)


@njit
def _store_families(m9, n, out, row0):
    """Write a family-S 3×3 block into out[0, row0:row0+3] and its family-A image into out[1, ...].

    Family A is family S rotated by π/(2n) with u_θ, t_θ negated, so A = D S D with D = diag(1, −1, 1):
    the rθ, θr, θx, xθ entries change sign (exact for n ≥ 1, verified by the numpy twin that builds A
    from m = −n). At n = 0 family A keeps only the torsional θθ entry (r and x motions vanish identically).
    """
    for i in range(3):
        for j in range(3):
            v = m9[3 * i + j]
            out[0, row0 + i, j] = v
            if n == 0:
                out[1, row0 + i, j] = v if (i == 1 and j == 1) else 0.0
            elif (i == 1) != (j == 1):
                out[1, row0 + i, j] = -v
            else:
                out[1, row0 + i, j] = v


@njit
def _mode_kernel(n, k, alpha, beta, kp2, lam, mu, radius, za0, za1, zb0, zb1, kind, compliance, out):
    """Wall stiffness (or compliance) of one ring mode, both families; see the module docstring."""
    a0, a1, a2 = _radial(n, alpha, radius, za0, za1, kind)
    b0, b1, b2 = _radial(n, beta, radius, zb0, zb1, kind)
    e = _ut(float(n), k, beta, kp2, lam, mu, radius, a0, a1, a2, b0, b1, b2)
    u = e[0:9]
    t = e[9:18]
    p, q = (u, t) if compliance else (t, u)
    if n == 0:
        res = _right_divide_n0(p, q, float(kind))
    else:
        res = _right_divide(p, q, float(kind))
    _store_families(res, n, out, 0)


@njit
def _mode_flat_kernel(n, k, alpha, beta, kp2, lam, mu, radius, ra, rb, kind, compliance, out):
    """_mode_kernel over flat arrays of length P (one n per point); ra, rb = Z_{n+1}/Z_n, out (P, 2, 3, 3)."""
    for i in range(n.shape[0]):
        _mode_kernel(n[i], k[i], alpha[i], beta[i], kp2[i], lam[i], mu[i], radius,
                     1.0 + 0.0j, ra[i], 1.0 + 0.0j, rb[i], kind, compliance, out[i])


@njit
def _mode_grid_kernel(n, k, alpha, beta, kp2, lam, mu, radius, ra, rb, kind, compliance, out):
    """_mode_kernel over P (k, ω) points × M modes; see the module docstring for shapes."""
    for i in range(k.shape[0]):
        for j in range(n.shape[0]):
            nj = n[j]
            _mode_kernel(nj, k[i], alpha[i], beta[i], kp2[i], lam[i], mu[i], radius,
                         1.0 + 0.0j, ra[i, nj], 1.0 + 0.0j, rb[i, nj], kind, compliance, out[i, j])


@njit
def _field_kernel(n, k, alpha, beta, kp2, lam, mu, radius, r, bes_a, bes_r, kind, out):
    """Field at radius r per unit wall displacement, flat over P points.

    Parameters
    ----------
    n : ndarray(int64), shape (P,)
    k, r : ndarray(float), shape (P,)
    alpha, beta, kp2, lam, mu : ndarray(complex), shape (P,)
    radius : float
    bes_a : ndarray(complex), shape (P, 4)
        (Z_n(α a), Z_{n+1}(α a), Z_n(β a), Z_{n+1}(β a)), each α/β pair up to a common factor.
    bes_r : ndarray(complex), shape (P, 4)
        The same at r, with the SAME factors as bes_a (so bes_r[:, 0]/bes_a[:, 0] = Z_n(α r)/Z_n(α a)).
    kind : int
        −1 (K_n, cavity) or +1 (I_n, cylinder).
    out : ndarray(complex), shape (P, 2, 6, 3)
        Rows (u_r, u_θ, u_x, t_r, t_θ, t_x) with t = σ·e_r at r; columns the wall displacement (r, θ, x).
    """
    for i in range(n.shape[0]):
        ni = n[i]
        a0, a1, a2 = _radial(ni, alpha[i], radius, bes_a[i, 0], bes_a[i, 1], kind)
        b0, b1, b2 = _radial(ni, beta[i], radius, bes_a[i, 2], bes_a[i, 3], kind)
        c0, c1, c2 = _radial(ni, alpha[i], r[i], bes_r[i, 0], bes_r[i, 1], kind)
        d0, d1, d2 = _radial(ni, beta[i], r[i], bes_r[i, 2], bes_r[i, 3], kind)
        ea = _ut(float(ni), k[i], beta[i], kp2[i], lam[i], mu[i], radius, a0, a1, a2, b0, b1, b2)
        er = _ut(float(ni), k[i], beta[i], kp2[i], lam[i], mu[i], r[i], c0, c1, c2, d0, d1, d2)
        ua = ea[0:9]
        if ni == 0:
            _store_families(_right_divide_n0(er[0:9], ua, 1.0), ni, out[i], 0)
            _store_families(_right_divide_n0(er[9:18], ua, 1.0), ni, out[i], 3)
        else:
            _store_families(_right_divide(er[0:9], ua, 1.0), ni, out[i], 0)
            _store_families(_right_divide(er[9:18], ua, 1.0), ni, out[i], 3)


@njit
def _kv_ratio_walk(za, zr, n, rho_a0, rho_r0, rho_a, rho_r, prod):
    """Per point: ρ_n = K_{n+1}/K_n at za and zr, and K_n(zr)/K_n(za) / (K_0(zr)/K_0(za)).

    Walks the ratio recurrence ρ_j = 1/ρ_{j−1} + 2j/z up to each point's own order (no (P, n_max) table,
    no overflow); the product Π_{j<n} ρ_j(zr)/ρ_j(za) is bounded by (a/r)^n-like decay for r ≥ a.

    Parameters
    ----------
    za, zr : ndarray(complex), shape (P,)   arguments q a and q r (zr = za when only the wall is needed)
    n : ndarray(int64), shape (P,)
    rho_a0, rho_r0 : ndarray(complex), shape (P,)   K_1/K_0 at za, zr
    rho_a, rho_r, prod : ndarray(complex), shape (P,)   outputs
    """
    for i in range(n.shape[0]):
        a = rho_a0[i]
        b = rho_r0[i]
        p = 1.0 + 0.0j
        ta = 2.0 / za[i]
        tb = 2.0 / zr[i]
        for j in range(1, n[i] + 1):
            p *= b / a
            a = 1.0 / a + j * ta
            b = 1.0 / b + j * tb
        rho_a[i] = a
        rho_r[i] = b
        prod[i] = p


# --------------------------------------------------------------------------------------------------
# argument handling
# --------------------------------------------------------------------------------------------------


def radial_wavenumbers(soil, k, omega, damping_sign=None):
    """Radial wavenumbers and damped moduli of the soil (PHYSICS.md §0.2, §2.2).

    Parameters
    ----------
    soil : Soil
    k : array_like(float)  axial wavenumber [rad/m]
    omega : array_like(float)  angular frequency [rad/s]
    damping_sign : array_like(float), optional
        Sign multiplying the loss terms; default sgn ω. (0 gives the undamped moduli.)

    Returns
    -------
    alpha, beta : ndarray(complex)
        sqrt(k² − k_p²), sqrt(k² − k_s²) [1/m], Re ≥ 0; where Re = 0 (undamped, propagating) the sign of
        Im follows sgn ω, the limit of the damped branch (outgoing waves).
    kp2 : ndarray(complex)  ρω²/(λ*+2μ*) [1/m²]
    lam, mu : ndarray(complex)  λ*, μ* [Pa]
    All of the broadcast shape of k and omega.
    """
    k, omega = np.broadcast_arrays(np.asarray(k, dtype=float), np.asarray(omega, dtype=float))
    sgn = np.sign(omega) if damping_sign is None else np.broadcast_to(np.asarray(damping_sign, float), omega.shape)
    lam, mu = soil.complex_moduli(sgn)
    rw2 = soil.density * omega**2
    kp2 = rw2 / (lam + 2.0 * mu)
    ks2 = rw2 / mu
    out = []
    for q2 in (k**2 - kp2, k**2 - ks2):
        q = np.sqrt(q2.astype(complex))
        # np.sqrt follows the sign of a zero imaginary part; fix the branch on the imaginary axis explicitly
        on_axis = q.real == 0.0
        q = np.where(on_axis, 1j * np.sign(omega) * np.abs(q.imag), q)
        out.append(q)
    return out[0], out[1], kp2.astype(complex), lam, mu


def rounding_estimate(soil, radius, n, k, omega):
    """Upper-bound estimate of the relative rounding error, 100 ε (k² + (1+n) n²/a²) / |k_s² − k_p²|.

    The potential basis degenerates as α → β (ω → 0 at fixed k, and n ≫ |β| a), where the P and SV (or
    P and SH) columns of U become nearly parallel; the error of K_cav grows like ε times a condition
    number. This heuristic was fitted to errors measured against 60-digit mpmath (random n ≤ 50,
    |k| ≤ 20 rad/m, 0.01 ≤ |f| ≤ 100 Hz, hard and soft soil, a = 5.85 m): the measured error was at most
    ~1/10 of it and typically 1/200. At ω = 0 (static limit by extrapolation) it is 1e-9 (measured ≤ 8e-10).

    Parameters
    ----------
    soil : Soil
    radius : float  [m]
    n, k, omega : array_like  ring order, wavenumber [rad/m], angular frequency [rad/s] (broadcast)

    Returns
    -------
    ndarray(float), broadcast shape
    """
    n, k, omega = np.broadcast_arrays(np.asarray(n, float), np.asarray(k, float), np.asarray(omega, float))
    gap = soil.density * omega**2 * abs(1.0 / soil.shear_modulus - 1.0 / soil.p_modulus)
    with np.errstate(divide="ignore"):
        est = 100 * np.finfo(float).eps * (k**2 + (1.0 + n) * (n / radius) ** 2) / gap
    return np.where(omega == 0, 1e-9, est)


#: warn when :func:`rounding_estimate` exceeds this relative error
_ROUNDING_WARN = 1e-6
#: static limit: evaluate at k_s² = _STATIC_X (k² + n²/a²), i.e. balance the O(ω⁴) Richardson remainder
#: against the rounding (ε/_STATIC_X); _STATIC_X ≈ (7.5 ε)^(1/3)
_STATIC_X = 1.2e-5


def _check_modes(soil, radius, n, k, omega, r=None, *, inside=False):
    radius = chk.positive("radius", radius, "m")
    n = np.asarray(n)
    if n.dtype.kind not in "iu":
        raise ValueError(f"n must be an integer array (ring-mode orders), got dtype {n.dtype}")
    if np.any(n < 0):
        raise ValueError(f"n must be >= 0 (family A covers the sine modes), got min {n.min()}")
    k = chk.finite_array("k", k)
    omega = chk.finite_array("omega", omega)
    arrays = [n.astype(np.int64), k, omega]
    if r is not None:
        r = chk.finite_array("r", r)
        bad = (r < radius * (1 - 1e-14)) if not inside else (r > radius * (1 + 1e-14)) | (r <= 0)
        if np.any(bad):
            rng = f"[radius={radius}, inf)" if not inside else f"(0, radius={radius}]"
            raise ValueError(f"r must be in {rng} m, got values from {r.min()} to {r.max()}")
        arrays.append(r)
    shape = np.broadcast_shapes(*(a.shape for a in arrays))
    flat = [np.broadcast_to(a, shape).ravel() for a in arrays]
    if np.any((flat[1] == 0) & (flat[2] == 0)):
        raise ValueError(
            "k = 0 together with omega = 0 is singular (2D static cavity: rigid-body and antiplane modes have "
            "no finite static stiffness); use a nonzero k or omega"
        )
    # the (k, omega[, r]) points without n: Bessel tables are built once per such point, then gathered
    sub_shape = np.broadcast_shapes(*(a.shape for a in arrays[1:]))
    sub = [np.broadcast_to(a, sub_shape).ravel() for a in arrays[1:]]
    size = int(np.prod(sub_shape, dtype=np.int64))
    idx = np.broadcast_to(np.arange(size).reshape(sub_shape), shape).ravel()
    return radius, flat, shape, sub, idx


def _kv_walk(n, za, zr):
    """(ρ_n(za), ρ_n(zr), K_n(zr)/K_n(za)) per flat point, ρ_n = K_{n+1}/K_n."""
    k0a, k0r = special.kve(0, za), special.kve(0, zr)
    rho_a, rho_r, prod = (np.empty(n.shape, complex) for _ in range(3))
    _kv_ratio_walk(za, zr, n, special.kve(1, za) / k0a, special.kve(1, zr) / k0r, rho_a, rho_r, prod)
    return rho_a, rho_r, (k0r / k0a) * np.exp(-(zr - za)) * prod


def _iv_ratio(n, z):
    """I_{n+1}(z)/I_n(z) per flat point from ive of both orders (the cylinder check only: clarity first;
    it underflows to NaN for n ≫ |z|, caught by _check_finite)."""
    return special.ive(n + 1, z) / special.ive(n, z)


def _check_finite(out, what):
    if not np.all(np.isfinite(out)):
        bad = int(np.count_nonzero(~np.isfinite(out)))
        raise ValueError(f"{what}: {bad} non-finite entries (n too large for the argument, or omega so small "
                         "that the basis is singular); check the inputs")


def _raw_modes(soil, radius, n, k, omega, dsign, kind, compliance):
    alpha, beta, kp2, lam, mu = radial_wavenumbers(soil, k, omega, dsign)
    if kind < 0:
        ra = _kv_walk(n, alpha * radius, alpha * radius)[0]
        rb = _kv_walk(n, beta * radius, beta * radius)[0]
    else:
        ra = _iv_ratio(n, alpha * radius)
        rb = _iv_ratio(n, beta * radius)
    out = np.empty((n.size, 2, 3, 3), dtype=complex)
    _mode_flat_kernel(n, k, alpha, beta, kp2, lam, mu, radius, ra, rb, kind, compliance, out)
    return out


def _kv_tables(n, idx, za, zr=None):
    """Per flat point from tables over the sub-points: ρ_n(za) [, ρ_n(zr), K_n(zr)/K_n(za)].

    za, zr have the sub-point shape (S,); idx maps each of the P flat points to its sub-point.
    """
    n_max = int(n.max())
    rat_a = kv_ratio_orders(n_max, za)
    rho_a = rat_a[idx, n]
    if zr is None:
        return rho_a
    rat_r = kv_ratio_orders(n_max, zr)
    cum = np.ones((za.size, n_max + 1), dtype=complex)
    np.cumprod(rat_r[:, :-1] / rat_a[:, :-1], axis=1, out=cum[:, 1:])
    k0 = special.kve(0, zr) / special.kve(0, za) * np.exp(-(zr - za))
    return rho_a, rat_r[idx, n], k0[idx] * cum[idx, n]


def _raw_modes_tables(soil, radius, n, idx, k, omega, r, compliance):
    """Cavity (K_n) stiffness/compliance or field with Bessel tables per (k, ω[, r]) sub-point; ω ≠ 0."""
    alpha, beta, kp2, lam, mu = radial_wavenumbers(soil, k, omega)
    g = [x[idx] for x in (k, alpha, beta, kp2, lam, mu)]
    if r is None:
        ra = _kv_tables(n, idx, alpha * radius)
        rb = _kv_tables(n, idx, beta * radius)
        out = np.empty((n.size, 2, 3, 3), dtype=complex)
        _mode_flat_kernel(n, *g, radius, ra, rb, -1, compliance, out)
        return out
    bes_a = np.empty((n.size, 4), dtype=complex)
    bes_r = np.empty((n.size, 4), dtype=complex)
    for col, q in ((0, alpha), (2, beta)):
        rho_a, rho_r, ratio = _kv_tables(n, idx, q * radius, q * r)
        bes_a[:, col] = 1.0
        bes_a[:, col + 1] = rho_a
        bes_r[:, col] = ratio
        bes_r[:, col + 1] = ratio * rho_r
    out = np.empty((n.size, 2, 6, 3), dtype=complex)
    _field_kernel(n, *g, radius, r[idx], bes_a, bes_r, -1, out)
    return out


def _raw_field(soil, radius, n, k, omega, dsign, r, kind):
    alpha, beta, kp2, lam, mu = radial_wavenumbers(soil, k, omega, dsign)
    bes_a = np.empty((n.size, 4), dtype=complex)
    bes_r = np.empty((n.size, 4), dtype=complex)
    for col, q in ((0, alpha), (2, beta)):
        za, zr = q * radius, q * r
        if kind < 0:
            rho_a, rho_r, ratio = _kv_walk(n, za, zr)
        else:
            ia, ir = special.ive(n, za), special.ive(n, zr)
            rho_a, rho_r = _iv_ratio(n, za), _iv_ratio(n, zr)
            ratio = ir / ia * np.exp(np.abs(zr.real) - np.abs(za.real))
        bes_a[:, col] = 1.0
        bes_a[:, col + 1] = rho_a
        bes_r[:, col] = ratio
        bes_r[:, col + 1] = ratio * rho_r
    out = np.empty((n.size, 2, 6, 3), dtype=complex)
    _field_kernel(n, k, alpha, beta, kp2, lam, mu, radius, r, bes_a, bes_r, kind, out)
    return out


def _evaluate(soil, radius, n, k, omega, r=None, *, kind, compliance=False):
    """Validate, evaluate flat, handle ω = 0 by the static limit, warn on rounding, reshape."""
    radius, flat, shape, sub, idx = _check_modes(soil, radius, n, k, omega, r, inside=kind > 0)
    n, k, omega = flat[:3]
    rr = flat[3] if r is not None else None
    if kind < 0 and np.all(sub[1] != 0) and n.size and sub[0].size * (n.max() + 1) <= 4 * n.size + 4096:
        # common case: many modes per (k, ω[, r]) point; tables per point, no static limit needed
        out = _raw_modes_tables(soil, radius, n, idx, sub[0], sub[1], sub[2] if rr is not None else None,
                                compliance)
        return _finish(out, soil, radius, n, k, omega, rr, kind, shape)

    def run(sel, w, dsign):
        if rr is None:
            return _raw_modes(soil, radius, n[sel], k[sel], w, dsign, kind, compliance)
        return _raw_field(soil, radius, n[sel], k[sel], w, dsign, rr[sel], kind)

    dyn = omega != 0
    out = run(dyn, omega[dyn], None) if np.all(dyn) else None
    if out is None:
        out = np.empty((n.size,) + ((2, 3, 3) if rr is None else (2, 6, 3)), dtype=complex)
        if np.any(dyn):
            out[dyn] = run(dyn, omega[dyn], None)
        st = ~dyn
        # undamped static limit (sgn 0 = 0): K(ω²) is analytic in ω² for k ≠ 0; Richardson on ω² = h, 2h
        kappa2 = k[st] ** 2 + (n[st] / radius) ** 2
        h = _STATIC_X * kappa2 * soil.shear_modulus / soil.density
        zero = np.zeros(h.shape)
        out[st] = 2.0 * run(st, np.sqrt(h), zero) - run(st, np.sqrt(2.0 * h), zero)
    return _finish(out, soil, radius, n, k, omega, rr, kind, shape)


def _finish(out, soil, radius, n, k, omega, rr, kind, shape):
    """Reject non-finite results, warn on rounding, reshape to shape + (2, rows, 3)."""
    what = ("cavity" if kind < 0 else "solid cylinder") + ("" if rr is None else " field")
    _check_finite(out, what)
    est = rounding_estimate(soil, radius, n, k, omega)
    if kind < 0 and est.size and est.max() > _ROUNDING_WARN:
        i = int(np.argmax(est))
        warnings.warn(
            f"{what}: estimated relative rounding error up to {est[i]:.1e} (n={n[i]}, k={k[i]:g} rad/m, "
            f"omega={omega[i]:g} rad/s): the potential basis is ill conditioned as omega -> 0",
            stacklevel=4,
        )
    return out.reshape(shape + out.shape[1:])


# --------------------------------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------------------------------

_PARAMS_DOC = """
    Parameters
    ----------
    soil : Soil
        Soil around the cavity.
    radius : float
        Cavity radius a [m], > 0 (the shell mid-surface radius in thin-shell PiP).
    n : array_like(int)
        Ring-mode order(s), ≥ 0.
    k : array_like(float)
        Axial wavenumber(s) [rad/m].
    omega : array_like(float)
        Angular frequency(ies) [rad/s]; sgn ω sets the damping sign. ω = 0 (with k ≠ 0) returns the
        undamped static limit; k = 0 with ω = 0 is rejected.
"""


def cavity_compliance(soil, radius, n, k, omega) -> np.ndarray:
    """Wall compliance of the soil around a cylindrical cavity, per ring mode.
    {params}
    Returns
    -------
    ndarray(complex), shape broadcast(n, k, omega) + (2, 3, 3)
        C[..., family, i, j] = U_i / T_j [m³/N], family (S, A), i the wall displacement (r, θ, x), j the
        traction applied to the soil T = −σ·e_r (r, θ, x). At n = 0 family S holds the P-SV block and the
        torsional θθ term, family A only the torsional θθ term.

    References
    ----------
    PHYSICS.md §2.2; anchor ``cavity_compliance_hard_r585.csv`` (anchors/README.md §1).
    """
    return _evaluate(soil, radius, n, k, omega, kind=-1, compliance=True)


def cavity_stiffness(soil, radius, n, k, omega) -> np.ndarray:
    """Wall dynamic stiffness K_cav = −T(a) U(a)⁻¹ of the soil around a cavity, per ring mode.
    {params}
    Returns
    -------
    ndarray(complex), shape broadcast(n, k, omega) + (2, 3, 3)
        K[..., family, i, j] [N/m³]: traction applied to the soil (−σ·e_r) component i per wall
        displacement j; the inverse of :func:`cavity_compliance` (family A at n = 0: θθ entry only).
        The shell ring-mode equation is (D_sh + K_cav) u = q_ext.

    References
    ----------
    PHYSICS.md §2.2.
    """
    return _evaluate(soil, radius, n, k, omega, kind=-1)


def solid_cylinder_stiffness(soil, radius, n, k, omega) -> np.ndarray:
    """Dynamic stiffness K_cyl = +T(a) U(a)⁻¹ of a solid soil cylinder (I_n inside), per ring mode.
    {params}
    Returns
    -------
    ndarray(complex), shape broadcast(n, k, omega) + (2, 3, 3)
        Traction σ·e_r applied to the cylinder's outer face per unit wall displacement [N/m³]. A load q on
        the surface r = a of a full space solves (K_cyl + K_cav) u = q.

    References
    ----------
    PHYSICS.md §2.2 (soil-filled cavity cross-check).
    """
    return _evaluate(soil, radius, n, k, omega, kind=+1)


def cavity_field(soil, radius, n, k, omega, r) -> np.ndarray:
    """Soil displacement and traction at radius r ≥ a per unit cavity-wall displacement, per ring mode.
    {params}    r : array_like(float)
        Receiver radius [m], ≥ radius (broadcast with n, k, omega).

    Returns
    -------
    ndarray(complex), shape broadcast(n, k, omega, r) + (2, 6, 3)
        [..., family, row, j]: rows (u_r, u_θ, u_x, t_r, t_θ, t_x) at r with t = σ·e_r [Pa per m], columns
        the wall displacement (r, θ, x) of the same mode and family, with the angular factors of that family.
        At r = a the top block is the identity and the bottom block is −K_cav (σ·e_r = −(−σ·e_r)).

    References
    ----------
    PHYSICS.md §2.2.
    """
    return _evaluate(soil, radius, n, k, omega, r, kind=-1)


def solid_cylinder_field(soil, radius, n, k, omega, r) -> np.ndarray:
    """Displacement and traction σ·e_r at radius r ≤ a inside a solid soil cylinder per unit wall displacement.
    {params}    r : array_like(float)
        Receiver radius [m], in (0, radius].

    Returns
    -------
    ndarray(complex), shape broadcast(n, k, omega, r) + (2, 6, 3)
        As :func:`cavity_field`; at r = a the bottom block is +K_cyl.
    """
    return _evaluate(soil, radius, n, k, omega, r, kind=+1)


for _f in (cavity_compliance, cavity_stiffness, solid_cylinder_stiffness, cavity_field, solid_cylinder_field):
    _f.__doc__ = _f.__doc__.replace("{params}", _PARAMS_DOC)
del _f
