"""Octave and one-third-octave bands (IEC 61260-1:2014, base 10), band integration and dB references.

Exact band centres and edges are used for every computation; ISO 266 nominal values only label the bands
(docs/theory.md §9). Frequencies here are in Hz and spectral densities per Hz.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from pip_tunnel import checks as chk
from pip_tunnel.config import njit

#: octave ratio of the base-10 system, G = 10^(3/10) (IEC 61260-1:2014 §5.2)
OCTAVE_RATIO = 10.0 ** 0.3
#: reference frequency f_r [Hz]
REFERENCE_FREQUENCY = 1000.0

#: velocity 10 nm/s [m/s]: ANSI S1.8-1969, common in European railway papers (seed 003 Fig. 17)
REF_VELOCITY_1E8 = 1.0e-8
#: velocity 1 nm/s [m/s]: ISO 1683
REF_VELOCITY_1E9 = 1.0e-9
#: velocity 1 µin/s [m/s]: the FTA "VdB" reference
REF_VELOCITY_VDB = 2.54e-8
#: acceleration 1 µm/s² [m/s²]: ISO 1683
REF_ACCELERATION_1E6 = 1.0e-6
#: acceleration 10 µm/s² [m/s²]: ANSI S1.8-1969
REF_ACCELERATION_1E5 = 1.0e-5
#: energy 1 J (seed 003 Fig. 13)
REF_ENERGY_1J = 1.0
#: force 1 N
REF_FORCE_1N = 1.0

#: ISO 266 R10 preferred-number mantissas, band index x ≡ 0..9 (mod 10) of the one-third-octave series
_R10 = (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)


def _fraction(fraction) -> int:
    return chk.one_of("fraction", fraction, (1, 3))


def exact_centres(index, fraction: int = 3) -> np.ndarray:
    """Exact mid-band frequencies f_m = f_r G^{x/b} [Hz] (odd b; IEC 61260-1:2014 Eq. 2).

    Parameters
    ----------
    index : array_like(int)
        Band number x (x = 0 is 1000 Hz; one-third octave x = -15 is 31.6 Hz, octave x = -5 is 31.6 Hz).
    fraction : {1, 3}
        b: 1 for octaves, 3 for one-third octaves.
    """
    b = _fraction(fraction)
    x = np.asarray(index)
    if not np.issubdtype(x.dtype, np.integer):
        raise ValueError(f"index must be integers, got dtype {x.dtype}")
    return REFERENCE_FREQUENCY * OCTAVE_RATIO ** (x / b)


def nominal_frequencies(index, fraction: int = 3) -> np.ndarray:
    """ISO 266 nominal mid-band frequencies [Hz] for band numbers x (labels only, never for computing)."""
    b = _fraction(fraction)
    x = np.asarray(index)
    if not np.issubdtype(x.dtype, np.integer):
        raise ValueError(f"index must be integers, got dtype {x.dtype}")
    x3 = x * (3 // b)  # an octave band x is the one-third-octave band 3x
    mant = np.asarray(_R10)[np.mod(x3, 10)]
    return mant * 10.0 ** (3 + np.floor_divide(x3, 10))


def _label(f: float) -> str:
    return f"{f:g}" if f < 1000 else (f"{f / 1000:g}k")


@dataclass(frozen=True, eq=False)
class Bands:
    """A contiguous set of octave or one-third-octave bands.

    Parameters
    ----------
    index : ndarray(int), shape (n,)
        Band numbers x, consecutive and increasing.
    fraction : {1, 3}
        1 for octave, 3 for one-third-octave bands.
    """

    index: np.ndarray
    fraction: int = 3

    def __post_init__(self):
        object.__setattr__(self, "fraction", _fraction(self.fraction))
        x = np.atleast_1d(np.asarray(self.index))
        if x.ndim != 1 or x.size == 0 or not np.issubdtype(x.dtype, np.integer):
            raise ValueError(f"Bands.index must be a non-empty 1-D integer array, got {self.index!r}")
        if np.any(np.diff(x) != 1):
            raise ValueError("Bands.index must be consecutive increasing integers")
        x = x.astype(np.int64)
        x.setflags(write=False)
        object.__setattr__(self, "index", x)

    @property
    def centres(self) -> np.ndarray:
        """Exact mid-band frequencies f_m [Hz], shape (n,)."""
        return exact_centres(self.index, self.fraction)

    @property
    def lower(self) -> np.ndarray:
        """Lower edges f_1 = f_m G^{−1/(2b)} [Hz] (IEC 61260-1:2014 Eq. 4)."""
        return self.centres * OCTAVE_RATIO ** (-0.5 / self.fraction)

    @property
    def upper(self) -> np.ndarray:
        """Upper edges f_2 = f_m G^{+1/(2b)} [Hz]."""
        return self.centres * OCTAVE_RATIO ** (0.5 / self.fraction)

    @property
    def bandwidths(self) -> np.ndarray:
        """f_2 − f_1 [Hz]."""
        return self.upper - self.lower

    @property
    def nominal(self) -> np.ndarray:
        """ISO 266 nominal centres [Hz]."""
        return nominal_frequencies(self.index, self.fraction)

    @property
    def labels(self) -> list[str]:
        """Nominal centres as strings ('31.5', '1k', ...)."""
        return [_label(float(f)) for f in self.nominal]

    def __len__(self) -> int:
        return int(self.index.size)


def _band_number(f: float, b: int) -> int:
    """Number of the band whose (log-)nearest exact centre is f."""
    return int(round(b * math.log10(f / REFERENCE_FREQUENCY) / 0.3))


def fractional_octave_bands(fmin: float, fmax: float, fraction: int = 3) -> Bands:
    """The bands from the one containing ``fmin`` to the one containing ``fmax`` [Hz].

    ``fractional_octave_bands(1, 250)`` gives the 25 one-third-octave bands with nominal centres 1-250 Hz
    (docs/theory.md §9 table).
    """
    b = _fraction(fraction)
    lo = chk.positive("fmin", fmin, "Hz")
    hi = chk.positive("fmax", fmax, "Hz")
    if hi < lo:
        raise ValueError(f"fmax must be >= fmin = {lo!r} Hz, got {hi!r}")
    return Bands(np.arange(_band_number(lo, b), _band_number(hi, b) + 1), b)


def third_octave_bands(fmin: float = 1.0, fmax: float = 250.0) -> Bands:
    """One-third-octave bands containing fmin..fmax [Hz] (default 1-250 Hz, ISO 14837-1 ground-borne noise
    and vibration)."""
    return fractional_octave_bands(fmin, fmax, 3)


def octave_bands(fmin: float = 1.0, fmax: float = 250.0) -> Bands:
    """Octave bands containing fmin..fmax [Hz]."""
    return fractional_octave_bands(fmin, fmax, 1)


# ---- band integration ------------------------------------------------------------------------------
@njit
def _band_integral_kernel(freq, spec, lower, upper, out):
    """out[r, b] = ∫_{lower_b}^{upper_b} S_r(f) df with S_r the piecewise-linear interpolant of spec[r] on freq.

    freq (n,) increasing; spec (m, n); lower, upper (nb,) inside [freq[0], freq[-1]]; out (m, nb).
    The trapezoid rule on the merged grid {f1, freq inside (f1, f2), f2} is exact for the interpolant.
    """
    n = freq.shape[0]
    for bnd in range(lower.shape[0]):
        f1 = lower[bnd]
        f2 = upper[bnd]
        i = np.searchsorted(freq, f1, side="right") - 1  # segment [freq[i], freq[i+1]] holds f1
        if i > n - 2:
            i = n - 2
        for r in range(spec.shape[0]):
            acc = 0.0
            a = f1
            j = i
            t = (a - freq[j]) / (freq[j + 1] - freq[j])
            sa = spec[r, j] + t * (spec[r, j + 1] - spec[r, j])
            while True:
                right = freq[j + 1]
                if right >= f2 or j == n - 2:
                    t = (f2 - freq[j]) / (freq[j + 1] - freq[j])
                    sb = spec[r, j] + t * (spec[r, j + 1] - spec[r, j])
                    acc += 0.5 * (f2 - a) * (sa + sb)
                    break
                sb = spec[r, j + 1]
                acc += 0.5 * (right - a) * (sa + sb)
                a = right
                sa = sb
                j += 1
            out[r, bnd] = acc


def band_levels(freq, spectrum, bands: Bands) -> np.ndarray:
    """Integrate a power or energy spectral density over each band.

    The density is interpolated linearly between its samples and integrated exactly between the exact band
    edges, so a flat density S gives S × bandwidth. Bands not inside [freq[0], freq[-1]] get NaN, with a
    warning.

    Parameters
    ----------
    freq : ndarray(float), shape (n,)
        Frequencies [Hz], strictly increasing, n ≥ 2.
    spectrum : ndarray(float), shape (..., n)
        One-sided density per Hz along the last axis (e.g. velocity PSD [(m/s)²/Hz], ESD [J/Hz]); real, and
        may be negative (a net inward energy-flux density). A density per rad/s must be multiplied by 2π first.
    bands : Bands
        From :func:`third_octave_bands`, :func:`octave_bands` or :func:`fractional_octave_bands`.

    Returns
    -------
    ndarray(float), shape (..., len(bands))
        Band mean-square value or band energy (units of spectrum × Hz).

    References
    ----------
    IEC 61260-1:2014 band edges; docs/theory.md §9.
    """
    f = chk.finite_array("freq", freq)
    if f.ndim != 1 or f.size < 2 or np.any(np.diff(f) <= 0.0):
        raise ValueError("freq must be 1-D, strictly increasing, with at least 2 samples")
    if np.iscomplexobj(spectrum):
        raise ValueError("spectrum must be real (a power or energy density); pass |X|^2, not X")
    s = chk.finite_array("spectrum", spectrum)
    if s.shape[-1:] != f.shape:
        raise ValueError(f"spectrum's last axis must have len(freq) = {f.size}, got shape {s.shape}")
    if not isinstance(bands, Bands):
        raise ValueError(f"bands must be a Bands instance, got {type(bands).__name__}")
    lo, hi = bands.lower, bands.upper
    inside = (lo >= f[0]) & (hi <= f[-1])
    if not np.all(inside):
        warnings.warn(
            f"bands {[bands.labels[i] for i in np.flatnonzero(~inside)]} Hz are not covered by freq "
            f"[{f[0]:g}, {f[-1]:g}] Hz; their levels are NaN",
            stacklevel=2,
        )
    flat = np.ascontiguousarray(s.reshape(-1, f.size))
    out = np.full((flat.shape[0], len(bands)), np.nan)
    if np.any(inside):
        sub = np.empty((flat.shape[0], int(inside.sum())))
        _band_integral_kernel(f, flat, np.ascontiguousarray(lo[inside]), np.ascontiguousarray(hi[inside]), sub)
        out[:, inside] = sub
    return out.reshape(s.shape[:-1] + (len(bands),))


# ---- decibels ----------------------------------------------------------------------------------------
def _positive_ref(ref) -> float:
    return chk.positive("ref", ref)


def db_amplitude(value, ref: float) -> np.ndarray:
    """L = 20 log10(|value| / ref) [dB] for root-power quantities (RMS velocity, force amplitude, ...).

    ``ref`` is in the units of ``value`` (e.g. REF_VELOCITY_1E8 for m/s); a zero value gives −inf.
    """
    r = _positive_ref(ref)
    v = np.abs(chk.finite_array("value", value, dtype=complex if np.iscomplexobj(value) else float))
    with np.errstate(divide="ignore"):
        return 20.0 * np.log10(v / r)


def db_power(value, ref: float) -> np.ndarray:
    """L = 10 log10(value / ref) [dB] for power quantities (energy, mean square, PSD).

    ``ref`` is in the units of ``value``: for a mean square velocity use REF_VELOCITY_1E8**2. Negative
    values (e.g. a net inward energy flux) raise ValueError; a zero value gives −inf.
    """
    r = _positive_ref(ref)
    v = chk.finite_array("value", value)
    if np.any(v < 0.0):
        raise ValueError(f"value must be >= 0 for a power level, got min {v.min()!r}")
    with np.errstate(divide="ignore"):
        return 10.0 * np.log10(v / r)


def convert_level(level, from_ref: float, to_ref: float) -> np.ndarray:
    """Re-reference a root-power level [dB]: L_to = L_from + 20 log10(from_ref / to_ref)."""
    a = chk.positive("from_ref", from_ref)
    b = chk.positive("to_ref", to_ref)
    return chk.finite_array("level", level) + 20.0 * math.log10(a / b)


def vdb_to_db(vdb, ref: float = REF_VELOCITY_1E8) -> np.ndarray:
    """FTA VdB (re 1 µin/s) to a velocity level re ``ref`` [dB]; re 1e-8 m/s this adds 8.10 dB."""
    return convert_level(vdb, REF_VELOCITY_VDB, ref)


def db_to_vdb(level, ref: float = REF_VELOCITY_1E8) -> np.ndarray:
    """Velocity level re ``ref`` [dB] to FTA VdB (re 1 µin/s)."""
    return convert_level(level, ref, REF_VELOCITY_VDB)
