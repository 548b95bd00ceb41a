"""The energy objective on the quick H25 case: Parseval, limits, the expected energy against realisations."""
from __future__ import annotations

import math

import numpy as np
import pytest

from dva_coupling import Absorber, AbsorberRow

ROW = AbsorberRow(Absorber(800.0, 31.0, 20e3), y=-2.95, spacing=4.5, count=15)


@pytest.mark.validation
@pytest.mark.parametrize("which", ["quick_objective", "quick_realisation"])
def test_parseval_and_consistency(which, request):
    """Parseval (docs/theory.md §7.2): the ESD integrates to E, E(θ) integrates to E with the strip's own θ
    weights, and for a realisation P(t) integrates to E; energy() (the per-frequency kernel) equals evaluate()
    (a separate computation: per-bin forces and strip fields for the expected excitation) to 1e-8."""
    obj = request.getfixturevalue(which)
    r = obj.evaluate(ROW)
    df = obj.frequency[1] - obj.frequency[0]
    w = obj.case.strip.weights
    for e, esd, et in ((r.energy, r.esd, r.e_theta), (r.energy_with, r.esd_with, r.e_theta_with)):
        assert np.sum(esd) * df == pytest.approx(e, rel=1e-12)
        assert np.sum(et * w) == pytest.approx(e, rel=1e-12)
    assert r.energy == pytest.approx(obj.energy(), rel=1e-10)
    assert r.energy_with == pytest.approx(obj.energy(ROW), rel=1e-8)
    if r.power is not None:
        dt = obj.case.grid.dt
        assert np.sum(r.power) * dt == pytest.approx(r.energy, rel=1e-9)
        assert np.sum(r.power_with) * dt == pytest.approx(r.energy_with, rel=1e-9)
    assert np.sum(r.band_energy) <= r.energy * (1 + 1e-12)


def test_vanishing_absorbers_change_nothing(quick_objective, quick_realisation):
    """An absorber of vanishing mass (and stiffness and damping with it) leaves E unchanged: IL → 0."""
    tiny = AbsorberRow(Absorber(1e-6, 31.0, 20e3 * 1e-8), y=-2.95, spacing=4.5, count=15)
    for obj in (quick_objective, quick_realisation):
        assert abs(obj.insertion_loss(tiny)) < 1e-8
        assert abs(obj.insertion_loss(ROW)) > 0.1


@pytest.mark.validation
def test_expected_energy_is_the_mean_of_realisations(quick_objective):
    """The mean of E and E′ over 16 profile realisations agrees with the expected energy within three standard
    errors (the bins of a stationary profile are uncorrelated, the two rails independent)."""
    es, es1 = [], []
    for seed in range(1, 17):
        o = quick_objective.with_excitation("realisation", seed=seed)
        es.append(o.energy())
        es1.append(o.energy(ROW))
    for sample, exp in ((np.array(es), quick_objective.energy()), (np.array(es1), quick_objective.energy(ROW))):
        se = sample.std(ddof=1) / math.sqrt(sample.size)
        assert abs(sample.mean() - exp) < 3 * se, (sample.mean(), exp, se)
        assert sample.std(ddof=1) > 0.05 * exp  # one realisation is a sample: ~30 % spread


def test_save_and_load_give_the_same_objective(quick_objective, tmp_path):
    """The saved folder (npy + JSON, no pickle), memory-mapped, evaluates identically."""
    from dva_coupling.objective import load_objective

    path = quick_objective.save(tmp_path / "obj")
    back = load_objective(path, verify=True)
    assert back.energy() == quick_objective.energy()
    assert back.energy(ROW) == pytest.approx(quick_objective.energy(ROW), rel=1e-12)


def test_layouts_off_the_kernel_grid_are_refused(quick_objective):
    with pytest.raises(ValueError, match="not a precomputed floor position"):
        quick_objective.energy(AbsorberRow(Absorber(800.0, 31.0, 2e4), y=-2.45, spacing=4.5, count=15))
    with pytest.raises(ValueError, match="multiples of"):
        quick_objective.energy(AbsorberRow(Absorber(800.0, 31.0, 2e4), y=-2.95, spacing=4.3, count=15))
