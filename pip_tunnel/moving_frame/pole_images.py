"""The periodic images of near-real poles in the wavenumber sums of a pass-by grid, and what removes them.

A sum over the grid's wavenumbers k_p = pΔk is, by Poisson summation,

    Σ_p F(k_p) = (1/Δk) Σ_n ∫ F(k) e^{iknL} dk,   L = 2π/Δk,

the integral (n = 0) plus its images at the window length L. Where F is analytic in a strip around the real
axis except for simple poles p_j of residue R_j, closing the contour of each image (n ≥ 1 upwards, n ≤ −1
downwards) gives the images in closed form, a geometric series per pole:

    Σ_p F(k_p) − (1/Δk) ∫ F dk = Σ_j R_j φ(p_j),
    φ(p) = +(2πi/Δk) q/(1 − q), q = e^{ipL}  (Im p > 0);   φ(p) = −(2πi/Δk) q/(1 − q), q = e^{−ipL}  (Im p < 0).

What is left out are the images of the rest of F (branch points, poles far from the axis), which decay like
e^{−|Im|L}. For F = 1/|k − z|² this is the Poisson kernel Δk Σ_p F(k_p) = (π/y) sinh(yL)/(cosh(yL) − cos(xL)),
z = x − iy (tests/pip_tunnel/test_pole_images.py checks both against direct sums).

The expected energies of a pass-by are such sums at each fixed-frame ω_m: F = w a conj(b), with a and b the
responses of two receivers to the wheel/rail forces and w the unevenness spectrum (docs/theory.md, convergence
with the moving-frame window). Their near-real poles are the column's poles z of the model's H̄(k, ω_m) (one
guided wave of the tunnel and floor, decay lengths of kilometres, |Im z| ≈ 0.01-0.04 Δk on the seed grids):
those the lattice finds and sharpens (:attr:`LatticeGreens.poles`). :func:`rail_source_poles` fits, per column,
the residues of the rail-source responses of the floor points and the strip receivers at each pole and their
values at its mirror z̄ (the pole's partner in conj(b)); :func:`continue_samples` continues a smooth sampled
function (forces, unevenness spectrum) to the complex wavenumber of a pole.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pip_tunnel.moving_frame.kx_integrals import fit_residues, refinement_points
from pip_tunnel.moving_frame.lattice import SOIL_PARITY, LatticeGreens, _clusters, _labels, _soil_field, _strip_rows

__all__ = ["image_weights", "continue_samples", "ColumnPoles", "rail_source_poles", "CONTINUATION_POINTS",
           "POINTS_PER_CALL"]

#: samples of the local Lagrange polynomial of :func:`continue_samples` (degree 5): the forces and the unevenness
#: spectrum are continued by less than 0.05 of a bin (|Im z| v / Δω̃ = |Im z|/Δk) off the real axis, where a
#: degree-5 polynomial of a function smooth on the bin scale is exact to far below the energies' tolerance
CONTINUATION_POINTS = 6
#: refinement points per model call of :func:`rail_source_poles` (the soil field's temporaries grow with them)
POINTS_PER_CALL = 2000


def image_weights(poles, dk: float) -> np.ndarray:
    """φ(p): what the periodic images of a simple pole p of unit residue add to a grid sum Σ_p F(k_p) (module
    docstring), so that Σ_p F(k_p) − Σ_j R_j φ(p_j) = (1/Δk) ∫ F dk.

    Parameters
    ----------
    poles : array_like(complex)
        Poles p [rad/m], off the real axis (any shape).
    dk : float
        Grid step Δk [rad/m], > 0.

    Returns
    -------
    ndarray(complex), shape of ``poles``  [m]
    """
    p = np.asarray(poles, complex)
    if not dk > 0:
        raise ValueError(f"dk must be > 0 rad/m, got {dk!r}")
    if np.any(p.imag == 0):
        raise ValueError("image_weights: a pole on the real axis has undamped images; poles must have Im p != 0")
    length = 2.0 * math.pi / dk
    up = p.imag > 0
    q = np.exp(np.where(up, 1j, -1j) * p * length)
    return np.where(up, 1.0, -1.0) * (2j * math.pi / dk) * q / (1.0 - q)


def continue_samples(values, index, points: int = CONTINUATION_POINTS) -> np.ndarray:
    """A function sampled at the integers 0 … n − 1, continued to complex fractional indices by the Lagrange
    polynomial through the ``points`` samples nearest to each index's real part (clipped to the samples).

    Parameters
    ----------
    values : array_like(complex), shape (..., n)
    index : array_like(complex), shape (n_u,)
        Fractional indices u (the sample i sits at u = i); |Im u| small against 1.
    points : int
        Samples per polynomial, 2 … n.

    Returns
    -------
    ndarray(complex), shape (..., n_u)
    """
    v = np.asarray(values)
    u = np.atleast_1d(np.asarray(index, complex))
    n = v.shape[-1]
    if not 2 <= points <= n:
        raise ValueError(f"points must be in 2..{n} (the samples), got {points}")
    base = np.clip(np.floor(u.real).astype(int) - points // 2 + 1, 0, n - points)      # (n_u,)
    idx = base[:, None] + np.arange(points)[None, :]                                      # (n_u, points)
    lag = np.ones(idx.shape, complex)
    for a in range(points):
        for b in range(points):
            if a != b:
                lag[:, a] *= (u - idx[:, b]) / (a - b)
    return np.sum(v[..., idx] * lag, axis=-1)


@dataclass(frozen=True)
class ColumnPoles:
    """The near-real poles of one fixed-frame column ω_m and the rail-source responses there (k > 0 poles z and
    their mirrors −z, which the model's symmetry H̄(−k) = P H̄(k) puts at every pole).

    Attributes
    ----------
    poles : ndarray(complex), shape (n_p,)
        p = z_1 … z_n, −z_1 … −z_n [rad/m].
    floor_res, floor_val : ndarray(complex), shape (n_p, n_y, 2)
        Residue of H̄_{floor y ← rail r} at p [m/N], and its value at conj(p) [m²/N].
    strip_res, strip_val : ndarray(complex), shape (n_p, n_θ, 6, 2)
        The same for the strip receivers' (u_r, u_θ, u_x, t_r, t_θ, t_x) [m/N, Pa m/N; m²/N, Pa m²/N]; zero for
        a pole beyond the column's soil window (the strip field there is below the lattice's tolerance).
    """

    poles: np.ndarray
    floor_res: np.ndarray
    floor_val: np.ndarray
    strip_res: np.ndarray
    strip_val: np.ndarray


def rail_source_poles(model, lattice: LatticeGreens, *, progress=None) -> list:
    """Residues and mirror values of the rail-source responses at every column's near-real poles.

    Per column m ≤ m_max with poles z (``lattice.poles[m]``, inside the structural window), the model is
    evaluated with the rails as sources at the lattice's refinement wavenumbers Re z + |Im z| t
    (:func:`pip_tunnel.moving_frame.kx_integrals.refinement_points`); each cluster's residues are fitted jointly
    on those samples and the grid samples within 2.5Δk (:func:`pip_tunnel.moving_frame.kx_integrals.fit_residues`,
    the fit of the lattice's own kernels), and the value at z̄ follows from the sample at Re z:
    H̄(z̄) = H̄(Re z) + Σ_j ρ_j [b_j(z̄) − b_j(Re z)], b_j the pole basis with its mirror.

    Parameters
    ----------
    model : DoubleDeckTunnel
        The model the lattice was computed for.
    lattice : LatticeGreens
    progress : callable(str), optional

    Returns
    -------
    list of (ColumnPoles or None), length m_max + 1
        None for a column without poles.
    """
    sp = lattice.spec
    g = sp.grid
    dk = g.dk
    rails, floor, soil = _labels(sp)
    n_y, n_s = len(floor), len(soil)
    J = lattice.struct.shape[1] - 1
    ksoil, _ = _strip_rows(model, sp)
    j_strip = lattice.strip.shape[3] - 1
    kgrid = dk * np.arange(J + 1)
    fidx = np.array([[lattice.struct_index(f, r) for r in range(2)] for f in floor]).reshape(n_y, 2)
    cols = []
    for m in range(1, sp.m_max + 1):
        z = np.asarray(lattice.poles[m]) if m < len(lattice.poles) else np.zeros(0, complex)
        z = z[(z.real > 0.5 * dk) & (z.real < (J - 0.5) * dk)]
        if z.size:
            jm = int(min(j_strip, math.floor(ksoil[m] / dk))) if n_s else -1
            kr = refinement_points(z, 0.0, kgrid[-1])
            kx = np.unique(kr[np.isfinite(kr)])
            cols.append((m, z, kx[kx > 0], jm))
    # the refinement samples of all columns, a few model calls (structural receivers, and the strip's where
    # they lie inside the column's soil window)
    k_all = np.concatenate([c[2] for c in cols]) if cols else np.zeros(0)
    m_all = np.concatenate([np.full(c[2].size, c[0]) for c in cols]) if cols else np.zeros(0, int)
    soil_ok = np.concatenate([c[2] <= (c[3] * dk if c[3] >= 0 else -1.0) for c in cols]) if cols else np.zeros(0, bool)
    st_all = np.zeros((n_y, 2, k_all.size), complex)
    so_all = np.zeros((n_s, 6, 2, k_all.size), complex)
    for need in (False, True):
        sel = np.flatnonzero(soil_ok == need)
        for a in range(0, sel.size, POINTS_PER_CALL):
            idx = sel[a:a + POINTS_PER_CALL]
            recs = list(floor) + (list(soil) if need else [])
            st, so = model.evaluate(k_all[idx], g.domega * m_all[idx], list(rails), recs, factored=need)
            st_all[..., idx] = st[:n_y]
            if need:
                so_all[..., idx] = _soil_field(so[0], so[1])
            del st, so
    if progress:
        progress(f"train-side poles: {sum(c[1].size for c in cols)} poles in {len(cols)} columns, "
                 f"{k_all.size} refinement points")
    out = [None] * (sp.m_max + 1)
    start = 0
    for m, z, kx, jm in cols:
        sl = slice(start, start + kx.size)
        start += kx.size
        grid_f = lattice.struct[fidx.ravel(), :, m].astype(complex).reshape(n_y, 2, J + 1)
        fres, fval = _fit_column(z, kgrid, grid_f, kx, st_all[..., sl], 1, dk)
        sres = np.zeros((z.size, n_s, 6, 2), complex)
        sval = np.zeros_like(sres)
        inside = z.real < (jm - 0.5) * dk
        if n_s and np.any(inside):
            ks = kgrid[:jm + 1]
            ok = kx <= ks[-1]
            for comp in range(6):
                grid_s = lattice.strip[:, comp, :, :jm + 1, m].astype(complex)              # (n_s, 2, jm + 1)
                r_, v_ = _fit_column(z[inside], ks, grid_s, kx[ok], so_all[:, comp, :, sl][..., ok],
                                     int(SOIL_PARITY[comp]), dk)
                sres[inside, :, comp] = r_
                sval[inside, :, comp] = v_
        out[m] = _with_mirrors(z, fres, fval, sres, sval)
    return out


def _fit_column(z, kgrid, grid_vals, kx, ext_vals, parity, dk):
    """Residues at the poles ``z`` (n_z,) and values at conj(z) of functions sampled on ``kgrid`` (..., n_k)
    and at the refinement points ``kx`` (..., n_x); returns two arrays (n_z, ...)."""
    shape = grid_vals.shape[:-1]
    fg = grid_vals.reshape(-1, kgrid.size)
    fe = ext_vals.reshape(-1, kx.size)
    res = np.zeros((z.size, fg.shape[0]), complex)
    val = np.zeros_like(res)
    order = np.argsort(z.real)
    zs = z[order]
    for cl in _clusters(zs, dk):
        near_k = np.any(np.abs(kgrid[:, None] - cl.real[None, :]) < 2.5 * dk, axis=1)
        near_e = np.any(np.abs(kx[:, None] - cl.real[None, :]) < 2.5 * dk, axis=1)
        kl = np.concatenate([kgrid[near_k], kx[near_e]])
        r = fit_residues(kl, np.concatenate([fg[:, near_k], fe[:, near_e]], axis=1), cl, parity=parity)  # (n_f, n_c)
        for i, zc in enumerate(cl):
            j = int(np.flatnonzero(zs == zc)[0])
            ix = int(np.argmin(np.abs(kx - zc.real)))                       # the refinement sample at Re z
            db = _basis(np.conj(zc), cl, parity) - _basis(kx[ix], cl, parity)     # (n_c,)
            res[order[j]] = r[:, i]
            val[order[j]] = fe[:, ix] + r @ db
    return res.reshape((z.size,) + shape), val.reshape((z.size,) + shape)


def _basis(k, poles, parity):
    """The pole basis of :func:`~pip_tunnel.moving_frame.kx_integrals.fit_residues` at one (complex) k."""
    b = 1.0 / (k - poles)
    return b - parity / (k + poles) if parity else b


def _with_mirrors(z, fres, fval, sres, sval) -> ColumnPoles:
    """Add the mirror poles −z: H̄(k) = P H̄(−k) gives residue −P ρ at −z and value P H̄(z̄) at −z̄."""
    par = SOIL_PARITY[None, None, :, None]
    return ColumnPoles(np.concatenate([z, -z]), np.concatenate([fres, -fres]), np.concatenate([fval, fval]),
                       np.concatenate([sres, -par * sres]), np.concatenate([sval, par * sval]))
