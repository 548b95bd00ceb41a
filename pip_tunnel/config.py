"""One place for numba flags, numerical tolerances and the FFT backend.

Tolerances are relative unless stated; each is used where the truncation it controls is made, and the
tests compare the truncated result with an untruncated one at the same tolerance.
"""
from __future__ import annotations

import contextlib
import functools

import numba

#: numba flags for every kernel: cached to disk so that a second run skips compilation; no fastmath,
#: because the Bessel recurrences and the 3x3 solves must keep IEEE semantics (inf/NaN checks).
NJIT = dict(cache=True, nogil=True, fastmath=False)

njit = functools.partial(numba.njit, **NJIT)

#: Version of the numerical methods. Bump it whenever a change alters computed numbers (a truncation rule,
#: a tolerance default, a quadrature): every on-disk cache keys on it (with the package version and the
#: values below), so results computed by older numerics are never reused.
NUMERICS_VERSION = 2

# ---- ring-mode series ------------------------------------------------------------------------------
#: relative tolerance used to choose the ring-mode count of a PiP series when n_modes=None
RING_MODE_TOL = 1e-6
#: hard cap on the automatic ring-mode count
N_MODES_MAX = 400
#: modes added to the wave count for responses on the shell itself (r = a) when n_modes is None
N_MODES_SHELL = 60
#: junction ring-mode count: N = JUNCTION_MODES_MIN + ⌈JUNCTION_MODES_PER_KA · |k| a⌉, capped at N_MODES_MAX. With the
#: Kummer tail the Green's functions then agree with N = 400 to ~1e-4 relative for 0 ≤ k ≤ 15 rad/m
#: (tests/pip_tunnel/test_double_deck.py::test_ring_mode_rule); the terms reach their 1/n² asymptote only for n ≫ |k| a.
JUNCTION_MODES_MIN = 100
JUNCTION_MODES_PER_KA = 2.0
#: with soil receivers requested: their field comes from the junction line FORCES, which converge more slowly
#: than the displacements (at k = 2 rad/m, 60 Hz: 4.6e-4 at N = 100, 7.5e-5 at N = 180); 100 + 7|k|a keeps them
#: at ~1e-4 over the soil receivers' k window (|k| ≲ 2.5 rad/m for the seed's hard soil)
SOIL_JUNCTION_MODES_PER_KA = 7.0

# ---- special functions, cavity, full space, floor --------------------------------------------------
#: warn when :func:`pip_tunnel.pip.cavity.rounding_estimate` exceeds this relative error
CAVITY_ROUNDING_WARN = 1e-6
#: cavity static limit: evaluate at k_s² = CAVITY_STATIC_X (k² + n²/a²), i.e. balance the O(ω⁴) Richardson
#: remainder against the rounding (ε/CAVITY_STATIC_X); CAVITY_STATIC_X ≈ (7.5 ε)^(1/3)
CAVITY_STATIC_X = 1.2e-5
#: warn when rounding in the g_s − g_p differences of the full-space Green's function (near field, static
#: limit) may exceed this relative error of the result
FULLSPACE_CANCELLATION_TOL = 1e-8
#: below this |κ²|/|k|² the floor's bending (and in-plane) exponent pairs are nearly degenerate (ω → 0); they
#: are separated by lifting κ² to this fraction of k², an O(1e-7) relative change of a quasi-static response
#: that keeps the exponential basis well conditioned (a double root would need y·e^{λy} functions).
FLOOR_DEGENERACY = 1e-7
#: relative offsets of the k-quadrature panel ends graded around each branch point (both sides)
BRANCH_GRADING = (0.5, 0.25, 0.1, 0.04, 0.015)

# ---- floor-mode identification (validation/dispersion.py) -----------------------------------------
#: points of each local window used by the pole fit
FIT_POINTS = 21
#: pole-fit iterations (window narrowed around the previous estimate each time)
FIT_ITERATIONS = 4
#: a local maximum of the sweep counts as a mode when it stands this far above its surroundings [dB]
PEAK_PROMINENCE_DB = 0.5
#: relative tolerance of the AAA rational approximation of a sweep
AAA_RTOL = 1e-9

# ---- moving-frame evaluation -------------------------------------------------------------------------
#: smallest |k| [rad/m] from which structural rows are interpolated in ω (quasi-static rows, see
#: :func:`pip_tunnel.moving_frame.greens.quasi_static_k`)
QS_K_MIN = 3.0
#: Chebyshev (first-kind) nodes per interpolated row; the interpolation error is checked in
#: tests/pip_tunnel/test_moving_greens.py against direct evaluation (≤ 1e-6 of the row's largest value)
QS_NODES = 12

# ---- wavenumber integrals (pip_tunnel.moving_frame.kx_integrals, pip_tunnel.moving_frame.lattice) ------------------------------
#: near-real poles closer to the real axis than this many grid steps Δk are subtracted and integrated exactly;
#: broader ones are left to the trapezoid sum (their periodic images decay like e^{−2π·width}, 4 % of their
#: own, small, share at 0.5). Subtracting broader ones (AAA's stand-ins for branch cuts) fits clusters of
#: poles jointly and was measured to lose accuracy (tests/pip_tunnel/test_lattice.py).
SHARP_POLE_WIDTH = 0.5

# ---- train: moving loads, forces, pass-by ------------------------------------------------------------
#: a root of P(k) (beam on a Kelvin foundation under a moving load) with |Im k| below this fraction of the
#: root scale counts as real (undamped resonance)
REAL_ROOT_TOL = 1e-9
#: |H_r(L/2)| / |H_r(0)| above this means the rail response has not decayed within half the moving-frame
#: window L = 2π/Δk, so the periodic images of the k-sum contaminate the axle-to-axle receptances.
WRAP_TOL = 1e-3
#: warn when more than this fraction of the spectral energy lies beyond the grid's Nyquist frequency π/Δt
ALIAS_TOL = 1e-3
#: warn when max|Im u| / max|Re u| of a raw pass-by history exceeds this: the unpaired Nyquist row
#: k = −π/Δx̃ or column ω̃ = −π/Δt carries energy (band edge not resolved), or the inputs are not
#: conjugate-symmetric
IMAG_TOL = 1e-4


def numerics_key() -> dict:
    """Every value above that changes computed numbers, with :data:`NUMERICS_VERSION`: what a cache keys on."""
    return {name: value for name, value in globals().items()
            if name.isupper() and name not in ("NJIT",) and isinstance(value, (int, float, tuple))}


@contextlib.contextmanager
def fft_backend():
    """Use pyFFTW behind ``scipy.fft`` when it is installed (``pip install tunnelvib[fftw]``).

    Without pyFFTW this is a no-op: scipy's own pocketfft is used.
    """
    try:
        import pyfftw.interfaces.scipy_fft as _fftw  # type: ignore
    except ImportError:
        yield
        return
    import scipy.fft

    with scipy.fft.set_backend(_fftw):
        yield
