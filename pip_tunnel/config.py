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

#: relative tolerance used to choose the ring-mode count of a PiP series when n_modes=None
RING_MODE_TOL = 1e-6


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
