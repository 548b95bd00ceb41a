"""TOML case files: the mapping between a :class:`optim.cases.Case` and its file (stdlib :mod:`tomllib`).

Top-level keys ``name``, ``base`` (start from a preset: H20, H25, S20, S25, then override any key) and ``quick``
(with base: the preset's coarse variant); tables [soil] [tunnel] [floor] [track] [track.rail] [track.fastener]
[train] [run] [unevenness] [strip] [design] [ga] (:data:`TABLES`; ``tunnelvib case --example`` prints them all)
the optional [ground] with [[ground.layers]] and [ground.halfspace] (:mod:`optim.cases.ground_io`) and the optional
[assessment] with its sub-tables (:mod:`optim.cases.assessment_io`; it needs [ground]).
Key names carry the SI unit after the quantity, ``_per_`` for a division (``density_kg_per_m3``,
``damping_Ns_per_m``, ``f_max_Hz``); angles are in degrees (``theta_min_deg``); dimensionless quantities
(``poisson_ratio``, ``damping_ratio_p``, ``loss_factor``) and counts (``grid_n``) have no suffix. An absent
optional value (``floor.depth_m``, ``ga.mutation_rate``, ...) is a left-out key. Every error is a
:class:`optim.cases.CaseError` naming the dotted key, the value and the allowed range (exit status 2 on the
command line); unknown keys name the nearest valid one.
"""
from __future__ import annotations

import math
import numbers
import re
import textwrap
import tomllib
from pathlib import Path

from pip_tunnel.double_deck import DoubleDeckTunnel
from pip_tunnel.double_deck.floor import Floor
from pip_tunnel.materials import Soil, Tunnel
from pip_tunnel.track import Fastener, Rail, Track
from train import Train, Vehicle

from optim.cases.assessment_io import assessment_from_dict, assessment_to_dict, assessment_toml_lines
from optim.cases.ground_io import ground_from_dict, ground_to_dict, ground_toml_lines
from optim.cases.schema import _SUBTABLES, _TOKEN_RE, _TOKENS, _TOP_KEYS, _TOP_TABLES, TABLES, _Key, _Table
from optim.cases.spec import PRESETS, Case, CaseError, DesignSpace, GASettings, StripSpec, _describe, _nearest

__all__ = ["load_case", "case_from_toml", "case_from_dict", "case_to_dict", "case_to_toml", "preset_dict",
           "example_toml", "TABLES"]


# ---- reading ---------------------------------------------------------------------------------------
def _reject_unknown(d: dict, allowed, where: str) -> None:
    for key in d:
        if key in allowed:
            continue
        dotted = f"{where}.{key}" if where else str(key)
        near = _nearest(str(key), allowed)
        if near is not None:
            hint = f"did you mean {(where + '.') if where else ''}{near}?"
        else:
            elsewhere = [f"{t.path}.{k.name}" for t in TABLES for k in t.keys if k.name == key]
            hint = (f"it belongs in [{elsewhere[0].rsplit('.', 1)[0]}]: {elsewhere[0]}" if elsewhere
                    else f"valid keys{' of [' + where + ']' if where else ''}: {', '.join(allowed)}")
        raise CaseError(f"unknown key {dotted} ({hint})", key=dotted)


def _number(key: str, v, integer: bool = False):
    what = "an integer" if integer else "a number"
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        raise CaseError(f"{key} must be {what}, got {_describe(v)}", key=key)
    if integer and not isinstance(v, numbers.Integral):
        raise CaseError(f"{key} must be an integer (no decimal point), got {v!r}", key=key)
    if not integer and not math.isfinite(v):
        raise CaseError(f"{key} must be a finite number, got {v!r}", key=key)
    return int(v) if integer else float(v)


def _value(key: str, spec: _Key, v):
    """The value of one key, type-checked (ranges are the dataclasses' business, except degrees and hi)."""
    if spec.kind == "float":
        return _number(key, v)
    if spec.kind == "int":
        n = _number(key, v, integer=True)
        if spec.hi is not None and not 1 <= n <= spec.hi:
            raise CaseError(f"{key} must be an integer in [1, {spec.hi}], got {n}", key=key)
        return n
    if spec.kind == "deg":
        x = _number(key, v)
        if not -180.0 <= x <= 180.0:
            raise CaseError(f"{key} must be in [-180, 180] deg, got {v!r}", key=key)
        return math.radians(x)
    if spec.kind == "floats":
        if not isinstance(v, (list, tuple)):
            raise CaseError(f"{key} must be an array of numbers [m], got {_describe(v)}", key=key)
        return tuple(_number(f"{key}[{i}]", x) for i, x in enumerate(v))
    if not isinstance(v, str):
        raise CaseError(f"{key} must be a string, one of {', '.join(map(repr, spec.choices))}, got {_describe(v)}",
                        key=key)
    if v not in spec.choices:
        near = _nearest(v, spec.choices)
        hint = f" (did you mean {near!r}?)" if near else ""
        raise CaseError(f"{key} must be one of {', '.join(map(repr, spec.choices))}, got {v!r}{hint}", key=key)
    return v


def _subdict(d: dict, path: str):
    cur = d
    for part in path.split("."):
        if not isinstance(cur, dict) or part not in cur:
            return None
        cur = cur[part]
    return cur


def _read_table(user: dict, merged: dict, table: _Table, has_base: bool) -> dict:
    """Arguments of the table's builder from the merged dict; unknown keys and types checked on ``user``."""
    sub = _subdict(merged, table.path)
    if sub is None:
        if table.required and not has_base:
            raise CaseError(f"section [{table.path}] is missing (required without a base preset; or start the file "
                            f"with base = \"H25\" to take it from a preset)", key=table.path)
        return {}
    if not isinstance(sub, dict):
        raise CaseError(f"{table.path} must be a table (a section [{table.path}]), got {_describe(sub)}",
                        key=table.path)
    own = _subdict(user, table.path) or {}
    _reject_unknown(own, [k.name for k in table.keys] + list(_SUBTABLES.get(table.path, ())), table.path)
    out = {}
    for spec in table.keys:
        key = f"{table.path}.{spec.name}"
        if spec.name in sub:
            out[spec.arg] = _value(key, spec, sub[spec.name])
        elif spec.required and not has_base:
            raise CaseError(f"{key} is missing: {spec.doc} (required without a base preset; seed: {spec.seed})",
                            key=key)
    return out


def _mapped(exc: ValueError, fallback: str) -> CaseError:
    """A dataclass's ValueError with its ``Class.field`` names replaced by the case-file keys."""
    msg = str(exc).replace("use depth=None", "omit floor.depth_m")
    found = []

    def sub(m):
        key = _TOKENS.get(m.group(1))
        if key is None:
            return m.group(1)
        found.append(key)
        return key

    msg = _TOKEN_RE.sub(sub, msg)
    key = found[0] if found else fallback
    if not msg.startswith(key):
        msg = f"{key}: {msg}"
    return CaseError(msg, key=key)


def _build(fallback: str, cls, *args, **kwargs):
    """``cls(*args, **kwargs)`` with its ValueError re-raised as a CaseError naming the case-file keys."""
    try:
        return cls(*args, **kwargs)
    except CaseError:
        raise
    except ValueError as exc:
        raise _mapped(exc, fallback) from None


def _merge(base: dict, user: dict) -> dict:
    out = dict(base)
    for k, v in user.items():
        out[k] = _merge(base[k], v) if isinstance(v, dict) and isinstance(base.get(k), dict) else v
    return out


def case_from_dict(d: dict, *, source: str | None = None, default_name: str | None = None) -> Case:
    """The :class:`Case` of a parsed case file (a dict as :func:`tomllib.load` returns it).

    Parameters
    ----------
    d : dict
        Top-level keys ``name``, ``base``, ``quick`` and the tables of the module docstring.
    source : str, optional
        Where ``d`` comes from (prefixes the error messages).
    default_name : str, optional
        Name when ``d`` has none and no base (e.g. the file's stem); else the base's name, else "case".

    Raises
    ------
    CaseError
        Naming the dotted key, the value and the allowed range.
    """
    try:
        return _case_from_dict(d, default_name)
    except CaseError as exc:
        if source is None:
            raise
        raise CaseError(exc.message, key=exc.key, source=source) from None
    except RecursionError:  # a dict nested past the interpreter's limit (no case file nests more than 3 deep)
        raise CaseError("nested too deeply for a case (tables or arrays inside each other)", source=source) from None


def _case_from_dict(d, default_name) -> Case:
    if not isinstance(d, dict):
        raise CaseError(f"a case must be a table of keys, got {_describe(d)}")
    _reject_unknown(d, list(_TOP_KEYS) + list(_TOP_TABLES), "")
    base = d.get("base")
    if base is not None and not isinstance(base, str):
        raise CaseError(f"base must be a preset name, one of {', '.join(PRESETS)}, got {_describe(base)}", key="base")
    if base is not None and base not in PRESETS:
        near = _nearest(base, PRESETS)
        hint = f" (did you mean {near!r}?)" if near else ""
        raise CaseError(f"base must be one of {', '.join(PRESETS)}, got {base!r}{hint}", key="base")
    quick = d.get("quick", False)
    if not isinstance(quick, bool):
        raise CaseError(f"quick must be true or false, got {_describe(quick)}", key="quick")
    if quick and base is None:
        raise CaseError("quick = true needs a base preset (base = \"H25\", ...): it selects the preset's coarse "
                        "variant", key="quick")
    merged = _merge(preset_dict(base, quick), d) if base is not None else d
    args = {t.path: _read_table(d, merged, t, base is not None) for t in TABLES}
    ground = ground_from_dict(merged.get("ground"))
    assessment = assessment_from_dict(merged.get("assessment"))
    name = merged.get("name") if "name" in d else (default_name or base or "case")
    if not isinstance(name, str):
        raise CaseError(f"name must be a string of 1-64 letters, digits, '_' or '-', got {_describe(name)}", key="name")
    _check_angles(args["strip"])
    run = dict(args["run"])
    model_kw = {k: run.pop(k) for k in ("n_modes", "ring_tol") if k in run}
    soil = _build("soil", Soil, **args["soil"])
    tunnel = _build("tunnel", Tunnel, **args["tunnel"])
    floor = _build("floor", Floor, **args["floor"])
    rail = _build("track.rail", Rail, **args["track.rail"])
    fastener = _build("track.fastener", Fastener, **args["track.fastener"])
    track = _build("track", Track, rail=rail, fastener=fastener, **args["track"])
    model = _build("floor.depth_m", DoubleDeckTunnel, soil, tunnel, floor, track, **model_kw)
    veh = dict(args["train"])
    n_cars, gap = veh.pop("cars"), veh.pop("car_gap")
    train = _build("train", Train, cars=(_build("train", Vehicle, **veh),) * n_cars, car_gap=gap)
    strip = _build("strip", StripSpec, **args["strip"])
    design = _build("design", DesignSpace, **args["design"])
    ga = _build("ga", GASettings, **args["ga"])
    case = _build("run", Case, name=name, model=model, train=train, strip=strip, design=design, ga=ga, **run,
                  **args["unevenness"], ground=ground, assessment=assessment)
    _check_loss_factors(d)
    return case


def _check_loss_factors(d: dict) -> None:
    """run.concrete_loss_factor replaces the lining's and floor's loss factors: refuse a file that also gives one
    of them a different nonzero value (0, the default, is "none given")."""
    eta = _subdict(d, "run.concrete_loss_factor")
    for part in ("tunnel", "floor"):
        own = _subdict(d, f"{part}.loss_factor")
        if eta is not None and own and own != eta:
            raise CaseError(f"{part}.loss_factor = {own!r} contradicts run.concrete_loss_factor = {eta!r}, which "
                            f"replaces it: give one of them", key=f"{part}.loss_factor")


def _check_angles(strip: dict) -> None:
    """theta_max_deg > theta_min_deg, said in degrees (StripSpec would say it in radians)."""
    lo = strip.get("theta_min", StripSpec.theta_min)
    hi = strip.get("theta_max", StripSpec.theta_max)
    if not hi > lo:
        raise CaseError(f"strip.theta_max_deg must be > strip.theta_min_deg = {math.degrees(lo):g} deg, got "
                        f"{math.degrees(hi):g}", key="strip.theta_max_deg")


def case_from_toml(path) -> Case:
    """The :class:`Case` of a TOML case file (stdlib :mod:`tomllib`); :class:`CaseError` on any problem."""
    from optim.outputs import read_input_file

    p = Path(path)
    try:
        raw = read_input_file(p, "case file", CaseError)
    except FileNotFoundError:
        raise CaseError(f"case file '{p}' not found") from None
    try:
        d = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise CaseError(f"not a UTF-8 text file ({exc.reason} at byte {exc.start})", source=str(p)) from None
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"not valid TOML: {exc}", source=str(p)) from None
    except RecursionError:  # tomllib parses nested arrays and inline tables recursively
        raise CaseError("nested too deeply for a case file (arrays or tables inside each other)",
                        source=str(p)) from None
    stem = re.sub(r"[^A-Za-z0-9_-]", "_", p.stem)[:64] or "case"
    return case_from_dict(d, source=str(p), default_name=stem)


# ---- writing ---------------------------------------------------------------------------------------
def case_to_dict(case: Case) -> dict:
    """The case as the dict of its file (SI, degrees; absent optional values left out), with
    ``case_from_dict(case_to_dict(c)) == c``."""
    if not isinstance(case, Case):
        raise ValueError(f"case_to_dict needs a Case, got {type(case).__name__}")
    out: dict = {"name": case.name}
    for t in TABLES:
        tab = {k.name: k.get(case) for k in t.keys if k.get(case) is not None}
        parent, _, leaf = t.path.rpartition(".")
        (out[parent] if parent else out)[leaf or t.path] = tab
    if case.ground is not None:
        out["ground"] = ground_to_dict(case.ground)
    if case.assessment is not None:
        out["assessment"] = assessment_to_dict(case.assessment)
    return out


def preset_dict(name: str, quick: bool = False) -> dict:
    """:func:`case_to_dict` of ``Case.preset(name, quick=quick)``."""
    return case_to_dict(Case.preset(name, quick=quick))


def _toml_float(x: float) -> str:
    """Short TOML text that reads back to exactly ``x``: plain from 0.01 to below 1e5, else engineering notation
    (``550e6``, ``6.93e-3``, ``23.5e-6``; powers of ten as ``1e-4``)."""
    if x == 0.0 or 1e-2 <= abs(x) < 1e5:
        return repr(float(x))
    for p in range(17):
        mant, exp = f"{x:.{p}e}".split("e")
        if float(f"{mant}e{exp}") == x:
            break
    e, digits = int(exp), mant.lstrip("-").replace(".", "")
    sign = "-" if x < 0 else ""
    if digits == "1":
        return f"{sign}1e{e}"
    e3 = 3 * (e // 3)
    point = 1 + e - e3                  # digits before the decimal point after the shift
    digits = digits.ljust(point, "0")
    whole, frac = digits[:point], digits[point:]
    text = f"{sign}{whole}{'.' + frac if frac else ''}e{e3}"
    return text if float(text) == x else repr(float(x))


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return _toml_float(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    items = [_toml_value(x) for x in v]
    if len(items) <= 8:
        return "[" + ", ".join(items) + "]"
    rows = [", ".join(items[i:i + 10]) + "," for i in range(0, len(items), 10)]
    return "[\n" + "\n".join("    " + r for r in rows) + "\n]"


def _comment(text: str) -> list:
    return ["# " + ln for ln in textwrap.wrap(text, 108, break_on_hyphens=False)]


def case_to_toml(case: Case, *, comments: bool = True, header: str | None = None) -> str:
    """The case as TOML text (:func:`case_from_toml` reads it back to ``case`` exactly).

    With ``comments`` every key carries its meaning, unit, allowed range and the seed's value, and absent
    optional keys are shown commented out. ``header``: comment lines put first (default: one line naming the case).
    """
    d = case_to_dict(case)
    lines = [f"# {ln}" if ln else "#" for ln in (header or f"tunnelvib case {case.name} (resolved)").splitlines()]
    lines += ["", f"name = {_toml_value(d['name'])}"]
    for t in TABLES:
        parent, _, leaf = t.path.rpartition(".")
        tab = d[parent][leaf] if parent else d[t.path]
        lines.append("")
        if comments:
            lines.append(f"# ---- {t.title}")
        lines.append(f"[{t.path}]")
        for k in t.keys:
            if comments:
                lines += _comment(f"{k.doc}. Seed: {k.seed}")
            if k.name in tab:
                lines.append(f"{k.name} = {_toml_value(tab[k.name])}")
            elif comments:
                lines.append(f"# {k.name} = {_toml_value(k.example)}")
    lines += ground_toml_lines(case.ground, comments, _toml_value, _comment)
    lines += assessment_toml_lines(case.assessment, comments, _toml_value, _comment)
    return "\n".join(lines) + "\n"


_EXAMPLE_HEADER = """\
tunnelvib case file (TOML): seed 003's case H25 (hard soil, 25 m/s), every key with its meaning, unit,
allowed range and the seed's value (Tables 1-6 and sections of seed 003: Noori, Arcos, Clot & Romeu).
Units are SI and in the key names (_Pa, _kg_per_m3, _m, _m_per_s, _Hz, _N_per_m, _Ns_per_m, ...); angles in
degrees. Check a file with `tunnelvib case FILE` (it prints the case resolved).

Instead of every key, a file may start from a preset and override only what differs:
    base = "S20"        # H20, H25, S20 or S25 (seed 003 §5.4); H25G ...: in a half-space, axis at 20 m
    quick = true        # optional: the preset's coarse grid and short GA (seconds)
    [run]
    speed_m_per_s = 22.5
"""


def example_toml() -> str:
    """The commented template of ``tunnelvib case --example``; it reads back to exactly ``Case.preset("H25")``."""
    required = ", ".join(f"[{t.path}]" for t in TABLES if t.required)
    defaults = ", ".join(f"{t.path}.{k.name}" for t in TABLES if t.required for k in t.keys if not k.required)
    rule = (f"Without base, the sections {required} are required, with all their keys but {defaults}, which have "
            "defaults; [unevenness], [strip], [design] and [ga] default to the values below. Keys shown commented "
            "out are optional: left out, they are none.")
    return case_to_toml(Case.preset("H25"), header=_EXAMPLE_HEADER + "\n" + textwrap.fill(rule, 108, break_on_hyphens=False))


# ---- loading: a preset or a file ---------------------------------------------------------------------
def load_case(spec: str, *, quick: bool = False) -> Case:
    """A preset name ("H20", "H25", "S20", "S25"; ``quick`` for its coarse variant) or a path to a .toml file."""
    if not isinstance(spec, str) or not spec:
        raise CaseError(f"CASE must be a preset ({', '.join(PRESETS)}) or a .toml case file, got {spec!r}")
    if spec in PRESETS:
        return Case.preset(spec, quick=quick)
    p = Path(spec)
    if p.suffix.lower() == ".toml" or p.exists():
        if quick:
            raise CaseError(f"--quick selects a preset's coarse variant; in the case file '{p}' write quick = true "
                            "next to base = \"...\" instead")
        return case_from_toml(p)
    near = _nearest(spec, PRESETS)
    hint = f" (did you mean {near}?)" if near else ""
    raise CaseError(f"CASE must be a preset ({', '.join(PRESETS)}) or a .toml case file; {spec!r} is neither{hint}")
