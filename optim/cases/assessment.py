"""The optional assessment of a case: where the vibration is judged and against what (section [assessment]).

:class:`AssessmentSpec` holds the ground receivers of the assessment (a façade line at the surface and/or named
points in the ground) and the metrics with their limits: DIN 4150-2:1999 (:class:`DinCriterion`), BS 6472-1:2008
VDV (:class:`VdvCriterion`), the ground-borne noise estimate L_pA and a one-third-octave L_v limit. The metrics
themselves are :mod:`train.assessment`; :mod:`optim.assessment` turns pass-by velocities at these receivers into
the table and figure of a report. The file layout is in :mod:`optim.cases.assessment_io`.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from pip_tunnel import checks as chk
from train.assessment.din4150 import AREAS, CYCLE, RATING_TIME, SOURCES, DinLimits

__all__ = ["AssessmentSpec", "DinCriterion", "VdvCriterion", "METRICS", "MAX_RECEIVERS", "MAX_POSITION",
           "DEFAULT_FACADE", "facade_name", "lv_limits_at"]

#: the metrics of an assessment, as named in a case file (``assessment.metrics``)
METRICS = ("din4150", "vdv", "noise", "velocity_level")
#: at most this many receivers (façade and points together)
MAX_RECEIVERS = 200
#: the largest |y| and depth z of a receiver [m] (as ground.surface_receivers_y_m)
MAX_POSITION = 1000.0
#: the façade line when no receiver is given: y = 0, 2, ..., 38 m at the surface (the seed's surface points)
DEFAULT_FACADE = (0.0, 38.0, 20)
#: the largest value of a DIN 4150-2 reference value A_u, A_o, A_r [-] and of a VDV limit [m/s^1.75]
MAX_KB = 100.0
MAX_VDV = 100.0
#: the range of a level limit: L_pA [dB(A) re 20 uPa] and L_v [dB re 1e-9 m/s]
LEVEL_RANGE = (0.0, 200.0)
#: the range of a one-third-octave band centre of an L_v limit [Hz]
BAND_RANGE = (0.5, 20000.0)
#: the most pass-bys per period a VDV accepts
MAX_VDV_PASSBYS = 100000
_NAME_RE = re.compile(r"[A-Za-z0-9][A-Za-z0-9 _.()/-]{0,63}")


def facade_name(i: int, n: int) -> str:
    """The name of the i-th (0-based) of n façade receivers: ``facade_01`` ... (zero-padded to n's width)."""
    return f"facade_{i + 1:0{max(2, len(str(n)))}d}"


def _seq(value, n: int | None = None) -> bool:
    """A tuple, list or 1-D array (of ``n`` items when given): never a string, a dict or a scalar."""
    ok = isinstance(value, (tuple, list)) or (isinstance(value, np.ndarray) and value.ndim == 1)
    return ok and (n is None or len(value) == n)


def _echo(value) -> str:
    """A value as an error message shows it (clipped: a huge value is not echoed in full)."""
    return chk.clip(repr(value))


def _max_passbys(period: str) -> int:
    """DIN 4150-2: every pass-by occupies at least one 30 s cycle of the rating time T_r (§6.4)."""
    return int(RATING_TIME[period] // CYCLE)


def _triple(name: str, value) -> tuple:
    """(A_u, A_o, A_r), each in (0, MAX_KB], A_u < A_o."""
    if not _seq(value, 3):
        raise ValueError(f"{name} must be (A_u, A_o, A_r), three reference values [-] in (0, {MAX_KB:g}], got "
                         f"{_echo(value)}")
    out = tuple(chk.in_range(f"{name}[{i}] ({sym})", v, 0.0, MAX_KB, lo_open=True)
                for i, (v, sym) in enumerate(zip(value, ("A_u", "A_o", "A_r"))))
    if not out[0] < out[1]:
        raise ValueError(f"{name}: A_u must be < A_o (DIN 4150-2:1999 Table 1), got A_u = {out[0]!r}, A_o = {out[1]!r}")
    return out


@dataclass(frozen=True)
class DinCriterion:
    """DIN 4150-2:1999 (effects on persons in buildings): KB_Fmax, KB_FTr and the §6.2 verdict, by day and at night.

    Parameters
    ----------
    building : str or None
        Building category, a row of Table 1: "industrial", "commercial", "mixed", "residential", "special"
        (hospitals and the like); the reference values are ``DinLimits.table(building, period, source)``.
        None: both ``day`` and ``night`` must be given.
    source : str
        The rail rule of §6.5.3: "underground_rail" (§6.5.3.2, A_o at night at least 0.3; the default, a tunnel),
        "surface_rail", "surface_local_rail" or "general" (Table 1 as printed).
    day, night : (float, float, float) or None
        Explicit reference values (A_u, A_o, A_r) [-] of the period, each in (0, 100], A_u < A_o; they replace
        the table's values of that period. None: the table's.
    n_day : int
        Pass-bys by day (06:00-22:00, T_r = 16 h), in [0, 1920] (each pass-by occupies at least one 30 s cycle).
    n_night : int
        Pass-bys at night (22:00-06:00, T_r = 8 h), in [0, 960].

    Notes
    -----
    The defaults (residential building, underground rail, 200 pass-bys by day and 20 at night) are examples of
    common criteria, not advice for a given site: state the building, its use and the timetable of the line.
    """

    building: str | None = "residential"
    source: str = "underground_rail"
    day: tuple | None = None
    night: tuple | None = None
    n_day: int = 200
    n_night: int = 20

    def __post_init__(self):
        c = type(self).__name__
        if self.building is not None:
            chk.one_of(f"{c}.building", self.building, AREAS)
        chk.one_of(f"{c}.source", self.source, SOURCES)
        for p in ("day", "night"):
            if getattr(self, p) is not None:
                chk.set_fields(self, **{p: _triple(f"{c}.{p}", getattr(self, p))})
            elif self.building is None:
                raise ValueError(f"{c}.{p} must be given (A_u, A_o, A_r) when {c}.building is None (no Table 1 row "
                                 f"to take them from), got None")
        chk.set_fields(self, n_day=chk.integer(f"{c}.n_day", self.n_day, 0, _max_passbys("day")),
                       n_night=chk.integer(f"{c}.n_night", self.n_night, 0, _max_passbys("night")))

    def limits(self, period: str) -> DinLimits:
        """The :class:`train.assessment.DinLimits` of ``period`` ("day" or "night")."""
        chk.one_of("period", period, tuple(RATING_TIME))
        own = getattr(self, period)
        if own is None:
            return DinLimits.table(self.building, period, self.source)
        return DinLimits(*own, period=period, label=f"DIN 4150-2:1999, given A_u, A_o, A_r ({period})")

    def passbys(self, period: str) -> int:
        """Pass-bys in ``period``."""
        chk.one_of("period", period, tuple(RATING_TIME))
        return self.n_day if period == "day" else self.n_night


@dataclass(frozen=True)
class VdvCriterion:
    """BS 6472-1:2008: the vibration dose value (W_b, vertical) of N pass-bys by day and at night, with limits.

    Parameters
    ----------
    limit_day, limit_night : float
        VDV limits [m/s^1.75], in (0, 100]; default 0.4 by day (07:00-23:00) and 0.2 at night (23:00-07:00), the
        upper ends of "low probability of adverse comment" for residential buildings in BS 6472-1:2008 Table 1:
        examples of common criteria, not advice for a given site.
    n_day, n_night : int
        Pass-bys in the period, in [0, 100000]; default 200 and 20 (examples: give the line's timetable).
    """

    limit_day: float = 0.4
    limit_night: float = 0.2
    n_day: int = 200
    n_night: int = 20

    def __post_init__(self):
        c = type(self).__name__
        chk.set_fields(
            self,
            limit_day=chk.in_range(f"{c}.limit_day", self.limit_day, 0.0, MAX_VDV, lo_open=True, unit="m/s^1.75"),
            limit_night=chk.in_range(f"{c}.limit_night", self.limit_night, 0.0, MAX_VDV, lo_open=True,
                                     unit="m/s^1.75"),
            n_day=chk.integer(f"{c}.n_day", self.n_day, 0, MAX_VDV_PASSBYS),
            n_night=chk.integer(f"{c}.n_night", self.n_night, 0, MAX_VDV_PASSBYS),
        )

    def limit(self, period: str) -> float:
        """The VDV limit of ``period`` [m/s^1.75]."""
        chk.one_of("period", period, ("day", "night"))
        return self.limit_day if period == "day" else self.limit_night

    def passbys(self, period: str) -> int:
        """Pass-bys in ``period``."""
        chk.one_of("period", period, ("day", "night"))
        return self.n_day if period == "day" else self.n_night


def _lv_limit(name: str, value):
    """A level for every band (float), or ((centre [Hz], level [dB]), ...) with increasing centres."""
    lo, hi = LEVEL_RANGE
    if value is None:
        return None
    if not _seq(value):
        return chk.in_range(name, value, lo, hi, unit="dB re 1e-9 m/s")
    pairs = tuple(value)
    if not pairs:
        raise ValueError(f"{name} must be a level [dB re 1e-9 m/s] or 1 or more (centre [Hz], level [dB]) pairs, "
                         "got an empty sequence")
    out = []
    for i, p in enumerate(pairs):
        if not _seq(p, 2):
            raise ValueError(f"{name}[{i}] must be a pair (band centre [Hz], level [dB re 1e-9 m/s]), got {_echo(p)}")
        f = chk.in_range(f"{name}[{i}] band centre", p[0], *BAND_RANGE, unit="Hz")
        level = chk.in_range(f"{name}[{i}] level", p[1], lo, hi, unit="dB re 1e-9 m/s")
        if out and not f > out[-1][0] * 2.0 ** (1.0 / 6.0):
            raise ValueError(f"{name}[{i}] band centre must exceed the previous one ({out[-1][0]!r} Hz) by more than "
                             f"a sixth of an octave (one limit per one-third-octave band, increasing), got {f!r}")
        out.append((f, level))
    return tuple(out)


@dataclass(frozen=True)
class AssessmentSpec:
    """Where a case's vibration is judged and against what: ground receivers and limits (section [assessment]).

    Parameters
    ----------
    facade : (float, float, int) or None
        A façade line at the surface (z = 0): (y_min [m], y_max [m], n), n receivers evenly spaced from y_min to
        y_max, |y| ≤ 1000 m, y_min ≤ y_max (< when n ≥ 2), 1 ≤ n ≤ 200; named ``facade_01``, ... None: no façade.
        When neither ``facade`` nor ``points`` is given: (0, 38, 20), y = 0, 2, ..., 38 m.
    points : tuple of (str, float, float)
        Named receivers (name, y [m], z [m]): y across the track, |y| ≤ 1000; z the depth below the surface, in
        [0, 1000] (z = 0 at the surface); names 1-64 letters, digits, spaces or ``_ . ( ) / -``, distinct.
        A case requires every receiver outside the tunnel lining.
    din : DinCriterion or None
        DIN 4150-2:1999 by day and at night (None: not judged). Default: :class:`DinCriterion` (residential).
    vdv : VdvCriterion or None
        BS 6472-1:2008 VDV by day and at night (None, the default: not judged).
    noise_limit : float or None
        Limit of the ground-borne noise estimate L_pA ≈ L_vA − 27 dB [dB(A) re 20 µPa], in [0, 200]; default 35
        dB(A) (None: not judged).
    lv_limit : float, tuple of (float, float), or None
        One-third-octave velocity level limit [dB re 1e-9 m/s], in [0, 200]: one level for every band, or
        ((band centre [Hz], level), ...) with increasing centres in [0.5, 20000] Hz, one per band (a limit applies
        to the band whose centre is within a sixth of an octave of it); None, the default: not judged.

    Notes
    -----
    The receivers are ground receivers ``("ground", y, z)`` of the pass-by in the ground (:attr:`ground_labels`),
    so a case with an assessment needs a ground ([ground]). The velocities judged are free-field ground
    velocities: no coupling loss into a building and no floor amplification. The default limits (DIN 4150-2
    residential, 35 dB(A)) are examples of common criteria, not advice for a given site.
    """

    facade: tuple | None = None
    points: tuple = ()
    din: DinCriterion | None = field(default_factory=DinCriterion)
    vdv: VdvCriterion | None = None
    noise_limit: float | None = 35.0
    lv_limit: float | tuple | None = None

    def __post_init__(self):
        c = type(self).__name__
        if not _seq(self.points):
            raise ValueError(f"{c}.points must be a sequence of (name, y [m], z [m]), got {_echo(self.points)}")
        if self.facade is None and len(self.points) == 0:
            chk.set_fields(self, facade=DEFAULT_FACADE)
        if self.facade is not None:
            chk.set_fields(self, facade=self._check_facade(c, self.facade))
        pts = []
        for i, p in enumerate(self.points):
            if not _seq(p, 3):
                raise ValueError(f"{c}.points[{i}] must be (name, y [m], z [m]), got {_echo(p)}")
            name = p[0]
            if not isinstance(name, str) or not _NAME_RE.fullmatch(name):
                raise ValueError(f"{c}.points[{i}] name must be 1-64 letters, digits, spaces or _ . ( ) / -, "
                                 f"starting with a letter or digit, got {_echo(name)}")
            y = chk.in_range(f"{c}.points[{i}] y", p[1], -MAX_POSITION, MAX_POSITION, unit="m")
            z = chk.in_range(f"{c}.points[{i}] z", p[2], 0.0, MAX_POSITION, unit="m (depth below the surface)")
            pts.append((name, y, z))
        chk.set_fields(self, points=tuple(pts))
        rec = self.receivers()
        if len(rec) > MAX_RECEIVERS:
            raise ValueError(f"{c}.points: at most {MAX_RECEIVERS} receivers with the façade, got {len(rec)}")
        names = [r[0] for r in rec]
        for i, r in enumerate(rec):
            if names.index(r[0]) != i:
                raise ValueError(f"{c}.points: receiver names must be distinct, got {r[0]!r} twice")
            if [s[1:] for s in rec].index(r[1:]) != i:
                other = rec[[s[1:] for s in rec].index(r[1:])][0]
                raise ValueError(f"{c}.points: receivers {other!r} and {r[0]!r} are both at y = {r[1]:g} m, "
                                 f"z = {r[2]:g} m; give distinct positions")
        for f, cls in (("din", DinCriterion), ("vdv", VdvCriterion)):
            v = getattr(self, f)
            if v is not None and not isinstance(v, cls):
                raise ValueError(f"{c}.{f} must be a {cls.__name__} or None, got {type(v).__name__}")
        if self.noise_limit is not None:
            chk.set_fields(self, noise_limit=chk.in_range(f"{c}.noise_limit", self.noise_limit, *LEVEL_RANGE,
                                                          unit="dB(A)"))
        chk.set_fields(self, lv_limit=_lv_limit(f"{c}.lv_limit", self.lv_limit))
        if self.metrics == ():
            raise ValueError(f"{c}: no metric to judge (din, vdv, noise_limit and lv_limit are all None); give at "
                             "least one")

    @staticmethod
    def _check_facade(c: str, facade) -> tuple:
        if not _seq(facade, 3):
            raise ValueError(f"{c}.facade must be (y_min [m], y_max [m], n), got {_echo(facade)}")
        lo = chk.in_range(f"{c}.facade y_min", facade[0], -MAX_POSITION, MAX_POSITION, unit="m")
        hi = chk.in_range(f"{c}.facade y_max", facade[1], -MAX_POSITION, MAX_POSITION, unit="m")
        n = chk.integer(f"{c}.facade n", facade[2], 1, MAX_RECEIVERS)
        if n >= 2 and not hi > lo:
            raise ValueError(f"{c}.facade y_max must be > y_min = {lo!r} m for n = {n} receivers, got {hi!r}")
        if n == 1 and not hi >= lo:
            raise ValueError(f"{c}.facade y_max must be >= y_min = {lo!r} m, got {hi!r}")
        return (lo, hi, n)

    # ---- derived ----------------------------------------------------------------------------------------
    @property
    def metrics(self) -> tuple:
        """The metrics judged, names of :data:`METRICS` in that order."""
        on = {"din4150": self.din is not None, "vdv": self.vdv is not None, "noise": self.noise_limit is not None,
              "velocity_level": self.lv_limit is not None}
        return tuple(m for m in METRICS if on[m])

    def facade_positions(self) -> np.ndarray:
        """y [m] of the façade receivers, shape (n,) (empty without a façade)."""
        if self.facade is None:
            return np.zeros(0)
        lo, hi, n = self.facade
        return np.linspace(lo, hi, n)

    def receivers(self) -> tuple:
        """(name, y [m], z [m]) of every receiver: the façade (z = 0) first, then the points."""
        ys = self.facade_positions()
        return tuple((facade_name(i, ys.size), float(y), 0.0) for i, y in enumerate(ys)) + tuple(self.points)

    @property
    def ground_labels(self) -> tuple:
        """The pass-by labels ``("ground", y, z)`` of :meth:`receivers`, in the same order."""
        return tuple(("ground", y, z) for _, y, z in self.receivers())

    def lv_limits_at(self, centres) -> np.ndarray:
        """The L_v limit [dB re 1e-9 m/s] in each band of ``centres`` [Hz], shape (n_bands,); NaN in a band with no
        limit (a per-band limit applies to the band whose centre is within a sixth of an octave of it)."""
        return lv_limits_at(self.lv_limit, centres)


def lv_limits_at(lv_limit, centres) -> np.ndarray:
    """The L_v limit [dB re 1e-9 m/s] of ``lv_limit`` (as :attr:`AssessmentSpec.lv_limit`, checked) in each band of
    ``centres`` [Hz], shape (n_bands,); NaN where there is no limit (a (centre, level) pair applies to the band
    whose centre is within a sixth of an octave of it)."""
    lim = _lv_limit("lv_limit", lv_limit)
    f = chk.finite_array("centres", centres)
    if f.ndim != 1 or np.any(f <= 0):
        raise ValueError(f"centres must be a 1-D array of band centres > 0 Hz, got shape {f.shape}")
    if lim is None:
        return np.full(f.shape, math.nan)
    if not isinstance(lim, tuple):
        return np.full(f.shape, float(lim))
    out = np.full(f.shape, math.nan)
    for fc, level in lim:
        out[np.abs(np.log2(f / fc)) < 1.0 / 6.0] = level
    return out
