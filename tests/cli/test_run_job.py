"""The main job ``tunnelvib run`` as a user meets it: no empty Fig. 11 in the expected-excitation job, warnings as
one line, and a rerun that loads the final pass-by instead of computing it again (issue 17, items 4 and 6)."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dva_coupling.energy import EnergyResult
from dva_coupling.plots import energy_figures, plot_power
from train.bands import third_octave_bands

ROOT = Path(__file__).resolve().parents[2]


def _result(realisation: bool) -> EnergyResult:
    f = np.linspace(1.0, 30.0, 30)
    bands = third_octave_bands(f[0], f[-1])
    t = np.linspace(0.0, 1.0, 8) if realisation else None
    p = np.ones(8) if realisation else None
    return EnergyResult(frequency=f, esd=np.ones(30), esd_with=np.ones(30), theta=np.array([0.5, 1.5]),
                        e_theta=np.ones(2), e_theta_with=np.ones(2), energy=1.0, energy_with=0.5, bands=bands,
                        band_energy=np.ones(len(bands)), band_energy_with=np.ones(len(bands)), t=t, power=p,
                        power_with=p, excitation="realisation" if realisation else "expected")


def test_fig11_only_for_a_realisation():
    """P(t) is a property of one profile realisation: an expected result has no Fig. 11 (never an empty frame)."""
    assert set(energy_figures(_result(True))) == {"fig11_power", "fig12_esd", "fig13_band_energy", "fig14_pattern"}
    assert set(energy_figures(_result(False))) == {"fig12_esd", "fig13_band_energy", "fig14_pattern"}
    with pytest.raises(ValueError, match="one rail-profile realisation"):
        plot_power(_result(False))


def _run(out: Path) -> subprocess.CompletedProcess:
    p = subprocess.run([sys.executable, "-m", "optim.cli", "run", "--quick", "--out", str(out)], cwd=ROOT,
                       capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stderr[-3000:]
    return p


def _arrays(path: Path) -> dict:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def test_quick_run_user_facing_output_and_a_rerun_loads_the_final_passby(tmp_path):
    """``tunnelvib run --quick`` (expected excitation): no fig11_power.png and summary.txt says why; warnings are
    one line ``warning: ...`` without a source file; the same command again loads the objective, the finished
    GA and the final pass-by from the cache and writes the same results.npz, bit for bit."""
    out = tmp_path / "o"
    first = _run(out)
    assert not (out / "fig11_power.png").exists() and (out / "fig12_esd.png").is_file()
    assert "no Fig. 11: P(t) is a property of one rail-profile realisation" in (out / "summary.txt").read_text()
    for err in (first.stderr,):
        assert "UserWarning" not in err and not re.search(r"\.py:\d+: ", err), err[-3000:]
        assert all(line.startswith("warning: ") for line in err.splitlines() if "warning" in line.lower()
                   and not line.startswith("[tunnelvib"))
    # the rails' window figure is in the summary, not a warning: the pass-by is that of one train, and what the
    # rails' poles leave on the grid near the guided wave's cut-on moves the energies by hundredths of a dB
    # (docs/theory.md, convergence with the moving-frame window)
    import json

    assert "half the moving-frame window" not in first.stderr
    w = json.loads((out / "summary.json").read_text())["moving_frame_window"]
    from optim.cases import load_case

    c = load_case("H25", quick=True)
    assert w["length_m"] == pytest.approx(c.grid_n * c.grid_dt * c.speed, rel=1e-12)   # L = N Δt v
    assert w["rail_receptance_at_half_window"] > w["tolerance"] and w["one_train"]
    assert f"moving-frame window L = {w['length_m']:.0f} m" in (out / "summary.txt").read_text()
    ref = _arrays(out / "results.npz")
    second = _run(out)
    assert "final pass-by: loaded from the cache" in second.stderr
    assert "Green's functions on the lattice" not in second.stderr  # nothing recomputed
    again = _arrays(out / "results.npz")
    assert set(again) == set(ref) and all(np.array_equal(again[k], ref[k]) for k in ref if k != "_meta")
