"""The optional [assessment] section of a case file (optim.cases.assessment, .assessment_io; issue 20 item 2):
exact round trips TOML -> Case -> TOML, the defaults, the refusal without [ground], and one error per bad value
naming the dotted key, the value and the allowed range."""
from __future__ import annotations

import copy
import math
import tomllib

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from optim.cases import (
    AssessmentSpec,
    Case,
    CaseError,
    DinCriterion,
    VdvCriterion,
    case_from_dict,
    case_from_toml,
    case_to_dict,
    case_to_toml,
    example_toml,
)

FULL = AssessmentSpec(
    facade=(-10.0, 30.0, 9),
    points=(("school", 25.5, 0.0), ("cellar (B1)", 12.0, 3.5)),
    din=DinCriterion(building="mixed", source="surface_rail", night=(0.12, 0.4, 0.06), n_day=300, n_night=45),
    vdv=VdvCriterion(limit_day=0.3, limit_night=0.15, n_day=280, n_night=30),
    noise_limit=32.5,
    lv_limit=((8.0, 75.0), (10.0, 74.5), (31.5, 70.0)),
)
CASE = Case.preset("H25G", quick=True).with_(assessment=FULL)
BASE = case_to_dict(CASE)


def _with(path: str, value=None, *, delete=False, d=None) -> dict:
    """A deep copy of ``d`` (default the full case) with the dotted key (list indices as numbers) set or deleted."""
    d = copy.deepcopy(BASE if d is None else d)
    parts = path.split(".")
    cur = d
    for p in parts[:-1]:
        cur = cur[int(p)] if isinstance(cur, list) else cur.setdefault(p, {})
    last = int(parts[-1]) if isinstance(cur, list) else parts[-1]
    if delete:
        del cur[last]
    else:
        cur[last] = value
    return d


def test_round_trip_toml_case_toml(tmp_path):
    """TOML -> Case -> TOML is exact: every field of the section (façade, points, DIN with a Table 1 row and an
    explicit night, VDV, noise, per-band L_v) reads back equal, and the written text is a fixed point."""
    text = case_to_toml(CASE)
    path = tmp_path / "case.toml"
    path.write_text(text)
    back = case_from_toml(path)
    assert back == CASE and back.assessment == FULL
    assert case_to_toml(back) == text
    assert case_from_dict(tomllib.loads(case_to_toml(CASE, comments=False))) == CASE
    for spec in (AssessmentSpec(), AssessmentSpec(points=(("p", 40.0, 2.0),), din=None, lv_limit=80.0),
                 AssessmentSpec(din=DinCriterion(building=None, day=(0.2, 3.0, 0.1), night=(0.1, 0.3, 0.05)))):
        c = Case.preset("H25G").with_(assessment=spec)
        assert case_from_dict(tomllib.loads(case_to_toml(c))) == c


def test_defaults():
    """Source: the docstrings of AssessmentSpec and DinCriterion, and DIN 4150-2:1999 Table 1 row 4 (residential:
    day A_u, A_o, A_r = 0.15, 3, 0.07; night 0.1, 0.2, 0.05) with §6.5.3.2 (underground rail: A_o at night at
    least 0.3). An empty [assessment] is AssessmentSpec(): the façade y = 0, 2, ..., 38 m at the surface, DIN
    4150-2 residential and ground-borne noise 35 dB(A)."""
    a = AssessmentSpec()
    assert a.facade == (0.0, 38.0, 20) and a.points == () and a.vdv is None and a.lv_limit is None
    assert a.metrics == ("din4150", "noise") and a.noise_limit == 35.0
    day, night = a.din.limits("day"), a.din.limits("night")
    assert (day.a_u, day.a_o, day.a_r) == (0.15, 3.0, 0.07) and (night.a_u, night.a_o, night.a_r) == (0.1, 0.3, 0.05)
    assert a.receivers()[0] == ("facade_01", 0.0, 0.0) and a.receivers()[-1] == ("facade_20", 38.0, 0.0)
    assert a.ground_labels == tuple(("ground", 2.0 * i, 0.0) for i in range(20))
    assert case_from_dict(_with("assessment", {})).assessment == a
    # points only: no default façade; the façade first, then the points
    b = AssessmentSpec(points=(("x", 5.0, 1.0),))
    assert b.facade is None and b.receivers() == (("x", 5.0, 1.0),) and b.ground_labels == (("ground", 5.0, 1.0),)
    c = AssessmentSpec(facade=(0.0, 0.0, 1), points=(("x", 5.0, 1.0),))
    assert [r[0] for r in c.receivers()] == ["facade_01", "x"]
    # without metrics: the defaults and every metric whose table is given
    d = _with("assessment", {"vdv": {}})
    assert case_from_dict(d).assessment.metrics == ("din4150", "vdv", "noise")
    assert case_from_dict(d).assessment.vdv == VdvCriterion()


def test_assessment_needs_ground():
    """The receivers are ground receivers ("ground", y, z): a case with [assessment] and no [ground] is refused,
    naming [ground]; so is a Case built without a ground."""
    d = case_to_dict(Case.preset("H25"))
    d["assessment"] = {"noise": {"limit_dBA": 30.0}}
    with pytest.raises(CaseError) as exc:
        case_from_dict(d)
    assert exc.value.key == "assessment" and "[ground]" in str(exc.value) and "\n" not in str(exc.value)
    with pytest.raises(ValueError, match=r"Case.assessment needs Case.ground"):
        Case.preset("H25").with_(assessment=AssessmentSpec())
    with pytest.raises(ValueError, match=r"Case.assessment must be an AssessmentSpec"):
        Case.preset("H25G").with_(assessment={"facade": (0, 1, 2)})


def test_template_shows_the_section_commented():
    """`tunnelvib case --example` shows [assessment] commented out, and still reads back to the H25 preset."""
    text = example_toml()
    assert "# [assessment]" in text and "# [assessment.din4150]" in text and "# limit_dBA = 35.0" in text
    assert "\n[assessment]" not in text
    assert case_from_dict(tomllib.loads(text)) == Case.preset("H25")


BAD = [
    ("facade n 0", "assessment.facade.n", 0, "assessment.facade.n", ["[1, 200]", "0"]),
    ("facade n 201", "assessment.facade.n", 201, "assessment.facade.n", ["[1, 200]", "201"]),
    ("facade n float", "assessment.facade.n", 2.5, "assessment.facade.n", ["integer", "2.5"]),
    ("facade far", "assessment.facade.y_min_m", -2000.0, "assessment.facade.y_min_m", ["[-1000.0, 1000.0]", "-2000"]),
    ("facade nan", "assessment.facade.y_max_m", math.nan, "assessment.facade.y_max_m", ["finite", "nan"]),
    ("facade reversed", "assessment.facade.y_max_m", -20.0, "assessment.facade.y_max_m", ["> y_min", "-20.0"]),
    ("facade missing n", "assessment.facade.n", None, "assessment.facade.n", ["missing", "[1, 200]"]),
    ("facade typo", "assessment.facade.y_mn_m", 3, "assessment.facade.y_mn_m", ["unknown key", "did you mean"]),
    ("facade unknown", "assessment.facade.count", 3, "assessment.facade.count", ["unknown key", "valid keys"]),
    ("facade not a table", "assessment.facade", [0, 1, 2], "assessment.facade", ["must be a table"]),
    ("point above ground", "assessment.points.0.z_m", -1.0, "assessment.points[0].z_m", ["[0.0, 1000.0]", "-1.0"]),
    ("point string", "assessment.points.1.y_m", "ten", "assessment.points[1].y_m", ["finite real number", "'ten'"]),
    ("point no name", "assessment.points.0.name", "", "assessment.points[0].name", ["1-64", "''"]),
    ("point missing y", "assessment.points.0.y_m", None, "assessment.points[0].y_m", ["missing", "|y| <= 1000"]),
    ("points repeat", "assessment.points.1.name", "school", "assessment.points", ["distinct", "'school'"]),
    ("point in the lining", "assessment.points", [{"name": "invert", "y_m": 1.0, "z_m": 24.0}], "assessment.points",
     ["'invert'", "inside the lining", "z = 24 m", "outer radius 6.05 m"]),
    ("points not tables", "assessment.points", 3, "assessment.points", ["array of tables"]),
    ("din building", "assessment.din4150.building", "house", "assessment.din4150.building", ["'house'", "residential"]),
    ("din source", "assessment.din4150.source", "tram", "assessment.din4150.source", ["'tram'", "underground_rail"]),
    ("din night count", "assessment.din4150.passbys_night", 961, "assessment.din4150.passbys_night",
     ["[0, 960]", "961"]),
    ("din day count", "assessment.din4150.passbys_day", -1, "assessment.din4150.passbys_day", ["[0, 1920]", "-1"]),
    ("din A_u > A_o", "assessment.din4150.limits_night", [0.5, 0.4, 0.05], "assessment.din4150.limits_night",
     ["A_u must be < A_o", "0.5"]),
    ("din A_u 0", "assessment.din4150.limits_night", [0.0, 0.4, 0.05], "assessment.din4150.limits_night[0]",
     ["(0.0, 100.0]", "A_u", "0.0"]),
    ("din two values", "assessment.din4150.limits_night", [0.1, 0.4], "assessment.din4150.limits_night",
     ["(A_u, A_o, A_r)", "0.4"]),
    ("din typo", "assessment.din4150.pasbys_day", 3, "assessment.din4150.pasbys_day", ["did you mean",
                                                                                      "passbys_day"]),
    ("vdv limit 0", "assessment.vdv.limit_day_m_per_s1_75", 0.0, "assessment.vdv.limit_day_m_per_s1_75",
     ["(0.0, 100.0]", "m/s^1.75", "0.0"]),
    ("vdv count", "assessment.vdv.passbys_night", 1000001, "assessment.vdv.passbys_night", ["[0, 100000]", "1000001"]),
    ("noise high", "assessment.noise.limit_dBA", 250.0, "assessment.noise.limit_dBA", ["[0.0, 200.0]", "250.0"]),
    ("noise inf", "assessment.noise.limit_dBA", math.inf, "assessment.noise.limit_dBA", ["finite", "inf"]),
    ("lv negative", "assessment.velocity_level.limit_dB", -5.0, "assessment.velocity_level.limit_dB",
     ["[0.0, 200.0]", "-5.0"]),
    ("lv same band", "assessment.velocity_level.limit_dB", [[10.0, 70.0], [10.5, 60.0]],
     "assessment.velocity_level.limit_dB[1][0]", ["sixth of an octave", "10.5"]),
    ("lv level", "assessment.velocity_level.limit_dB", [[10.0, 300.0]], "assessment.velocity_level.limit_dB[0][1]",
     ["[0.0, 200.0]", "300.0"]),
    ("lv centre", "assessment.velocity_level.limit_dB", [[0.1, 60.0]], "assessment.velocity_level.limit_dB[0][0]",
     ["[0.5, 20000.0]", "0.1"]),
    ("lv missing", "assessment.velocity_level.limit_dB", None, "assessment.velocity_level.limit_dB", ["missing"]),
    ("metric typo", "assessment.metrics", ["din"], "assessment.metrics[0]", ["did you mean 'din4150'", "'din'"]),
    ("metric unlisted", "assessment.metrics", ["din4150", "noise", "velocity_level"], "assessment.vdv",
     ["not in assessment.metrics"]),
    ("no metric", "assessment.metrics", [], "assessment.metrics", ["at least one"]),
    ("unknown key", "assessment.limits", 3, "assessment.limits", ["unknown key"]),
    ("not a table", "assessment", 3, "assessment", ["must be a table", "3"]),
]


@pytest.mark.parametrize("path, value, key, fragments", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_errors_name_key_value_range(path, value, key, fragments):
    """One CaseError per bad [assessment] value: a single line naming the dotted key, the value received and the
    allowed range (the ranges of the AssessmentSpec docstring)."""
    d = _with(path, value, delete=value is None)
    with pytest.raises(CaseError) as exc:
        case_from_dict(d)
    msg = str(exc.value)
    assert exc.value.key == key, msg
    assert "\n" not in msg and key in msg, msg
    for f in fragments:
        assert f in msg, (f, msg)


def test_error_from_a_file_names_the_file(tmp_path):
    """Read from a file, the error names the file and the key (as every case-file error)."""
    p = tmp_path / "bad.toml"
    p.write_text(case_to_toml(CASE).replace("limit_dBA = 32.5", "limit_dBA = 320.0"))
    with pytest.raises(CaseError) as exc:
        case_from_toml(p)
    assert exc.value.key == "assessment.noise.limit_dBA" and str(exc.value).startswith(str(p))


@pytest.mark.parametrize("kwargs, fragments", [
    (dict(facade=(0.0, 1.0, 0)), ["AssessmentSpec.facade n", "[1, 200]", "0"]),
    (dict(facade=(5.0, 1.0, 3)), ["AssessmentSpec.facade y_max", "> y_min = 5.0", "1.0"]),
    (dict(points=(("a", 1.0, -0.5),)), ["AssessmentSpec.points[0] z", "[0.0, 1000.0]", "-0.5"]),
    (dict(points=(("a", 1.0),)), ["AssessmentSpec.points[0]", "(name, y [m], z [m])"]),
    (dict(noise_limit=math.nan), ["AssessmentSpec.noise_limit", "finite", "nan"]),
    (dict(lv_limit=-1.0), ["AssessmentSpec.lv_limit", "[0.0, 200.0]", "-1.0"]),
    (dict(din=None, noise_limit=None), ["no metric to judge"]),
    (dict(din="residential"), ["AssessmentSpec.din must be a DinCriterion"]),
    (dict(facade=(0.0, 10.0, 150), points=tuple((f"p{i}", 100.0 + i, 0.0) for i in range(51))),
     ["at most 200 receivers", "201"]),
])
def test_dataclass_errors_name_field_value_range(kwargs, fragments):
    """AssessmentSpec itself (built in code) names the field, the value and the range in a ValueError."""
    with pytest.raises(ValueError) as exc:
        AssessmentSpec(**kwargs)
    for f in fragments:
        assert f in str(exc.value), (f, str(exc.value))


@pytest.mark.parametrize("cls, kwargs, fragments", [
    (DinCriterion, dict(building=None), ["DinCriterion.day must be given", "building is None"]),
    (DinCriterion, dict(n_night=961), ["DinCriterion.n_night", "[0, 960]", "961"]),
    (DinCriterion, dict(day=(0.2, 0.1, 0.05)), ["DinCriterion.day: A_u must be < A_o", "0.2"]),
    (VdvCriterion, dict(limit_night=-0.1), ["VdvCriterion.limit_night", "(0.0, 100.0]", "-0.1"]),
    (VdvCriterion, dict(n_day=True), ["VdvCriterion.n_day", "integer", "True"]),
])
def test_criteria_errors(cls, kwargs, fragments):
    """DinCriterion and VdvCriterion name the field, the value and the range."""
    with pytest.raises(ValueError) as exc:
        cls(**kwargs)
    for f in fragments:
        assert f in str(exc.value), (f, str(exc.value))


_SECTION_KEYS = [("", "metrics"), ("facade", "y_min_m"), ("facade", "n"), ("points", None), ("din4150", "building"),
                 ("din4150", "limits_day"), ("din4150", "passbys_night"), ("vdv", "limit_day_m_per_s1_75"),
                 ("noise", "limit_dBA"), ("velocity_level", "limit_dB"), ("", "bogus")]
_scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**12, 10**12), st.floats(allow_nan=True),
                     st.text(max_size=12))
_values = st.recursive(_scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                          st.dictionaries(st.text(max_size=6), inner, max_size=3)),
                       max_leaves=8)


@settings(max_examples=120, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.sampled_from(_SECTION_KEYS), _values), min_size=1, max_size=4))
def test_wild_section_values_give_a_case_or_one_case_error(items):
    """Property (as tests/test_fuzz.py for the other sections): any [assessment] fragment with wild values (wrong
    types, NaN, nesting) gives a Case or one CaseError, never another exception."""
    d = copy.deepcopy(BASE)
    sec = d["assessment"]
    for (sub, key), value in items:
        if key is None:
            sec[sub] = value
        elif sub == "":
            sec[key] = value
        elif isinstance(sec.get(sub), dict):
            sec[sub][key] = value
    try:
        case_from_dict(d)
    except CaseError:
        pass
