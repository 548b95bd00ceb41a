"""Classical tuning of a single viscous dynamic vibration absorber (DVA) on an SDOF primary.

Notation (docs/theory.md §8): primary (m, k, c), ω_p = sqrt(k/m), ζ_p = c/(2 m ω_p) (viscous); absorber
(m_a = μ m, k_a, c_a), ω_a = sqrt(k_a/m_a); tuning f = ω_a/ω_p; frequency ratio g = ω/ω_p; absorber
damping ratio ζ = c_a/(2 m_a ω_a), referred to the absorber's own frequency (Warburton, Asami). Every
optimum is returned as ``(f, ζ)`` in that convention.

Two excitations are supported:

``"force"``
    harmonic force F on the primary, response X k / F (primary displacement, dimensionless).
``"base"``
    harmonic base acceleration a, response (relative displacement of the primary) · ω_p² / a.

Both transfer functions share the absorber's dimensionless dynamic-mass factor
d(g) = (f² + 2iζfg)/(f² − g² + 2iζfg): with Den(g) = 1 − g² + 2iζ_p g − μ g² d(g),
H_force = 1/Den and H_base = −(1 + μ d)/Den (derived from the two equations of motion).

The exact H∞ optimum is found as a minimax with two equal peaks whose gradients with respect to (f, ζ)
are antiparallel (the necessary condition of a two-parameter minimax of two smooth peak functions); peak
locations are roots of d|H|²/dg, and peak gradients follow from the envelope theorem, so the optimum is
found to machine precision rather than to a Nelder–Mead tolerance. H2 norms are computed exactly from a
Lyapunov equation.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import linalg, optimize

from pip_tunnel import checks as chk

EXCITATIONS = ("force", "base")

# Frequency-ratio window searched for response peaks. Both peaks of a tuned absorber with μ <= 2 lie in
# (0.2, 1.6); the window is wider so that detuned trial points during an optimisation are still covered.
_G_LO, _G_HI, _G_N = 1e-3, 4.0, 4001


def _check_common(mass_ratio, primary_damping=0.0, excitation="force"):
    mu = chk.in_range("mass_ratio", mass_ratio, 0.0, 2.0, lo_open=True)
    zp = chk.in_range("primary_damping", primary_damping, 0.0, 0.5, hi_open=True)
    chk.one_of("excitation", excitation, EXCITATIONS)
    return mu, zp


def _check_tuning(tuning, damping):
    f = chk.positive("tuning", tuning)
    z = chk.nonnegative("damping", damping)
    return f, z


# ---- closed forms -------------------------------------------------------------------------------------


def den_hartog(mass_ratio: float) -> tuple[float, float]:
    """Den Hartog fixed-point tuning for a force-excited undamped primary.

    Parameters
    ----------
    mass_ratio : float
        μ = m_a/m [-], in (0, 2].

    Returns
    -------
    f, zeta : float
        f = 1/(1+μ), ζ = sqrt(3μ / (8(1+μ))) (ζ referred to ω_a; the same optimum in Den Hartog's own
        ζ' = c_a/(2 m_a ω_p) is f ζ = sqrt(3μ/(8(1+μ)³))).

    References
    ----------
    Den Hartog 1956; docs/theory.md §8 table; seed 001 Eq. 11.
    """
    mu, _ = _check_common(mass_ratio)
    return 1.0 / (1.0 + mu), math.sqrt(3.0 * mu / (8.0 * (1.0 + mu)))


def krenk(mass_ratio: float) -> tuple[float, float]:
    """Krenk's tuning: f = 1/(1+μ), ζ = sqrt(μ / (2(1+μ))).

    With this f both modes have equal modal damping for every ζ below the bifurcation
    ζ_b = sqrt(μ/(1+μ)) (see :func:`modal_damping`).

    References
    ----------
    Krenk 2005, J. Appl. Mech. 72:936; docs/theory.md §8.
    """
    mu, _ = _check_common(mass_ratio)
    return 1.0 / (1.0 + mu), math.sqrt(mu / (2.0 * (1.0 + mu)))


def fixed_point_base(mass_ratio: float) -> tuple[float, float]:
    """Fixed-point tuning for harmonic base acceleration → relative displacement (Warburton 1982).

    f = sqrt(1 − μ/2)/(1+μ), ζ = sqrt(3μ / (8(1+μ)(1 − μ/2))); docs/theory.md §8 table. Valid for μ < 2.
    """
    mu, _ = _check_common(mass_ratio)
    if mu >= 2.0:
        raise ValueError(f"mass_ratio must be < 2 for base excitation, got {mass_ratio!r}")
    return math.sqrt(1.0 - mu / 2.0) / (1.0 + mu), math.sqrt(3.0 * mu / (8.0 * (1.0 + mu) * (1.0 - mu / 2.0)))


def _h2_closed_form(mu: float, excitation: str) -> tuple[float, float]:
    if excitation == "force":
        return math.sqrt(1.0 + mu / 2.0) / (1.0 + mu), math.sqrt(mu * (4.0 + 3.0 * mu) / (8.0 * (1.0 + mu) * (2.0 + mu)))
    if mu >= 2.0:
        raise ValueError(f"mass_ratio must be < 2 for base excitation, got {mu!r}")
    return (
        math.sqrt(1.0 - mu / 2.0) / (1.0 + mu),
        math.sqrt(mu * (1.0 - mu / 4.0) / (4.0 * (1.0 + mu) * (1.0 - mu / 2.0))),
    )


# ---- transfer functions ------------------------------------------------------------------------------


def _transfer(g, mu, f, z, zp, excitation, derivs=False):
    """H(g) and, if asked, ∂H/∂g, ∂H/∂f, ∂H/∂ζ (all complex, shape of g).

    Singular points of the formula (values of H, not of the derivatives): an undamped absorber (ζ = 0) at its own
    frequency g = f has d = ∞, where H takes its limit (force: 0, the antiresonance; base: 1/g², the primary
    stands still while the base moves); an undamped resonance (Den = 0, or Den so small that 1/Den overflows)
    gives H = ∞ + 0j.
    """
    g = np.asarray(g, dtype=float)
    n = f * f + 2j * z * f * g
    m = n - g * g
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        d = n / m
        den = 1.0 - g * g + 2j * zp * g - mu * g * g * d
        num = 1.0 if excitation == "force" else -(1.0 + mu * d)
        h = num / den
    bad = ~np.isfinite(h)
    if np.any(bad):
        anti = m == 0.0
        with np.errstate(divide="ignore"):
            limit = np.zeros_like(g) if excitation == "force" else 1.0 / (g * g)
        h = np.where(bad & anti, limit + 0j, np.where(bad, complex(math.inf, 0.0), h))
    if not derivs:
        return h
    m2 = m * m
    d_g = (-g * g * 2j * z * f + 2.0 * g * n) / m2
    d_f = -g * g * (2.0 * f + 2j * z * g) / m2
    d_z = -g * g * (2j * f * g) / m2
    den_g = -2.0 * g + 2j * zp - mu * (2.0 * g * d + g * g * d_g)
    out = []
    for dd, extra in ((d_g, den_g), (d_f, -mu * g * g * d_f), (d_z, -mu * g * g * d_z)):
        num_x = 0.0 if excitation == "force" else -mu * dd
        out.append((num_x * den - num * extra) / (den * den))
    return h, out[0], out[1], out[2]


def primary_frf(freq_ratio, mass_ratio, tuning, damping, primary_damping=0.0, excitation="force"):
    """Dimensionless primary frequency response with one absorber attached.

    Parameters
    ----------
    freq_ratio : array_like(float)
        g = ω/ω_p [-], >= 0.
    mass_ratio : float
        μ [-], in (0, 2].
    tuning, damping : float
        f = ω_a/ω_p (> 0) and ζ = c_a/(2 m_a ω_a) (>= 0) [-].
    primary_damping : float
        ζ_p = c/(2 m ω_p) [-], in [0, 0.5), viscous.
    excitation : {"force", "base"}
        see the module docstring.

    Returns
    -------
    ndarray(complex), shape of ``freq_ratio``
        X k/F (force) or X_rel ω_p²/a (base). Never NaN: with ζ = 0 the antiresonance g = f takes its limit
        (force 0, base 1/g²); an exact undamped resonance gives ∞ + 0j.

    References
    ----------
    docs/theory.md §8 (|Xk/F|² formula, which |primary_frf|² reproduces for ζ_p = 0).
    """
    mu, zp = _check_common(mass_ratio, primary_damping, excitation)
    f, z = _check_tuning(tuning, damping)
    g = chk.finite_array("freq_ratio", freq_ratio)
    if np.any(g < 0):
        raise ValueError("freq_ratio must be >= 0")
    return _transfer(g, mu, f, z, zp, excitation)


def fixed_points(mass_ratio: float, tuning: float) -> np.ndarray:
    """Frequency ratios g₁ < g₂ where |Xk/F| of an undamped primary does not depend on ζ.

    Roots of (2+μ) g⁴ − 2(1 + (1+μ) f²) g² + 2 f² = 0 (equal |H| for ζ = 0 and ζ → ∞).

    Returns
    -------
    ndarray(float), shape (2,)
        g₁, g₂ [-].

    References
    ----------
    Den Hartog 1956, fixed-point construction.
    """
    mu, _ = _check_common(mass_ratio)
    f = chk.positive("tuning", tuning)
    a, b, c = 2.0 + mu, -2.0 * (1.0 + (1.0 + mu) * f * f), 2.0 * f * f
    disc = math.sqrt(b * b - 4.0 * a * c)
    return np.sqrt(np.array([(-b - disc) / (2 * a), (-b + disc) / (2 * a)]))


# ---- peaks and H∞ ------------------------------------------------------------------------------------


def _peaks(mu, f, z, zp, excitation):
    """Local maxima of |H(g)|: locations (ascending) and heights."""
    g = np.linspace(_G_LO, _G_HI, _G_N)
    h, hg, _, _ = _transfer(g, mu, f, z, zp, excitation, derivs=True)
    phi = np.real(hg * np.conj(h))
    idx = np.flatnonzero((phi[:-1] > 0) & (phi[1:] <= 0))

    def slope(x):
        hh, hhg, _, _ = _transfer(np.array(x), mu, f, z, zp, excitation, derivs=True)
        return float(np.real(hhg * np.conj(hh)))

    locs = np.array([optimize.brentq(slope, g[i], g[i + 1], xtol=1e-15, rtol=1e-15) for i in idx])
    if locs.size == 0:
        locs = np.array([g[np.argmax(np.abs(h))]])
    return locs, np.abs(_transfer(locs, mu, f, z, zp, excitation))


def peak_amplitude(mass_ratio, tuning, damping, primary_damping=0.0, excitation="force") -> float:
    """max_g |H(g)| of :func:`primary_frf` (the H∞ norm of the dimensionless response) [-].

    ``inf`` for an undamped system (ζ = ζ_p = 0), whose resonances are unbounded (as :func:`h2_norm`).
    """
    mu, zp = _check_common(mass_ratio, primary_damping, excitation)
    f, z = _check_tuning(tuning, damping)
    if z == 0.0 and zp == 0.0:
        return math.inf
    return float(np.max(_peaks(mu, f, z, zp, excitation)[1]))


def _equal_peak_residual(p, mu, zp, excitation):
    f, z = p
    if f <= 0 or z <= 0:
        return np.array([1.0, 1.0])
    locs, hts = _peaks(mu, f, z, zp, excitation)
    if locs.size < 2:
        return np.array([1.0, 1.0])
    two = np.argsort(hts)[-2:]
    gl = np.sort(locs[two])
    h, _, hf, hz = _transfer(gl, mu, f, z, zp, excitation, derivs=True)
    a = np.abs(h)
    grad = np.stack([np.real(hf * np.conj(h)) / a, np.real(hz * np.conj(h)) / a], axis=1)
    cross = grad[0, 0] * grad[1, 1] - grad[0, 1] * grad[1, 0]
    return np.array([(a[0] - a[1]) / a.mean(), cross / (np.linalg.norm(grad[0]) * np.linalg.norm(grad[1]))])


def hinf_optimum(mass_ratio: float, primary_damping: float = 0.0, excitation: str = "force") -> tuple[float, float]:
    """Exact H∞ (minimax) absorber tuning, found numerically.

    Parameters
    ----------
    mass_ratio : float
        μ [-], in (0, 2] (base excitation: < 2).
    primary_damping : float
        ζ_p [-], viscous, in [0, 0.5). Only numerical solutions exist for ζ_p > 0 (Asami et al. 2002).
    excitation : {"force", "base"}

    Returns
    -------
    f, zeta : float
        tuning ratio and absorber damping ratio (ζ referred to ω_a) minimising max_g |H(g)|.

    Notes
    -----
    Solves equal peak heights and antiparallel peak gradients in (f, ζ) by Powell's hybrid method from
    the fixed-point tuning. If the two-peak conditions cannot be met (a heavily damped primary whose
    response has a single peak), the peak is minimised directly by Nelder–Mead.

    References
    ----------
    Nishihara & Asami 2002 (JVA 124:576); docs/theory.md §8 exact H∞ table.
    """
    mu, zp = _check_common(mass_ratio, primary_damping, excitation)
    start = den_hartog(mu) if excitation == "force" else fixed_point_base(mu)
    sol = optimize.root(_equal_peak_residual, np.array(start), args=(mu, zp, excitation), method="hybr",
                        options={"xtol": 1e-14})
    # hybr may report "no further progress" when the residual is already at rounding level: judge by it.
    if np.all(np.isfinite(sol.x)) and np.max(np.abs(sol.fun)) < 1e-10:
        f, z = sol.x
        locs, _ = _peaks(mu, f, z, zp, excitation)
        if locs.size >= 2:
            return float(f), float(z)

    def peak(p):
        if p[0] <= 0 or p[1] <= 0:
            return np.inf
        return float(np.max(_peaks(mu, p[0], p[1], zp, excitation)[1]))

    res = optimize.minimize(peak, np.array(start), method="Nelder-Mead",
                            options={"xatol": 1e-10, "fatol": 1e-13, "maxiter": 4000})
    return float(res.x[0]), float(res.x[1])


def hinf_damping_nishihara(mass_ratio: float) -> float:
    """Closed-form exact-H∞ damping ratio of Nishihara & Asami, ζ = ¼ sqrt((8 + 9μ − 4 sqrt(4+3μ))/(1+μ)).

    docs/theory.md §8 (verified to 8 digits there); used as an independent check of :func:`hinf_optimum`.
    """
    mu, _ = _check_common(mass_ratio)
    return 0.25 * math.sqrt((8.0 + 9.0 * mu - 4.0 * math.sqrt(4.0 + 3.0 * mu)) / (1.0 + mu))


# ---- H2 -----------------------------------------------------------------------------------------------


def h2_norm(mass_ratio, tuning, damping, primary_damping=0.0, excitation="force") -> float:
    """∫₀^∞ |H(g)|² dg of :func:`primary_frf`, exactly, from a Lyapunov equation.

    In dimensionless time τ = ω_p t with state s = (x, y, x', y'), ∫_{-∞}^{∞}|H|² dg = 2π C P Cᵀ with
    A P + P Aᵀ + B Bᵀ = 0, so the one-sided integral is π C P Cᵀ.

    Returns
    -------
    float
        the one-sided integral [-] (white-noise variance per unit two-sided spectral density, up to 2π).

    References
    ----------
    docs/theory.md §8 (minimised force values 22.1599, 13.96575, 9.821046, 6.876907 for μ = 0.02 ... 0.2).
    """
    mu, zp = _check_common(mass_ratio, primary_damping, excitation)
    f, z = _check_tuning(tuning, damping)
    return _h2(mu, f, z, zp, excitation)


def _h2(mu, f, z, zp, excitation):
    if z == 0.0 and zp == 0.0:
        return math.inf  # undamped: eigenvalues on the imaginary axis (rounding may put them either side)
    ka, ca = f * f, 2.0 * z * f
    a = np.zeros((4, 4))
    a[0, 2] = a[1, 3] = 1.0
    # primary: x'' = -x - 2ζ_p x' - μ[k_a(x - y) + c_a(x' - y')] + u
    a[2] = [-1.0 - mu * ka, mu * ka, -2.0 * zp - mu * ca, mu * ca]
    a[3] = [ka, -ka, ca, -ca]
    b = np.array([0.0, 0.0, 1.0, 0.0]) if excitation == "force" else np.array([0.0, 0.0, -1.0, -1.0])
    if np.max(np.real(np.linalg.eigvals(a))) >= 0.0:
        return math.inf
    p = linalg.solve_continuous_lyapunov(a, -np.outer(b, b))
    return float(math.pi * p[0, 0])


def h2_optimum(mass_ratio: float, excitation: str = "force", primary_damping: float = 0.0) -> tuple[float, float]:
    """H2 optimum: (f, ζ) minimising ∫|H|² dg for white excitation.

    Parameters
    ----------
    mass_ratio : float
        μ [-], in (0, 2] (base excitation: < 2).
    excitation : {"force", "base"}
        white force → primary displacement, or white base acceleration → relative displacement.
    primary_damping : float
        ζ_p [-], viscous, in [0, 0.5). For ζ_p = 0 the closed forms are returned; for ζ_p > 0 the exact
        H2 norm (:func:`h2_norm`) is minimised numerically from the undamped optimum.

    Returns
    -------
    f, zeta : float

    References
    ----------
    Undamped force: f = sqrt(1+μ/2)/(1+μ), ζ = sqrt(μ(4+3μ)/(8(1+μ)(2+μ))); undamped base (Warburton 1982):
    f = sqrt(1−μ/2)/(1+μ), ζ = sqrt(μ(1−μ/4)/(4(1+μ)(1−μ/2))). docs/theory.md §8; damped primary: Asami,
    Nishihara & Baz 2002 (numerical here).
    """
    mu, zp = _check_common(mass_ratio, primary_damping, excitation)
    start = _h2_closed_form(mu, excitation)
    if zp == 0.0:
        return start
    return _h2_numerical(mu, zp, excitation, start)


def _h2_numerical(mu, zp, excitation, start):
    def obj(p):
        if p[0] <= 0 or p[1] <= 0:
            return math.inf
        return math.log(_h2(mu, p[0], p[1], zp, excitation))

    res = optimize.minimize(obj, np.array(start), method="Nelder-Mead",
                            options={"xatol": 1e-11, "fatol": 1e-15, "maxiter": 4000})
    return float(res.x[0]), float(res.x[1])


# ---- modal damping ------------------------------------------------------------------------------------


def modal_damping(mass_ratio, tuning, damping, primary_damping=0.0) -> np.ndarray:
    """Modal damping ratios −Re λ/|λ| of the two modes of primary + absorber.

    Returns
    -------
    ndarray(float), shape (2,)
        oscillatory modes ascending by |λ|; an overdamped mode (real eigenvalue pair, possible past the
        bifurcation) is reported as 1.

    References
    ----------
    Krenk 2005 (equal modal damping for f = 1/(1+μ), ζ < ζ_b); docs/theory.md §8 (μ = 0.05: 0.0682 for
    Den Hartog, 0.0788 for Krenk).
    """
    mu, zp = _check_common(mass_ratio, primary_damping)
    f, z = _check_tuning(tuning, damping)
    ka, ca = f * f, 2.0 * z * f
    a = np.array([
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        [-1.0 - mu * ka, mu * ka, -2.0 * zp - mu * ca, mu * ca],
        [ka, -ka, ca, -ca],
    ])
    lam = np.linalg.eigvals(a)
    osc = lam[np.imag(lam) > 0]
    osc = osc[np.argsort(np.abs(osc))]
    zeta = -np.real(osc) / np.abs(osc)
    # an overdamped pair counts as critically damped or more: report 1
    return np.concatenate([zeta, np.ones(2 - osc.size)])
