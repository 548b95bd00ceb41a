"""Energy flow radiated through a cylindrical strip: P(t), E, E(θ), energy spectral density, bands, IL.

Seed 003 Eqs. 31, 37-39 with the sign fixed (docs/theory.md §7.1): the soil traction on the strip is stored as
t = σ·e_r and the traction of the inner region on the outer one is τ = −t, so the energy radiated outward is

    E = r Δx Σ_θ w_θ ∫ v·τ dt = (1/2π) ∫ r Δx Σ_θ w_θ V·conj(τ) dω = Σ_{m ≥ 1} (Δω/π) Re[−iω_m r Δx Σ_θ w_θ u·conj(t)]

(Parseval on the real, band-limited histories of the grid; v = iωu; m = 0 carries nothing). For the 6N_θ-vector
s = (u(θ_1..N_θ), t(θ_1..N_θ)) of the strip receivers at one frequency this is the Hermitian form e = sᴴ W s with
W = (Δω/π) r Δx diag(w_θ) ⊗ [[0, iω/2], [−iω/2, 0]] per displacement/traction pair (:func:`strip_weights`).
The θ quadrature is the trapezoid rule on the receivers' arc (or Simpson's, ``StripSpec.quadrature``), the
weights of :func:`pip_tunnel.flux.newton_cotes_weights`;
E(θ) is the energy per radian [J/rad] and ∫E(θ)dθ = E with the same weights. IL = 10 log10(E/E′) (Eq. 37).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pip_tunnel import checks as chk
from pip_tunnel.flux import newton_cotes_weights

__all__ = ["Strip", "strip_weights", "energy_density", "insertion_loss", "velocity_band_levels",
           "band_energies", "EnergyResult"]


@dataclass(frozen=True)
class Strip:
    """A cylindrical strip of soil receivers at section x_e = 0.

    Parameters
    ----------
    radius : float
        r [m], outside the tunnel.
    thetas : tuple of float
        Receiver angles θ [rad] from the horizontal (π/2 straight up), increasing, ≥ 2 of them, evenly spaced.
    length : float
        Δx of seed Eq. 31 [m], > 0 (E ∝ Δx; the IL does not depend on it).
    quadrature : {"trapezoid", "simpson"}
        Rule of the θ integral over [θ_first, θ_last] (Simpson needs an odd number of receivers).
    """

    radius: float
    thetas: tuple
    length: float = 1.0
    quadrature: str = "trapezoid"

    def __post_init__(self):
        chk.set_fields(self, radius=chk.positive("Strip.radius", self.radius, "m"),
                       length=chk.positive("Strip.length", self.length, "m"))
        th = np.asarray(chk.finite_array("Strip.thetas", self.thetas), float)
        if th.ndim != 1 or th.size < 2 or np.any(np.diff(th) <= 0):
            raise ValueError(f"Strip.thetas must be >= 2 increasing angles [rad], got {self.thetas!r}")
        if not np.allclose(np.diff(th), th[1] - th[0], rtol=1e-9, atol=1e-12):
            raise ValueError("Strip.thetas must be evenly spaced (the θ quadrature is a Newton-Cotes rule)")
        chk.one_of("Strip.quadrature", self.quadrature, ("trapezoid", "simpson"))
        if self.quadrature == "simpson" and th.size % 2 == 0:
            raise ValueError(f"Strip.quadrature 'simpson' needs an odd number of receivers, got {th.size}")
        object.__setattr__(self, "thetas", tuple(float(t) for t in th))

    @classmethod
    def upper_half(cls, radius: float = 12.0, n: int = 21, length: float = 1.0, quadrature: str = "trapezoid"):
        """``n`` receivers on the upper half circle, θ = 0, π/(n − 1), …, π (seed: r = 12 m, 21 receivers)."""
        n = chk.integer("Strip.upper_half n", n, 2, 100000)
        return cls(radius, tuple(np.linspace(0.0, math.pi, n)), length, quadrature)

    @property
    def receivers(self) -> tuple:
        """Labels ("soil", r, θ) of the receivers."""
        return tuple(("soil", self.radius, t) for t in self.thetas)

    @property
    def weights(self) -> np.ndarray:
        """θ quadrature weights w_θ [rad], shape (n,) (:func:`pip_tunnel.flux.newton_cotes_weights`)."""
        return newton_cotes_weights(self.thetas, self.quadrature)


def strip_weights(strip: Strip, omega: np.ndarray, domega: float) -> np.ndarray:
    """Per frequency, the diagonal blocks of W: e = Σ_θ Re[c(ω) u_θ·conj(t_θ)] with
    c_θ(ω) = −i ω (Δω/π) r Δx w_θ; returns c, shape (n_w, n_θ) (module docstring)."""
    w = np.asarray(omega, float)
    return (-1j * w[:, None]) * (domega / math.pi) * strip.radius * strip.length * strip.weights[None, :]


def energy_density(u, t, c) -> np.ndarray:
    """Energy per frequency and receiver, Re[c u·conj(t)] summed over components.

    Parameters
    ----------
    u, t : ndarray(complex), shape (n_w, n_θ, 3)
        Displacement [m s] and traction σ·e_r [Pa s] spectra at the strip receivers (components r, θ, x).
    c : ndarray(complex), shape (n_w, n_θ)
        :func:`strip_weights` (for E(θ) per radian divide by w_θ).

    Returns
    -------
    ndarray(float), shape (n_w, n_θ)  [J]
    """
    return np.real(c * np.sum(u * np.conj(t), axis=-1))


def insertion_loss(energy_without, energy_with) -> float:
    """IL = 10 log10(E/E′) [dB] (seed Eq. 37), positive when the absorbers reduce the energy."""
    e0, e1 = float(energy_without), float(energy_with)
    if not (e0 > 0 and e1 > 0):
        raise ValueError(f"insertion_loss needs positive energies, got E = {e0!r} J, E' = {e1!r} J")
    return 10.0 * math.log10(e0 / e1)


def band_energies(freq, energy_per_bin, bands) -> np.ndarray:
    """Energy in each band [J]: Σ of the per-frequency energies whose frequency lies in [lower, upper)
    (the per-bin energies of the grid are band integrals of the ESD over Δf each)."""
    f = np.asarray(freq, float)
    e = np.asarray(energy_per_bin, float)
    out = np.zeros(e.shape[:-1] + (len(bands),))
    for i, (lo, hi) in enumerate(zip(bands.lower, bands.upper)):
        sel = (f >= lo) & (f < hi)
        out[..., i] = e[..., sel].sum(axis=-1)
    return out


@dataclass(frozen=True)
class EnergyResult:
    """Energy flow through the strip with and without a layout (seed Figs. 11-14).

    Attributes
    ----------
    frequency : ndarray(float), shape (n_f,)  fixed-frame frequencies f_m [Hz], m = 1..M
    esd, esd_with : ndarray(float), shape (n_f,)  energy spectral density [J/Hz] (∫ ESD df = E)
    theta : ndarray(float), shape (n_θ,)  receiver angles [rad]
    e_theta, e_theta_with : ndarray(float), shape (n_θ,)  E(θ) [J/rad]
    energy, energy_with : float  E, E′ [J]
    bands : train.bands.Bands  one-third-octave bands (IEC 61260)
    band_energy, band_energy_with : ndarray(float), shape (n_bands,)  [J]
    t : ndarray(float), shape (N,) or None  time [s]
    power, power_with : ndarray(float), shape (N,) or None  P(t) [W] (seed Eq. 38)
    excitation : str  "realisation" or "expected"
    """

    frequency: np.ndarray
    esd: np.ndarray
    esd_with: np.ndarray
    theta: np.ndarray
    e_theta: np.ndarray
    e_theta_with: np.ndarray
    energy: float
    energy_with: float
    bands: object
    band_energy: np.ndarray
    band_energy_with: np.ndarray
    t: np.ndarray | None
    power: np.ndarray | None
    power_with: np.ndarray | None
    excitation: str

    @property
    def insertion_loss(self) -> float:
        """IL [dB]."""
        return insertion_loss(self.energy, self.energy_with)

    @property
    def units(self) -> dict:
        return {"frequency": "Hz", "esd": "J/Hz", "theta": "rad", "e_theta": "J/rad", "energy": "J",
                "band_energy": "J (dB re 1 J in plots)", "t": "s", "power": "W", "insertion_loss": "dB"}


def velocity_band_levels(frequency, *mean_squares):
    """One-third-octave velocity levels L_v [dB re 1e-9 m/s, ISO 1683] from per-frequency mean squares.

    Parameters
    ----------
    frequency : ndarray(float), shape (M,)
        f_m [Hz].
    *mean_squares : ndarray(float), shape (M, n_receivers)
        Per frequency and receiver, the contribution to the mean-square velocity [(m/s)²] (e.g.
        ``EnergyObjective.velocity_mean_square``); each band sums its frequencies f_lo ≤ f < f_hi.

    Returns
    -------
    bands : train.bands.Bands
        IEC 61260-1 bands from max(1 Hz, f_1) to f_M.
    levels : ndarray(float), shape (n_receivers, n_bands), one per mean square given
    """
    from train.bands import REF_VELOCITY_1E9, db_power, third_octave_bands

    f = np.asarray(frequency, float)
    bands = third_octave_bands(max(1.0, f[0]), f[-1])
    out = []
    for ms in mean_squares:
        lv = np.zeros((ms.shape[1], len(bands)))
        for i, (lo, hi) in enumerate(zip(bands.lower, bands.upper)):
            sel = (f >= lo) & (f < hi)
            lv[:, i] = db_power(np.maximum(ms[sel].sum(axis=0), 1e-300), REF_VELOCITY_1E9**2)
        out.append(lv)
    return (bands, *out)
