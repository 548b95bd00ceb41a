"""Wavenumber integrals of sampled 2.5D Green's functions with the near-real poles treated exactly.

The x-domain kernel of a 2.5D Green's function, h(x) = (1/2π) ∫ H(k) e^{−ikx} dk (docs/theory.md §0.1; seed
003 Eqs. 5 and 28), is needed at absorber offsets of up to ~100 m. On a uniform k grid of step Δk the
trapezoid sum returns the *periodised* kernel Σ_l h(x + l 2π/Δk) (Poisson summation); for a wave that decays
over a length much longer than 2π/Δk the periodic images are as large as the kernel itself. The seed's
undamped concrete has exactly such a wave: in hard soil at 30 Hz a tunnel/floor wave at k ≈ 0.5437 rad/m
with Im k ≈ −3.7e-4 rad/m (decay length ≈ 2.7 km), twenty times narrower than the seed grid's Δk = 0.029 rad/m.

Singularity subtraction removes that error. Near-real poles z (|Im z| below a few Δk) are located by a
rational (AAA) approximation of a probe function on the grid (all responses of one model share the poles at
one frequency: they are poles of the assembled system), their residues are fitted for every response from
extra samples around each pole, and

    h(x) = (1/2π) Σ_j w_j [H(k_j) − Σ_z r_z/(k_j − z)] e^{−ik_j x} + Σ_z r_z T(z, x),

where the remainder is smooth on the grid scale (trapezoid weights w_j) and
T(z, x) = (1/2π) ∫_a^b e^{−ikx}/(k − z) dk is exact (:func:`pole_transform`, with the exponential integral
E1). The remainder's own images then decay like e^{−Im(z') L} over the far poles z' only.

References: J.-P. Berrut, L. N. Trefethen (barycentric interpolation) and Y. Nakatsukasa, O. Sète,
L. N. Trefethen, "The AAA algorithm for rational approximation", SIAM J. Sci. Comput. 40 (2018) A1494 (as
``scipy.interpolate.AAA``); singularity subtraction is the standard treatment of guided-wave poles in
wavenumber integration (e.g. Kausel, *Fundamental Solutions in Elastodynamics*, CUP 2006).
"""
from __future__ import annotations

import functools
import math
import warnings

import numpy as np
from scipy import special

from pip_tunnel import checks as chk

__all__ = ["near_real_poles", "refine_poles", "refinement_points", "fit_residues", "pole_transform", "kernel_transform"]

#: relative offsets t of the extra samples k = Re z + |Im z| t placed around each near-real pole
REFINE_OFFSETS = (0.0, -0.5, 0.5, -1.0, 1.0, -2.0, 2.0, -4.0, 4.0, -8.0, 8.0)


def _aaa(AAA, z, f, rtol, max_terms):
    """scipy's AAA fit, without its "failed to converge" warning: ``rtol`` is an aim here, not a requirement.
    Only the poles nearest the real axis are used, they are captured in the first few terms, and the kernels
    built on them are checked against independent quadrature (tests/pip_tunnel/test_lattice.py); on a seed case the
    warning otherwise fires for many of the thousands of local fits and says nothing actionable. Nor its note that
    its clean-up removed "Froissart doublets" (spurious pole-zero pairs of residue < 1e-13, already gone from the
    fit: the rails' fits of the quick grid at N = 2048 meet a few)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="AAA failed to converge", category=RuntimeWarning)
        warnings.filterwarnings("ignore", message=r"\d+ Froissart doublets? detected", category=RuntimeWarning)
        return AAA(z, f, rtol=rtol, max_terms=max_terms)


def near_real_poles(k, f, *, dk: float, width: float = 1.5, rtol: float = 1e-9, parity: int = 0,
                    window: int = 12, skip: int | None = None, merge: float = 0.0) -> np.ndarray:
    """Poles z of a sampled function with |Im z| < ``width``·Δk inside the sampled range.

    A pole closer to the real axis than the grid step shows on the grid as a sample standing off the smooth
    trend of its neighbours (a local maximum of |f|, or a jump against the cubic through the two samples on
    either side). Each such candidate gets a rational (AAA) fit of the 2·``window`` + 1 samples around it;
    its poles within 3Δk of the candidate and closer to the axis than ``width``·Δk are returned. Local fits
    cost ~ms where one AAA fit of a whole column of ~10³ samples costs ~0.1-1 s.

    Parameters
    ----------
    k : ndarray(float), shape (n,)
        Uniform, increasing sample wavenumbers [rad/m].
    f : ndarray(complex), shape (n,)
        Samples (a probe: e.g. a sum of normalised responses of one model at one frequency).
    dk : float
        Grid step Δk [rad/m].
    width : float
        Returned poles satisfy |Im z| < ``width``·Δk: the trapezoid error of a pole at distance δ from the
        axis is ~e^{−2πδ/Δk} (1e-4 at δ = 1.5 Δk).
    rtol : float
        Relative tolerance of the local AAA fits.
    parity : {0, 1, −1}
        ±1: samples on k ≥ 0 of an even (+1) or odd (−1) function; only poles with Re z > Δk/2 are sought.
    window : int
        Half-width of each local fit [samples].
    skip : int, optional
        A candidate closer than ``skip`` samples to the last fitted one is not fitted again (default
        ``window // 2``). Poles are kept only within 3Δk of their fit's candidate, so where candidates crowd (a
        sharp pole next to a smooth maximum) the default can drop a pole 3-5 samples from the last fitted
        candidate: measured on the moving-frame rail receptance of the quick H25 grid (ω̃ = 145 rad/s);
        ``skip=1`` fits every candidate that is not the neighbour of the last one.
    merge : float
        Poles closer than max(1e-3Δk, ``merge``·|Im z|) are one pole fitted in two windows (default 0: the
        first criterion only, as the lattice's kernels were validated with); with ``skip`` small, overlapping
        windows return one pole to a few 1e-3 of its |Im z| (``merge=0.1`` for the moving-frame rails).

    Returns
    -------
    ndarray(complex), shape (n_poles,)
        Poles [rad/m], sorted by real part.
    """
    from scipy.interpolate import AAA

    k = chk.finite_array("near_real_poles k", k)
    f = chk.finite_array("near_real_poles f", f, dtype=complex)
    if k.ndim != 1 or k.shape != f.shape or k.size < 8:
        raise ValueError(f"near_real_poles needs 1-D k and f of equal length >= 8, got {k.shape}, {f.shape}")
    dk = chk.positive("dk", dk, "rad/m")
    a = np.abs(f)
    if not np.any(a > 0):
        return np.zeros(0, complex)
    n = k.size
    i = np.arange(2, n - 2)
    local_max = (a[i] > a[i - 1]) & (a[i] >= a[i + 1])
    pred = (-f[i - 2] + 4.0 * f[i - 1] + 4.0 * f[i + 1] - f[i + 2]) / 6.0  # cubic through i±1, i±2
    scale = np.maximum.reduce([a[i - 2], a[i - 1], a[i], a[i + 1], a[i + 2]])
    jump = np.abs(f[i] - pred) > 0.05 * scale
    cand = i[local_max | jump]
    found = []
    last = -10 * window
    skip = window // 2 if skip is None else int(skip)
    for c in cand:
        if c - last < skip:  # already covered by the previous window
            continue
        last = c
        lo, hi = max(0, c - window), min(n, c + window + 1)
        if hi - lo < 8:
            continue
        fit = _aaa(AAA, k[lo:hi], f[lo:hi], rtol, min(20, (hi - lo) // 2))
        z = np.asarray(fit.poles())
        sel = (np.abs(z.imag) < width * dk) & (np.abs(z.real - k[c]) < 3.0 * dk)
        sel &= (z.real > (0.5 * dk if parity else k[0] + 0.5 * dk)) & (z.real < k[-1] - 0.5 * dk)
        found.extend(z[sel])
    found = np.sort_complex(np.array(found, complex))
    if found.size > 1:  # merge duplicates from overlapping windows (fits of one pole differ by ≪ its |Im z|)
        tol_merge = np.maximum(1e-3 * dk, merge * np.minimum(np.abs(found[1:].imag), np.abs(found[:-1].imag)))
        keep = np.concatenate([[True], np.abs(np.diff(found)) > tol_merge])
        found = found[keep]
    return found


def refine_poles(k_local, f_local, poles, *, rtol: float = 1e-11) -> np.ndarray:
    """Sharpen pole estimates with a rational (AAA) fit of samples that resolve them.

    The kernels of :func:`kernel_transform` are dominated by the near-real poles when they are sharp (the seed's
    undamped concrete: the pole term is ~10× the rest at 20 Hz), so a pole misplaced by 1 % of its distance
    from the axis misfits the residues by percents. Grid samples alone place it to ~1 %; samples at
    :func:`refinement_points` (spacing ~|Im z|/2 around it) place it to ~1e-8.

    Parameters
    ----------
    k_local : ndarray(float), shape (n,)  distinct sample wavenumbers around the poles [rad/m]
    f_local : ndarray(complex), shape (n,)  a probe sampled there
    poles : ndarray(complex), shape (n_poles,)  estimates

    Returns
    -------
    ndarray(complex), shape (n_poles,)
        Each estimate replaced by the nearest pole of the fit if that lies within half its distance from the
        real axis, else kept.
    """
    from scipy.interpolate import AAA

    z0 = np.atleast_1d(np.asarray(poles, complex))
    kl = np.asarray(k_local, float)
    order = np.argsort(kl)
    kl, fl = kl[order], np.asarray(f_local, complex)[order]
    if z0.size == 0 or kl.size < 6:
        return z0
    c, s_ = 0.5 * (kl[0] + kl[-1]), max(0.5 * (kl[-1] - kl[0]), 1e-300)
    fit = _aaa(AAA, (kl - c) / s_, fl, rtol, min(30, kl.size // 2))
    zf = np.asarray(fit.poles()) * s_ + c
    out = z0.copy()
    for i, z in enumerate(z0):
        d = np.abs(zf - z)
        j = int(np.argmin(d)) if d.size else -1
        if j >= 0 and d[j] < 0.5 * abs(z.imag):
            out[i] = zf[j]
    return out


def refinement_points(poles, k_min: float, k_max: float) -> np.ndarray:
    """Extra sample wavenumbers around each pole: Re z + |Im z|·t, t in :data:`REFINE_OFFSETS` [rad/m],
    inside (k_min, k_max), shape (n_poles, len(REFINE_OFFSETS)) (NaN where outside)."""
    z = np.atleast_1d(np.asarray(poles, complex))
    t = np.asarray(REFINE_OFFSETS)
    out = z.real[:, None] + np.abs(z.imag)[:, None] * t[None, :]
    out[(out <= k_min) | (out >= k_max)] = np.nan
    return out


def _pole_basis(k, poles, parity):
    """Columns 1/(k − z) (with the mirror pole −z of an even/odd function) per pole, shape (len(k), n_poles)."""
    k = np.asarray(k, float)[:, None]
    z = np.asarray(poles, complex)[None, :]
    b = 1.0 / (k - z)
    if parity:
        # f(−k) = parity f(k): the pole at z with residue r has a partner at −z with residue −parity·r
        b = b - parity / (k + z)
    return b


def fit_residues(k_local, f_local, poles, *, parity: int = 0, degree: int = 3) -> np.ndarray:
    """Residues of ``poles`` for many functions from samples near the poles (linear least squares).

    Model: f(k) = Σ_z r_z b_z(k) + Σ_{n ≤ degree} c_n ((k − k_c)/s)^n on the local samples, with b_z of
    :func:`_pole_basis`, k_c the samples' centre and s their half-span.

    Parameters
    ----------
    k_local : ndarray(float), shape (n_loc,)
        Sample wavenumbers near the poles [rad/m] (refinement points plus the nearest grid points).
    f_local : ndarray(complex), shape (n_f, n_loc)
        Samples of each function.
    poles : ndarray(complex), shape (n_poles,)
    parity, degree : int
        Parity of the functions (0 none, ±1 even/odd) and degree of the smooth background.

    Returns
    -------
    ndarray(complex), shape (n_f, n_poles)
    """
    kl = np.asarray(k_local, float)
    fl = np.asarray(f_local, complex)
    z = np.asarray(poles, complex)
    if z.size == 0:
        return np.zeros((fl.shape[0], 0), complex)
    kc = 0.5 * (kl.max() + kl.min())
    sc = max(0.5 * (kl.max() - kl.min()), np.finfo(float).tiny)
    A = np.hstack([_pole_basis(kl, z, parity), ((kl[:, None] - kc) / sc) ** np.arange(degree + 1)[None, :]])
    # column scaling keeps the least-squares problem well conditioned (pole columns ~ 1/|Im z|)
    norm = np.linalg.norm(A, axis=0)
    coef, *_ = np.linalg.lstsq(A / norm, fl.T, rcond=None)
    return (coef[: z.size] / norm[: z.size, None]).T


def pole_transform(poles, x, a: float, b: float) -> np.ndarray:
    """T(z, x) = (1/2π) ∫_a^b e^{−ikx} / (k − z) dk, exact, for a < Re z < b.

    For x ≠ 0: T = T_∞ − (e^{−izx}/2π) [E1(ix(b − z)) − E1(ix(a − z))], with the whole-line value
    T_∞ = −i e^{−izx} (x > 0, Im z < 0), +i e^{−izx} (x < 0, Im z > 0), 0 otherwise (residues). The two tail
    integrals run along paths that do not cross the branch cut of E1 (each stays in one half plane of
    s = ix(k − z)). For x = 0: (1/2π)(Log(b − z) − Log(a − z)) (the segment avoids z).

    Parameters
    ----------
    poles : ndarray(complex), shape (n_poles,)
    x : ndarray(float), shape (n_x,)  offsets [m]
    a, b : float  integration range [rad/m]

    Returns
    -------
    ndarray(complex), shape (n_poles, n_x)  [m⁰·(rad/m)⁰] (multiply by a residue)
    """
    z = np.asarray(poles, complex)[:, None]
    x = np.asarray(x, float)[None, :]
    if np.any((z.real <= a) | (z.real >= b)):
        raise ValueError("pole_transform: every pole must satisfy a < Re z < b")
    out = np.empty(np.broadcast(z, x).shape, complex)
    zero = np.broadcast_to(x == 0.0, out.shape)
    zz = np.broadcast_to(z, out.shape)
    xx = np.broadcast_to(x, out.shape)
    out[zero] = (np.log(b - zz[zero]) - np.log(a - zz[zero])) / (2.0 * math.pi)
    nz = ~zero
    zn, xn = zz[nz], xx[nz]
    ph = np.exp(-1j * zn * xn)
    full = np.where((xn > 0) & (zn.imag < 0), -1j * ph, 0.0) + np.where((xn < 0) & (zn.imag > 0), 1j * ph, 0.0)
    tails = special.exp1(1j * xn * (b - zn)) - special.exp1(1j * xn * (a - zn))
    out[nz] = full - ph * tails / (2.0 * math.pi)
    return out


@functools.lru_cache(maxsize=16)
def _trig_table(dk: float, n_k: int, x: tuple, parity: int) -> np.ndarray:
    """cos(k_j x) (even) or sin(k_j x) (odd) on k_j = jΔk, real, shape (n_k, n_x); cached: one lattice reuses
    it for every column."""
    kx = np.outer(dk * np.arange(n_k), np.asarray(x))
    out = np.cos(kx) if parity > 0 else np.sin(kx)
    out.setflags(write=False)
    return out


def _real_matmul(g, t):
    """g @ t for complex g and real t as two real products (half the arithmetic of a complex product)."""
    gr = np.ascontiguousarray(g.real)
    gi = np.ascontiguousarray(g.imag)
    return gr @ t + 1j * (gi @ t)


def kernel_transform(k, f, x, poles=(), residues=None, *, parity: int = 0) -> np.ndarray:
    """h(x) = (1/2π) ∫ f(k) e^{−ikx} dk over the sampled range, near-real poles subtracted and added exactly.

    Parameters
    ----------
    k : ndarray(float), shape (n_k,)
        Uniform increasing wavenumbers [rad/m]; with ``parity`` ±1 they start at k = 0 and the function is
        continued to −k by f(−k) = parity·f(k) (the range is then [−k_max, k_max]).
    f : ndarray(complex), shape (n_f, n_k)
        Samples of n_f functions.
    x : ndarray(float), shape (n_x,)
        Offsets [m] (x_receiver − x_source).
    poles : array_like(complex), shape (n_poles,)
        Near-real poles inside the range (with ``parity``: Re z > 0; the mirror poles are implied).
    residues : ndarray(complex), shape (n_f, n_poles), optional
        Residues of f at ``poles`` (:func:`fit_residues`).
    parity : {0, 1, −1}

    Returns
    -------
    ndarray(complex), shape (n_f, n_x)
        h in the units of f times rad/m.
    """
    k = np.asarray(k, float)
    f = np.atleast_2d(np.asarray(f, complex))
    x = np.atleast_1d(np.asarray(x, float))
    z = np.atleast_1d(np.asarray(poles, complex))
    dk = float(k[1] - k[0])
    w = np.full(k.size, dk)
    w[0] = w[-1] = 0.5 * dk
    if z.size:
        r = np.asarray(residues, complex).reshape(f.shape[0], z.size)
        g = f - r @ _pole_basis(k, z, parity).T
    else:
        g = f
    if parity:
        if k[0] != 0.0:
            raise ValueError("kernel_transform with parity needs k[0] = 0")
        n_tab = 256 * (1 + k.size // 256)  # few distinct tables: columns differ in length
        trig = _trig_table(dk, n_tab, tuple(x.tolist()), parity)[: k.size]
        h = _real_matmul(g * w, trig) / math.pi
        if parity < 0:
            h = -1j * h
    else:
        h = (g * w) @ np.exp(-1j * np.outer(k, x)) / (2.0 * math.pi)
    if z.size:
        a, b = (-k[-1], k[-1]) if parity else (k[0], k[-1])
        T = pole_transform(z, x, a, b)
        if parity:
            T = T - parity * pole_transform(-z, x, a, b)
        h = h + r @ T
    return h
