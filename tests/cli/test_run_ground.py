"""The main job on a case with a [ground] and an [assessment] (issue 19 item 3, issue 20 items 2-3): the GA on the
surface objective, both insertion losses, the strip-optimal design judged at the surface, the assessment table,
the cache; on the quick H25 case 20 m deep in a half-space of its soil, with a tiny GA."""
from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
CASE = """base = "H25"
quick = true
[ga]
population = 6
generations = 2
[ground]
axis_depth_m = 20.0
surface_receivers_y_m = [0.0, 15.0]
[assessment]
metrics = ["din4150", "noise"]
[assessment.facade]
y_min_m = 10.0
y_max_m = 20.0
n = 2
"""


def _run(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "optim.cli", "run", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=1200)


def test_surface_objective_needs_a_ground():
    """--objective surface on a case without [ground] exits 1 (invalid parameters, optim.cli.main) naming what
    is missing."""
    p = _run("--quick", "--objective", "surface")
    assert p.returncode == 1 and "needs a case with [ground]" in p.stderr


@pytest.mark.validation
def test_the_job_designs_for_the_surface_and_reports_both(tmp_path):
    """summary.json: the GA optimised the surface objective; the surface IL equals 10 log10(e/e′) of the
    SurfaceObjective rebuilt here from the job's cache (an independent construction of the same numbers), the
    strip IL that of the strip objective; the strip-optimal design's surface IL and the gain are stated; every
    receiver × metric of the [assessment] has a row with a margin = limit − value; a rerun loads the ground stage
    from the cache and gives the same summary."""
    from optim.cases import case_from_toml
    from optim.surface import ground_for, surface_objective
    from optim.workflow import objective_for, objective_key
    from pip_tunnel.store import Store

    f = tmp_path / "g.toml"
    f.write_text(CASE, encoding="utf-8")
    out = tmp_path / "o"
    p = _run(str(f), "--out", str(out), "--strong-realisations", "0")
    assert p.returncode == 0, p.stderr[-3000:]
    s = json.loads((out / "summary.json").read_text())
    assert s["optimised_for"].startswith("expected mean-square vertical velocity at the surface receivers")
    case = case_from_toml(f)
    obj, _ = objective_for(case, cache_root=out / "cache")
    gf = ground_for(case, obj, store=Store(out / "cache" / "ground"), key=objective_key(case))
    assert gf.meta.get("loaded")
    surf = surface_objective(case, obj, gf)
    from dva_coupling import Absorber, AbsorberRow

    d = s["design"]
    lay = (AbsorberRow(Absorber(d["m_d"], d["f_d"], d["c_d"]), d["y_d"], d["l_d"], d["count"]),)
    from optim.runners import one_thread

    # as the job's GA evaluated them (one BLAS thread: the last bits of its products depend on the thread count,
    # 3e-9 relative in this strip IL with two threads)
    with one_thread():
        surf_il, strip_il = surf.insertion_loss(lay), obj.insertion_loss(lay)
    assert s["surface_insertion_loss_dB"] == pytest.approx(surf_il, rel=1e-9)
    assert s["strip_insertion_loss_dB"] == pytest.approx(strip_il, rel=1e-9)
    # the summary's IL is the final pass-by's (EnergyObjective.evaluate: per-frequency bin sums), the other
    # the tables': two computations equal to 1e-8 in the energies (tests/dva_coupling/test_objective.py)
    assert s["strip_insertion_loss_dB"] == pytest.approx(s["insertion_loss_dB"], rel=1e-6)
    o = s["strip_optimal_design"]
    assert o["surface_gain_of_the_surface_design_dB"] == pytest.approx(
        s["surface_insertion_loss_dB"] - o["surface_insertion_loss_dB"], abs=1e-12)
    assert [r["name"] for r in s["surface_receivers"]] == ["facade_01", "facade_02"]
    rows = list(csv.DictReader((out / "assessment.csv").open(encoding="utf-8")))
    assert {r["receiver"] for r in rows} == {"facade_01", "facade_02"}
    for r in rows:
        if r["limit [unit]"] not in ("", "None") and r["value_with [unit]"] not in ("", "None"):
            assert float(r["margin_with = limit - value [unit]"]) == pytest.approx(
                float(r["limit [unit]"]) - float(r["value_with [unit]"]), rel=1e-6, abs=1e-9)
    with np.load(out / "results.npz", allow_pickle=False) as z:
        assert z["surface_level_dB_re_1e-9"].shape[0] == 2
    for name in ("surface_levels.png", "assessment.txt", "fig_assessment_levels.png"):
        assert (out / name).stat().st_size > 0
    assert "at the ground surface" in (out / "summary.txt").read_text()
    p2 = _run(str(f), "--out", str(out), "--strong-realisations", "0")
    assert p2.returncode == 0 and "ground on the fixed-frame lattice: loaded from the cache" in p2.stderr
    s2 = json.loads((out / "summary.json").read_text())
    assert s2["surface_insertion_loss_dB"] == s["surface_insertion_loss_dB"]
