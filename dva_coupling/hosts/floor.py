"""The floor of a double-deck tunnel as an absorber host, with the train's pass-by as its excitation.

Precomputation for one case (model, grid, excitation and a :class:`FloorHostOptions`: train, strip, candidate
floor positions, band, kernel grids), from :func:`pip_tunnel.moving_frame.lattice.lattice_greens`:

* the wheel/rail forces of the train without absorbers (seed 003 Eqs. 1-7; the seed's weak coupling: the
  absorbers hardly change them, measured in tests/dva_coupling/test_strong.py), either for one seeded FRA profile per
  rail (``"realisation"``) or per unit unevenness of each rail (``"expected"``);
* along every anti-diagonal of the moving-frame grid (fixed-frame ω_m = mΔω̃, m = 1 … M), the k-resolved
  responses of the floor points, of the strip receivers and of the rails to those forces,
  a(m, p) = (Δk/2π) Σ_i H̄_{·,i}(k_p, ω_m) G_i(k_p, ω̃_{m−p}), G_i = Σ_n F_{i,n} e^{ik_p x̃_n} (seed Eq. 8), so
  that the no-absorber response at any fixed section x is Σ_p a(m, p) e^{−ik_p x} (the phase of seed Eq. 26);
* the fixed-frame kernels of the floor points (one row, no periodic images) in :class:`LatticeGreens`.

The two rails' profiles are independent; with ``"expected"`` each bin ω̃_q of either rail carries the mean
square E|Ê_q|² = π T S_t(ω̃_q) of the FRA spectrum (T = NΔt, S_t the one-sided moving-frame PSD), and distinct
bins are uncorrelated, so every expected energy is a sum over bins of the bin's deterministic energy.
"""
from __future__ import annotations

import math
import time
import weakref
from dataclasses import dataclass, field, replace

import numpy as np
from threadpoolctl import threadpool_limits

from pip_tunnel import checks as chk
from pip_tunnel.moving_frame.greens import structural_k_window
from pip_tunnel.heap import release_heap
from pip_tunnel.moving_frame.lattice import SOIL_PARITY, LatticeGreens, LatticeSpec, lattice_greens, lattice_nbytes
from pip_tunnel.moving_frame import MovingFrameGrid
from pip_tunnel.presets import SEED_FLOOR_POINTS
from pip_tunnel.track import kelvin_receptance
from pip_tunnel.moving_frame.moving_poles import moving_rail_poles
from train import Train
from train.forces import axle_rail_receptance, warn_window, wheel_rail_forces
from train.response import force_wavenumber_spectrum
from train.unevenness import moving_frame_psd, profile_spectrum, rail_profiles

from dva_coupling.energy import Strip, strip_weights
from dva_coupling.hosts.pole_terms import TrainPoleTerms, train_pole_terms

__all__ = ["FloorHostCase", "FloorHostOptions", "precompute_floor_host", "floor_host_lattice",
           "floor_host_lattice_nbytes", "rail_tail_at_x0", "axle_receptance", "adopt_axle_receptance",
           "FRA_MAX_WAVELENGTH"]

#: upper wavelength limit of the FRA fit, 1000 ft [m] (docs/theory.md §6)
FRA_MAX_WAVELENGTH = 304.8
EXCITATIONS = ("realisation", "expected")


@dataclass(frozen=True)
class FloorHostOptions:
    """What one floor-host case is precomputed with, apart from the model, the grid and the excitation; taken by
    :func:`precompute_floor_host` and :class:`dva_coupling.EnergyObjective`. The defaults are the seed's (seed 003
    §5): its train, FRA class 3, 21 receivers on the upper half circle r = 12 m with Δx = 1 m, the 20 candidate
    floor positions, 80 Hz, and kernels for 15 absorbers spaced in multiples of 0.5 m.

    Parameters
    ----------
    strip : Strip
        Energy strip (receivers at x_e = 0); default ``Strip.upper_half()``.
    floor_points : sequence of float
        Candidate absorber positions y [m] across the floor, ≥ 1 finite values, distinct (stored as a tuple);
        default the seed's 20, y_i = −4.95 + 0.5 i (:data:`pip_tunnel.presets.SEED_FLOOR_POINTS`).
    f_max : float
        Fixed-frame band of the energy and of the coupling [Hz], > 0 (seed: 80 Hz; Eq. 32 sets the force band).
    tol : float
        Truncation tolerance of the Green's functions [-], in (0, 0.1].
    separation_step, max_separation : float
        Grid of the absorber separations of the fixed-frame kernels [m], both > 0: separations must be multiples
        of ``separation_step`` up to ``max_separation`` (seed design space: multiples of 0.5 m up to
        14 × 8 = 112 m).
    offset_step, max_offset : float
        Grid of the absorber offsets from the receiver section x_e = 0 [m], both > 0. A row of ``count``
        absorbers spaced l centred on x0 = 0 has offsets (i − (count − 1)/2) l: multiples of l for an odd count
        (0.5 m for spacings in multiples of 0.5 m, the default: the seed's and the main job's 15 absorbers), of
        l/2 for an even count (then 0.25 m). Default max 56 m, half the longest seed row.
    track_class : int
        FRA track class of the unevenness, 1 … 6 (seed: 3).
    train : train.Train or None
        The vehicle; None is ``Train.preset("seed003")``.
    window_free : bool
        True (default): the pass-by of ONE train on an infinite track. The rails' near-real poles are integrated
        exactly in the wheel/rail forces (:func:`pip_tunnel.moving_frame.moving_poles.moving_rail_poles`), and
        with the expected excitation the periodic images of the responses' near-real poles are removed from
        every expected sum (:mod:`dva_coupling.hosts.pole_terms`): energies then change by < 0.1 dB when the
        window is doubled. False: the periodic pass-by of the grid (the train repeated every window length L),
        for comparison (its energies drift by tenths of a dB per doubling; docs/theory.md, convergence with the
        moving-frame window).
    """

    strip: Strip = field(default_factory=Strip.upper_half)
    floor_points: tuple = SEED_FLOOR_POINTS
    f_max: float = 80.0
    tol: float = 1e-4
    separation_step: float = 0.5
    max_separation: float = 112.0
    offset_step: float = 0.5
    max_offset: float = 56.0
    track_class: int = 3
    train: Train | None = None
    window_free: bool = True

    def __post_init__(self):
        if not isinstance(self.strip, Strip):
            raise ValueError(f"FloorHostOptions.strip must be a dva_coupling.Strip, got {type(self.strip).__name__}")
        ys = chk.finite_array("FloorHostOptions.floor_points", self.floor_points)
        if ys.ndim != 1 or ys.size < 1 or np.unique(ys).size != ys.size:
            raise ValueError("FloorHostOptions.floor_points must be >= 1 distinct finite positions y [m], got "
                             f"{self.floor_points!r}")
        if self.train is not None and not isinstance(self.train, Train):
            raise ValueError(f"FloorHostOptions.train must be a train.Train or None, got {type(self.train).__name__}")
        if not isinstance(self.window_free, (bool, np.bool_)):
            raise ValueError(f"FloorHostOptions.window_free must be True or False, got {self.window_free!r}")
        chk.set_fields(
            self,
            floor_points=tuple(float(y) for y in self.floor_points),
            f_max=chk.positive("FloorHostOptions.f_max", self.f_max, "Hz"),
            tol=chk.in_range("FloorHostOptions.tol", self.tol, 0.0, 0.1, lo_open=True),
            separation_step=chk.positive("FloorHostOptions.separation_step", self.separation_step, "m"),
            max_separation=chk.positive("FloorHostOptions.max_separation", self.max_separation, "m"),
            offset_step=chk.positive("FloorHostOptions.offset_step", self.offset_step, "m"),
            max_offset=chk.positive("FloorHostOptions.max_offset", self.max_offset, "m"),
            track_class=chk.integer("FloorHostOptions.track_class", self.track_class, 1, 6),
        )

    def kernel_grids(self) -> tuple[tuple, tuple]:
        """(separations, offsets) [m] of the fixed-frame kernels: 0, step, … up to the maximum (rounded to a
        whole number of steps)."""
        seps = tuple(self.separation_step * np.arange(int(round(self.max_separation / self.separation_step)) + 1))
        offs = tuple(self.offset_step * np.arange(int(round(self.max_offset / self.offset_step)) + 1))
        return seps, offs


@dataclass
class FloorHostCase:
    """Everything the energy objective needs for one case (module docstring).

    Attributes
    ----------
    lattice : LatticeGreens
    grid : MovingFrameGrid
    strip : Strip
    excitation : str
    omega : ndarray(float), shape (M,)  fixed-frame ω_m [rad/s], m = 1..M
    k : ndarray(float), shape (2J + 1,)  k_p [rad/m], p = −J..J
    floor_resp : ndarray(complex64), shape (n_exc, n_y, M, 2J + 1)  a(m, p) of the floor points [m s]
    strip_resp : ndarray(complex64), shape (n_exc, n_θ, 6, M, 2J_s + 1)  the strip, p = −J_s..J_s [m s, Pa s]
    rail_resp : ndarray(complex), shape (n_exc, 2, M)  rails at x = 0 [m s]
    weight : ndarray(float), shape (n_exc, M, 2J + 1)  per (m, p): E|Ê|² of the bin ω̃_{m−p} [m² s²]
        for ``"expected"`` (rails stacked as n_exc = 2), 1 for ``"realisation"`` (n_exc = 1)
    forces : ndarray(complex), shape (n_exc, 2, n_axles, N)  wheel/rail forces [N s] (per unit Ê for expected)
    c : ndarray(complex), shape (M, n_θ)  strip energy weights (:func:`dva_coupling.energy.strip_weights`)
    meta : dict
    model, train : the case's model and train (None when loaded from disk)
    unevenness : ndarray(complex), shape (n_exc, 2, N) or None  profile spectra under the leading axle [m s]
    pole_terms : TrainPoleTerms or None
        The images of the expected sums (:mod:`dva_coupling.hosts.pole_terms`); None for a realisation or a
        periodic pass-by (``FloorHostOptions.window_free`` False).
    axle_h : ndarray(complex), shape (N, 2 n_axles, 2 n_axles) or None
        The rails' receptance between the axles the forces were computed with [m/N] (:func:`axle_receptance`).
    """

    lattice: LatticeGreens
    grid: MovingFrameGrid
    strip: Strip
    excitation: str
    omega: np.ndarray
    k: np.ndarray
    floor_resp: np.ndarray
    strip_resp: np.ndarray
    rail_resp: np.ndarray
    weight: np.ndarray
    forces: np.ndarray
    c: np.ndarray
    meta: dict
    model: object = None
    train: object = None
    unevenness: np.ndarray | None = None
    pole_terms: TrainPoleTerms | None = None
    axle_h: np.ndarray | None = None

    @property
    def floor_points(self) -> np.ndarray:
        return np.asarray(self.lattice.spec.floor_points, float)

    def floor_index(self, y: float) -> int:
        """Index of floor position y [m] among the precomputed ones (ValueError naming them otherwise)."""
        d = np.abs(self.floor_points - y)
        i = int(np.argmin(d))
        if d[i] > 1e-9:
            raise ValueError(f"absorber row y = {y} m is not a precomputed floor position; choose one of "
                             f"{[round(v, 6) for v in self.floor_points]} or rebuild with it in floor_points")
        return i


#: id(lattice) -> {(rail, fastener, grid, axles): (H_r, window figures)}, dropped with the lattice
_AXLE_RECEPTANCES: dict = {}


def axle_receptance(lattice, track, grid: MovingFrameGrid, axle_positions, *, model=None):
    """The moving-frame rail receptances between the axles (:func:`train.forces.axle_rail_receptance` of
    ``lattice.rails_h_tilde``), shape (N, 2 n_axles, 2 n_axles) [m/N] read-only, and its window figures
    (``{"wrap", "half_window_m"}``), computed once per lattice object, track, grid, axle positions and ``model``:
    the forces of every excitation and profile seed on one lattice, and the strong-coupling solves, share them
    (0.9 s of H̃ and the axle sums each on a seed grid). ``model`` (the lattice's): those of ONE train, the
    rails' near-real poles integrated exactly (:func:`pip_tunnel.moving_frame.moving_poles.moving_rail_poles`,
    about 9 s on the seed grid); None: the plain grid sums (the periodic pass-by). No warning here: the caller
    decides (:func:`train.forces.warn_window`)."""
    x = np.asarray(axle_positions, float)
    key = _axle_key(track, grid, x, model is not None)
    entry = _axle_entry(lattice)
    if key not in entry:
        info = {}
        h = lattice.rails_h_tilde(track.rail, track.fastener)
        poles = None
        if model is not None:
            band = np.flatnonzero(np.abs(grid.omega) <= lattice.spec.omega_tilde_max)
            k_limit = (min(lattice.spec.n_struct_rows, grid.n // 2) - 0.5) * grid.dk
            rp = moving_rail_poles(model, grid, h, band, k_limit=k_limit)
            poles = [rp.of_column(q) for q in range(grid.n)]
        # one BLAS thread: the bits of the axle sums' products depend on the thread count (measured, 2e-16), and a
        # rerun that computes them at another stage of the job (e.g. for the strong-coupling check after a kill)
        # must give the forces of the uninterrupted run bit for bit
        with threadpool_limits(1):
            hr = axle_rail_receptance(h, grid.k, x, wrap_tol=math.inf, info=info, poles=poles)
        del h
        hr.flags.writeable = False
        entry[key] = (hr, info)
    return entry[key]


def adopt_axle_receptance(lattice, track, grid: MovingFrameGrid, axle_positions, case: FloorHostCase) -> bool:
    """Make ``case.axle_h`` (with the case's window figures) what :func:`axle_receptance` returns for ``lattice``
    with the same track, grid and axles: for the same Green's functions loaded again (the strong-coupling check of
    a memory-mapped objective builds its realisations on the lattice from the job's cache). Their forces then
    have the bits of the case's own, and the rails' poles (about 10 s on the seed grid) are not located again.
    Returns False (nothing done) for a case without ``axle_h`` or on another grid."""
    x = np.asarray(axle_positions, float)
    hr = case.axle_h
    if hr is None or (case.grid.n, case.grid.dt, case.grid.speed) != (grid.n, grid.dt, grid.speed) \
            or hr.shape != (grid.n, 2 * x.size, 2 * x.size):
        return False
    h = np.array(hr)
    h.flags.writeable = False
    _axle_entry(lattice)[_axle_key(track, grid, x, bool(case.meta.get("one_train", False)))] = (
        h, {"wrap": float(case.meta["rail_wrap"]), "half_window_m": float(case.meta["half_window_m"])})
    return True


def _axle_key(track, grid, x, one_train: bool) -> tuple:
    """What an axle receptance of one lattice depends on: the track, the grid, the axles, one train or periodic."""
    return (track.rail, track.fastener, (grid.n, grid.dt, grid.speed), tuple(x.tolist()), bool(one_train))


def _axle_entry(lattice) -> dict:
    """The memo of ``lattice``'s axle receptances ({key: (H_r, window figures)}), dropped with the lattice."""
    lid = id(lattice)
    entry = _AXLE_RECEPTANCES.get(lid)
    if entry is None:
        entry = _AXLE_RECEPTANCES[lid] = {}
        weakref.finalize(lattice, _AXLE_RECEPTANCES.pop, lid, None)   # an id is reused only after its object died
    return entry


def _forces(model, grid, train, lattice, excitation, track_class, seed, wmax, one_train):
    """Wheel/rail forces (n_exc, 2, n_axles, N) [N s], the profile spectra used, and the rail receptance's window
    figures (``{"wrap", "half_window_m"}``, :func:`train.forces.axle_rail_receptance`); ``one_train``: those of
    one train (:func:`axle_receptance` with the model)."""
    x = np.asarray(train.axle_positions, float)
    grid.check_train_fits(x)
    hr, window = axle_receptance(lattice, model.track, grid, x, model=model if one_train else None)
    if not one_train:
        # the periodic pass-by's images are what the warning reports; for one train the rails' remainder left on
        # the grid at L/2 (3-5 % of the peak near the guided wave's cut-on, ω̃ ≈ 12.5 Hz on H25, and falling
        # only slowly with N: 0.052, 0.042, 0.031 for N = 512, 1024, 2048 on the quick grid) moves the energies
        # by ≤ 0.03 dB per doubling (validation/window.py): reported in ``meta["rail_wrap"]``, not warned about
        warn_window(window["wrap"], 2.0 * window["half_window_m"])
    kh = {car.contact_stiffness for car in train.cars}.pop()
    z_v = train.wheel_impedance(grid.omega)
    v = grid.speed
    if excitation == "realisation":
        lam = (2 * math.pi * v / wmax, min(grid.length, FRA_MAX_WAVELENGTH))
        xp, r = rail_profiles(track_class, (grid.n - 1) * grid.dx, grid.dx, seed, wavelengths=lam)
        xp = xp - grid.length / 2
        unev = [np.stack([profile_spectrum(xp, ri, grid.omega, v) for ri in r])]
    else:
        unev = [np.stack([np.ones(grid.n), np.zeros(grid.n)]), np.stack([np.zeros(grid.n), np.ones(grid.n)])]
    out = [wheel_rail_forces(hr, u, grid.omega, x, v, contact_stiffness=kh, vehicle_impedance=z_v,
                             critical_speed=model.track.critical_speed, soil_s_speed=model.soil.s_speed,
                             omega_max=wmax) for u in unev]
    return np.stack(out), np.stack(unev), dict(window), hr


def precompute_floor_host(model, grid: MovingFrameGrid, options: FloorHostOptions | None = None, *,
                          excitation: str = "expected", seed: int = 1, lattice: LatticeGreens | None = None,
                          naive_kernels: bool = False, progress=None) -> FloorHostCase:
    """Green's functions, forces and anti-diagonal responses of one case (module docstring).

    Parameters
    ----------
    model : DoubleDeckTunnel
    grid : MovingFrameGrid
        Pass-by grid; its speed is the train speed.
    options : FloorHostOptions, optional
        Train, FRA class, strip, floor positions, band, tolerance and kernel grids (default: the seed's).
    excitation : {"expected", "realisation"}
    seed : int
        For ``"realisation"``, the profile seed (a non-negative integer).
    lattice : LatticeGreens, optional
        Reuse Green's functions computed for the same model, grid, strip and floor positions (another
        excitation or profile seed of one case costs only the forces and the anti-diagonal sums).
    progress : callable(str), optional

    Returns
    -------
    FloorHostCase
    """
    opt = _options(grid, options)
    chk.one_of("excitation", excitation, EXCITATIONS)
    seed = chk.integer("seed", seed, 0)
    train = Train.preset("seed003") if opt.train is None else opt.train
    strip, track_class, ys = opt.strip, opt.track_class, opt.floor_points
    t0 = time.perf_counter()
    spec = _lattice_spec(model, grid, opt, naive_kernels, lattice)
    wmax, kst = spec.omega_tilde_max, spec.k_struct
    if lattice is not None:
        if lattice.spec != spec and not (naive_kernels is False and lattice.spec == replace(spec, naive_kernels=True)):
            raise ValueError("precompute_floor_host: the given lattice was computed for another grid, band, strip, "
                             "floor positions or kernel grid")
        lat = lattice
    else:
        lat = _lattice(model, spec, opt, progress)
    forces, unev, window, hr = _forces(model, grid, train, lat, excitation, track_class, seed, wmax, opt.window_free)
    if progress:
        progress(f"wheel/rail forces ({excitation}{', one train' if opt.window_free else ''}): "
                 f"{time.perf_counter() - t0:.0f} s")
    resp = _antidiagonal_responses(lat, grid, train, forces, ys, excitation, track_class, model.track)
    terms = None
    if opt.window_free and excitation == "expected":
        terms = train_pole_terms(model, lat, grid, train, forces, track_class, progress=progress)
    release_heap()  # the forces' and sums' temporaries, freed, back to the system (not kept in the heap)
    M = spec.m_max
    omega = grid.domega * np.arange(1, M + 1)
    # the rails' receptance at half the window relative to its peak (periodic: the images in the forces; one train:
    # what its poles leave on the grid): reported by the main job's summary
    meta = dict(lat.meta, seconds_total=time.perf_counter() - t0, omega_tilde_max=wmax, k_struct=kst,
                rail_wrap=float(window["wrap"]), half_window_m=float(window["half_window_m"]),
                one_train=bool(opt.window_free))
    return FloorHostCase(lat, grid, strip, excitation, omega, resp["k"], resp["floor"], resp["strip"],
                         resp["rails"], resp["weight"], forces, strip_weights(strip, omega, grid.domega), meta,
                         model, train, unev, terms, hr)


def floor_host_lattice(model, grid: MovingFrameGrid, options: FloorHostOptions | None = None, *,
                       naive_kernels: bool = False, progress=None, before=None) -> LatticeGreens:
    """The Green's functions on the lattice that :func:`precompute_floor_host` computes when it is given none
    (the same values): for a caller that keeps them elsewhere first (e.g. writes them to a cache and maps them,
    so that they are not in memory during the forces and the anti-diagonal sums) and passes them as ``lattice``.
    ``before``: called with the bytes of the tables (:func:`pip_tunnel.moving_frame.lattice.lattice_nbytes`, also
    about the size of their cache folder) before they are computed, e.g. to check the disk."""
    opt = _options(grid, options)
    spec = _lattice_spec(model, grid, opt, naive_kernels, None)
    if before is not None:
        before(lattice_nbytes(model, spec))
    return _lattice(model, spec, opt, progress)


def floor_host_lattice_nbytes(model, grid: MovingFrameGrid, options: FloorHostOptions | None = None) -> int:
    """Bytes of the Green's functions :func:`floor_host_lattice` would compute (about the size of their cache
    folder), from their spec alone: a second or so of model evaluations (the structural window), no lattice."""
    return lattice_nbytes(model, _lattice_spec(model, grid, _options(grid, options), False, None))


def _lattice_spec(model, grid, opt, naive_kernels, lattice) -> LatticeSpec:
    """The :class:`LatticeSpec` of a case (the structural window from ``lattice`` if given: it carries it)."""
    strip, f_max, tol = opt.strip, opt.f_max, opt.tol
    v = grid.speed
    if v >= model.soil.s_speed:
        raise ValueError(f"train speed {v} m/s must be below the soil's shear-wave speed {model.soil.s_speed:.4g} m/s")
    wmax = min(2 * math.pi * f_max * (1 + v / model.soil.s_speed), float(np.max(np.abs(grid.omega))))
    ys = opt.floor_points
    seps, offs = opt.kernel_grids()
    # the structural window is a property of the model and grid: a given lattice carries it
    kst = lattice.spec.k_struct if lattice is not None else structural_k_window(
        model, v, wmax, float(np.max(np.abs(grid.k))), tol, ys, ys)
    return LatticeSpec(grid, ys, tuple((strip.radius, t) for t in strip.thetas), wmax, 2 * math.pi * f_max, kst,
                       seps, offs, tol=tol, naive_kernels=naive_kernels)


def _lattice(model, spec, opt, progress) -> LatticeGreens:
    if progress:
        progress(f"Green's functions on the lattice: {spec.n_struct_rows} k rows, {spec.m_max} fixed-frame "
                 f"columns to {opt.f_max:g} Hz, {len(opt.floor_points)} floor positions, {len(opt.strip.thetas)} "
                 "strip receivers")
    return lattice_greens(model, spec, progress=progress)


def _options(grid, options) -> FloorHostOptions:
    """``options`` (default :class:`FloorHostOptions`), with ``grid`` and it checked."""
    if not isinstance(grid, MovingFrameGrid):
        raise ValueError(f"grid must be a MovingFrameGrid, got {type(grid).__name__}")
    opt = FloorHostOptions() if options is None else options
    if not isinstance(opt, FloorHostOptions):
        raise ValueError(f"options must be a FloorHostOptions, got {type(opt).__name__}")
    return opt


def rail_tail_at_x0(track, grid: MovingFrameGrid, g, m, q_max: int, J: int) -> np.ndarray:
    """The rails' response at x = 0 from the grid rows beyond the structural window, shape (2, M) [m s].

    Beyond |j_p| > J the rails see a rigid floor: on the diagonal the Kelvin receptance
    :func:`pip_tunnel.track.kelvin_receptance` at the fixed-frame ω_m (the tail :meth:`LatticeGreens.rails_h_tilde`
    gives the forces), 0 between the rails. It carries the local deflection of each rail under the wheels, which
    the structural rows alone miss (5-13 % at the contact, tests/train/test_passby_energy_balance.py).

    Parameters
    ----------
    track : pip_tunnel.Track
    g : ndarray(complex), shape (2, N_k, N_ω̃)  force wavenumber spectra of the two rails on the grid [N s]
    m : ndarray(int), shape (M,)  fixed-frame indices ω_m = mΔω̃
    q_max : int  the force band |j_q| ≤ q_max;  J : int  the structural rows |j_p| ≤ J
    """
    n = grid.n
    jt = grid.j[np.abs(grid.j) > J]
    q = m[:, None] - jt[None, :]
    valid = np.abs(q) <= q_max
    qi = np.clip(q + n // 2, 0, n - 1)
    pi = jt + n // 2
    kel = kelvin_receptance(track.rail, track.fastener, grid.k[pi][None, :], grid.domega * m[:, None].astype(float))
    scale = grid.dk / (2.0 * math.pi)
    return np.stack([np.sum(np.where(valid, kel * g[r][pi[None, :], qi], 0.0), axis=1) for r in range(2)]) * scale


def _antidiagonal_responses(lat, grid, train, forces, ys, excitation, track_class, track):
    """a(m, p) of floor points, strip and rails for m = 1..M (module docstring)."""
    sp = lat.spec
    n = grid.n
    # rows beyond the grid's own k range (|j| ≥ N/2) are not on the moving-frame grid
    J, M, Q = min(sp.n_struct_rows - 1, n // 2 - 1), sp.m_max, sp.q_max
    J_s = min(lat.strip.shape[3] - 1, J)
    p = np.arange(-J, J + 1)
    m = np.arange(1, M + 1)
    q = m[:, None] - p[None, :]                                   # (M, 2J+1)
    valid = np.abs(q) <= Q
    qi = np.clip(q + n // 2, 0, n - 1)
    pi = p + n // 2
    x = np.asarray(train.axle_positions, float)
    n_exc = forces.shape[0]
    scale = grid.dk / (2.0 * math.pi)
    floor = np.zeros((n_exc, len(ys), M, p.size), np.complex64)
    strip = np.zeros((n_exc,) + lat.strip.shape[:2] + (M, 2 * J_s + 1), np.complex64)
    rails = np.zeros((n_exc, 2, M), complex)
    ap = np.abs(p)
    ps = np.arange(-J_s, J_s + 1)
    sel_s = (p >= -J_s) & (p <= J_s)
    for e in range(n_exc):
        g = force_wavenumber_spectrum(forces[e], x, grid)           # (2, N_k, N_ω̃)
        gm = np.where(valid[None], g[:, pi[None, :], qi], 0.0) * scale   # (2, M, 2J+1)
        for iy, y in enumerate(ys):
            acc = sum(lat.struct[lat.struct_index(("floor", y), r)][ap[None, :], m[:, None]] * gm[r] for r in range(2))
            floor[e, iy] = acc
        for rr in range(2):
            acc = sum(lat.struct[lat.struct_index(f"rail{rr + 1}", r)][ap[None, :], m[:, None]] * gm[r] for r in range(2))
            rails[e, rr] = acc.sum(axis=1)
        rails[e] += rail_tail_at_x0(track, grid, g, m, Q, J)
        if J_s >= 0:
            par = np.where(ps[None, None, :] < 0, SOIL_PARITY[:, None, None], 1)   # (6, 1, 2J_s+1)
            for r in range(2):
                gs = gm[r][:, sel_s]
                for t in range(strip.shape[1]):  # per receiver: the same elementwise products, 1/n_θ the temporaries
                    tab = lat.strip[t, :, r][:, np.abs(ps)[None, :], m[:, None]]         # (6, M, 2J_s+1)
                    strip[e, t] += (tab * par * gs[None]).astype(np.complex64)
    if excitation == "expected":
        w = np.zeros(grid.n)
        nz = grid.omega != 0
        w[nz] = math.pi * grid.duration * moving_frame_psd(track_class, grid.omega[nz], grid.speed)
        weight = np.where(valid, w[qi], 0.0)[None].repeat(n_exc, axis=0)
    else:
        weight = np.ones((1,) + valid.shape)
    return {"k": grid.dk * p, "floor": floor, "strip": strip, "rails": rails, "weight": weight}
