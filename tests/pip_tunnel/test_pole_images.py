"""The periodic images of near-real poles in grid sums (pip_tunnel.moving_frame.pole_images)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

from pip_tunnel.moving_frame.pole_images import continue_samples, image_weights

DK = 0.02945                       # the seed grid's Δk [rad/m] (H25, N = 2048, Δt = 1/240 s)
Z = 0.54365 - 0.00037j             # the guided wave of hard soil at 30 Hz [rad/m]


def test_the_images_of_a_lorentzian_are_the_poisson_kernel():
    """Σ_p Δk/|k_p − z|² = (π/y) sinh(yL)/(cosh(yL) − cos(xL)) (Poisson kernel, z = x − iy, L = 2π/Δk), and
    removing the images of its two poles z, z̄ (residues ∓1/(2iy)) leaves the integral π/y. Reference: the
    closed form, and the direct sum over |k| ≤ 2000 rad/m (tail ≈ 2/2000 of the integrand's 1/k²)."""
    x, y = Z.real, -Z.imag
    L = 2 * math.pi / DK
    k = DK * np.arange(-int(2000 / DK), int(2000 / DK) + 1)
    direct = DK * np.sum(1.0 / np.abs(k - Z) ** 2)
    kernel = (math.pi / y) * math.sinh(y * L) / (math.cosh(y * L) - math.cos(x * L))
    assert direct == pytest.approx(kernel, rel=1e-5)
    res = np.array([1 / (Z - np.conj(Z)), 1 / (np.conj(Z) - Z)])
    images = DK * np.sum(res * image_weights(np.array([Z, np.conj(Z)]), DK))
    assert direct - images.real == pytest.approx(math.pi / y, rel=1e-5)
    assert abs(images.imag) < 1e-9 * math.pi / y
    assert abs(direct / (math.pi / y) - 1) > 0.5         # the plain sum is far off: the check can fail


def _a(k, rho, d):
    """A response with the guided wave's pole pair ±z (even in k) and a smooth part (poles ±i: images e^{−L})."""
    return (rho / (k - Z) - rho / (k + Z) + 0.3 / (k * k + 1)) * np.exp(-1j * k * d)


def test_removing_the_images_gives_the_integral_of_a_response_product():
    """F = w a conj(b) as in the expected pass-by sums: w smooth (poles ±2i), a and b with the near-real poles ±z
    and the section phases e^{−ikd} (d_a − d_b = 37.5 m against L = 213 m). Σ_p F(k_p) − Σ_poles R φ(p) equals
    (1/Δk)∫F dk to 1e-7, R the residues of F at ±z (poles of a) and at conj(±z) (poles of conj b). Reference:
    adaptive quadrature split at the poles; the plain sum is 30-100 % off."""
    ra, rb, da, db = 1.0 + 0.5j, 0.7 - 0.2j, 7.5, -30.0
    w = lambda k: 1.0 / (1.0 + (k / 2.0) ** 2)                                          # noqa: E731
    F = lambda k: w(k) * _a(k, ra, da) * np.conj(_a(k, rb, db))                          # noqa: E731
    bsharp = lambda k, rho, d: np.conj(_a(np.conj(k), rho, d))                          # noqa: E731
    K = 40.0
    k = DK * np.arange(-int(K / DK), int(K / DK) + 1)
    grid = np.sum(F(k)) - 0.5 * (F(k[0]) + F(k[-1]))
    poles, R = [], []
    for p, res in ((Z, ra), (-Z, -ra)):                           # poles of a: residue × the rest at p
        poles.append(p)
        R.append(w(p) * res * np.exp(-1j * p * da) * bsharp(p, rb, db))
    for p, res in ((Z, rb), (-Z, -rb)):                           # poles of conj(b) at p̄: residue conj(res)
        pb = np.conj(p)
        poles.append(pb)
        R.append(w(pb) * _a(pb, ra, da) * np.conj(res * np.exp(-1j * p * db)))
    corrected = grid - np.sum(np.array(R) * image_weights(np.array(poles), DK))
    pts = sorted([-Z.real, Z.real])
    ref = sum((1j if part else 1.0) * integrate.quad(lambda t: (F(t).imag if part else F(t).real), -K, K,
                                                     points=pts, limit=20000, epsabs=1e-13)[0]
              for part in (0, 1)) / DK
    assert abs(corrected - ref) < 1e-7 * abs(ref)
    assert abs(grid - ref) > 0.3 * abs(ref)


def test_image_weights_refuse_real_poles_and_bad_steps():
    with pytest.raises(ValueError, match="real axis"):
        image_weights(np.array([0.5 + 0j]), DK)
    with pytest.raises(ValueError, match="dk"):
        image_weights(np.array([Z]), 0.0)


def test_continuation_reproduces_polynomials_off_the_axis():
    """The local Lagrange polynomial (6 samples) is exact for degree ≤ 5 at complex indices, at the ends
    (clipped windows) too. A function turning by 0.3 rad per sample (the axle delays' phase turns by up to
    0.6 rad per bin of ω̃ on the seed grid) is continued to its analytic value to 2e-5, the Lagrange remainder
    0.3⁶ |Π(u − i)| / 6! ≈ 1e-5."""
    i = np.arange(30.0)
    poly = lambda u: 1 + 2j * u - 0.3 * u**2 + 0.01 * u**3 - 1e-4j * u**5                # noqa: E731
    u = np.array([0.2 + 0.03j, 3.5 - 0.02j, 14.0, 28.7 + 0.04j])
    assert np.allclose(continue_samples(poly(i), u), poly(u), rtol=1e-12, atol=1e-12)
    smooth = lambda u: np.exp(0.3j * u) / (1 + 0.01 * u**2)                              # noqa: E731
    u = np.array([10.3 + 0.02j, 15.8 - 0.03j])
    assert np.allclose(continue_samples(np.stack([smooth(i), 2 * smooth(i)]), u), [smooth(u), 2 * smooth(u)],
                       rtol=2e-5, atol=0)
    with pytest.raises(ValueError, match="points"):
        continue_samples(np.ones(4), np.array([1.0]), points=6)
