"""The worked examples in examples/: they parse, and (once the real evaluator exists) run in quick form."""
from __future__ import annotations

import math
import os
from pathlib import Path

import pytest

from optim.study_spec import Hooks, load_study

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "h20_soil_speed.toml"


def test_h20_soil_speed_parses_to_nine_points_none_sharing_greens():
    """Against the stand-in case module (same keys as the case files): 3 × 3 points, the seed's design, and
    no two points sharing Green's functions (soil and speed both change them)."""
    s = load_study(EXAMPLE, Hooks(evaluator="tests.study_fakes:evaluate_point", case_module="tests.study_fakes"))
    assert s.quick and s.kind == "layout" and len(s.points) == 9
    assert s.layout.as_dict() == {"y_d": 3.55, "l_d": 7.5, "f_d": 31.52, "c_d": 14090.0, "m_d": 800.0, "count": 15}
    assert len(s.groups("greens")) == 9
    assert [a.unit for a in s.axes] == ["Pa", "m/s"]


@pytest.mark.slow
def test_h20_soil_speed_runs_in_quick_form(tmp_path):
    """The real evaluator on the example (quick grids): every point ok with a finite insertion loss. Minutes (9
    Green's-function sets of the quick grids), hence `slow`: python -m pytest -m slow tests/test_examples.py."""
    pytest.importorskip("optim.case", reason="optim.case (case files) is not merged yet")
    pytest.importorskip("optim.design_job", reason="optim.design_job:evaluate_point (the lead's) is not merged yet")
    from optim.study import run_study

    with open(os.devnull, "w") as log:
        res = run_study(load_study(EXAMPLE, Hooks()), tmp_path / "h20", log=log)
    assert res.extra["counts"] == {"ok": 9, "failed": 0, "missing": 0}
    il = [r["insertion_loss_dB"] for r in res.extra["table"].rows]
    assert all(math.isfinite(v) for v in il)
    assert (tmp_path / "h20" / "plots" / "insertion_loss_dB.png").is_file()
