"""The worked examples in examples/: they parse, and they run in quick form."""
from __future__ import annotations

import math
import os
from pathlib import Path

import pytest

from optim.studies import Hooks, load_study

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "h20_soil_speed.toml"


def test_h20_soil_speed_parses_to_nine_points_none_sharing_greens():
    """Against the stand-in case module (same keys as the case files): 3 × 3 points, the seed's design, and
    no two points sharing Green's functions (soil and speed both change them)."""
    s = load_study(EXAMPLE, Hooks(evaluator="tests.optim.study_fakes:evaluate_point", case_module="tests.optim.study_fakes"))
    assert s.quick and s.kind == "layout" and len(s.points) == 9
    assert s.layout.as_dict() == {"y_d": 3.55, "l_d": 7.5, "f_d": 31.52, "c_d": 14090.0, "m_d": 800.0, "count": 15}
    assert len(s.groups("greens")) == 9
    assert [a.unit for a in s.axes] == ["Pa", "m/s"]


@pytest.mark.slow
def test_h20_soil_speed_runs_in_quick_form(tmp_path):
    """The real evaluator on the example (quick grids): every point ok with a finite insertion loss. Minutes (9
    Green's-function sets of the quick grids), hence `slow`: python -m pytest -m slow tests/optim/test_examples.py."""
    from optim.studies import run_study

    with open(os.devnull, "w") as log:
        res = run_study(load_study(EXAMPLE, Hooks()), tmp_path / "h20", log=log)
    assert res.extra["counts"] == {"ok": 9, "failed": 0, "missing": 0}
    il = [r["insertion_loss_dB"] for r in res.extra["table"].rows]
    assert all(math.isfinite(v) for v in il)
    assert (tmp_path / "h20" / "plots" / "insertion_loss_dB.png").is_file()


TUNING = ROOT / "examples" / "h25_tuning.toml"


def test_h25_tuning_parses_to_nine_points_sharing_one_greens_set():
    """Only the absorbers change along its axes, so all 9 points share one Green's-function and force set."""
    s = load_study(TUNING, Hooks())
    assert s.quick and s.kind == "layout" and len(s.points) == 9
    assert len(s.groups("greens")) == 1 and len(s.groups("forces")) == 1
    assert [a.unit for a in s.axes] == ["Hz", "N s/m"]


def test_h25_tuning_runs_in_quick_form_and_the_seed_tuning_point_equals_a_direct_evaluation(tmp_path):
    """The real evaluator on the second example (quick grids, one Green's set computed once, then loaded):
    every point ok, and the point at the seed's own tuning (28.83 Hz, 27.07 kN s/m) equals the main job's
    `evaluate_point` called directly on that layout — the study machinery adds nothing to the number.
    Detuning by ±10 % or halving/doubling the damping cannot raise the IL of a tuned absorber everywhere: the
    9 values are not all equal (the axes reach the evaluator)."""
    from optim.studies import run_study

    with open(os.devnull, "w") as log:
        res = run_study(load_study(TUNING, Hooks()), tmp_path / "h25", log=log)
    assert res.extra["counts"] == {"ok": 9, "failed": 0, "missing": 0}
    rows = res.extra["table"].rows
    il = [r["insertion_loss_dB"] for r in rows]
    assert all(math.isfinite(v) for v in il)
    assert max(il) - min(il) > 0.01
    centre = [r for r in rows if r["layout.frequency_Hz"] == 28.83 and r["layout.damping_Ns_per_m"] == 27070.0]
    assert len(centre) == 1
    assert (tmp_path / "h25" / "plots" / "insertion_loss_dB.png").is_file()

    from dataclasses import replace

    from optim.cases import Case
    from optim.runners import one_thread
    from optim.workflow import evaluate_point

    case = Case.preset("H25", quick=True)
    case = case.with_(design=replace(case.design, positions=(-2.45,)))
    seed_row = {"y_d": -2.45, "l_d": 4.5, "f_d": 28.83, "c_d": 27070.0, "m_d": 800.0, "count": 15}
    with one_thread():  # as every runner evaluates a point: the last bits of BLAS products depend on the threads
        direct = evaluate_point(case, "layout", seed_row, None, cache_root=tmp_path / "h25" / "cache")
    assert direct["insertion_loss_dB"] == pytest.approx(centre[0]["insertion_loss_dB"], rel=1e-9, abs=1e-12)
    # the window is a result of the point (L = N Δt v; the rails' receptance at L/2 over its peak), not a warning
    assert direct["window_length_m"] == pytest.approx(case.grid_n * case.grid_dt * case.speed, rel=1e-12)
    assert direct["rail_receptance_at_half_window"] > 1e-3   # what the rails' poles leave near the cut-on
    assert centre[0]["rail_receptance_at_half_window"] == direct["rail_receptance_at_half_window"]


def test_seed_cases_design_parses_to_the_four_seed_cases():
    """The zipped axes of examples/seed_cases_design.toml give exactly the seed's four cases (soil of seed 003
    Table 1 and the speeds), each with its own Green's functions."""
    from optim.cases import Case

    s = load_study(ROOT / "examples" / "seed_cases_design.toml", Hooks())
    assert s.kind == "design" and len(s.points) == 4 and len(s.groups("greens")) == 4
    for p, name in zip(s.points, ("H20", "H25", "S20", "S25")):
        ref = Case.preset(name)
        assert p.case.model == ref.model and p.case.speed == ref.speed
