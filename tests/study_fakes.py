"""Stand-ins for the study tests: a minimal case module and cheap point evaluators (closed forms).

``optim.case`` (case files) and ``optim.design_job:evaluate_point`` (the real evaluator) are written in parallel
with the study infrastructure; the tests inject these through :class:`optim.study_spec.Hooks` (or the
``TUNNELVIB_CASE_MODULE`` / ``TUNNELVIB_STUDY_EVALUATOR`` variables for the command line). Nothing here is part of
the package.

The fake evaluator is a pure function of the case values, the layout and the seed. It keeps a "Green's function"
array in the study's :class:`pip_tunnel.store.Store` under a fingerprint of the Green's-function inputs only, and
appends one line per call to the counter file named by ``STUDY_FAKE_COUNTER`` (``eval ...`` per evaluation,
``greens ...`` per Green's-function set computed), so that tests count what was (re)computed.
"""
from __future__ import annotations

import copy
import math
import os
import time
import tomllib
from dataclasses import dataclass

import numpy as np

__all__ = ["CaseError", "Case", "preset_dict", "case_from_dict", "case_to_dict", "load_case", "key_units",
           "evaluate_point", "counts"]


class CaseError(ValueError):
    """An invalid case value (names the key)."""


_PRESETS = {
    "H20": {"soil": {"young": 2.0e8, "density": 2000.0, "poisson": 0.3},
            "run": {"speed": 20.0, "f_max": 80.0, "n_grid": 2048},
            "train": {"preset": "seed003"},
            "unevenness": {"class": 4, "realisation": "seeded"},
            "fake": {"fail": False}},
}


def preset_dict(name: str, quick: bool = False) -> dict:
    if name not in _PRESETS:
        raise CaseError(f"preset {name!r} unknown; presets are {sorted(_PRESETS)}")
    d = copy.deepcopy(_PRESETS[name])
    if quick:
        d["run"]["n_grid"] = 256
    return d


@dataclass(frozen=True)
class Case:
    soil_young: float
    soil_density: float
    soil_poisson: float
    speed: float
    f_max: float
    n_grid: int
    train: str
    unevenness_class: int
    realisation: str
    fail: bool


def case_from_dict(d: dict) -> Case:
    known = preset_dict("H20")
    for sec, vals in d.items():
        if sec not in known:
            raise CaseError(f"unknown case table {sec!r}")
        for k in vals:
            if k not in known[sec]:
                raise CaseError(f"unknown case key {sec}.{k}")
    if not d["soil"]["young"] > 0:
        raise CaseError(f"soil.young must be > 0 Pa, got {d['soil']['young']!r}")
    if not d["run"]["speed"] > 0:
        raise CaseError(f"run.speed must be > 0 m/s, got {d['run']['speed']!r}")
    return Case(float(d["soil"]["young"]), float(d["soil"]["density"]), float(d["soil"]["poisson"]),
                float(d["run"]["speed"]), float(d["run"]["f_max"]), int(d["run"]["n_grid"]), d["train"]["preset"],
                int(d["unevenness"]["class"]), d["unevenness"]["realisation"], bool(d["fake"]["fail"]))


def case_to_dict(c: Case) -> dict:
    return {"soil": {"young": c.soil_young, "density": c.soil_density, "poisson": c.soil_poisson},
            "run": {"speed": c.speed, "f_max": c.f_max, "n_grid": c.n_grid}, "train": {"preset": c.train},
            "unevenness": {"class": c.unevenness_class, "realisation": c.realisation}, "fake": {"fail": c.fail}}


def load_case(spec) -> Case:
    if str(spec) in _PRESETS:
        return case_from_dict(preset_dict(str(spec)))
    with open(spec, "rb") as fh:
        return case_from_dict(tomllib.load(fh))


def key_units(key: str):
    return {"soil.young": "Pa", "soil.density": "kg/m³", "run.speed": "m/s", "run.f_max": "Hz"}.get(key)


def _count(line: str) -> None:
    path = os.environ.get("STUDY_FAKE_COUNTER")
    if path:
        with open(path, "a", encoding="utf-8") as fh:  # O_APPEND: one short line per write, whole
            fh.write(line + "\n")


def counts(path) -> dict:
    """``{"eval": [...], "greens": [...]}``: the lines of a counter file."""
    out = {"eval": [], "greens": []}
    try:
        text = open(path, encoding="utf-8").read()
    except FileNotFoundError:
        return out
    for line in text.splitlines():
        what, _, rest = line.partition(" ")
        out[what].append(rest)
    return out


def _greens(case: Case, y: float) -> dict:
    k = np.linspace(0.0, 1.0, 4096)
    return {"g": np.exp(-k * case.soil_young / 1e8) / (1.0 + (case.speed / 20.0) * k) * (1 + 0.01 * y)}


def evaluate_point(case, kind, layout, out_dir, *, cache_root, seed, log):
    """A closed-form stand-in of the real evaluator (same signature and result names)."""
    from pip_tunnel.store import Store, fingerprint

    ident = f"{case.soil_young!r} {case.speed!r} {seed}"
    _count(f"eval {ident}")
    print(f"fake evaluator: {ident}", file=log)
    if case.fail:
        raise RuntimeError(f"fake failure at soil.young = {case.soil_young}")
    delay = float(os.environ.get("STUDY_FAKE_SLEEP", "0"))
    if delay:
        time.sleep(delay)
    y = layout.y if layout is not None else 3.55
    key = fingerprint("fake-greens", case.soil_young, case.soil_density, case.speed, case.f_max, case.n_grid, y)

    def compute():
        _count(f"greens {key[:16]}")
        return _greens(case, y)

    g, _ = Store(cache_root).get_or_compute(key, "greens", compute)
    rough = 1.0 + 0.1 * case.unevenness_class + 0.01 * (np.random.default_rng(seed).random() - 0.5)
    e_without = float(g["g"].sum() * rough * case.speed ** 2 * 1e-6)
    if kind == "layout":
        m = layout.mass * layout.count / layout.spacing * math.sqrt(2e8 / case.soil_young)
        e_with = e_without / (1.0 + m / 1000.0 * math.exp(-((layout.frequency - 30.0) / 10.0) ** 2))
        return {"insertion_loss_dB": 10 * math.log10(e_without / e_with), "energy_without_J": e_without,
                "energy_with_J": e_with}
    from optim.ga import minimize

    def objective(X):
        return (X[:, 0] - 3.0) ** 2 + (X[:, 1] - 30.0 * case.speed / 20.0) ** 2 / 100.0

    r = minimize(objective, [[0.0, 7.0], [10.0, 60.0]], seed=seed, population=8, generations=3)
    e_with = e_without / (1.0 + 1.0 / (1.0 + r.f))
    return {"insertion_loss_dB": 10 * math.log10(e_without / e_with), "energy_without_J": e_without,
            "energy_with_J": e_with, "y_d_m": float(r.x[0]), "f_d_Hz": float(r.x[1])}


evaluate_point.units = {"insertion_loss_dB": "dB", "energy_without_J": "J", "energy_with_J": "J", "y_d_m": "m",
                        "f_d_Hz": "Hz"}
