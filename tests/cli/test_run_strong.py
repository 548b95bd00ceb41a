"""The main job reports the optimum's IL under strong coupling beside the weak one it optimised (issue 20,
item 4): ``tunnelvib run --strong-realisations N``, on the quick H25 case with a tiny GA."""
from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
CASE = 'base = "H25"\nquick = true\n[ga]\npopulation = 4\ngenerations = 1\n'


def _run(*args, cwd=ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "optim.cli", "run", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=900)


def test_bad_strong_realisations_exit_2_with_the_range():
    """argparse refuses a count outside [0, 64] with one line naming the range (no job is run)."""
    p = _run("--quick", "--strong-realisations", "65")
    assert p.returncode == 2 and "must be an integer in [0, 64]" in p.stderr


@pytest.mark.validation
def test_the_job_reports_the_strong_il_and_a_rerun_loads_it(tmp_path):
    """summary.json: what the GA optimised, the strong IL with its SE (exact weak IL of the expected energy +
    the paired strong-minus-weak term, StrongInsertionLoss.strong_from_weak), the realisation estimates;
    summary.txt says it; strong_coupling.csv and results.npz hold the per-realisation table. The seeds are
    the case's profile seed p, p + 1 (optim.workflow.strong_coupling_check), and the weak energies of seed p
    are those of the realisation objective that optim.workflow.objective_for builds from the same cache (the
    check's floor-host options are the job's). Rerun: loaded from the cache, the same numbers."""
    from dva_coupling import Absorber, AbsorberRow

    from optim.cases import load_case
    from optim.workflow import objective_for

    (tmp_path / "tiny.toml").write_text(CASE, encoding="utf-8")
    out = tmp_path / "o"
    p = _run(str(tmp_path / "tiny.toml"), "--out", str(out), "--strong-realisations", "2")
    assert p.returncode == 0, p.stderr[-3000:]
    assert "strong coupling: realisation 2/2 (profile seed 2)" in p.stderr and "ETA" in p.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["optimised_for"] == "expected energy, weak coupling" and s["strong_realisations"] == 2
    d = s["strong_coupling"]
    assert d["profile_seeds"] == [1, 2]
    assert s["insertion_loss_strong_dB"] == pytest.approx(s["insertion_loss_dB"] + d["strong_minus_weak_dB"])
    assert s["insertion_loss_strong_se_dB"] == pytest.approx(d["strong_minus_weak_se_dB"])
    assert 0 < d["strong_minus_weak_se_dB"] < 1 and abs(d["strong_minus_weak_dB"]) < 2
    text = (out / "summary.txt").read_text()
    assert "the GA optimised the expected energy, weak coupling" in text and "IL under strong coupling" in text
    rows = list(csv.DictReader((out / "strong_coupling.csv").open()))
    with np.load(out / "results.npz", allow_pickle=False) as z:
        npz = {k: z[k] for k in z.files if k.startswith("strong_")}
    assert [int(r["profile_seed"]) for r in rows] == [1, 2] and npz["strong_profile_seed"].tolist() == [1, 2]
    assert float(rows[0]["energy_J"]) == pytest.approx(npz["strong_energy_J"][0], rel=1e-7)
    il_w = 10 * np.log10(npz["strong_energy_J"].sum() / npz["strong_energy_weak_J"].sum())
    assert d["insertion_loss_weak_dB"] == pytest.approx(il_w)

    case = load_case(str(tmp_path / "tiny.toml")).with_(excitation="realisation", profile_seed=1)
    obj, _ = objective_for(case, cache_root=out / "cache")
    dz = s["design"]
    row = AbsorberRow(Absorber(dz["m_d"], dz["f_d"], dz["c_d"]), dz["y_d"], dz["l_d"], dz["count"])
    assert obj.energy() == pytest.approx(npz["strong_energy_J"][0], rel=1e-6)
    assert obj.energy((row,)) == pytest.approx(npz["strong_energy_weak_J"][0], rel=1e-6)

    again = _run(str(tmp_path / "tiny.toml"), "--out", str(out), "--strong-realisations", "2")
    assert again.returncode == 0, again.stderr[-3000:]
    assert "strong coupling (2 realisations): loaded from the cache" in again.stderr
    s2 = json.loads((out / "summary.json").read_text())
    assert s2["insertion_loss_strong_dB"] == s["insertion_loss_strong_dB"]

    skip = _run(str(tmp_path / "tiny.toml"), "--out", str(out), "--strong-realisations", "0")
    assert skip.returncode == 0, skip.stderr[-3000:]
    s0 = json.loads((out / "summary.json").read_text())
    assert s0["strong_realisations"] == 0 and s0["insertion_loss_strong_dB"] is None
    assert s0["insertion_loss_dB"] == s["insertion_loss_dB"]
    assert "not computed (--strong-realisations 0)" in (out / "summary.txt").read_text()
    assert not (out / "strong_coupling.csv").exists()  # no table of the earlier run left behind
