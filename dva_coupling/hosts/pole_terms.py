"""The images of the guided wave in the expected sums of a pass-by, per fixed-frame column, for their removal.

Every expected quantity of the energy objective is, per fixed-frame ω_m, a sum over the moving-frame bins of
the grid, Σ_{e,p} w_e(k_p) a(k_p) conj(b(k_p)), with a, b the responses of two receivers to the wheel/rail forces
of one unit unevenness on rail e (:mod:`dva_coupling.hosts.floor`) and w_e the unevenness spectrum. The
responses share the near-real poles p of the model at ω_m (the tunnel/floor wave of the undamped concrete, decay
lengths of kilometres, against windows of 160-640 m), and the sum returns the integral over k plus the periodic
images of the pass-by at the window length L, which for such poles are as large as the integral itself. Closing
the contour (:mod:`pip_tunnel.moving_frame.pole_images`) gives the images in closed form from, per pole p,

* the residue of a at p, ρ_a = Σ_r Res H̄_{a,r}(p) Γ_{e,r}(p), and the value of b at conj(p), b(p̄) =
  Σ_r H̄_{b,r}(p̄) Γ_{e,r}(p̄), with Γ_{e,r}(k) = (Δk/2π) Σ_n F_{e,r,n}(ω_m − kv) e^{ikx̃_n} the train's line
  load continued to complex k (the forces by :func:`~pip_tunnel.moving_frame.pole_images.continue_samples`,
  the axle phases exactly);
* images = Σ_p [φ(p) w(p) ρ_a conj(b(p̄)) e^{−ipd} + φ(p̄) w(p̄) a(p̄) conj(ρ_b) e^{−ip̄d}] for receivers at
  sections x_a − x_b = d (φ of :func:`~pip_tunnel.moving_frame.pole_images.image_weights`, w(p) at Re ω̃:
  the unevenness spectrum changes by ~1e-4 over the continuation's |Im ω̃| = |Im p| v).

Subtracting them makes the sums those of ONE train on an infinite track, window-free, provided the forces are
those of one train too (the rails' poles integrated exactly, :func:`train.forces.axle_rail_receptance` with
``poles``). Measured on the quick H25 grid, N = 512/1024/2048: E without absorbers 2.3397/2.3321/2.3159 J (−0.014,
−0.030 dB per doubling), against 2.839/2.374/2.270 J of the plain sums with the same forces (−0.78, −0.19 dB);
on the full H25 grid, N = 2048 → 4096, +0.001 dB (validation/window.py).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pip_tunnel.moving_frame.pole_images import continue_samples, image_weights, rail_source_poles
from train.unevenness import moving_frame_psd

__all__ = ["TrainPoleTerms", "train_pole_terms", "POLE_TERM_ARRAYS"]

#: the arrays of a :class:`TrainPoleTerms`, as an objective folder stores them
POLE_TERM_ARRAYS = ("poles", "c_p", "c_pb", "floor_res", "floor_val", "strip_res", "strip_val")


@dataclass(frozen=True)
class TrainPoleTerms:
    """Per column and pole, what the images of the expected sums are formed from (module docstring). Columns
    have at most n_p poles; the unused slots have zero weights.

    Attributes
    ----------
    poles : ndarray(complex), shape (M, n_p)  p [rad/m]
    c_p, c_pb : ndarray(complex), shape (n_exc, M, n_p)  φ(p) w_e(p) and φ(p̄) w_e(p̄) [m³ s²]
    floor_res, floor_val : ndarray(complex), shape (n_exc, M, n_p, n_y)
        ρ and the value at p̄ of the floor points' responses (per bin, as ``FloorHostCase.floor_resp``) [m s rad/m, m s]
    strip_res, strip_val : ndarray(complex), shape (n_exc, M, n_p, 6 n_θ)
        The same of the strip receivers' components, receiver-major (θ, component) [SI as ``strip_resp``].
    """

    poles: np.ndarray
    c_p: np.ndarray
    c_pb: np.ndarray
    floor_res: np.ndarray
    floor_val: np.ndarray
    strip_res: np.ndarray
    strip_val: np.ndarray

    def arrays(self) -> dict:
        return {n: getattr(self, n) for n in POLE_TERM_ARRAYS}

    def images_diag(self, ms: slice, ra, va, rb, vb) -> np.ndarray:
        """The images of :meth:`images` for pairs of receivers (a_i, b_i) at one section: shapes (n_exc, m, n_p,
        ...) each, the result (m, ...)."""
        cp, cpb = self.c_p[:, ms], self.c_pb[:, ms]
        extra = (None,) * (ra.ndim - 3)
        return np.sum(cp[(...,) + extra] * ra * np.conj(vb) + cpb[(...,) + extra] * va * np.conj(rb), axis=(0, 2))

    def images(self, ms: slice, ra, va, rb, vb, d=None) -> np.ndarray:
        """Σ_{e,p} φ(p) w(p) ρ_a conj(b(p̄)) e^{−ipd} + φ(p̄) w(p̄) a(p̄) conj(ρ_b) e^{−ip̄d} on the columns ``ms``:
        the images in a sum over bins and excitations of w a conj(b) (subtract them).

        Parameters
        ----------
        ms : slice  columns (of m = 1 … M)
        ra, va : ndarray(complex), shape (n_exc, m, n_p, n_a)  residues and p̄ values of the a receivers on ``ms``
        rb, vb : ndarray(complex), shape (n_exc, m, n_p, n_b)  the same of the b receivers
        d : ndarray(float), shape (n_d,) or None
            Sections x_a − x_b [m] (None: 0, one section).

        Returns
        -------
        ndarray(complex), shape (m, n_d, n_a, n_b), or (m, n_a, n_b) for ``d`` None
        """
        cp, cpb = self.c_p[:, ms], self.c_pb[:, ms]
        # Σ_e per (m, pole, a, b): elementwise products, summed over the excitations in a fixed order
        t1 = np.sum((cp[..., None] * ra)[..., :, None] * np.conj(vb)[..., None, :], axis=0)     # (m, n_p, n_a, n_b)
        t2 = np.sum((cpb[..., None] * va)[..., :, None] * np.conj(rb)[..., None, :], axis=0)
        if d is None:
            return np.sum(t1 + t2, axis=1)
        m, n_p, n_a, n_b = t1.shape
        p = self.poles[ms]
        d = np.asarray(d, float)
        ph = np.swapaxes(_phases(np.concatenate([p, np.conj(p)], axis=1), d), 1, 2)              # (m, n_d, 2 n_p)
        # one small product per column (its bits do not depend on the block): the poles' exponentials in d
        t = np.concatenate([t1, t2], axis=1).reshape(m, 2 * n_p, n_a * n_b)
        return (ph @ t).reshape(m, d.size, n_a, n_b)


def _phases(p, d) -> np.ndarray:
    """e^{−ipd}, shape p.shape + (n_d,). The sections of a row and their separations are equally spaced: then
    e^{−ipd_0} times the powers of e^{−ipΔd} (products instead of complex exponentials, 10 × cheaper; rounding
    grows like n_d ε, 3e-15 for the seed's 29 separations)."""
    d = np.asarray(d, float)
    if d.size > 2 and np.all(np.abs(np.diff(d) - (d[1] - d[0])) <= 1e-9 * max(1.0, abs(d[1] - d[0]))):
        step = np.exp(-1j * p * (d[1] - d[0]))
        out = np.empty(p.shape + (d.size,), complex)
        out[..., 0] = np.exp(-1j * p * d[0])
        for i in range(1, d.size):
            np.multiply(out[..., i - 1], step, out=out[..., i])
        return out
    return np.exp(-1j * p[..., None] * d)


def train_pole_terms(model, lattice, grid, train, forces, track_class: int, *, progress=None) -> TrainPoleTerms:
    """The :class:`TrainPoleTerms` of the expected pass-by (``forces`` per unit unevenness of each rail,
    (2, 2, n_axles, N) [N s], those of one train) on ``lattice``.

    Parameters
    ----------
    model : DoubleDeckTunnel
    lattice : LatticeGreens
    grid : MovingFrameGrid
    train : train.Train
    forces : ndarray(complex), shape (n_exc, 2, n_axles, N)
    track_class : int
        FRA class of the unevenness spectrum w.
    progress : callable(str), optional
    """
    cols = rail_source_poles(model, lattice, progress=progress)
    sp = lattice.spec
    M = sp.m_max
    n = grid.n
    v, dk, dw = grid.speed, grid.dk, grid.domega
    x = np.asarray(train.axle_positions, float)
    n_exc = forces.shape[0]
    n_y, n_t = len(sp.floor_points), len(sp.strip)
    n_p = max([c.poles.size for c in cols if c is not None] or [1])
    poles = np.zeros((M, n_p), complex)              # unused slots: zero weights
    c_p = np.zeros((n_exc, M, n_p), complex)
    c_pb = np.zeros_like(c_p)
    floor_res = np.zeros((n_exc, M, n_p, n_y), complex)
    floor_val = np.zeros_like(floor_res)
    strip_res = np.zeros((n_exc, M, n_p, 6 * n_t), complex)
    strip_val = np.zeros_like(strip_res)
    scale = dk / (2.0 * math.pi)
    q_max = sp.q_max
    for m, col in enumerate(cols):
        if col is None:
            continue
        p = col.poles
        k = p.size
        poles[m - 1, :k] = p
        both = np.concatenate([p, np.conj(p)])
        wt = m * dw - both * v                                                # ω̃ at p and p̄ [rad/s]
        u = wt / dw + n // 2                                                  # fractional index into grid.omega
        # the force band ends at |q| ≤ q_max (forces zero beyond): no continuation across its edge, and no pole
        # image where ω̃ is outside it (the grid sums hold no bin there either); ω̃ = 0 carries no unevenness
        ok = (np.abs(wt.real) <= (q_max - 3) * dw) & (np.abs(wt.real) >= 0.5 * dw)
        w = np.zeros(both.size)
        w[ok] = math.pi * grid.duration * moving_frame_psd(track_class, wt.real[ok], v)
        phi = image_weights(both, dk) * w
        ph = np.exp(1j * np.outer(both, x))                                   # (2k, n_axles)
        for e in range(n_exc):
            f = continue_samples(forces[e], u)                               # (2, n_axles, 2k)
            gam = scale * np.einsum("rnu,un->ur", f, ph) * ok[:, None]       # (2k, 2) Γ_r at p, then p̄
            gp, gpb = gam[:k], gam[k:]
            c_p[e, m - 1, :k], c_pb[e, m - 1, :k] = phi[:k], phi[k:]
            floor_res[e, m - 1, :k] = np.einsum("jyr,jr->jy", col.floor_res, gp)
            floor_val[e, m - 1, :k] = np.einsum("jyr,jr->jy", col.floor_val, gpb)
            strip_res[e, m - 1, :k] = np.einsum("jtcr,jr->jtc", col.strip_res, gp).reshape(k, -1)
            strip_val[e, m - 1, :k] = np.einsum("jtcr,jr->jtc", col.strip_val, gpb).reshape(k, -1)
    return TrainPoleTerms(poles, c_p, c_pb, floor_res, floor_val, strip_res, strip_val)
