"""A design case as values: the model, the train, the run, the strip, the design space and the GA settings.

A :class:`Case` is everything ``tunnelvib run CASE`` needs (issue 11, item 3). It is built from a preset
(:meth:`Case.preset`: the four cases of seed 003 §5.4, H20, H25, S20, S25) or from a TOML case file
(:func:`optim.cases.case_from_toml`, :func:`optim.cases.load_case`; the file layout and its key names are in
:mod:`optim.cases.toml_io` and :mod:`optim.cases.schema`).
Its parts are frozen dataclasses in SI units, validated on construction: :class:`StripSpec` (the cylindrical
strip of the energy flow, seed Eq. 31), :class:`DesignSpace` (the design variables of seed §4.1 and their
bounds) and :class:`GASettings` (the genetic algorithm, MATLAB ``ga`` defaults as in the seed). Errors name the
field, the value and the allowed range (``ValueError``); read from a case file they become :class:`CaseError`
naming the file's dotted key.
"""
from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.fft

from pip_tunnel import checks as chk
from pip_tunnel.double_deck import DoubleDeckTunnel
from pip_tunnel.moving_frame import MovingFrameGrid
from pip_tunnel.presets import GROUND_SUFFIX, SEED_CASES, SEED_FLOOR_POINTS, seed_case, seed_case_speed
from train import Train

from optim.cases.assessment import AssessmentSpec
from optim.cases.ground import GroundSpec
from optim.outputs import check_nonnegative_int

__all__ = ["Case", "StripSpec", "DesignSpace", "GASettings", "CaseError", "PRESETS", "SEED_POSITIONS", "GRID_N_MAX",
           "degrees_exact"]

#: names of the preset cases (seed 003 §5.4); H25 is the default of the main job. With the suffix "G" (H20G, H25G,
#: S20G, S25G): the same case in a homogeneous half-space of its soil, axis at 20 m ([ground], :class:`GroundSpec`)
PRESETS = tuple(SEED_CASES) + tuple(f"{n}{GROUND_SUFFIX}" for n in SEED_CASES)
#: the seed's 20 candidate absorber positions on the floor, y_i = −4.95 + 0.5 i, i = 0..19 [m] (seed 003 §5.2)
SEED_POSITIONS = SEED_FLOOR_POINTS  # the seed's 20 candidate positions (pip_tunnel.presets)
#: largest moving-frame grid accepted (a 2048² grid already takes ~4 GB of Green's functions, docs/design.md §5)
GRID_N_MAX = 16384

_EXCITATIONS = ("expected", "realisation")
_QUADRATURES = ("trapezoid", "simpson")


def _nearest(name: str, candidates) -> str | None:
    """The candidate closest to ``name`` (ignoring case; ``difflib``), or None."""
    cands = list(candidates)
    lower = {c.lower(): c for c in cands}
    near = difflib.get_close_matches(name.lower(), list(lower), n=1, cutoff=0.6)
    return lower[near[0]] if near else None


def _describe(v) -> str:
    """How a wrong value read from a case file is named in an error (its type, and its content)."""
    if isinstance(v, bool):
        return f"{str(v).lower()} (a boolean)"
    if isinstance(v, str):
        return f"the string {v!r}"
    if isinstance(v, dict):
        return "a table"
    if isinstance(v, (list, tuple)):
        return f"an array {list(v)!r}"
    return repr(v)


class CaseError(ValueError):
    """An invalid case (file): one line naming the key (dotted, e.g. ``design.spacing_max_m``), the value
    received and the allowed range.

    Attributes
    ----------
    key : str or None
        The dotted case-file key (None when the error concerns the whole file, e.g. bad TOML syntax).
    source : str or None
        The case file (or preset) the error was found in.
    exit_code : int
        2: the command line exits with status 2 and prints the message, never a traceback (``optim.cli.main``).
    """

    exit_code = 2

    def __init__(self, message: str, *, key: str | None = None, source: str | None = None):
        # one line, and a huge value (a 10 MB name) is not echoed in full
        message = chk.clip(" ".join(str(message).split("\n")), 1000)
        key = None if key is None else chk.clip(key)
        self.message, self.key, self.source = message, key, source
        super().__init__(f"{source}: {message}" if source else message)


def degrees_exact(theta: float) -> float:
    """Degrees d of an angle θ [rad] with ``math.radians(d) == θ`` exactly, when such a float exists.

    ``math.degrees`` alone is not an exact inverse (about 9 % of angles in [−π, π] come back one unit in the last
    place off); the floats next to it are tried. :class:`StripSpec` stores its angles as ``radians`` of such a
    degree value, so that a case written in degrees reads back to the same case.
    """
    d = math.degrees(theta)
    if math.radians(d) == theta:
        return d
    for steps in range(1, 9):
        for direction in (math.inf, -math.inf):
            e = d
            for _ in range(steps):
                e = math.nextafter(e, direction)
            if math.radians(e) == theta:
                return e
    return d


def _angle(name: str, value) -> float:
    v = chk.in_range(name, value, -math.pi, math.pi, unit="rad")
    return math.radians(degrees_exact(v))


@dataclass(frozen=True)
class StripSpec:
    """The cylindrical strip through which the energy radiated upwards is computed (seed 003 Eq. 31, Fig. 5).

    Soil receivers at radius ``radius`` and angles θ_j evenly spaced from ``theta_min`` to ``theta_max``
    (θ from the horizontal, π/2 straight up; docs/design.md §2); the energy is ``length`` × r × the θ integral
    (by ``quadrature``) of the power per unit area.

    Parameters
    ----------
    radius : float
        Strip radius r_m [m], > 0; a case requires it ≥ the tunnel's mid-surface radius (5.85 m for the seed).
        Seed 003 §5.2: 12 m.
    n_receivers : int
        Number of receivers on the strip, in [2, 1441] (odd for Simpson). Seed: 21 (spacing π/20).
    theta_min, theta_max : float
        First and last receiver angle [rad], in [−π, π], theta_min < theta_max. Seed: 0 and π (the upper half).
        Stored as ``radians`` of an exact degree value (:func:`degrees_exact`; a change of at most one unit in the
        last place), so that case files, which give degrees, round-trip exactly.
    length : float
        Δx of seed Eq. 31, the strip length along the tunnel [m], > 0. Seed: 1 m (energy per metre).
    quadrature : {"trapezoid", "simpson"}
        Rule of the θ integral; Simpson needs an odd ``n_receivers``.
    """

    radius: float = 12.0
    n_receivers: int = 21
    theta_min: float = 0.0
    theta_max: float = math.pi
    length: float = 1.0
    quadrature: str = "trapezoid"

    def __post_init__(self):
        chk.set_fields(
            self,
            radius=chk.positive("StripSpec.radius", self.radius, "m"),
            n_receivers=chk.integer("StripSpec.n_receivers", self.n_receivers, 2, 1441),
            theta_min=_angle("StripSpec.theta_min", self.theta_min),
            theta_max=_angle("StripSpec.theta_max", self.theta_max),
            length=chk.positive("StripSpec.length", self.length, "m"),
        )
        if not self.theta_max > self.theta_min:
            raise ValueError(f"StripSpec.theta_max must be > StripSpec.theta_min = {self.theta_min!r} rad, "
                             f"got {self.theta_max!r}")
        chk.one_of("StripSpec.quadrature", self.quadrature, _QUADRATURES)
        if self.quadrature == "simpson" and self.n_receivers % 2 == 0:
            raise ValueError(f"StripSpec.n_receivers must be odd for quadrature 'simpson' (an even number of "
                             f"intervals), got {self.n_receivers}")

    @property
    def thetas(self) -> np.ndarray:
        """Receiver angles θ_j [rad], shape (n_receivers,)."""
        return np.linspace(self.theta_min, self.theta_max, self.n_receivers)

    @property
    def receivers(self) -> tuple:
        """((r, θ_0), (r, θ_1), …) [m, rad]: the strip's soil receivers, θ ascending."""
        return tuple((self.radius, float(t)) for t in self.thetas)


@dataclass(frozen=True)
class DesignSpace:
    """Design variables of the absorber rows and their bounds (seed 003 §4.1, items 1-7).

    Parameters
    ----------
    rows : int
        Number of absorber rows M, in [1, number of positions] (seed: 1).
    positions : tuple of float
        Candidate transverse positions y of a row on the floor [m], strictly increasing, finite; a case requires
        |y| < floor width / 2. Seed: y_i = −4.95 + 0.5 i, i = 0..19 (:data:`SEED_POSITIONS`).
    spacing_min, spacing_max, spacing_step : float
        Distance l_d between consecutive absorbers of a row [m]: from spacing_min to spacing_max in steps of
        spacing_step; 0 < spacing_min ≤ spacing_max, step > 0 and (max − min)/step an integer. Seed: 1 to 8 m in
        0.5 m steps ("because of the size of the DVAs").
    f_min, f_max : float
        Band of the absorber natural frequency f_d [Hz], 0 < f_min < f_max; the design takes the grid's
        fixed-frame frequencies inside it (seed item 6), so a case requires at least one of them inside and
        f_max ≤ the case's f_max. The seed names no bounds; 20-40 Hz holds all four Table 7 optima (28.8-31.6 Hz).
    c_min, c_max : float
        Bounds of the absorber viscous damping c_d [N s/m], 0 < c_min ≤ c_max (< when n_damping > 1). Seed:
        5 kN s/m to 500 kN s/m.
    n_damping : int
        Number of damping values, linearly spaced from c_min to c_max, in [1, 100000]. Seed: 316.
    mass : float
        Mass m_d of one absorber [kg], > 0 (seed: 800 kg, fixed in the pre-design stage).
    count : int
        Number N of absorbers in a row, in [1, 1000] (seed: 15, fixed).
    mass_budget : float or None
        Optional total absorber mass [kg], > 0: then the absorber mass is a design variable and
        rows × count × m_d may not exceed it (beyond the seed, issue 11 item 2); None: ``mass`` fixed.
    """

    rows: int = 1
    positions: tuple = SEED_POSITIONS
    spacing_min: float = 1.0
    spacing_max: float = 8.0
    spacing_step: float = 0.5
    f_min: float = 20.0
    f_max: float = 40.0
    c_min: float = 5e3
    c_max: float = 5e5
    n_damping: int = 316
    mass: float = 800.0
    count: int = 15
    mass_budget: float | None = None

    def __post_init__(self):
        if isinstance(self.positions, (str, bytes)) or not hasattr(self.positions, "__len__"):
            raise ValueError(f"DesignSpace.positions must be a sequence of floor positions [m], got {self.positions!r}")
        pos = tuple(chk.finite(f"DesignSpace.positions[{i}]", y) for i, y in enumerate(self.positions))
        if not pos:
            raise ValueError("DesignSpace.positions must hold at least one position [m], got an empty sequence")
        for i in range(1, len(pos)):
            if not pos[i] > pos[i - 1]:
                raise ValueError(f"DesignSpace.positions must be strictly increasing, got positions[{i - 1}] = "
                                 f"{pos[i - 1]!r} m and positions[{i}] = {pos[i]!r} m")
        chk.set_fields(self, positions=pos, rows=chk.integer("DesignSpace.rows", self.rows, 1, len(pos)))
        lo = chk.positive("DesignSpace.spacing_min", self.spacing_min, "m")
        hi = chk.finite("DesignSpace.spacing_max", self.spacing_max)
        if not hi >= lo:
            raise ValueError(f"DesignSpace.spacing_max must be >= DesignSpace.spacing_min = {lo!r} m, got {hi!r}")
        step = chk.positive("DesignSpace.spacing_step", self.spacing_step, "m")
        n = (hi - lo) / step
        if abs(n - round(n)) > 1e-9 * max(1.0, n):
            raise ValueError(f"DesignSpace.spacing_step must divide spacing_max - spacing_min = {hi - lo!r} m into "
                             f"whole steps, got {step!r}")
        chk.set_fields(self, spacing_min=lo, spacing_max=hi, spacing_step=step)
        f_lo = chk.positive("DesignSpace.f_min", self.f_min, "Hz")
        f_hi = chk.finite("DesignSpace.f_max", self.f_max)
        if not f_hi > f_lo:
            raise ValueError(f"DesignSpace.f_max must be > DesignSpace.f_min = {f_lo!r} Hz, got {f_hi!r}")
        chk.set_fields(self, f_min=f_lo, f_max=f_hi)
        n_c = chk.integer("DesignSpace.n_damping", self.n_damping, 1, 100000)
        c_lo = chk.positive("DesignSpace.c_min", self.c_min, "N s/m")
        c_hi = chk.finite("DesignSpace.c_max", self.c_max)
        if n_c > 1 and not c_hi > c_lo:
            raise ValueError(f"DesignSpace.c_max must be > DesignSpace.c_min = {c_lo!r} N s/m when n_damping > 1, "
                             f"got {c_hi!r}")
        if not c_hi >= c_lo:
            raise ValueError(f"DesignSpace.c_max must be >= DesignSpace.c_min = {c_lo!r} N s/m, got {c_hi!r}")
        chk.set_fields(self, n_damping=n_c, c_min=c_lo, c_max=c_hi,
                       mass=chk.positive("DesignSpace.mass", self.mass, "kg"),
                       count=chk.integer("DesignSpace.count", self.count, 1, 1000))
        if self.mass_budget is not None:
            chk.set_fields(self, mass_budget=chk.positive("DesignSpace.mass_budget", self.mass_budget, "kg"))

    @property
    def spacings(self) -> np.ndarray:
        """Candidate spacings l_d [m], spacing_min to spacing_max in steps of spacing_step, shape (n,)."""
        n = int(round((self.spacing_max - self.spacing_min) / self.spacing_step)) + 1
        return self.spacing_min + self.spacing_step * np.arange(n)

    @property
    def dampings(self) -> np.ndarray:
        """Candidate dampings c_d [N s/m], ``linspace(c_min, c_max, n_damping)``."""
        return np.linspace(self.c_min, self.c_max, self.n_damping)


@dataclass(frozen=True)
class GASettings:
    """Settings of the genetic algorithm, with MATLAB ``ga`` semantics and defaults as the seed used them.

    Parameters
    ----------
    population : int
        Individuals per generation, in [2, 100000]. MATLAB ``PopulationSize``: 50 for up to 5 variables (the
        seed's problem has 4: y_d, l_d, f_d, c_d).
    generations : int
        Generations after the initial one, in [0, 1000000] (the termination rule). 150 = 3 × MATLAB's default of
        50, as seed 003 §4.1 states ("triple that of the default value proposed by the algorithm").
    elite : int
        Best individuals copied unchanged into the next generation, in [0, population − 1]. MATLAB
        ``EliteCount`` = ceil(0.05 · population) = 3 for 50.
    crossover_fraction : float
        Fraction of the next generation, elites excluded, made by crossover, the rest by mutation, in [0, 1].
        MATLAB ``CrossoverFraction`` = 0.8.
    mutation_rate : float or None
        Probability that one variable of a mutated child changes, in [0, 1]; None: 1 / (number of variables).
    tournament : int
        Tournament size of parent selection, in [1, population] (1 = random selection). MATLAB's default is
        stochastic uniform selection; the seed chose selection "more random than driven", and a tournament of 2
        is the weakest selection pressure above random.
    seed : int
        Seed of the GA's one random generator, ≥ 0: one seed, one design, serial or parallel.
    """

    population: int = 50
    generations: int = 150
    elite: int = 3
    crossover_fraction: float = 0.8
    mutation_rate: float | None = None
    tournament: int = 2
    seed: int = 1

    def __post_init__(self):
        pop = chk.integer("GASettings.population", self.population, 2, 100000)
        chk.set_fields(
            self, population=pop,
            generations=chk.integer("GASettings.generations", self.generations, 0, 1000000),
            elite=chk.integer("GASettings.elite", self.elite, 0, pop - 1),
            crossover_fraction=chk.in_range("GASettings.crossover_fraction", self.crossover_fraction, 0.0, 1.0),
            tournament=chk.integer("GASettings.tournament", self.tournament, 1, pop),
            seed=check_nonnegative_int("GASettings.seed", self.seed),
        )
        if self.mutation_rate is not None:
            chk.set_fields(self, mutation_rate=chk.in_range("GASettings.mutation_rate", self.mutation_rate, 0.0, 1.0))


@dataclass(frozen=True)
class Case:
    """One design case: model, train, run, unevenness, strip, design space and GA (issue 11, item 3).

    Parameters
    ----------
    name : str
        Case name used in file names and titles: 1-64 letters, digits, '_' or '-'.
    model : DoubleDeckTunnel
        Track-floor-tunnel-soil model (seed 003 Tables 1-5 for the presets).
    train : Train
        The train; all its cars equal (a case file describes one vehicle and the number of cars). Seed: two cars
        of Table 6, 7 m between bogies of consecutive cars.
    speed : float
        Train speed v [m/s], > 0 and below the soil's shear-wave speed (seed: 20 or 25 m/s).
    grid_n : int
        Samples N of the moving-frame grid, even, in [64, 16384], and a length the profile synthesis keeps periodic
        (``scipy.fft.next_fast_len(N, real=True) == N``: 2^a 3^b 5^c, e.g. 512, 1000, 2048). Seed: 2048.
    grid_dt : float
        Time step Δt [s], > 0. Seed: 1/240 s.
    f_max : float
        Highest fixed-frame frequency of interest [Hz], in (0, 1/(2Δt)] (the grid's Nyquist). Seed: 80 Hz.
    track_class : int
        FRA class of the rail unevenness, 1-6 (6 the smoothest). Seed: 3.
    profile_seed : int
        Seed of the random rail profiles, ≥ 0 (used by ``excitation="realisation"``).
    excitation : {"expected", "realisation"}
        Design on the expected energy over profiles (seed-free, the default) or on one profile realisation
        (the seed's method).
    strip : StripSpec
    design : DesignSpace
    ga : GASettings
    concrete_loss_factor : float or None
        If given, in [0, 1): the structural loss factor of the lining and the floor; it replaces
        ``model.tunnel.loss_factor`` and ``model.floor.loss_factor`` on construction (the seed gives none;
        docs/design.md §6 on the window). None leaves the model's own values.
    tol : float
        Truncation tolerance of the moving-frame Green's functions, in (0, 0.1].
    ground : GroundSpec or None
        The model placed in a layered half-space (section [ground]), for the pass-by at the surface; None: the
        full-space model only.
    assessment : AssessmentSpec or None
        Where the vibration is judged and against what (section [assessment]: ground receivers, metrics and
        limits; :mod:`optim.assessment`); needs ``ground``, and every receiver outside the lining. None: none.

    Notes
    -----
    Cross-checks: the train fits the moving-frame window (:meth:`MovingFrameGrid.check_train_fits`), the strip
    lies in the soil (radius ≥ the tunnel's mid-surface radius), every design position is on the floor
    (|y| < width/2), the absorber band lies below ``f_max`` and holds at least one grid frequency k Δf,
    Δf = 1/(N Δt).
    """

    name: str
    model: DoubleDeckTunnel
    train: Train
    speed: float
    grid_n: int = 2048
    grid_dt: float = 1.0 / 240.0
    f_max: float = 80.0
    track_class: int = 3
    profile_seed: int = 1
    excitation: str = "expected"
    strip: StripSpec = field(default_factory=StripSpec)
    design: DesignSpace = field(default_factory=DesignSpace)
    ga: GASettings = field(default_factory=GASettings)
    concrete_loss_factor: float | None = None
    tol: float = 1e-4
    ground: GroundSpec | None = None
    assessment: AssessmentSpec | None = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not re.fullmatch(r"[A-Za-z0-9_-]{1,64}", self.name):
            raise ValueError(f"Case.name must be 1-64 letters, digits, '_' or '-', got {self.name!r}")
        for f, cls in (("model", DoubleDeckTunnel), ("train", Train), ("strip", StripSpec),
                       ("design", DesignSpace), ("ga", GASettings)):
            if not isinstance(getattr(self, f), cls):
                raise ValueError(f"Case.{f} must be a {cls.__name__}, got {type(getattr(self, f)).__name__}")
        if any(car != self.train.cars[0] for car in self.train.cars):
            raise ValueError("Case.train must have equal cars (a case file describes one vehicle and the number "
                             f"of cars), got {len(set(self.train.cars))} different vehicles")
        self._check_run()
        self._check_loss_factor()
        self._check_parts()

    def _check_run(self) -> None:
        cs = self.model.soil.s_speed
        v = chk.positive("Case.speed", self.speed, "m/s")
        if not v < cs:
            raise ValueError(f"Case.speed must be below the soil's shear-wave speed {cs:.4g} m/s (Soil.young, "
                             f"Soil.poisson, Soil.density), got {v!r}")
        n = chk.integer("Case.grid_n", self.grid_n, 64, GRID_N_MAX)
        if n % 2 or scipy.fft.next_fast_len(n, real=True) != n:
            raise ValueError(f"Case.grid_n must be even and of the form 2^a 3^b 5^c (e.g. 512, 1000, 2048; the rail "
                             f"profiles are synthesised periodic on N samples), got {n}")
        dt = chk.positive("Case.grid_dt", self.grid_dt, "s")
        chk.set_fields(self, speed=v, grid_n=n, grid_dt=dt)
        chk.set_fields(self, f_max=chk.in_range("Case.f_max", self.f_max, 0.0, 0.5 / dt, lo_open=True,
                                                unit="Hz (the grid's Nyquist 1/(2 Case.grid_dt))"))
        try:
            self.grid.check_train_fits(self.train.axle_positions)
        except ValueError:
            raise ValueError(f"Case.grid_n: the moving-frame window N dt v = {self.grid.length:.6g} m must exceed the "
                             f"train span {self.train.length:.6g} m (Train.cars, Train.car_gap); increase Case.grid_n "
                             f"or Case.grid_dt, got grid_n = {n}") from None
        chk.set_fields(
            self,
            track_class=chk.integer("Case.track_class", self.track_class, 1, 6),
            profile_seed=check_nonnegative_int("Case.profile_seed", self.profile_seed),
            tol=chk.in_range("Case.tol", self.tol, 0.0, 0.1, lo_open=True),
        )
        chk.one_of("Case.excitation", self.excitation, _EXCITATIONS)

    def _check_loss_factor(self) -> None:
        if self.concrete_loss_factor is None:
            return
        eta = chk.in_range("Case.concrete_loss_factor", self.concrete_loss_factor, 0.0, 1.0, hi_open=True)
        m = self.model
        model = replace(m, tunnel=replace(m.tunnel, loss_factor=eta), floor=replace(m.floor, loss_factor=eta))
        chk.set_fields(self, concrete_loss_factor=eta, model=model)

    def _check_parts(self) -> None:
        self.model.pip  # noqa: B018  (PipTunnel validates DoubleDeckTunnel.ring_tol, which DoubleDeckTunnel does not)
        a = self.model.radius
        if not self.strip.radius >= a:
            raise ValueError(f"StripSpec.radius must be >= the tunnel's mid-surface radius {a:.6g} m (Tunnel."
                             f"inner_radius + Tunnel.thickness/2; the strip lies in the soil), got {self.strip.radius!r}")
        half = 0.5 * self.model.floor.width
        for i, y in enumerate(self.design.positions):
            if not abs(y) < half:
                raise ValueError(f"DesignSpace.positions[{i}] = {y!r} m is off the floor: |y| must be < Floor.width/2 "
                                 f"= {half!r} m")
        if self.ground is not None:
            if not isinstance(self.ground, GroundSpec):
                raise ValueError(f"Case.ground must be a GroundSpec or None, got {type(self.ground).__name__}")
            self.ground.tunnel(self.model)  # the lining inside one layer, the case's soil around it
        if self.assessment is not None:
            self._check_assessment()
        d = self.design
        if d.f_max > self.f_max:
            raise ValueError(f"DesignSpace.f_max must be <= Case.f_max = {self.f_max!r} Hz (the absorbers must be "
                             f"tuned inside the computed band), got {d.f_max!r}")
        df = 1.0 / (self.grid_n * self.grid_dt)
        if math.ceil(d.f_min / df - 1e-9) * df > d.f_max * (1.0 + 1e-12):
            raise ValueError(f"DesignSpace.f_min, DesignSpace.f_max: the band [{d.f_min!r}, {d.f_max!r}] Hz holds none "
                             f"of the grid's frequencies k/(Case.grid_n Case.grid_dt) = k {df:.6g} Hz; widen it")

    def _check_assessment(self) -> None:
        a = self.assessment
        if not isinstance(a, AssessmentSpec):
            raise ValueError(f"Case.assessment must be an AssessmentSpec or None, got {type(a).__name__}")
        if self.ground is None:
            raise ValueError("Case.assessment needs Case.ground: the assessment receivers are ground receivers "
                             "('ground', y, z) of the pass-by in a ground; add a [ground] section (or start from "
                             "base = \"H25G\", ...), got no ground")
        d, r_out = self.ground.axis_depth, self.model.tunnel.outer_radius
        for name, y, z in a.receivers():
            r = math.hypot(y, z - d)
            if not r > r_out:
                raise ValueError(f"AssessmentSpec.points: receiver {name!r} at y = {y:g} m, z = {z:g} m is {r:.4g} m "
                                 f"from the tunnel axis (depth {d:g} m), inside the lining (outer radius "
                                 f"{r_out:g} m); move it into the soil")

    # ---- derived --------------------------------------------------------------------------------------
    @property
    def grid(self) -> MovingFrameGrid:
        """The pass-by grid ``MovingFrameGrid(grid_n, grid_dt, speed)``."""
        return MovingFrameGrid(self.grid_n, self.grid_dt, self.speed)

    def ground_tunnel(self):
        """The :class:`pip_tunnel.ground.TunnelInGround` of the case's model in its ground, or None."""
        return None if self.ground is None else self.ground.tunnel(self.model)

    def with_(self, **changes) -> "Case":
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    @classmethod
    def preset(cls, name: str = "H25", *, quick: bool = False) -> "Case":
        """A case of seed 003 §5.4: "H20", "H25", "S20", "S25" (hard or soft soil of Table 1, 20 or 25 m/s), or
        with the suffix "G" (H25G, ...) the same case in a homogeneous half-space of its soil, axis at 20 m.

        The seed tunnel, floor and track (Tables 2-5), its two-car train (Table 6, §5.1), FRA class 3, the
        strip of §5.2 and the design space of §4.1, the grid N = 2048, Δt = 1/240 s, 80 Hz.

        ``quick=True``: a coarse case for tests and smoke runs: N = 512, Δt = 1/80 s (window T = 6.4 s),
        f_max = 35 Hz (the floor modes near 30 Hz stay in), 11 strip receivers, absorber band 20-35 Hz,
        positions every 1.0 m (every other of the seed's 20), 32 damping values, a GA of 16 × 12 generations
        (1 elite = ceil(0.05 · 16)).
        """
        if name not in PRESETS:
            near = _nearest(str(name), PRESETS)
            hint = f" (did you mean {near!r}?)" if near else ""
            raise CaseError(f"preset must be one of {', '.join(PRESETS)}, got {name!r}{hint}", key="base")
        if not isinstance(quick, bool):
            raise ValueError(f"Case.preset quick must be True or False, got {quick!r}")
        base = name[:-len(GROUND_SUFFIX)] if name.endswith(GROUND_SUFFIX) else name
        common = dict(name=name, model=seed_case(base), train=Train.preset("seed003"), speed=seed_case_speed(base))
        if base != name:
            common["ground"] = GroundSpec()  # the seed's soil as a half-space, axis at 20 m
        if not quick:
            return cls(**common)
        return cls(**common, grid_n=512, grid_dt=1.0 / 80.0, f_max=35.0, strip=StripSpec(n_receivers=11),
                   design=DesignSpace(positions=SEED_POSITIONS[::2], f_max=35.0, n_damping=32),
                   ga=GASettings(population=16, generations=12, elite=1))
