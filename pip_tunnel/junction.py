"""Floor-shell junction: the shell-in-soil compliance at the two junction lines and its ring-mode series.

Per junction line e (left, right) at angle θ_e on the shell mid-surface, the generalised displacements are
(u_r, u_θ, u_x, β) with β = (u_θ − ∂u_r/∂θ)/a the rotation about +x, and the generalised line loads
(F_r, F_θ, F_x, M) per unit length in x. A line moment M is applied to the shell through its equivalent
surface loads q_θ = M/a² δ(θ − θ_e), q_r = M/a² δ'(θ − θ_e) (PHYSICS.md §3.4).

With the ring-mode receptance H_f(n) of :meth:`PipTunnel.mode_receptance` (family f ∈ {S, A}), the loads of
one line have modal amplitudes Q_f(n) = ε_n/(2πa) O_f(n, θ_e)ᵀ (F_r, F_θ, F_x, M) and the generalised
displacements are (u_r, u_θ, u_x, β) = Σ_{n,f} O_f(n, θ) H_f(n) Q_f(n), where

    O_S(n, θ) = [[cos, 0, 0], [0, sin, 0], [0, 0, cos], [n sin/a, sin/a, 0]]
    O_A(n, θ) = [[sin, 0, 0], [0, cos, 0], [0, 0, sin], [−n cos/a, cos/a, 0]]     (arguments nθ)

so the load matrix is the transpose of the observation matrix: the virtual-work identity of PHYSICS.md §3.4
holds mode by mode, and the 8×8 junction compliance J is reciprocal.

Tail correction
---------------
The moment-rotation terms decay like 1/n², so plain partial sums converge only like 1/N (PHYSICS.md §3.5b).
Each term is c_n cos(nx) or s_n sin(nx) with x = θ_e − θ_e' or θ_e + θ_e' and smooth coefficient sequences;
the last two coefficients are fitted by α/n² + β/n³ and the tail Σ_{n>N} is added in closed form
(:mod:`pip_tunnel.ring_series`, Kummer's transformation). The remainder is O(N⁻³) relative to the 1/n² part.
"""
from __future__ import annotations

import math

import numpy as np

from . import _checks as chk
from . import ring_series
from .config import njit

#: generalised dofs per junction line, in this order
LINE_DOFS = ("u_r", "u_theta", "u_x", "beta")


def junction_angles(mean_radius: float, width: float, depth: float) -> tuple[float, float]:
    """Angles (θ_left, θ_right) [rad] of the floor edges (y = ∓b/2, z = −depth) on the shell mid-surface.

    Raises ValueError if the edges are not on the mid-surface circle (relative mismatch > 1e-6).
    """
    a = chk.positive("mean_radius", mean_radius, "m")
    half = 0.5 * chk.positive("width", width, "m")
    d = chk.finite("depth", depth)
    rho = math.hypot(half, d)
    if abs(rho - a) > 1e-6 * a:
        fit = 2.0 * math.sqrt(max(a * a - d * d, 0.0))
        raise ValueError(
            f"floor edges at (±{half} m, {-d} m) lie at radius {rho:.6g} m, not on the shell mid-surface "
            f"a = {a} m: with depth {d} m the width must be {fit:.6g} m (or use depth=None)"
        )
    th_r = math.atan2(-d, half)
    th_l = math.atan2(-d, -half)
    return th_l, th_r


def edge_rotation(theta: float) -> np.ndarray:
    """R (4×4): floor edge dofs (u, v, w_down, φ) = R · (u_r, u_θ, u_x, β) at a junction at angle θ.

    y = r cos θ, z = r sin θ (z up); w is positive downward; φ = β (both counter-clockwise about +x).
    R is orthogonal, so line forces transform with Rᵀ.
    """
    c, s = math.cos(theta), math.sin(theta)
    return np.array(
        [
            [0.0, 0.0, 1.0, 0.0],
            [c, -s, 0.0, 0.0],
            [-s, -c, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def _obs_split(n: int, a: float):
    """O_f(n, θ) = cos(nθ) Oc_f + sin(nθ) Os_f: the constant matrices (2 families, 2 parts, 4, 3)."""
    o = np.zeros((2, 2, 4, 3))
    # family S: cos part rows u_r, u_x; sin part rows u_θ, β
    o[0, 0, 0, 0] = 1.0
    o[0, 0, 2, 2] = 1.0
    o[0, 1, 1, 1] = 1.0
    o[0, 1, 3, 0] = n / a
    o[0, 1, 3, 1] = 1.0 / a
    # family A: cos part rows u_θ, β; sin part rows u_r, u_x
    o[1, 0, 1, 1] = 1.0
    o[1, 0, 3, 0] = -n / a
    o[1, 0, 3, 1] = 1.0 / a
    o[1, 1, 0, 0] = 1.0
    o[1, 1, 2, 2] = 1.0
    return o


@njit
def _coefficients(H, obs, eps_a, out):
    """Per point and mode: trigonometric coefficient matrices of one line-pair term.

    H : (P, M, 2, 3, 3); obs : (M, 2, 2, 4, 3) split observation matrices; eps_a : (M,) ε_n/(2πa).
    out : (P, M, 4, 4, 4): [cos(nΔ), cos(nΣ), sin(nΔ), sin(nΣ)] coefficients, Δ = θ_e − θ_e', Σ = θ_e + θ_e'.
    """
    P, M = H.shape[0], H.shape[1]
    opq = np.empty((2, 2, 4, 4), dtype=np.complex128)
    for p in range(P):
        for n in range(M):
            for a_ in range(2):
                for b_ in range(2):
                    for i in range(4):
                        for j in range(4):
                            acc = 0j
                            for f in range(2):
                                for u in range(3):
                                    oi = obs[n, f, a_, i, u]
                                    if oi == 0.0:
                                        continue
                                    for v in range(3):
                                        oj = obs[n, f, b_, j, v]
                                        if oj != 0.0:
                                            acc += oi * H[p, n, f, u, v] * oj
                            opq[a_, b_, i, j] = acc
            e = eps_a[n]
            for i in range(4):
                for j in range(4):
                    cc, ss, cs, sc = opq[0, 0, i, j], opq[1, 1, i, j], opq[0, 1, i, j], opq[1, 0, i, j]
                    out[p, n, 0, i, j] = 0.5 * e * (cc + ss)
                    out[p, n, 1, i, j] = 0.5 * e * (cc - ss)
                    out[p, n, 2, i, j] = 0.5 * e * (sc - cs)
                    out[p, n, 3, i, j] = 0.5 * e * (sc + cs)


@njit
def _assemble(coef, trig, tails, tail_on, out):
    """J[p] (8×8) from coefficient sequences.

    coef : (P, M, 4, 4, 4); trig : (2, 2, 4, M) values cos(nΔ), cos(nΣ), sin(nΔ), sin(nΣ) per line pair;
    tails : (2, 2, 4, 2) closed-form tails [Σ_{n>N} g(nx)/n², /n³] for the four kinds; tail_on : bool.
    """
    P, M = coef.shape[0], coef.shape[1]
    N = M - 1
    u = float(N - 1)
    v = float(N)
    for p in range(P):
        for e in range(2):
            for ep in range(2):
                for i in range(4):
                    for j in range(4):
                        acc = 0j
                        for kind in range(4):
                            s = 0j
                            for n in range(M):
                                s += coef[p, n, kind, i, j] * trig[e, ep, kind, n]
                            if tail_on and N >= 3:
                                xu = coef[p, N - 1, kind, i, j]
                                xv = coef[p, N, kind, i, j]
                                al = (xu * u**3 - xv * v**3) / (u - v)
                                be = xu * u**3 - al * u
                                s += al * tails[e, ep, kind, 0] + be * tails[e, ep, kind, 1]
                            acc += s
                        out[p, 4 * e + i, 4 * ep + j] = acc


def junction_compliance(H: np.ndarray, mean_radius: float, thetas, *, tail: bool = True) -> np.ndarray:
    """8×8 compliance of the shell in the soil between two junction lines.

    Parameters
    ----------
    H : ndarray(complex), shape (..., N+1, 2, 3, 3)
        Ring-mode receptance (D_sh + K_cav)⁻¹ from :meth:`PipTunnel.mode_receptance` [m³/N].
    mean_radius : float
        Shell mid-surface radius a [m].
    thetas : (float, float)
        Junction angles (θ_left, θ_right) [rad] (:func:`junction_angles`).
    tail : bool
        Add the Kummer tail (module docstring); False gives the plain partial sum.

    Returns
    -------
    J : ndarray(complex), shape (..., 8, 8)
        Rows (u_r, u_θ, u_x, β) of line 0 then line 1 [m²/N, m/N, rad/N...] per unit line load
        (F_r, F_θ, F_x, M) [N/m, N m/m] of line 0 then line 1.
    """
    H = np.asarray(H)
    if H.ndim < 4 or H.shape[-3:] != (2, 3, 3):
        raise ValueError(f"H must have shape (..., N+1, 2, 3, 3), got {H.shape}")
    a = chk.positive("mean_radius", mean_radius, "m")
    th = np.asarray(thetas, dtype=float)
    if th.shape != (2,):
        raise ValueError(f"thetas must be (theta_left, theta_right), got shape {th.shape}")
    lead = H.shape[:-4]
    M = H.shape[-4]
    Hf = np.ascontiguousarray(H.reshape((-1, M, 2, 3, 3)), dtype=complex)
    n = np.arange(M)
    obs = np.stack([_obs_split(int(m), a) for m in n])
    eps_a = np.where(n == 0, 1.0, 2.0) / (2.0 * np.pi * a)
    coef = np.empty((Hf.shape[0], M, 4, 4, 4), dtype=complex)
    _coefficients(Hf, obs, eps_a, coef)
    trig = np.empty((2, 2, 4, M))
    tails = np.zeros((2, 2, 4, 2))
    for e in range(2):
        for ep in range(2):
            dl, sm = th[e] - th[ep], th[e] + th[ep]
            trig[e, ep] = [np.cos(n * dl), np.cos(n * sm), np.sin(n * dl), np.sin(n * sm)]
            if M - 1 >= 1:
                td, ts = ring_series.tails(dl, M - 1), ring_series.tails(sm, M - 1)
                tails[e, ep, 0] = td[[0, 1]]
                tails[e, ep, 1] = ts[[0, 1]]
                tails[e, ep, 2] = td[[2, 3]]
                tails[e, ep, 3] = ts[[2, 3]]
    out = np.empty((Hf.shape[0], 8, 8), dtype=complex)
    _assemble(coef, trig, tails, bool(tail), out)
    return out.reshape(lead + (8, 8))
