"""The schema of TOML case files: every table, key, unit, allowed range and preset value (:data:`TABLES`).

Read and written by :mod:`optim.cases.toml_io`; ``tunnelvib case --example`` prints it as a commented file.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Callable

from optim.cases.spec import degrees_exact

__all__ = ["TABLES"]


@dataclass(frozen=True)
class _Key:
    """One key of a case file: its name, the argument it fills, its kind and its documentation."""

    name: str
    arg: str                      # argument of the table's builder (a dataclass field)
    kind: str                     # "float", "int", "str", "floats", "deg"
    doc: str                      # meaning [unit], allowed range (for the template)
    seed: str                     # the seed's value and where it comes from
    get: Callable                 # Case -> value in file units (None: absent, the key is left out)
    required: bool = False        # required when there is no base preset
    choices: tuple = ()
    token: str = ""               # "Class.field" naming it in the dataclasses' messages
    hi: int | None = None         # upper bound checked here (where no dataclass bounds it)
    example: Any = None           # shown, commented out, for an absent optional key


@dataclass(frozen=True)
class _Table:
    path: str
    title: str
    keys: tuple
    required: bool = False


def _m(c):
    return c.model


def _veh(c):
    return c.train.cars[0]


def _keys(cls: str, *specs) -> tuple:
    out = []
    for s in specs:
        name, arg, kind, doc, seed, get = s[:6]
        kw = dict(s[6]) if len(s) > 6 else {}
        out.append(_Key(name, arg, kind, doc, seed, get, token=kw.pop("token", f"{cls}.{arg}"), **kw))
    return tuple(out)


_R = {"required": True}
_E_DOC = "Young's modulus E [Pa], > 0"
_NU_DOC = "Poisson's ratio [-], in (-1, 0.5)"
_RHO_DOC = "density [kg/m^3], > 0"
_ETA_DOC = "structural loss factor eta [-], in [0, 1): E* = E (1 + i eta sgn omega)"

TABLES = (
    _Table("soil", "seed 003 Table 1 (values below: hard soil)", _keys(
        "Soil",
        ("young_modulus_Pa", "young", "float", _E_DOC, "hard 550e6, soft 15e6", lambda c: _m(c).soil.young, _R),
        ("poisson_ratio", "poisson", "float", _NU_DOC, "hard 0.3, soft 0.49", lambda c: _m(c).soil.poisson, _R),
        ("density_kg_per_m3", "density", "float", _RHO_DOC, "hard 2000, soft 1600", lambda c: _m(c).soil.density, _R),
        ("damping_ratio_p", "damping_p", "float", "P-wave damping ratio xi_p [-], in [0, 0.5) (loss factor 2 xi_p)",
         "hard 0.03, soft 0.05", lambda c: _m(c).soil.damping_p, _R),
        ("damping_ratio_s", "damping_s", "float", "S-wave damping ratio xi_s [-], in [0, 0.5) (loss factor 2 xi_s)",
         "hard 0.03, soft 0.05", lambda c: _m(c).soil.damping_s, _R)), required=True),
    _Table("tunnel", "the lining, a thin shell with the soil attached at its mid-surface: seed 003 Table 2", _keys(
        "Tunnel",
        ("young_modulus_Pa", "young", "float", _E_DOC, "50e9", lambda c: _m(c).tunnel.young, _R),
        ("poisson_ratio", "poisson", "float", _NU_DOC, "0.175", lambda c: _m(c).tunnel.poisson, _R),
        ("density_kg_per_m3", "density", "float", _RHO_DOC, "3000", lambda c: _m(c).tunnel.density, _R),
        ("thickness_m", "thickness", "float", "wall thickness [m], in (0, inner_radius_m)", "0.4",
         lambda c: _m(c).tunnel.thickness, _R),
        ("inner_radius_m", "inner_radius", "float", "interior radius [m], > 0", "5.65",
         lambda c: _m(c).tunnel.inner_radius, _R),
        ("loss_factor", "loss_factor", "float", _ETA_DOC + "; default 0", "none given (0)",
         lambda c: _m(c).tunnel.loss_factor)), required=True),
    _Table("floor", "the interior floor, a strip plate between two junction lines: seed 003 Table 3", _keys(
        "Floor",
        ("young_modulus_Pa", "young", "float", _E_DOC, "30e9", lambda c: _m(c).floor.young, _R),
        ("poisson_ratio", "poisson", "float", _NU_DOC, "0.175", lambda c: _m(c).floor.poisson, _R),
        ("density_kg_per_m3", "density", "float", _RHO_DOC, "3000", lambda c: _m(c).floor.density, _R),
        ("thickness_m", "thickness", "float", "plate thickness [m], in (0, width_m)", "0.5",
         lambda c: _m(c).floor.thickness, _R),
        ("width_m", "width", "float", "width between the junction lines [m], > 0 and < 2 x the shell's mid-surface "
         "radius", "10.9", lambda c: _m(c).floor.width, _R),
        ("loss_factor", "loss_factor", "float", _ETA_DOC + "; default 0", "none given (0)",
         lambda c: _m(c).floor.loss_factor),
        ("depth_m", "depth", "float", "mid-plane depth below the tunnel axis [m], inside the shell; omitted: the "
         "edges on the shell mid-surface", "omitted (2.126 m)", lambda c: _m(c).floor.depth,
         {"example": 2.126}),
        ("junction", "junction", "str", "floor-shell junction, \"rigid\" or \"pinned\"; default rigid",
         "not stated (rigid: docs/design.md §3)", lambda c: _m(c).floor.junction, {"choices": ("rigid", "pinned")})),
        required=True),
    _Table("track", "two rails on continuous fasteners, centred on the floor (docs/design.md §3)", _keys(
        "Track",
        ("gauge_m", "gauge", "float", "distance between the rails [m], > 0, both rails on the floor", "1.5",
         lambda c: _m(c).track.gauge, _R),
        ("centre_m", "centre", "float", "floor abscissa y of the track centre line [m]; default 0 (floor centre)",
         "0", lambda c: _m(c).track.centre)), required=True),
    _Table("track.rail", "Euler-Bernoulli rail: seed 003 Table 4", _keys(
        "Rail",
        ("young_modulus_Pa", "young", "float", _E_DOC, "207e9", lambda c: _m(c).track.rail.young, _R),
        ("density_kg_per_m3", "density", "float", _RHO_DOC, "7850", lambda c: _m(c).track.rail.density, _R),
        ("area_m2", "area", "float", "cross-section area [m^2], > 0", "6.93e-3", lambda c: _m(c).track.rail.area, _R),
        ("second_moment_m4", "inertia", "float", "second moment of area about the horizontal axis [m^4], > 0",
         "23.5e-6", lambda c: _m(c).track.rail.inertia, _R)), required=True),
    _Table("track.fastener", "continuous fastener layer under each rail, per metre of rail: seed 003 Table 5", _keys(
        "Fastener",
        ("stiffness_N_per_m2", "stiffness", "float", "stiffness k_f [N/m^2], > 0", "20e6",
         lambda c: _m(c).track.fastener.stiffness, _R),
        ("damping_Ns_per_m2", "damping", "float", "viscous damping c_f [N s/m^2], >= 0", "10e3",
         lambda c: _m(c).track.fastener.damping, _R)), required=True),
    _Table("train", "equal cars, each a Lei & Noda half vehicle on each rail (half masses): seed 003 Table 6, §5.1",
           _keys(
        "Vehicle",
        ("cars", "cars", "int", "number of cars, in [1, 100]", "2 (8 axles)", lambda c: len(c.train.cars),
         {"required": True, "token": "Train.cars", "hi": 100}),
        ("car_gap_m", "car_gap", "float", "trailing bogie centre of a car to the leading bogie centre of the next "
         "[m], > half the sum of adjacent wheelbases", "7", lambda c: c.train.car_gap,
         {"required": True, "token": "Train.car_gap"}),
        ("wheel_mass_kg", "wheel_mass", "float", "wheel plus half axle [kg], > 0", "950", lambda c: _veh(c).wheel_mass, _R),
        ("bogie_mass_kg", "bogie_mass", "float", "half bogie [kg], > 0", "4700", lambda c: _veh(c).bogie_mass, _R),
        ("bogie_pitch_inertia_kg_m2", "bogie_inertia", "float", "pitch inertia of a half bogie [kg m^2], > 0", "1300",
         lambda c: _veh(c).bogie_inertia, _R),
        ("body_mass_kg", "body_mass", "float", "half car body [kg], > 0", "22500", lambda c: _veh(c).body_mass, _R),
        ("body_pitch_inertia_kg_m2", "body_inertia", "float", "pitch inertia of a half car body [kg m^2], > 0",
         "5.5e5", lambda c: _veh(c).body_inertia, _R),
        ("primary_stiffness_N_per_m", "primary_stiffness", "float", "one primary spring (per wheel) [N/m], >= 0",
         "1.4e6", lambda c: _veh(c).primary_stiffness, _R),
        ("primary_damping_Ns_per_m", "primary_damping", "float", "one primary dashpot (per wheel) [N s/m], >= 0",
         "9e3", lambda c: _veh(c).primary_damping, _R),
        ("secondary_stiffness_N_per_m", "secondary_stiffness", "float", "one secondary spring (per bogie) [N/m], >= 0",
         "6e5", lambda c: _veh(c).secondary_stiffness, _R),
        ("secondary_damping_Ns_per_m", "secondary_damping", "float", "one secondary dashpot (per bogie) [N s/m], >= 0",
         "2.1e4", lambda c: _veh(c).secondary_damping, _R),
        ("contact_stiffness_N_per_m", "contact_stiffness", "float", "linearised Hertz spring of one wheel [N/m], > 0",
         "1e9", lambda c: _veh(c).contact_stiffness, _R),
        ("wheelbase_m", "wheelbase", "float", "axle distance in a bogie [m], > 0", "2.2", lambda c: _veh(c).wheelbase, _R),
        ("bogie_spacing_m", "bogie_spacing", "float", "distance between the bogie centres of a car [m], > wheelbase_m",
         "15", lambda c: _veh(c).bogie_spacing, _R)), required=True),
    _Table("run", "train speed and the moving-frame grid: seed 003 §5.2, §5.4", _keys(
        "Case",
        ("speed_m_per_s", "speed", "float", "train speed [m/s], > 0 and below the soil's shear-wave speed",
         "20 (H20, S20) or 25 (H25, S25)", lambda c: c.speed, _R),
        ("grid_n", "grid_n", "int", "samples N in t, x, k and omega: even, in [64, 16384], 2^a 3^b 5^c (512, 1024, 2048)",
         "2048", lambda c: c.grid_n),
        ("grid_dt_s", "grid_dt", "float", "time step [s], > 0; window T = N dt, frequency step 1/T",
         "1/240 (T = 8.533 s)", lambda c: c.grid_dt),
        ("f_max_Hz", "f_max", "float", "highest fixed-frame frequency of interest [Hz], in (0, 1/(2 grid_dt_s)]",
         "80 (Eq. 32)", lambda c: c.f_max),
        ("greens_tolerance", "tol", "float", "truncation tolerance of the moving-frame Green's functions [-], "
         "in (0, 0.1]", "not stated (1e-4)", lambda c: c.tol),
        ("concrete_loss_factor", "concrete_loss_factor", "float", "if given, in [0, 1): the loss factor of the lining "
         "and the floor (replaces tunnel.loss_factor and floor.loss_factor)", "none given",
         lambda c: c.concrete_loss_factor, {"example": 0.05}),
        ("junction_ring_modes", "n_modes", "int", "ring modes of the floor-shell junction series, in [3, 400]; "
         "omitted: the per-point rule of docs/design.md §3", "not stated (omitted)", lambda c: _m(c).n_modes,
         {"token": "DoubleDeckTunnel.n_modes", "example": 200}),
        ("ring_mode_tolerance", "ring_tol", "float", "tolerance of the soil-receiver ring-mode rule [-], in (0, 0.1]",
         "not stated (1e-6)", lambda c: _m(c).ring_tol, {"token": "PipTunnel.ring_tol"})), required=True),
    _Table("unevenness", "rail unevenness: seed 003 §5.1", _keys(
        "Case",
        ("fra_class", "track_class", "int", "FRA track class, 1-6 (6 the smoothest)", "3", lambda c: c.track_class),
        ("seed", "profile_seed", "int", "seed of the random rail profiles (two uncorrelated rails), >= 0", "not stated",
         lambda c: c.profile_seed),
        ("excitation", "excitation", "str", "design on the \"expected\" energy over profiles (seed-free) or on one "
         "\"realisation\" (the seed's method)", "one realisation", lambda c: c.excitation,
         {"choices": ("expected", "realisation")}))),
    _Table("strip", "the cylindrical strip of the energy flow, seed 003 Eq. 31, Fig. 5, §5.2", _keys(
        "StripSpec",
        ("radius_m", "radius", "float", "strip radius [m], >= the tunnel's mid-surface radius (5.85 m)", "12",
         lambda c: c.strip.radius),
        ("receivers", "n_receivers", "int", "soil receivers on the strip, in [2, 1441] (odd for simpson)",
         "21 (spacing 9 deg)", lambda c: c.strip.n_receivers),
        ("theta_min_deg", "theta_min", "deg", "first receiver angle from the horizontal [deg], in [-180, 180]",
         "0", lambda c: degrees_exact(c.strip.theta_min)),
        ("theta_max_deg", "theta_max", "deg", "last receiver angle [deg], in [-180, 180], > theta_min_deg (90 = "
         "straight up)", "180", lambda c: degrees_exact(c.strip.theta_max)),
        ("length_m", "length", "float", "strip length along the tunnel, dx of Eq. 31 [m], > 0", "1 (per metre)",
         lambda c: c.strip.length),
        ("quadrature", "quadrature", "str", "rule of the theta integral, \"trapezoid\" or \"simpson\"", "not stated",
         lambda c: c.strip.quadrature, {"choices": ("trapezoid", "simpson")}))),
    _Table("design", "design variables and bounds: seed 003 §4.1 items 1-7", _keys(
        "DesignSpace",
        ("rows", "rows", "int", "absorber rows M, in [1, number of positions]", "1 (item 1)", lambda c: c.design.rows),
        ("positions_m", "positions", "floats", "candidate row positions y on the floor [m], increasing, |y| < "
         "width_m/2", "-4.95 + 0.5 i, i = 0..19 (§5.2)", lambda c: list(c.design.positions)),
        ("spacing_min_m", "spacing_min", "float", "smallest absorber spacing l_d [m], > 0", "1 (item 3)",
         lambda c: c.design.spacing_min),
        ("spacing_max_m", "spacing_max", "float", "largest spacing [m], >= spacing_min_m", "8 (item 3)",
         lambda c: c.design.spacing_max),
        ("spacing_step_m", "spacing_step", "float", "spacing step [m], > 0, dividing max - min", "0.5 (item 3)",
         lambda c: c.design.spacing_step),
        ("frequency_min_Hz", "f_min", "float", "lowest absorber frequency f_d [Hz], > 0 (f_d runs over the grid's "
         "fixed-frame frequencies in the band)", "not stated (item 6)", lambda c: c.design.f_min),
        ("frequency_max_Hz", "f_max", "float", "highest absorber frequency [Hz], > frequency_min_Hz, <= run.f_max_Hz",
         "not stated (Table 7: 28.8-31.6)", lambda c: c.design.f_max),
        ("damping_min_Ns_per_m", "c_min", "float", "lowest absorber damping c_d [N s/m], > 0", "5e3 (item 7)",
         lambda c: c.design.c_min),
        ("damping_max_Ns_per_m", "c_max", "float", "highest absorber damping [N s/m], >= damping_min_Ns_per_m",
         "5e5 (item 7)", lambda c: c.design.c_max),
        ("damping_values", "n_damping", "int", "damping values, linearly spaced, in [1, 100000]", "316 (item 7)",
         lambda c: c.design.n_damping),
        ("absorber_mass_kg", "mass", "float", "mass m_d of one absorber [kg], > 0", "800 (item 4)",
         lambda c: c.design.mass),
        ("absorbers_per_row", "count", "int", "absorbers N in a row, in [1, 1000]", "15 (item 5)",
         lambda c: c.design.count),
        ("mass_budget_kg", "mass_budget", "float", "if given, > 0: total absorber mass [kg]; the absorber mass becomes "
         "a design variable", "none (mass fixed)", lambda c: c.design.mass_budget,
         {"example": 12000.0}))),
    _Table("ga", "the genetic algorithm, MATLAB ga semantics: seed 003 §4.1", _keys(
        "GASettings",
        ("population", "population", "int", "individuals per generation, in [2, 100000]",
         "MATLAB default 50 (<= 5 variables)", lambda c: c.ga.population),
        ("generations", "generations", "int", "generations after the first, in [0, 1000000]",
         "150 = 3 x MATLAB's 50", lambda c: c.ga.generations),
        ("elite", "elite", "int", "elites kept unchanged, in [0, population - 1]", "MATLAB ceil(0.05 population) = 3",
         lambda c: c.ga.elite),
        ("crossover_fraction", "crossover_fraction", "float", "fraction of the non-elite children made by crossover, "
         "in [0, 1]", "MATLAB 0.8", lambda c: c.ga.crossover_fraction),
        ("mutation_rate", "mutation_rate", "float", "if given, in [0, 1]: probability that a variable of a mutated "
         "child changes; omitted: 1 / number of variables", "not stated (omitted)", lambda c: c.ga.mutation_rate,
         {"example": 0.25}),
        ("tournament", "tournament", "int", "tournament size of parent selection, in [1, population]",
         "selection 'more random than driven': 2", lambda c: c.ga.tournament),
        ("seed", "seed", "int", "seed of the GA's random generator, >= 0", "not stated", lambda c: c.ga.seed))),
)

_TOP_KEYS = ("name", "base", "quick")
#: [ground]: optim.cases.ground_io; [assessment]: optim.cases.assessment_io
_TOP_TABLES = tuple(t.path for t in TABLES if "." not in t.path) + ("ground", "assessment")
_SUBTABLES = {"track": ("rail", "fastener")}
#: "Class.field" in a dataclass message -> dotted case-file key
_TOKENS = {k.token: f"{t.path}.{k.name}" for t in TABLES for k in t.keys}
_TOKENS.update({"MovingFrameGrid.n": "run.grid_n", "MovingFrameGrid.dt": "run.grid_dt_s",
                "MovingFrameGrid.speed": "run.speed_m_per_s", "DoubleDeckTunnel.track": "track",
                "DoubleDeckTunnel.ring_tol": "run.ring_mode_tolerance", "Case.name": "name", "Case.train": "train",
                "TunnelInGround.axis_depth": "ground.axis_depth_m", "TunnelInGround.model": "ground",
                "GroundSpec.axis_depth": "ground.axis_depth_m", "GroundSpec.halfspace": "ground.halfspace",
                "GroundSpec.layers": "ground.layers", "GroundSpec.surface_receivers": "ground.surface_receivers_y_m",
                "Case.ground": "ground", "Case.assessment": "assessment", "AssessmentSpec.points": "assessment.points"})
_TOKEN_RE = re.compile(r"\b([A-Z][A-Za-z]+\.[a-z_]+)\b")
