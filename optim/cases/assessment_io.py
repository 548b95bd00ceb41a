"""The [assessment] section of a case file: reading, writing and its commented template.

Layout (lengths in m; every sub-table optional)::

    [assessment]
    metrics = ["din4150", "noise"]        # judged: din4150, vdv, noise, velocity_level (default below)

    [assessment.facade]                   # a façade line at the surface, z = 0
    y_min_m = 0.0
    y_max_m = 38.0
    n = 20                                # 1-200 receivers, facade_01 ...

    [[assessment.points]]                 # repeated: named receivers, z the depth below the surface
    name = "school"
    y_m = 25.0
    z_m = 0.0

    [assessment.din4150]                  # DIN 4150-2:1999
    building = "residential"              # Table 1 row; omitted with both limits_* given: none
    source = "underground_rail"           # the rail rule of §6.5.3
    limits_night = [0.1, 0.2, 0.05]       # optional (A_u, A_o, A_r), replaces the table's values
    passbys_day = 200                     # 06-22 h
    passbys_night = 20                    # 22-06 h

    [assessment.vdv]                      # BS 6472-1:2008, W_b
    limit_day_m_per_s1_75 = 0.4
    limit_night_m_per_s1_75 = 0.2
    passbys_day = 200                     # 07-23 h
    passbys_night = 20                    # 23-07 h

    [assessment.noise]                    # L_pA = L_vA - 27 dB (ISO 14837-1 Annex, Kurzweil 1979)
    limit_dBA = 35.0

    [assessment.velocity_level]           # one-third-octave L_v re 1e-9 m/s
    limit_dB = 75.0                       # or [[8.0, 75.0], [10.0, 74.0], ...]: (band centre Hz, level) pairs

Without ``metrics``, the metrics judged are din4150 and noise and every metric whose table is given; with it,
exactly those listed (a table of an unlisted metric is refused). Without a façade and points, the façade
y = 0, 2, ..., 38 m. A case with [assessment] needs [ground]: the receivers are ground receivers. Every error is a
:class:`CaseError` naming the dotted key (e.g. ``assessment.facade.n``), the value and the allowed range.
"""
from __future__ import annotations

import re

from optim.cases.assessment import DEFAULT_FACADE, METRICS, AssessmentSpec, DinCriterion, VdvCriterion
from optim.cases.ground_io import _unknown
from optim.cases.spec import CaseError, _describe, _nearest

__all__ = ["assessment_from_dict", "assessment_to_dict", "assessment_toml_lines", "ASSESSMENT_KEYS"]

#: the keys of [assessment] itself
ASSESSMENT_KEYS = ("metrics", "facade", "points") + METRICS
_FACADE_KEYS = ("y_min_m", "y_max_m", "n")
_POINT_KEYS = ("name", "y_m", "z_m")
_DIN_KEYS = ("building", "source", "limits_day", "limits_night", "passbys_day", "passbys_night")
_VDV_KEYS = ("limit_day_m_per_s1_75", "limit_night_m_per_s1_75", "passbys_day", "passbys_night")
_NOISE_KEYS = ("limit_dBA",)
_LV_KEYS = ("limit_dB",)
_DEFAULT_METRICS = ("din4150", "noise")

#: the dataclasses' field names in their messages -> the dotted case-file keys (first match wins, in this order)
_TOKENS = (
    (r"AssessmentSpec\.points\[(\d+)\] name", r"assessment.points[\1].name"),
    (r"AssessmentSpec\.points\[(\d+)\] y", r"assessment.points[\1].y_m"),
    (r"AssessmentSpec\.points\[(\d+)\] z", r"assessment.points[\1].z_m"),
    (r"AssessmentSpec\.points", "assessment.points"),
    (r"AssessmentSpec\.facade y_min", "assessment.facade.y_min_m"),
    (r"AssessmentSpec\.facade y_max", "assessment.facade.y_max_m"),
    (r"AssessmentSpec\.facade n", "assessment.facade.n"),
    (r"AssessmentSpec\.facade", "assessment.facade"),
    (r"AssessmentSpec\.noise_limit", "assessment.noise.limit_dBA"),
    (r"AssessmentSpec\.lv_limit\[(\d+)\] band centre", r"assessment.velocity_level.limit_dB[\1][0] (band centre)"),
    (r"AssessmentSpec\.lv_limit\[(\d+)\] level", r"assessment.velocity_level.limit_dB[\1][1] (level)"),
    (r"AssessmentSpec\.lv_limit", "assessment.velocity_level.limit_dB"),
    (r"DinCriterion\.(day|night)\[(\d)\]", r"assessment.din4150.limits_\1[\2]"),
    (r"DinCriterion\.(day|night)", r"assessment.din4150.limits_\1"),
    (r"DinCriterion\.building", "assessment.din4150.building"),
    (r"DinCriterion\.source", "assessment.din4150.source"),
    (r"DinCriterion\.n_(day|night)", r"assessment.din4150.passbys_\1"),
    (r"VdvCriterion\.limit_(day|night)", r"assessment.vdv.limit_\1_m_per_s1_75"),
    (r"VdvCriterion\.n_(day|night)", r"assessment.vdv.passbys_\1"),
    (r"AssessmentSpec", "assessment"),
)


def _mapped(exc: ValueError) -> CaseError:
    """A dataclass's ValueError with its field names replaced by the case-file keys (the first one is the key)."""
    msg, first = str(exc), None
    for pattern, repl in _TOKENS:  # the key: the field named first in the message
        m = re.search(pattern, msg)
        if m is not None and (first is None or m.start() < first[0]):
            first = (m.start(), m.expand(repl).split(" ")[0])
    for pattern, repl in _TOKENS:
        msg = re.sub(pattern, repl, msg)
    key = "assessment" if first is None else first[1]
    return CaseError(msg if msg.startswith(key) else f"{key}: {msg}", key=key)


def _table(v, key: str, hint: str) -> dict:
    if not isinstance(v, dict):
        raise CaseError(f"{key} must be a table ({hint}), got {_describe(v)}", key=key)
    return v


def _required(tab: dict, key: str, where: str, doc: str):
    if key not in tab:
        raise CaseError(f"{where}.{key} is missing: {doc}", key=f"{where}.{key}")
    return tab[key]


def _array(v, key: str, what: str) -> list:
    if not isinstance(v, list):
        raise CaseError(f"{key} must be an array of {what}, got {_describe(v)}", key=key)
    return v


def _metrics(d: dict) -> tuple:
    if "metrics" not in d:
        return tuple(m for m in METRICS if m in _DEFAULT_METRICS or m in d)
    key = "assessment.metrics"
    ms = _array(d["metrics"], key, f"metric names ({', '.join(METRICS)})")
    for i, m in enumerate(ms):
        if not isinstance(m, str) or m not in METRICS:
            near = _nearest(m, METRICS) if isinstance(m, str) else None
            hint = f" (did you mean {near!r}?)" if near else ""
            raise CaseError(f"{key}[{i}] must be one of {', '.join(map(repr, METRICS))}, got {_describe(m)}{hint}",
                            key=f"{key}[{i}]")
    if len(set(ms)) != len(ms):
        raise CaseError(f"{key} must name each metric once, got {ms!r}", key=key)
    if not ms:
        raise CaseError(f"{key} must name at least one metric of {', '.join(map(repr, METRICS))}, got []", key=key)
    for m in METRICS:
        if m in d and m not in ms:
            raise CaseError(f"assessment.{m} is given but {m!r} is not in assessment.metrics = {ms!r}: add it there "
                            f"or remove [assessment.{m}]", key=f"assessment.{m}")
    return tuple(m for m in METRICS if m in ms)


def _points(v) -> tuple:
    pts = _array(v, "assessment.points", "tables ([[assessment.points]] sections: name, y_m, z_m)")
    out = []
    for i, p in enumerate(pts):
        where = f"assessment.points[{i}]"
        p = _table(p, where, "name, y_m, z_m")
        _unknown(p, _POINT_KEYS, where)
        out.append((_required(p, "name", where, "the receiver's name, 1-64 letters, digits, spaces or _ . ( ) / -"),
                    _required(p, "y_m", where, "y across the track [m], |y| <= 1000"),
                    _required(p, "z_m", where, "depth below the surface [m], in [0, 1000] (0: at the surface)")))
    return tuple(out)


def _din(tab: dict) -> DinCriterion:
    where = "assessment.din4150"
    _unknown(tab, _DIN_KEYS, where)
    explicit = "limits_day" in tab and "limits_night" in tab
    kw = {"building": tab.get("building", None if explicit else "residential")}
    for f, k in (("source", "source"), ("day", "limits_day"), ("night", "limits_night"), ("n_day", "passbys_day"),
                 ("n_night", "passbys_night")):
        if k in tab:
            v = tab[k]
            if f in ("day", "night"):
                v = tuple(_array(v, f"{where}.{k}", "three reference values [A_u, A_o, A_r]"))
            kw[f] = v
    if kw["building"] is not None and not isinstance(kw["building"], str):
        raise CaseError(f"{where}.building must be a string, got {_describe(kw['building'])}", key=f"{where}.building")
    return DinCriterion(**kw)


def _vdv(tab: dict) -> VdvCriterion:
    _unknown(tab, _VDV_KEYS, "assessment.vdv")
    names = dict(zip(_VDV_KEYS, ("limit_day", "limit_night", "n_day", "n_night")))
    return VdvCriterion(**{names[k]: v for k, v in tab.items()})


def _lv(tab: dict):
    where = "assessment.velocity_level"
    _unknown(tab, _LV_KEYS, where)
    v = _required(tab, "limit_dB", where, "the L_v limit [dB re 1e-9 m/s], one number for every band or an array of "
                                          "[band centre Hz, level dB] pairs")
    if isinstance(v, list):
        return tuple(tuple(p) if isinstance(p, list) else p for p in v)
    if isinstance(v, dict):
        raise CaseError(f"{where}.limit_dB must be a number or an array of [band centre Hz, level dB] pairs, got "
                        f"{_describe(v)}", key=f"{where}.limit_dB")
    return v


def assessment_from_dict(d) -> AssessmentSpec | None:
    """The :class:`AssessmentSpec` of a parsed [assessment] table (None when absent); CaseError naming the key."""
    if d is None:
        return None
    d = _table(d, "assessment", "a section [assessment]")
    _unknown(d, ASSESSMENT_KEYS, "assessment")
    metrics = _metrics(d)
    subs = {m: _table(d.get(m, {}), f"assessment.{m}", f"a section [assessment.{m}]") for m in METRICS}
    facade = None
    if "facade" in d:
        tab = _table(d["facade"], "assessment.facade", "a section [assessment.facade]: y_min_m, y_max_m, n")
        _unknown(tab, _FACADE_KEYS, "assessment.facade")
        facade = tuple(_required(tab, k, "assessment.facade", doc) for k, doc in zip(_FACADE_KEYS, (
            "first receiver y [m], |y| <= 1000", "last receiver y [m], |y| <= 1000, > y_min_m for n >= 2",
            "number of receivers, an integer in [1, 200]")))
    points = _points(d["points"]) if "points" in d else ()
    try:
        din = _din(subs["din4150"]) if "din4150" in metrics else None
        vdv = _vdv(subs["vdv"]) if "vdv" in metrics else None
        noise = None
        if "noise" in metrics:
            _unknown(subs["noise"], _NOISE_KEYS, "assessment.noise")
            noise = subs["noise"].get("limit_dBA", AssessmentSpec.noise_limit)
        lv = _lv(subs["velocity_level"]) if "velocity_level" in metrics else None
        return AssessmentSpec(facade=facade, points=points, din=din, vdv=vdv, noise_limit=noise, lv_limit=lv)
    except CaseError:
        raise
    except ValueError as exc:
        raise _mapped(exc) from None


def assessment_to_dict(a: AssessmentSpec) -> dict:
    """The [assessment] table of ``a`` (``assessment_from_dict(assessment_to_dict(a)) == a``)."""
    out: dict = {"metrics": list(a.metrics)}
    if a.facade is not None:
        out["facade"] = dict(zip(_FACADE_KEYS, a.facade))
    if a.points:
        out["points"] = [dict(zip(_POINT_KEYS, p)) for p in a.points]
    if a.din is not None:
        din: dict = {} if a.din.building is None else {"building": a.din.building}
        din["source"] = a.din.source
        for p in ("day", "night"):
            if getattr(a.din, p) is not None:
                din[f"limits_{p}"] = list(getattr(a.din, p))
        din.update(passbys_day=a.din.n_day, passbys_night=a.din.n_night)
        out["din4150"] = din
    if a.vdv is not None:
        out["vdv"] = dict(zip(_VDV_KEYS, (a.vdv.limit_day, a.vdv.limit_night, a.vdv.n_day, a.vdv.n_night)))
    if a.noise_limit is not None:
        out["noise"] = {"limit_dBA": a.noise_limit}
    if a.lv_limit is not None:
        lv = a.lv_limit
        out["velocity_level"] = {"limit_dB": [list(p) for p in lv] if isinstance(lv, tuple) else lv}
    return out


_DOC = ("optional: where the vibration is judged and against what, for the report table and figure "
        "(optim.assessment). Needs [ground]: the receivers are ground receivers. metrics: the metrics judged, of "
        "\"din4150\" (DIN 4150-2:1999 KB_Fmax, KB_FTr), \"vdv\" (BS 6472-1:2008, W_b), \"noise\" (ground-borne noise "
        "L_pA = L_vA - 27 dB, ISO 14837-1 Annex), \"velocity_level\" (one-third-octave L_v re 1e-9 m/s); omitted: "
        "din4150, noise and any metric whose table is given. [assessment.facade]: y_min_m, y_max_m (|y| <= 1000 m), "
        "n in [1, 200], at the surface; [[assessment.points]]: name, y_m, z_m (depth, in [0, 1000] m); neither: "
        "the facade y = 0, 2, ..., 38 m. [assessment.din4150]: building (industrial, commercial, mixed, "
        "residential, special; Table 1), source (underground_rail, surface_rail, surface_local_rail, general; "
        "§6.5.3), optional limits_day / limits_night = [A_u, A_o, A_r] in (0, 100], passbys_day in [0, 1920], "
        "passbys_night in [0, 960]. [assessment.vdv]: limit_day_m_per_s1_75, limit_night_m_per_s1_75 in (0, 100], "
        "passbys_day, passbys_night in [0, 100000]. [assessment.noise]: limit_dBA in [0, 200]. "
        "[assessment.velocity_level]: limit_dB in [0, 200], one number or [[band centre Hz, level dB], ...]. The "
        "values shown (DIN 4150-2 residential, 35 dB(A), VDV 0.4 / 0.2) are examples of common criteria, not "
        "advice for a given site")

_TEMPLATE = ["# [assessment]", "# metrics = [\"din4150\", \"vdv\", \"noise\"]", "# [assessment.facade]",
             f"# y_min_m = {DEFAULT_FACADE[0]}", f"# y_max_m = {DEFAULT_FACADE[1]}", f"# n = {DEFAULT_FACADE[2]}",
             "# [[assessment.points]]", "# name = \"school\"", "# y_m = 25.0", "# z_m = 0.0",
             "# [assessment.din4150]", "# building = \"residential\"", "# source = \"underground_rail\"",
             "# passbys_day = 200", "# passbys_night = 20", "# [assessment.vdv]", "# limit_day_m_per_s1_75 = 0.4",
             "# limit_night_m_per_s1_75 = 0.2", "# passbys_day = 200", "# passbys_night = 20",
             "# [assessment.noise]", "# limit_dBA = 35.0"]


def assessment_toml_lines(a: AssessmentSpec | None, comments: bool, toml_value, comment) -> list:
    """TOML lines of the [assessment] section (``toml_value``, ``comment``: the formatters of toml_io); for None,
    with ``comments``, the section shown commented out (the template)."""
    lines: list = []
    if a is None:
        if comments:
            lines += ["", "# ---- the assessment (optional; needs [ground])"] + comment(_DOC) + _TEMPLATE
        return lines
    d = assessment_to_dict(a)
    lines.append("")
    if comments:
        lines += ["# ---- the assessment"] + comment(_DOC)
    lines += ["[assessment]", f"metrics = {toml_value(d['metrics'])}"]
    if "facade" in d:
        lines += ["", "[assessment.facade]"] + [f"{k} = {toml_value(v)}" for k, v in d["facade"].items()]
    for p in d.get("points", []):
        lines += ["", "[[assessment.points]]"] + [f"{k} = {toml_value(v)}" for k, v in p.items()]
    for m in METRICS:
        if m in d:
            lines += ["", f"[assessment.{m}]"] + [f"{k} = {toml_value(v)}" for k, v in d[m].items()]
    return lines
