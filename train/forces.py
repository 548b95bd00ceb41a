"""Wheel/rail contact forces in the moving frame (seed 003 §2.2, Eqs. 1-7; docs/theory.md §5).

Rails are numbered 1, 2 (array index 0, 1); the unknowns are ordered [rail 1 axles…, rail 2 axles…], each
rail block in the axle order of ``axle_positions`` (``Train.axle_positions``: front to back). Displacements
and forces are positive downward; unevenness E_r > 0 is a bump (docs/design.md §2).

Spectra are continuous Fourier transforms over t in the moving frame (``MovingFrameGrid.spectrum``): the
unevenness spectrum is in [m s], the forces in [N s].
"""
from __future__ import annotations

import math
import warnings

import numpy as np

from pip_tunnel import checks as chk
from pip_tunnel.config import WRAP_TOL

from pip_tunnel.moving_frame import MovingFrameGrid
from pip_tunnel.moving_frame.kx_integrals import pole_transform
from train.moving_load import check_speed
from train.unevenness import axle_phases


class WindowWarning(UserWarning):
    """The rail response has not decayed within half the moving-frame window: the axle-to-axle receptances, and
    so the forces, carry its periodic images (:func:`axle_rail_receptance`). A category of its own so that a
    caller that reports the figure elsewhere (the main job's summary) can leave the warning out."""


def _uniform_k(k) -> tuple[np.ndarray, float]:
    k = chk.finite_array("k", k)
    if k.ndim != 1 or k.size < 4:
        raise ValueError(f"k must be a 1-D array of at least 4 wavenumbers, got shape {k.shape}")
    dk = float(k[1] - k[0])
    if not dk > 0.0 or not np.allclose(np.diff(k), dk, rtol=1e-9, atol=0.0):
        raise ValueError("k must be uniformly spaced and increasing (the grid of MovingFrameGrid.k)")
    return k, dk


def _axles(axle_positions) -> np.ndarray:
    x = chk.finite_array("axle_positions", axle_positions)
    if x.ndim != 1 or x.size == 0:
        raise ValueError(f"axle_positions must be a non-empty 1-D array [m], got shape {x.shape}")
    return x


def _rail_blocks(h_tilde) -> np.ndarray:
    h = np.asarray(h_tilde)
    if h.ndim == 2:
        h = h[None, None]
    if h.ndim != 4 or h.shape[0] != h.shape[1] or h.shape[0] not in (1, 2):
        raise ValueError(
            "h_tilde must have shape (n_rails, n_rails, N_k, N_omega) with n_rails in (1, 2), "
            f"or (N_k, N_omega) for one rail; got {h.shape}"
        )
    return chk.finite_array("h_tilde", h, dtype=np.complex128)


def axle_rail_receptance(h_tilde, k, axle_positions, *, wrap_tol: float = WRAP_TOL, poles=None,
                         info: dict | None = None) -> np.ndarray:
    """Moving-frame rail receptances between axles, seed Eq. 5, by a direct sum over the k grid.

    H_{r_i r_j, nm}(ω̃) = (1/2π) ∫ H̃_{r_i r_j}(k, ω̃) e^{−ik(x̃_n − x̃_m)} dk ≈ (Δk/2π) Σ_p H̃(k_p, ω̃) e^{−ik_p d},
    d = x̃_n − x̃_m, for every distinct separation d (one BLAS product per rail block).

    Parameters
    ----------
    h_tilde : ndarray(complex), shape (n_rails, n_rails, N_k, N_ω̃) or (N_k, N_ω̃)
        H̃_{r_i r_j}(k_p, ω̃_q) [m²/N]: deflection of rail i per unit load on rail j (seed Eq. 1 blocks, rails
        coupled through the floor), on the full uniform k grid and any set of ω̃ columns.
    k : ndarray(float), shape (N_k,)
        Uniform wavenumbers [rad/m] (``MovingFrameGrid.k``).
    axle_positions : ndarray(float), shape (n_axles,)
        Moving-frame axle positions x̃_n [m].
    wrap_tol : float
        Warn if |H_r(L/2)| > wrap_tol · |H_r(0)| (maxima over ω̃, direct rail blocks), L = 2π/Δk; with
        ``poles``, H_r(L/2) of the remainder summed on the grid (the pole terms have no images).
    poles : sequence of (ndarray, ndarray) or None, length N_ω̃, optional
        Per column of ``h_tilde``, the near-real poles z̃ (n_z,) [rad/m] of H̃ in k and the residues of every rail
        block, shape (n_rails, n_rails, n_z) (:func:`pip_tunnel.moving_frame.moving_poles.moving_rail_poles`), or
        None for a column without poles. Each column's pole part P(k) = Σ_z r_z/(k − z̃) is then subtracted
        from the grid samples and integrated exactly (singularity subtraction, Notes): the receptance of ONE
        train, without the periodic images at d + lL that the plain sum returns.
    info : dict, optional
        Filled with ``"wrap"``, the ratio that ``wrap_tol`` is compared with [-], and ``"half_window_m"``, L/2 [m]
        (for a caller that reports them instead of warning).

    Returns
    -------
    ndarray(complex), shape (N_ω̃, n_rails·n_axles, n_rails·n_axles)
        H_r [m/N], unknowns ordered [rail 1 axles…, rail 2 axles…].

    Notes
    -----
    Error of the sum (Poisson summation): it returns exactly Σ_l H_r(d + lL) of the band-limited kernel,
    i.e. the true receptance plus its periodic images at distance L = NΔx̃ (the aliasing the warning
    estimates), minus the part of the integral beyond |k| > k_max = π/Δx̃. For a rail H̃ → 1/(EIk⁴) there, so
    the truncation error at d = 0 is ≈ 1/(3π EI k_max³): 3e-5 of |H_r(0)| for the seed rail on the seed grid
    at 25 m/s (k_max = 30 rad/m), decreasing like Δt³ (tests/train/test_forces.py). An FFT
    over k would give the receptance only on the x̃ grid, and axle spacings (2.2 m) are not multiples of
    Δx̃ = vΔt, so the direct sum is used: no interpolation error, cost N_k · N_ω̃ · n_separations.

    A guided wave of the tunnel and floor that decays over a length ≫ L (the seed's undamped concrete: 2.7 km
    at 30 Hz, L = 160-320 m) makes the images as large as H_r. With ``poles`` each column is

        H_r(d) = (Δk/2π) Σ_p [H̃(k_p) − P(k_p)] e^{−ik_p d} + Σ_z r_z T(z̃, d),

    T(z̃, d) = (1/2π) ∫_a^b e^{−ikd}/(k − z̃) dk exact (:func:`pip_tunnel.moving_frame.kx_integrals.pole_transform`)
    over [a, b] = [k_0 − Δk/2, k_{N−1} + Δk/2], the range of which the plain sum is the midpoint rule; the
    remainder H̃ − P is smooth on the grid scale and its images decay like those of the rest of H̃.

    References
    ----------
    Seed 003 Eqs. 1, 5; docs/theory.md §0.1 (kernel e^{−ik(x_rec − x_src)}), §4.3 (closed-form check).
    """
    h = _rail_blocks(h_tilde)
    k, dk = _uniform_k(k)
    if h.shape[2] != k.size:
        raise ValueError(f"h_tilde has {h.shape[2]} wavenumber rows but k has {k.size}")
    x = _axles(axle_positions)
    n_r, n_a, n_w = h.shape[0], x.size, h.shape[3]
    length = 2.0 * math.pi / dk
    span = float(x.max() - x.min())
    if not span < length:
        raise ValueError(
            f"the moving-frame window 2*pi/dk = {length:.6g} m must exceed the train span {span:.6g} m "
            "(axle separations alias onto each other); refine the k grid"
        )
    sep = x[:, None] - x[None, :]
    d_unique, inverse = np.unique(sep, return_inverse=True)  # exact: no rounding of separations
    inverse = inverse.reshape(n_a, n_a)
    # last column: the half-window separation, to estimate the wrap-around error
    d_all = np.concatenate([d_unique, [0.5 * length]])
    kern = np.exp(-1j * np.outer(k, d_all)) * (dk / (2.0 * math.pi))
    # per column with poles: (column, residues (n_r, n_r, n_z), grid sum of the pole basis, exact integral − it)
    pole_cols = _pole_corrections(poles, k, dk, d_all, kern, n_r, n_w)
    out = np.empty((n_w, n_r * n_a, n_r * n_a), dtype=np.complex128)
    wrap = 0.0
    i0 = int(np.flatnonzero(d_unique == 0.0)[0])
    for i in range(n_r):
        for jr in range(n_r):
            r = h[i, jr].T @ kern  # (N_ω̃, n_separations + 1)
            remainder_half = r[:, -1].copy()  # the remainder's value at L/2 (its images), for the warning
            for c, res, grid_part, corr in pole_cols:
                remainder_half[c] -= res[i, jr] @ grid_part[:, -1]
                r[c] += res[i, jr] @ corr
            out[:, i * n_a:(i + 1) * n_a, jr * n_a:(jr + 1) * n_a] = r[:, inverse]
            if i == jr:
                peak = np.max(np.abs(r[:, i0]))
                if peak > 0.0:
                    wrap = max(wrap, float(np.max(np.abs(remainder_half)) / peak))
    if not (isinstance(wrap_tol, (int, float)) and wrap_tol >= 0.0):
        raise ValueError(f"wrap_tol must be a number >= 0 (math.inf disables the warning), got {wrap_tol!r}")
    if info is not None:
        info.update(wrap=wrap, half_window_m=0.5 * length)
    warn_window(wrap, length, wrap_tol)
    return out


def warn_window(wrap: float, length: float, wrap_tol: float = WRAP_TOL) -> None:
    """The :class:`WindowWarning` of :func:`axle_rail_receptance` when ``wrap`` = |H_r(L/2)|/|H_r(0)| [-] exceeds
    ``wrap_tol``, L = ``length`` [m] (for a caller that computed the receptance once and reuses it)."""
    if wrap > wrap_tol:
        warnings.warn(
            f"rail receptance at half the moving-frame window (x = {0.5 * length:.4g} m) is {wrap:.2e} of its "
            f"peak (tolerance {wrap_tol:g}): the response has not decayed within L = 2*pi/dk = {length:.4g} m "
            "and its periodic images contaminate H_r. A longer window (MovingFrameGrid.n) helps where the "
            "response decays within reach; the guided waves of an undamped tunnel decay over kilometres: then "
            "integrate the rails' poles exactly (axle_rail_receptance(poles=...) with "
            "pip_tunnel.moving_frame.moving_poles.moving_rail_poles; docs/theory.md, convergence with the "
            "moving-frame window)",
            WindowWarning, stacklevel=3,
        )


def _pole_corrections(poles, k, dk, d_all, kern, n_r, n_w):
    """Per column with poles, (column, residues, grid sum of the pole basis (n_z, n_d), exact − grid sum (n_z, n_d))
    for :func:`axle_rail_receptance` (its Notes)."""
    if poles is None:
        return []
    if len(poles) != n_w:
        raise ValueError(f"poles must give one entry (or None) per column of h_tilde ({n_w}), got {len(poles)}")
    a, b = float(k[0]) - 0.5 * dk, float(k[-1]) + 0.5 * dk
    out = []
    for c, entry in enumerate(poles):
        if entry is None:
            continue
        z = np.atleast_1d(np.asarray(entry[0], dtype=np.complex128))
        res = np.asarray(entry[1], dtype=np.complex128)
        if z.size == 0:
            continue
        if res.shape != (n_r, n_r, z.size) or not np.all(np.isfinite(res)) or not np.all(np.isfinite(z)):
            raise ValueError(f"poles[{c}]: residues must be finite with shape ({n_r}, {n_r}, {z.size}), got "
                             f"{res.shape}")
        if np.any((z.real <= a) | (z.real >= b)):
            raise ValueError(f"poles[{c}]: every pole must lie inside the k grid's range ({a:.6g}, {b:.6g}) rad/m")
        grid_part = (1.0 / (k[:, None] - z[None, :])).T @ kern          # (n_z, n_d), kern carries Δk/2π
        out.append((c, res, grid_part, pole_transform(z, d_all, a, b) - grid_part))
    return out


def axle_unevenness(unevenness, omega, axle_positions, speed) -> np.ndarray:
    """Unevenness under every axle from the profile spectrum of each rail, docs/theory.md §5 (last item).

    E_{r_i,n}(ω̃) = Ê_i(ω̃) e^{iω̃ x̃_n / v}: the axle at x̃_n meets the profile that the axle at x̃ = 0 meets
    at t + x̃_n/v (a trailing axle, x̃_n < 0, later).

    Parameters
    ----------
    unevenness : ndarray(complex), shape (n_rails, N_ω̃)
        Ê_i(ω̃): moving-frame spectrum of rail i's profile under a wheel at x̃ = 0, r_i(vt) [m s]; E > 0 a bump.
    omega : ndarray(float), shape (N_ω̃,)
        Moving-frame angular frequency ω̃ [rad/s].
    axle_positions : ndarray(float), shape (n_axles,)
        x̃_n [m].
    speed : float
        Train speed v [m/s], > 0.

    Returns
    -------
    ndarray(complex), shape (N_ω̃, n_rails·n_axles)
        E_r [m s], ordered [rail 1 axles…, rail 2 axles…].
    """
    v = chk.positive("speed", speed, "m/s")
    w = chk.finite_array("omega", omega)
    x = _axles(axle_positions)
    e = chk.finite_array("unevenness", unevenness, dtype=np.complex128)
    if w.ndim != 1:
        raise ValueError(f"omega must be 1-D, got shape {w.shape}")
    if e.ndim != 2 or e.shape[1] != w.size:
        raise ValueError(f"unevenness must have shape (n_rails, {w.size}), got {e.shape}")
    phase = axle_phases(w, x, v).T  # (N_ω̃, n_axles)
    return (e.T[:, :, None] * phase[:, None, :]).reshape(w.size, -1)


def _vehicle_blocks(a, n_r, n_w, n_a, name) -> np.ndarray:
    """Block-diagonal (N_ω̃, n_r n_a, n_r n_a) vehicle matrix from (N_ω̃, n_a, n_a) or (n_r, N_ω̃, n_a, n_a)."""
    a = np.asarray(a, dtype=np.complex128)
    if a.shape == (n_w, n_a, n_a):
        a = np.broadcast_to(a, (n_r,) + a.shape)
    if a.shape != (n_r, n_w, n_a, n_a):
        raise ValueError(
            f"{name} must have shape ({n_w}, {n_a}, {n_a}) (same half vehicles on every rail) or "
            f"({n_r}, {n_w}, {n_a}, {n_a}), got {a.shape}"
        )
    out = np.zeros((n_w, n_r * n_a, n_r * n_a), dtype=np.complex128)
    for i in range(n_r):
        out[:, i * n_a:(i + 1) * n_a, i * n_a:(i + 1) * n_a] = a[i]
    return out


def wheel_rail_forces(
    rail_receptance,
    unevenness,
    omega,
    axle_positions,
    speed,
    *,
    contact_stiffness,
    vehicle_receptance=None,
    vehicle_impedance=None,
    critical_speed=None,
    soil_s_speed=None,
    omega_max=None,
) -> np.ndarray:
    """Wheel/rail interaction forces for a given unevenness, seed Eq. 7, one batched solve per ω̃.

    F = (H_v + H_r + k_H⁻¹ I)⁻¹ E_r, or, from the vehicle's dynamic stiffness Z_v = H_v⁻¹ (finite at
    ω̃ = 0, where the free vehicle's receptance is unbounded), F = (I + Z_v (H_r + k_H⁻¹ I))⁻¹ Z_v E_r.

    Parameters
    ----------
    rail_receptance : ndarray(complex), shape (N_ω̃, n_rails·n_axles, n_rails·n_axles)
        H_r [m/N] from :func:`axle_rail_receptance`.
    unevenness : ndarray(complex), shape (n_rails, N_ω̃)
        Profile spectrum Ê_i(ω̃) of each rail under an axle at x̃ = 0 [m s] (phases between axles are applied
        here, :func:`axle_unevenness`).
    omega : ndarray(float), shape (N_ω̃,)
        Moving-frame angular frequency ω̃ [rad/s].
    axle_positions : ndarray(float), shape (n_axles,)
        x̃_n [m] (``Train.axle_positions``).
    speed : float
        Train speed v [m/s], > 0 (checked against ``critical_speed`` and ``soil_s_speed`` if given).
    contact_stiffness : float
        Linearised Hertz stiffness k_H [N/m], > 0; ``math.inf`` for a rigid contact.
    vehicle_receptance : ndarray(complex), shape (N_ω̃, n_axles, n_axles) or (n_rails, N_ω̃, n_axles, n_axles)
        H_v [m/N] of the half vehicles on each rail (``Train.receptance``); columns with ω̃ = 0 are not read
        and get F = 0 (the limit H_v → ∞; the quasi-static load is not part of the dynamic excitation,
        seed §2.2).
    vehicle_impedance : ndarray(complex), same shapes
        Z_v [N/m] (``Train.wheel_impedance``), instead of ``vehicle_receptance``; valid at every ω̃.
    critical_speed, soil_s_speed : float, optional
        Speed limits [m/s], see :func:`~train.moving_load.check_speed`.
    omega_max : float, optional
        Band limit ω̃_max [rad/s], > 0: forces at |ω̃| > ω̃_max are set to 0 and not solved for (seed Eq. 32,
        ω̃_max = ω_max(1 + v/β); keeps the grid's Nyquist row free of energy).

    Returns
    -------
    ndarray(complex), shape (n_rails, n_axles, N_ω̃)
        F_{r_i,n}(ω̃) [N s], positive pressing the rail down.

    References
    ----------
    Seed 003 Eqs. 1-7; docs/theory.md §5.
    """
    v = check_speed(speed, critical_speed=critical_speed, soil_s_speed=soil_s_speed)
    if contact_stiffness == math.inf:
        compliance = 0.0
    else:
        compliance = 1.0 / chk.positive("contact_stiffness", contact_stiffness, "N/m")
    hr = chk.finite_array("rail_receptance", rail_receptance, dtype=np.complex128)
    w = chk.finite_array("omega", omega)
    x = _axles(axle_positions)
    n_a, n_w = x.size, w.size
    if hr.ndim != 3 or hr.shape[0] != n_w or hr.shape[1] != hr.shape[2] or hr.shape[1] % n_a:
        raise ValueError(
            f"rail_receptance must have shape ({n_w}, n_rails*{n_a}, n_rails*{n_a}), got {hr.shape}"
        )
    n_r = hr.shape[1] // n_a
    e = axle_unevenness(unevenness, w, x, v)
    if e.shape[1] != n_r * n_a:
        raise ValueError(f"unevenness has {e.shape[1] // n_a} rails but rail_receptance has {n_r}")
    if (vehicle_receptance is None) == (vehicle_impedance is None):
        raise ValueError("give exactly one of vehicle_receptance or vehicle_impedance")
    band = np.ones(n_w, dtype=bool)
    if omega_max is not None:
        band = np.abs(w) <= chk.positive("omega_max", omega_max, "rad/s")
    eye = np.eye(n_r * n_a)
    a = hr + compliance * eye
    out = np.zeros((n_w, n_r * n_a), dtype=np.complex128)
    if vehicle_impedance is not None:
        z = _vehicle_blocks(vehicle_impedance, n_r, n_w, n_a, "vehicle_impedance")[band]
        z = chk.finite_array("vehicle_impedance", z, dtype=np.complex128)
        out[band] = np.linalg.solve(eye + z @ a[band], (z @ e[band][:, :, None]))[:, :, 0]
    else:
        hv = _vehicle_blocks(vehicle_receptance, n_r, n_w, n_a, "vehicle_receptance")
        nz = (w != 0.0) & band
        hv = chk.finite_array("vehicle_receptance (at omega != 0)", hv[nz], dtype=np.complex128)
        out[nz] = np.linalg.solve(hv + a[nz], e[nz][:, :, None])[:, :, 0]
    return out.T.reshape(n_r, n_a, n_w)


def train_forces(grid: MovingFrameGrid, h_tilde_rails, train, unevenness, *, critical_speed=None,
                 soil_s_speed=None, decay_length: float = 0.0, omega_max=None) -> np.ndarray:
    """Wheel/rail forces of a :class:`train.vehicle.Train` on the whole moving-frame grid.

    Parameters
    ----------
    grid : MovingFrameGrid
    h_tilde_rails : ndarray(complex), shape (n_rails, n_rails, N, N)
        H̃ between the rails on the full grid [m²/N] (``grid.evaluate``).
    train : Train
        Provides ``axle_positions``, ``wheel_impedance(omega)`` and, through its cars, k_H
        (``Vehicle.contact_stiffness``, equal for all cars).
    unevenness : ndarray(complex), shape (n_rails, N)
        Profile spectrum of each rail under an axle at x̃ = 0 [m s], on ``grid.omega``.
    critical_speed, soil_s_speed : float, optional
        Speed limits [m/s].
    decay_length : float
        Decay length of the rail response [m] for :meth:`MovingFrameGrid.check_train_fits`.
    omega_max : float, optional
        Band limit ω̃_max [rad/s] of the forces (:func:`wheel_rail_forces`).

    Returns
    -------
    ndarray(complex), shape (n_rails, n_axles, N)
        Forces [N s] on ``grid.omega``.
    """
    if not isinstance(grid, MovingFrameGrid):
        raise ValueError(f"grid must be a MovingFrameGrid, got {type(grid).__name__}")
    x = np.asarray(train.axle_positions, dtype=float)
    grid.check_train_fits(x, decay_length)
    khs = {car.contact_stiffness for car in train.cars}
    if len(khs) != 1:
        raise ValueError(f"all cars must share one contact stiffness k_H, got {sorted(khs)}")
    hr = axle_rail_receptance(h_tilde_rails, grid.k, x)
    return wheel_rail_forces(
        hr, unevenness, grid.omega, x, grid.speed, contact_stiffness=khs.pop(),
        vehicle_impedance=train.wheel_impedance(grid.omega), critical_speed=critical_speed,
        soil_s_speed=soil_s_speed, omega_max=omega_max,
    )
