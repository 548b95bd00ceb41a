"""Vertical rail unevenness: FRA spectra, seeded random profiles, measured data, moving-frame spectra.

Units: profiles r(x) [m] positive up as a bump on the rail head (a bump pushes the wheel up, i.e. against the
downward-positive displacements, so E_r > 0 is a bump, docs/theory.md §5); spatial angular frequency
(wavenumber) Ω [rad/m]; PSDs one-sided, σ² = ∫_0^∞ S_v(Ω) dΩ, in m²/(rad/m).

The FRA class table is tagged [L] in docs/theory.md §6 (recalled from FRA / Hamid & Yang 1981 via Lei & Noda
2002, not re-read from the original): verify it against Lei & Noda (2002) Table 2 before relying on the
absolute level. The tests check this module against the closed forms derived from that table, not against
an independent copy of it.
"""
from __future__ import annotations

import math
import os
import warnings

import numpy as np
import scipy.fft

from pip_tunnel import checks as chk
from pip_tunnel.config import njit

#: FRA vertical-profile parameters per class: (A_v [cm² rad/m], Ω_c [rad/m]); class 6 is the best track.
#: docs/theory.md §6 [L]; the fit is meant for wavelengths of about 1.5-300 m.
FRA_VERTICAL = {
    1: (1.2107, 0.8245),
    2: (1.0181, 0.8245),
    3: (0.6816, 0.8245),
    4: (0.5376, 0.8245),
    5: (0.2095, 0.8245),
    6: (0.0339, 0.8245),
}
#: the FRA constant k of S_v = k A_v Ω_c² / (Ω² (Ω² + Ω_c²))
FRA_K = 0.25
_CM2_TO_M2 = 1.0e-4


def _fra_params(track_class) -> tuple[float, float]:
    c = chk.integer("track_class", track_class, 1, 6)
    a_v, omega_c = FRA_VERTICAL[c]
    return FRA_K * a_v * _CM2_TO_M2, omega_c


def fra_psd(track_class: int, wavenumber) -> np.ndarray:
    """FRA one-sided PSD of the vertical rail profile.

    S_v(Ω) = k A_v Ω_c² / (Ω² (Ω² + Ω_c²)), k = 0.25, converted from cm²/(rad/m) to m²/(rad/m).

    Parameters
    ----------
    track_class : int
        FRA class, 1 (worst) to 6 (best).
    wavenumber : array_like(float)
        Spatial angular frequency Ω = 2π/λ [rad/m], > 0, any shape.

    Returns
    -------
    ndarray(float), shape of ``wavenumber``
        S_v [m²/(rad/m)], one-sided: σ² = ∫_0^∞ S_v dΩ.

    References
    ----------
    FRA / Hamid & Yang (1981), as used by Lei & Noda (2002) [L]; docs/theory.md §6.
    """
    ka, wc = _fra_params(track_class)
    om = chk.finite_array("wavenumber", wavenumber)
    if np.any(om <= 0.0):
        raise ValueError(f"wavenumber must be > 0 rad/m (S_v diverges at 0), got min {om.min()!r}")
    return ka * wc**2 / (om**2 * (om**2 + wc**2))


def _fra_cumulative(ka: float, wc: float, om: np.ndarray) -> np.ndarray:
    """Antiderivative F(Ω) = −k A_v (1/Ω + arctan(Ω/Ω_c)/Ω_c) of S_v [m²]; F(Ω2) − F(Ω1) is the band
    variance."""
    return -ka * (1.0 / om + np.arctan(om / wc) / wc)


def fra_band_variance(track_class: int, k1, k2) -> np.ndarray:
    """Variance of the FRA profile between two wavenumbers, closed form.

    σ² = k A_v [(1/Ω1 − 1/Ω2) − (arctan(Ω2/Ω_c) − arctan(Ω1/Ω_c)) / Ω_c].

    Parameters
    ----------
    track_class : int
        FRA class 1-6.
    k1, k2 : array_like(float)
        Band limits Ω1 < Ω2 [rad/m], > 0 (broadcast together). For wavelengths λ_min..λ_max use
        Ω1 = 2π/λ_max, Ω2 = 2π/λ_min.

    Returns
    -------
    ndarray(float)
        σ² [m²] (class 3, 1-30 m: 5.402e-5 m²).

    References
    ----------
    docs/theory.md §6 [D, V].
    """
    ka, wc = _fra_params(track_class)
    a = chk.finite_array("k1", k1)
    b = chk.finite_array("k2", k2)
    if np.any(a <= 0.0):
        raise ValueError(f"k1 must be > 0 rad/m, got min {a.min()!r}")
    if np.any(b < a):
        raise ValueError("k2 must be >= k1 (band limits reversed)")
    return _fra_cumulative(ka, wc, b) - _fra_cumulative(ka, wc, a)


# ---- random profiles ------------------------------------------------------------------------------
def _grid(length, dx) -> tuple[int, int, float]:
    length = chk.positive("length", length, "m")
    dx = chk.positive("dx", dx, "m")
    if dx > length:
        raise ValueError(f"dx must be <= length = {length!r} m, got {dx!r}")
    n = int(math.ceil(length / dx - 1e-9)) + 1
    nfft = scipy.fft.next_fast_len(n, real=True)
    return n, nfft, dx


def _band(wavelengths, dx: float, period: float) -> tuple[float, float]:
    """Validated wavenumber band [Ω1, Ω2] from (λ_min, λ_max); None means all the grid resolves."""
    if wavelengths is None:
        return 2.0 * math.pi / period, math.pi / dx
    try:
        lmin, lmax = wavelengths
    except (TypeError, ValueError):
        raise ValueError(f"wavelengths must be a pair (min, max) in m, got {wavelengths!r}") from None
    lmin = chk.positive("wavelengths[0]", lmin, "m")
    lmax = chk.positive("wavelengths[1]", lmax, "m")
    if not lmax > lmin:
        raise ValueError(f"wavelengths must be (min, max) with min < max, got ({lmin!r}, {lmax!r}) (reversed?)")
    if lmin < 2.0 * dx:
        warnings.warn(
            f"wavelengths[0] = {lmin} m is below the Nyquist wavelength 2*dx = {2 * dx} m; the content between "
            "them is dropped", stacklevel=3,
        )
    if lmax > period:
        warnings.warn(
            f"wavelengths[1] = {lmax} m exceeds the synthesis period {period} m; wavelengths longer than the "
            "period are dropped (make length larger)", stacklevel=3,
        )
    return 2.0 * math.pi / lmax, 2.0 * math.pi / lmin


def _bin_edges(nfft: int, dx: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Centres Ω_n = nΔΩ, n = 1..m (Nyquist excluded), and the clipped bin edges [Ω_n ± ΔΩ/2]."""
    dom = 2.0 * math.pi / (nfft * dx)
    m = (nfft - 1) // 2
    centres = dom * np.arange(1, m + 1)
    return centres - 0.5 * dom, centres + 0.5 * dom, dom


def _synthesise(bin_variance: np.ndarray, n: int, nfft: int, rng: np.random.Generator) -> np.ndarray:
    """r_j = Σ_n a_n cos(Ω_n x_j + φ_n), a_n = sqrt(2 σ_n²), φ_n ~ U(0, 2π), via one inverse real FFT.

    irfft(c)_j = (1/nfft)(c_0 + 2 Re Σ c_n e^{2πinj/nfft}), so c_n = (nfft/2) a_n e^{iφ_n}.
    """
    phase = rng.uniform(0.0, 2.0 * math.pi, bin_variance.size)
    c = np.zeros(nfft // 2 + 1, dtype=np.complex128)
    c[1 : bin_variance.size + 1] = 0.5 * nfft * np.sqrt(2.0 * bin_variance) * np.exp(1j * phase)
    return scipy.fft.irfft(c, n=nfft)[:n]


def _fra_bin_variance(track_class, nfft, dx, band) -> np.ndarray:
    lo, hi, _ = _bin_edges(nfft, dx)
    a = np.clip(lo, band[0], band[1])
    b = np.clip(hi, band[0], band[1])
    out = np.zeros(lo.size)
    ok = b > a
    out[ok] = fra_band_variance(track_class, a[ok], b[ok])
    return out


def _fra_setup(track_class, length, dx, wavelengths):
    """Validated grid (n, nfft, dx) and FRA bin variances σ_n² [m²] of the synthesis."""
    _fra_params(track_class)
    n, nfft, dx = _grid(length, dx)
    band = _band(wavelengths, dx, nfft * dx)
    return n, nfft, dx, _fra_bin_variance(track_class, nfft, dx, band)


def _seed(seed):
    """A seed of the profile generators: a non-negative integer, or a ``np.random.SeedSequence`` (as is)."""
    return seed if isinstance(seed, np.random.SeedSequence) else chk.seed("seed", seed)


def random_profile(track_class: int, length: float, dx: float, seed, wavelengths=None):
    """One FRA random rail profile by random-phase synthesis (FFT).

    r(x) = Σ_n sqrt(2 σ_n²) cos(Ω_n x + φ_n), φ_n independent U(0, 2π). σ_n² is the exact FRA variance of
    the band [Ω_n − ΔΩ/2, Ω_n + ΔΩ/2] clipped to the requested wavelengths (closed form, not S_v(Ω_n) ΔΩ), so
    the expected variance equals :func:`fra_band_variance` of the band exactly. The profile is the first
    ``n`` samples of one period nfft·dx (nfft = a fast FFT length ≥ n).

    Parameters
    ----------
    track_class : int
        FRA class 1-6.
    length : float
        Profile length [m], > 0; x runs from 0 to at least ``length``.
    dx : float
        Sample spacing [m], in (0, length].
    seed : int or numpy SeedSequence
        Non-negative integer (or a SeedSequence), passed to ``np.random.default_rng``; same seed, same profile.
    wavelengths : (float, float), optional
        (λ_min, λ_max) [m], 0 < λ_min < λ_max; default: everything the grid resolves (2 dx to the period).

    Returns
    -------
    x : ndarray(float), shape (n,)
        Positions [m], n = ceil(length/dx) + 1.
    r : ndarray(float), shape (n,)
        Profile [m].

    References
    ----------
    docs/theory.md §6 (random-phase generation; Cantero TTB-2D ``B19_GenerateProfile.m`` uses the same IFFT
    construction [S]).
    """
    seed = _seed(seed)
    n, nfft, dx, var = _fra_setup(track_class, length, dx, wavelengths)
    r = _synthesise(var, n, nfft, np.random.default_rng(seed))
    return dx * np.arange(n), r


def rail_profiles(track_class: int, length: float, dx: float, seed, wavelengths=None, n_rails: int = 2):
    """Uncorrelated FRA profiles for several rails from one seed.

    Each rail draws its phases from its own child of ``np.random.SeedSequence(seed)`` (``spawn``), so the
    rails are independent and the whole set is reproducible from ``seed`` (seed 003 §5.1: rails
    uncorrelated, after Ntotsios et al. 2017).

    Returns
    -------
    x : ndarray(float), shape (n,)
        Positions [m].
    r : ndarray(float), shape (n_rails, n)
        Profiles [m], row i for rail i + 1.

    See :func:`random_profile` for the other parameters.
    """
    seed = _seed(seed)
    n_rails = chk.integer("n_rails", n_rails, 1)
    n, nfft, dx, var = _fra_setup(track_class, length, dx, wavelengths)
    root = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    children = root.spawn(n_rails)
    r = np.stack([_synthesise(var, n, nfft, np.random.default_rng(c)) for c in children])
    return dx * np.arange(n), r


def tabulated_psd(table_wavenumber, table_psd, wavenumber) -> np.ndarray:
    """Log-log interpolation of a tabulated one-sided PSD (e.g. from :func:`read_psd_csv`).

    Parameters
    ----------
    table_wavenumber : ndarray(float), shape (m,)
        Ω [rad/m], > 0, strictly increasing.
    table_psd : ndarray(float), shape (m,)
        S [m²/(rad/m)], ≥ 0.
    wavenumber : array_like(float)
        Where to evaluate [rad/m], > 0.

    Returns
    -------
    ndarray(float), shape of ``wavenumber``
        S [m²/(rad/m)]; zero outside the table range (no extrapolation).
    """
    kt, st = _check_psd_table(table_wavenumber, table_psd, "table")
    om = chk.finite_array("wavenumber", wavenumber)
    if np.any(om <= 0.0):
        raise ValueError(f"wavenumber must be > 0 rad/m, got min {om.min()!r}")
    tiny = np.finfo(float).tiny
    out = np.exp(np.interp(np.log(om), np.log(kt), np.log(np.maximum(st, tiny))))
    out[(om < kt[0]) | (om > kt[-1])] = 0.0
    out[out <= tiny] = 0.0
    return out


def profile_from_psd(table_wavenumber, table_psd, length: float, dx: float, seed, wavelengths=None):
    """Random-phase profile from a tabulated (measured) PSD; like :func:`random_profile`.

    The bin variance is S(Ω_n) times the width of the bin inside the band (midpoint rule, log-log
    interpolated S, zero outside the table). Returns ``(x, r)`` [m].
    """
    seed = _seed(seed)
    kt, st = _check_psd_table(table_wavenumber, table_psd, "table")
    n, nfft, dx = _grid(length, dx)
    band = _band(wavelengths, dx, nfft * dx)
    lo, hi, _ = _bin_edges(nfft, dx)
    a = np.clip(lo, band[0], band[1])
    b = np.clip(hi, band[0], band[1])
    var = np.zeros(lo.size)
    ok = b > a
    var[ok] = tabulated_psd(kt, st, 0.5 * (a[ok] + b[ok])) * (b[ok] - a[ok])
    r = _synthesise(var, n, nfft, np.random.default_rng(seed))
    return dx * np.arange(n), r


def moving_frame_psd(track_class: int, omega_tilde, speed: float) -> np.ndarray:
    """PSD of the unevenness seen by a wheel moving at constant speed, S_t(ω̃) = S_v(|ω̃|/v) / v.

    Parameters
    ----------
    track_class : int
        FRA class 1-6.
    omega_tilde : array_like(float)
        Moving-frame angular frequency ω̃ [rad/s], nonzero, any shape.
    speed : float
        Train speed v [m/s], > 0.

    Returns
    -------
    ndarray(float), shape of ``omega_tilde``
        S_t [m²/(rad/s)], one-sided in ω̃: σ² = ∫_0^∞ S_t dω̃ (even in ω̃; the two-sided density is S_t/2).

    References
    ----------
    docs/theory.md §6 [D].
    """
    v = chk.positive("speed", speed, "m/s")
    w = chk.finite_array("omega_tilde", omega_tilde)
    if np.any(w == 0.0):
        raise ValueError("omega_tilde must be nonzero (the FRA PSD diverges at zero wavenumber)")
    return fra_psd(track_class, np.abs(w) / v) / v


# ---- profile -> moving-frame excitation --------------------------------------------------------------
@njit
def _profile_dft_kernel(x, r, k, dx, out):
    """out[m] = dx Σ_j r_j exp(i k_m x_j): the rectangle-rule ∫ r(x) e^{ikx} dx (seed Eq. 4, spatial part)."""
    for m in range(k.shape[0]):
        s = 0.0 + 0.0j
        km = k[m]
        for j in range(x.shape[0]):
            s += r[j] * complex(math.cos(km * x[j]), math.sin(km * x[j]))
        out[m] = dx * s


def _check_profile(x, r) -> tuple[np.ndarray, np.ndarray, float]:
    x = chk.finite_array("x", x)
    r = chk.finite_array("r", r)
    if x.ndim != 1 or r.shape != x.shape or x.size < 2:
        raise ValueError(f"x and r must be 1-D of the same length >= 2, got shapes {x.shape} and {r.shape}")
    d = np.diff(x)
    dx = float(d.mean())
    if not dx > 0.0 or np.any(d <= 0.0):
        raise ValueError("x must be strictly increasing")
    if np.max(np.abs(d - dx)) > 1e-6 * dx:
        dev = float(np.max(np.abs(d - dx)))
        raise ValueError(f"x must be uniformly spaced (max deviation {dev:.3g} m from dx = {dx:.6g} m)")
    return x, r, dx


def profile_spectrum(x, r, omega_tilde, speed: float) -> np.ndarray:
    """Time spectrum of the unevenness under a wheel at x̃ = 0 of the moving frame.

    That wheel is at fixed-frame x = v t, so it sees e_0(t) = r(v t), and with the time transform of seed
    Eq. 4 (kernel e^{−iω̃t}):

        E_0(ω̃) = ∫ r(v t) e^{−iω̃t} dt = R̂(k_r) / v,   R̂(k) = ∫ r(x) e^{+ikx} dx,   k_r = −ω̃ / v.

    The profile is taken as zero outside [x_0, x_{n−1}]; the integral is the rectangle rule on the samples.

    Parameters
    ----------
    x : ndarray(float), shape (n,)
        Fixed-frame positions [m], uniformly spaced, increasing. To cover a pass-by over t ∈ [t0, t1] by axles at
        x̃ ∈ [x̃_min, 0] the profile must span [x̃_min + v t0, v t1].
    r : ndarray(float), shape (n,)
        Profile [m].
    omega_tilde : array_like(float)
        ω̃ [rad/s], any shape.
    speed : float
        v [m/s], > 0.

    Returns
    -------
    ndarray(complex), shape of ``omega_tilde``
        E_0(ω̃) [m s]; E_0(−ω̃) = conj E_0(ω̃).

    References
    ----------
    Seed 003 Eqs. 4 and 6; docs/theory.md §5 (last item) with the 1/v Jacobian of x = v t made explicit.
    """
    x, r, dx = _check_profile(x, r)
    v = chk.positive("speed", speed, "m/s")
    w = chk.finite_array("omega_tilde", omega_tilde)
    k = np.ascontiguousarray((-w / v).ravel())
    out = np.empty(k.size, dtype=np.complex128)
    _profile_dft_kernel(x, r, k, dx, out)
    return (out / v).reshape(w.shape)


def axle_profile_spectra(x, r, omega_tilde, speed: float, axle_positions) -> np.ndarray:
    """Unevenness spectra at every axle, E_r,n(ω̃) = E_0(ω̃) e^{+iω̃ x̃_n / v} (seed Eq. 6, E_r).

    An axle at x̃_n < 0 is at x = x̃_n + v t, so it meets each point of the profile −x̃_n/v later than the
    leading axle: the delay gives the factor e^{−iω̃(−x̃_n/v)} = e^{+iω̃x̃_n/v} (docs/theory.md §5).

    Parameters
    ----------
    x, r, omega_tilde, speed
        As :func:`profile_spectrum`.
    axle_positions : array_like(float), shape (n_axles,)
        Moving-frame x̃_n [m] (e.g. ``Train.axle_positions``).

    Returns
    -------
    ndarray(complex), shape ``(n_axles,) + omega_tilde.shape``
        E_r,n(ω̃) [m s].

    See Also
    --------
    train.forces.axle_unevenness : the same phase factor applied to precomputed spectra of several rails.
    """
    e0 = profile_spectrum(x, r, omega_tilde, speed)
    return e0[None, ...] * axle_phases(omega_tilde, axle_positions, speed)


def axle_phases(omega_tilde, axle_positions, speed: float) -> np.ndarray:
    """e^{+iω̃ x̃_n / v}, shape ``(n_axles,) + omega_tilde.shape``: the delay of axle n behind x̃ = 0 (docs/theory.md §5)."""
    xa = chk.finite_array("axle_positions", axle_positions)
    if xa.ndim != 1:
        raise ValueError(f"axle_positions must be 1-D, got shape {xa.shape}")
    v = chk.positive("speed", speed, "m/s")
    return np.exp(1j * np.multiply.outer(xa, np.asarray(omega_tilde, dtype=float)) / v)


# ---- readers ---------------------------------------------------------------------------------------------
def _read_two_columns(path, what: str) -> np.ndarray:
    p = os.fspath(path)
    if not os.path.isfile(p):
        raise ValueError(f"{what} file not found: {p!r}")
    rows = []
    with open(p, encoding="utf-8") as fh:
        for lineno, line in enumerate(fh, start=1):
            s = line.strip()
            if not s or s.startswith("#"):
                continue
            parts = [q.strip() for q in s.replace(";", ",").split(",")]
            if len(parts) != 2:
                raise ValueError(f"{p}:{lineno}: expected 2 comma-separated columns, got {len(parts)}: {s!r}")
            try:
                rows.append((float(parts[0]), float(parts[1])))
            except ValueError:
                if rows:
                    raise ValueError(f"{p}:{lineno}: not a number: {s!r}") from None
                continue  # header line(s) before the first data row
    if len(rows) < 2:
        raise ValueError(f"{p}: {what} needs at least 2 data rows, found {len(rows)}")
    a = np.array(rows)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{p}: {what} contains NaN or infinite values")
    return a


def _check_psd_table(k, s, where: str) -> tuple[np.ndarray, np.ndarray]:
    k = chk.finite_array(f"{where} wavenumber", k)
    s = chk.finite_array(f"{where} psd", s)
    if k.ndim != 1 or s.shape != k.shape or k.size < 2:
        raise ValueError(f"{where}: wavenumber and psd must be 1-D of equal length >= 2, got {k.shape}, {s.shape}")
    if np.any(k <= 0.0) or np.any(np.diff(k) <= 0.0):
        raise ValueError(f"{where}: wavenumber must be > 0 rad/m and strictly increasing")
    if np.any(s < 0.0):
        raise ValueError(f"{where}: psd must be >= 0 m^2/(rad/m), got min {s.min()!r}")
    return k, s


def read_psd_csv(path):
    """Read a measured one-sided PSD: CSV columns wavenumber Ω [rad/m], psd [m²/(rad/m)].

    Header lines before the data and ``#`` comments are allowed. Returns ``(wavenumber, psd)``, each ndarray (m,).
    Raises ValueError (with file and line) for a missing file, wrong column count, non-numbers, fewer
    than 2 rows, Ω ≤ 0 or not strictly increasing, or psd < 0. Convert cycles/m to rad/m (×2π, PSD ÷2π)
    before writing the file.
    """
    a = _read_two_columns(path, "PSD")
    return _check_psd_table(a[:, 0], a[:, 1], os.fspath(path))


def read_profile_csv(path):
    """Read a measured profile: CSV columns x [m], r [m] (uniformly spaced, increasing x).

    Header lines before the data and ``#`` comments are allowed. Returns ``(x, r)``, each ndarray (n,).
    """
    a = _read_two_columns(path, "profile")
    try:
        x, r, _ = _check_profile(a[:, 0], a[:, 1])
    except ValueError as e:
        raise ValueError(f"{os.fspath(path)}: {e}") from None
    return x, r
