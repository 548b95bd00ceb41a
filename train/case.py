"""A whole pass-by on the 2.5D double-deck model: Green's functions → forces → responses.

Seed 003 §2.2 and §5.3: moving-frame rail Green's functions of the model (rigid-floor Kelvin tail beyond the
structural k window, :meth:`pip_tunnel.MovingFrameGreens.rails_h_tilde`), FRA random profiles on the two rails
(uncorrelated, seeded), wheel/rail forces of the train (Eqs. 1-7), and pass-by time histories and spectra at
the rails, floor points and soil receivers (Eqs. 8-9). :func:`run_passby` composes the three stages of
:mod:`train.pipeline`, which can also be called one by one.
"""
from __future__ import annotations

from pip_tunnel import checks as chk
from pip_tunnel.greens import SOIL_COMPONENTS
from pip_tunnel.moving_frame import MovingFrameGrid

from .pipeline import FRA_MAX_WAVELENGTH, PassbyCase, ProfileSpec, passby_forces, passby_greens, passby_responses
from .vehicle import Train

__all__ = ["run_passby", "PassbyCase", "FRA_MAX_WAVELENGTH"]


def run_passby(model, grid: MovingFrameGrid, *, receivers=("rail1", "rail2"), train: Train | None = None,
               track_class: int = 3, seed: int, wavelengths=None, f_max: float = 80.0, tol: float = 1e-4,
               soil_components=("u_r", "t_r"), cache_dir=None, progress=None, x: float = 0.0) -> PassbyCase:
    """Run one pass-by of ``train`` (default: the seed's two-car train) over ``model``.

    The composition ``passby_responses(g, passby_forces(g, model, train, ProfileSpec(seed, track_class,
    wavelengths)), train, x=x)`` with ``g = passby_greens(model, grid, receivers)`` (:mod:`train.pipeline`).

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
        Profile wavelength band [m] (:class:`train.pipeline.ProfileSpec`).
    f_max : float
        Highest fixed-frame frequency of interest [Hz] (seed Eq. 32 sets the ω̃ band from it).
    tol : float
        Truncation tolerance of the Green's functions (:func:`pip_tunnel.moving_frame_greens`).
    soil_components : sequence of str
        Which of :data:`pip_tunnel.greens.SOIL_COMPONENTS` to pass by at soil receivers.
    cache_dir : path, optional
        Resumable cache of the Green's functions.
    progress : callable(done, total, seconds), optional
    x : float
        Section of the receivers [m] (default 0).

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
    profile = ProfileSpec(seed, track_class, wavelengths)
    greens = passby_greens(model, grid, receivers, f_max=f_max, tol=tol, cache_dir=cache_dir, progress=progress)
    forces = passby_forces(greens, model, train, profile)
    return passby_responses(greens, forces, train, x=x, soil_components=soil_components)
