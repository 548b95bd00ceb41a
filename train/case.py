"""A whole pass-by on the 2.5D double-deck model: Green's functions → forces → responses at x = 0.

Seed 003 §2.2 and §5.3: moving-frame rail Green's functions of the model (rigid-floor Kelvin tail beyond the
structural k window, :meth:`pip_tunnel.MovingFrameGreens.rails_h_tilde`), FRA random profiles on the two rails
(uncorrelated, seeded), wheel/rail forces of the train (Eqs. 1-7), and pass-by time histories and spectra at
the rails, floor points and soil receivers (Eqs. 8-9).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pip_tunnel import checks as chk
from pip_tunnel.config import fft_backend
from pip_tunnel.greens import SOIL_COMPONENTS, label_str
from pip_tunnel.moving_frame import MovingFrameGrid
from pip_tunnel.moving_greens import MovingFrameGreens, moving_frame_greens

from .forces import train_forces
from .passby import PassbyResult, passby
from .unevenness import profile_spectrum, rail_profiles
from .vehicle import Train

#: upper wavelength limit of the FRA fit, 1000 ft [m] (docs/theory.md §6)
FRA_MAX_WAVELENGTH = 304.8


@dataclass(frozen=True)
class PassbyCase:
    """Everything of one pass-by.

    Attributes
    ----------
    grid : MovingFrameGrid
    greens : MovingFrameGreens
        The moving-frame Green's functions used (rail sources).
    unevenness : ndarray(complex), shape (2, N)
        Profile spectra under the leading axle [m s] on ``grid.omega``.
    forces : ndarray(complex), shape (2, n_axles, N)
        Wheel/rail forces [N s] on ``grid.omega``; time histories via ``grid.history``.
    structural : PassbyResult
        Vertical displacement [m] (down) and velocity [m/s] at the structural receivers, in the order of
        ``greens.structural_receivers``.
    soil : dict
        Component name (:data:`~pip_tunnel.greens.SOIL_COMPONENTS`) → PassbyResult over ``greens.soil_receivers`` (displacements [m],
        tractions σ·e_r [Pa]).
    """

    grid: MovingFrameGrid
    greens: MovingFrameGreens
    unevenness: np.ndarray
    forces: np.ndarray
    structural: PassbyResult
    soil: dict

    def contact_forces(self) -> np.ndarray:
        """Dynamic wheel/rail force histories [N], shape (2, n_axles, N) (real)."""
        return np.real(self.grid.history(self.forces))

    def structural_index(self, label) -> int:
        return self.greens.structural_receivers.index(label_str(label))

    def soil_index(self, label) -> int:
        return self.greens.soil_receivers.index(label_str(label))


def run_passby(model, grid: MovingFrameGrid, *, receivers=("rail1", "rail2"), train: Train | None = None,
               track_class: int = 3, seed: int, wavelengths=None, f_max: float = 80.0, tol: float = 1e-4,
               soil_components=("u_r", "t_r"), cache_dir=None, progress=None) -> PassbyCase:
    """Run one pass-by of ``train`` (default: the seed's two-car train) over ``model``.

    Parameters
    ----------
    model : pip_tunnel.DoubleDeckTunnel
    grid : MovingFrameGrid
        Pass-by grid (``MovingFrameGrid.seed(v)``: N = 2048, Δt = 1/240 s); its speed is the train speed.
    receivers : sequence
        Labels as :meth:`DoubleDeckTunnel.greens` (rails, ``("floor", y)``, ``("soil", r, θ)``); the rails are
        always computed (they carry the forces).
    train : Train, optional
        Default ``Train.preset("seed003")``.
    track_class : int
        FRA class 1-6 (seed: 3).
    seed : int
        Seed of the random profiles (one seed, two uncorrelated rails).
    wavelengths : (float, float), optional
        Profile wavelength band [m]; default (2πv/ω̃_max, min(N Δx̃, 304.8 m)): from the shortest wavelength the
        force band excites (the seed extrapolates the FRA fit there, docs/theory.md §6) to the fit's upper limit.
    f_max : float
        Highest fixed-frame frequency of interest [Hz] (seed Eq. 32 sets the ω̃ band from it).
    tol : float
        Truncation tolerance of the Green's functions (:func:`pip_tunnel.moving_frame_greens`).
    soil_components : sequence of str
        Which of :data:`pip_tunnel.greens.SOIL_COMPONENTS` to pass by at soil receivers.
    cache_dir : path, optional
        Resumable cache of the Green's functions.
    progress : callable(done, total, seconds), optional

    Returns
    -------
    PassbyCase
    """
    if not isinstance(grid, MovingFrameGrid):
        raise ValueError(f"grid must be a MovingFrameGrid, got {type(grid).__name__}")
    train = Train.preset("seed003") if train is None else train
    seed = chk.seed("seed", seed)
    for c in soil_components:
        chk.one_of("soil_components", c, SOIL_COMPONENTS)
    v = grid.speed
    recs = ["rail1", "rail2"] + [r for r in receivers if label_str(r) not in ("rail1", "rail2")]
    mg = moving_frame_greens(model, grid, ["rail1", "rail2"], recs, f_max=f_max, k_max="auto", tol=tol,
                             cache_dir=cache_dir, progress=progress)
    wmax = mg.meta["omega_tilde_max"]
    h_rails = mg.rails_h_tilde(model.track.rail, model.track.fastener)
    # The moving-frame solution is periodic in t with T = NΔt, so the profile must be periodic with L = vT:
    # one period sampled at Δx̃ (N samples; a power-of-two N makes the synthesis period exactly L). Every axle
    # then meets a smooth profile (a non-periodic segment would put a step, hence a force impulse, at the wrap).
    lam = wavelengths if wavelengths is not None else (2 * math.pi * v / wmax, min(grid.length, FRA_MAX_WAVELENGTH))
    x, r = rail_profiles(track_class, (grid.n - 1) * grid.dx, grid.dx, seed, wavelengths=lam)
    if x.size != grid.n or not np.isclose(x[-1] + grid.dx, grid.length):
        raise ValueError(f"profile synthesis is not periodic on the grid (N = {grid.n}); use a power-of-two N")
    x = x - grid.length / 2  # the leading axle is at x = v t, t in [−T/2, T/2)
    unev = np.stack([profile_spectrum(x, ri, grid.omega, v) for ri in r])
    with fft_backend():  # pyFFTW behind scipy.fft when installed (tunnelvib[fftw])
        forces = train_forces(grid, h_rails, train, unev, critical_speed=model.track.critical_speed,
                              soil_s_speed=model.soil.s_speed, omega_max=wmax)
        axles = np.asarray(train.axle_positions, float)
        structural = passby(mg.passby_blocks(mg.structural_receivers), forces, axles, grid)
        soil = {}
        if mg.soil_receivers:
            for c in soil_components:
                soil[c] = passby(mg.passby_blocks(mg.soil_receivers, SOIL_COMPONENTS.index(c)), forces, axles, grid)
    return PassbyCase(grid, mg, unev, forces, structural, soil)
