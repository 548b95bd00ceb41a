"""The insertion loss under strong coupling over several rail-profile realisations (issue 20, item 4):
:func:`dva_coupling.strong.strong_insertion_loss` and its estimators."""
from __future__ import annotations

import math

import numpy as np
import pytest

from dva_coupling import Absorber, AbsorberRow
from dva_coupling.strong import MAX_SEEDS, StrongInsertionLoss, strong_coupling, strong_insertion_loss

ROW = AbsorberRow(Absorber(800.0, 31.0, 20e3), y=-2.95, spacing=4.5, count=15)


def _result(e, ew, es, seeds=None):
    n = len(e)
    return StrongInsertionLoss(tuple(range(n)) if seeds is None else seeds, np.asarray(e, float),
                               np.asarray(ew, float), np.asarray(es, float), np.ones(n, int), np.zeros(n), 1e-6)


@pytest.mark.validation
def test_a_vanishing_absorber_has_no_insertion_loss_under_either_coupling(quick_objective):
    """Seed 003 Eq. 37, IL = 10 log10(E/E′): with m_d → 0 the absorbers' dynamic stiffness k* = −ω² m_d (k_d +
    iωc_d)/(k_d + iωc_d − ω² m_d) (seed Eq. 16) vanishes, so E′ = E under weak and strong coupling alike, per
    realisation and for the ratio of the mean energies; the strong forces are the weak ones."""
    tiny = AbsorberRow(Absorber(1e-6, 31.0, 20e-3), y=-2.95, spacing=4.5, count=15)
    r = strong_insertion_loss(quick_objective, tiny, [3, 4])
    assert r.n == 2 and r.seeds == (3, 4)
    assert np.all(np.abs(r.il_weak_dB) < 1e-6) and np.all(np.abs(r.il_strong_dB) < 1e-6)
    assert abs(r.insertion_loss_weak_dB) < 1e-6 and abs(r.insertion_loss_strong_dB) < 1e-6
    assert abs(r.strong_minus_weak_dB) < 1e-6 and np.all(r.force_change < 1e-8)
    assert r.energy_J[0] != pytest.approx(r.energy_J[1], rel=1e-3)  # two different profiles


@pytest.mark.validation
def test_one_seed_is_strong_coupling_of_that_realisation(quick_objective, quick_realisation):
    """The per-seed numbers are :func:`dva_coupling.strong.strong_coupling` on the realisation objective of that
    seed (tests/dva_coupling/test_strong.py checks it against the objective's weak energies), whether built from
    the expected objective or given as that realisation; the weak E, E′ are those of
    :meth:`~dva_coupling.EnergyObjective.energy` (the GA's weak coupling)."""
    ref = strong_coupling(quick_realisation, ROW, tol=1e-8)
    for obj in (quick_objective, quick_realisation):
        r = strong_insertion_loss(obj, ROW, [1], tol=1e-8)
        assert r.n == 1 and r.seeds == (1,)
        assert r.energy_J[0] == pytest.approx(ref.energy, rel=1e-12)
        assert r.energy_weak_J[0] == pytest.approx(ref.energy_weak, rel=1e-12)
        assert r.energy_strong_J[0] == pytest.approx(ref.energy_strong, rel=1e-9)
        assert r.il_strong_dB[0] == pytest.approx(ref.insertion_loss_strong, abs=1e-8)
        assert r.insertion_loss_strong_dB == pytest.approx(ref.insertion_loss_strong, abs=1e-8)
        assert r.insertion_loss_weak_dB == pytest.approx(ref.insertion_loss_weak, abs=1e-8)
        assert math.isnan(r.insertion_loss_strong_se_dB)  # one sample: no standard error
    assert r.energy_weak_J[0] == pytest.approx(quick_realisation.energy(ROW), rel=1e-6)
    assert r.energy_J[0] == pytest.approx(quick_realisation.energy(), rel=1e-6)
    # the default GMRES tolerance (1e-6) against 1e-8: the IL moves by far less than any SE
    loose = strong_insertion_loss(quick_realisation, ROW, [1])
    assert loose.insertion_loss_strong_dB == pytest.approx(ref.insertion_loss_strong, abs=1e-4)


def test_means_and_standard_errors_against_a_hand_computation():
    """The estimators of the docstring of StrongInsertionLoss, by hand on four realisations: IL of the mean
    energies 10 log10(ΣE/ΣE′); its SE by the delta method for a ratio of means (Cochran, Sampling Techniques,
    3rd ed., §6.3; Casella & Berger §5.5.4): Var ln(ā/b̄) ≈ (s_a²/ā² + s_b²/b̄² − 2 s_ab/(ā b̄))/n with the
    sample (co)variances (ddof 1), here from np.cov; the strong-minus-weak difference 10 log10(ΣE′_w/ΣE′_s)
    with the same paired SE; IL_strong of the expected energy = exact weak IL + that difference."""
    e = np.array([1.25, 2.95, 2.41, 3.04])
    ew = np.array([1.07, 1.68, 1.92, 1.83])
    es = np.array([1.01, 1.71, 1.76, 1.78])
    r = _result(e, ew, es, seeds=(5, 6, 7, 8))

    def by_hand(a, b):
        n = a.size
        (saa, sab), (_, sbb) = np.cov(a, b, ddof=1)
        var = (saa / a.mean() ** 2 + sbb / b.mean() ** 2 - 2 * sab / (a.mean() * b.mean())) / n
        return 10 * math.log10(a.sum() / b.sum()), 10 / math.log(10) * math.sqrt(var)

    for (a, b), il, se in (((e, ew), r.insertion_loss_weak_dB, r.insertion_loss_weak_se_dB),
                           ((e, es), r.insertion_loss_strong_dB, r.insertion_loss_strong_se_dB),
                           ((ew, es), r.strong_minus_weak_dB, r.strong_minus_weak_se_dB)):
        h_il, h_se = by_hand(a, b)
        assert il == pytest.approx(h_il, rel=1e-12) and se == pytest.approx(h_se, rel=1e-12)
    assert r.il_weak_dB == pytest.approx(10 * np.log10(e / ew), rel=1e-12)
    assert r.il_strong_dB == pytest.approx(10 * np.log10(e / es), rel=1e-12)
    assert r.strong_minus_weak_dB == pytest.approx(r.insertion_loss_strong_dB - r.insertion_loss_weak_dB, abs=1e-12)
    v, se = r.strong_from_weak(1.13)
    assert v == pytest.approx(1.13 + r.strong_minus_weak_dB) and se == r.strong_minus_weak_se_dB
    d = r.summary()
    assert d["strong_realisations"] == 4 and d["profile_seeds"] == [5, 6, 7, 8]
    assert d["insertion_loss_strong_se_dB"] == pytest.approx(r.insertion_loss_strong_se_dB)
    t = r.table()
    assert t["profile_seed"].tolist() == [5, 6, 7, 8] and set(t) <= set(r.units()) | {"profile_seed",
                                                                                      "gmres_products"}
    one = _result(e[:1], ew[:1], es[:1]).summary()
    assert one["insertion_loss_weak_se_dB"] is None and one["strong_minus_weak_se_dB"] is None


def test_the_delta_method_standard_error_matches_the_spread_of_repeated_estimates():
    """The SE means what it says: over 2000 repeated draws of n = 16 paired, correlated, log-normal energies
    (the shape of the realisations' scatter, ~30 % in E), the standard deviation of the IL of the mean energies
    equals the mean delta-method SE within 10 % (a Monte Carlo check of the delta method, Casella & Berger
    §5.5.4)."""
    rng = np.random.default_rng(20)
    il, se = [], []
    for _ in range(2000):
        z = rng.standard_normal((2, 16))
        e = np.exp(0.3 * z[0])
        ew = 0.75 * np.exp(0.3 * (0.9 * z[0] + math.sqrt(1 - 0.81) * z[1]))
        r = _result(e, ew, ew * 0.95)
        il.append(r.insertion_loss_weak_dB)
        se.append(r.insertion_loss_weak_se_dB)
    assert np.std(il, ddof=1) == pytest.approx(np.mean(se), rel=0.10)


@pytest.mark.parametrize("seeds, match", [
    ([], r"1 to 64 profile seeds, got 0"),
    (list(range(MAX_SEEDS + 1)), r"1 to 64 profile seeds, got 65"),
    ([1, -2], r"seeds\[1\] must be a non-negative integer, got -2"),
    ([1.5], r"seeds\[0\] must be a non-negative integer, got 1.5"),
    ([True], r"seeds\[0\] must be a non-negative integer, got True"),
    ([3, 4, 3], r"distinct, got 3 more than once"),
    ("12", r"sequence of 1 to 64 distinct non-negative integers, got '12'"),
    (7, r"sequence of 1 to 64 distinct non-negative integers, got 7"),
])
def test_bad_seeds_are_refused_naming_the_value_and_the_range(seeds, match):
    """Input checks (docs/design.md §1: every error names the field, the value and the allowed range): the seeds
    are checked before anything is computed, so no objective is needed to see the error."""
    with pytest.raises(ValueError, match=match):
        strong_insertion_loss(None, ROW, seeds)


def test_a_loaded_objective_or_another_reading_is_refused():
    """A loaded objective keeps neither the model nor the structure tables (dva_coupling/objective.py,
    load_objective); the strong solve couples with the corrected equations only (docs/theory.md §10)."""
    from types import SimpleNamespace

    loaded = SimpleNamespace(reading="corrected", model=None, excitation="expected",
                             case=SimpleNamespace(model=None, lattice=SimpleNamespace()))
    with pytest.raises(ValueError, match="built in this process"):
        strong_insertion_loss(loaded, ROW, [1])
    with pytest.raises(ValueError, match="reading 'K_d'"):
        strong_insertion_loss(SimpleNamespace(reading="K_d"), ROW, [1])


def test_axle_receptance_is_computed_once_per_lattice(quick_objective):
    """``dva_coupling.hosts.floor.axle_receptance``: the forces of every profile seed and the strong solves on one
    lattice share one H_r. Checked against a direct :func:`train.forces.axle_rail_receptance` of the lattice's
    H̃ (seed Eq. 5), bit for bit, with the rails' poles of one train (the default objective's) and without them
    (the periodic pass-by, another entry); the shared array is read-only; other axle positions are another
    entry; the memo goes with its lattice, and a lattice loaded again adopts the case's own H_r."""
    import gc

    from threadpoolctl import threadpool_limits

    from dva_coupling.hosts import floor
    from pip_tunnel.moving_frame.moving_poles import moving_rail_poles
    from train.forces import axle_rail_receptance

    c = quick_objective.case
    lat, track, grid, model = c.lattice, c.model.track, c.grid, c.model
    x = np.asarray(c.train.axle_positions, float)
    hr, info = floor.axle_receptance(lat, track, grid, x, model=model)
    again, _ = floor.axle_receptance(lat, track, grid, x, model=model)
    assert again is hr and not hr.flags.writeable
    h = lat.rails_h_tilde(track.rail, track.fastener)
    band = np.flatnonzero(np.abs(grid.omega) <= lat.spec.omega_tilde_max)
    rp = moving_rail_poles(model, grid, h, band, k_limit=(min(lat.spec.n_struct_rows, grid.n // 2) - 0.5) * grid.dk)
    with threadpool_limits(1):          # as axle_receptance: the products' bits depend on the thread count
        direct = axle_rail_receptance(h, grid.k, x, wrap_tol=np.inf, poles=[rp.of_column(q) for q in range(grid.n)])
        plain = axle_rail_receptance(h, grid.k, x, wrap_tol=np.inf)
    assert np.array_equal(hr, direct) and info["wrap"] == c.meta["rail_wrap"]
    periodic, info_p = floor.axle_receptance(lat, track, grid, x)
    assert np.array_equal(periodic, plain) and info_p["wrap"] > 5 * info["wrap"]
    other, _ = floor.axle_receptance(lat, track, grid, x[:4])
    assert other.shape == (grid.n, 8, 8)
    import dataclasses

    copy = dataclasses.replace(lat)
    # the same Green's functions as another object (loaded again): the case's own H_r is adopted, not recomputed
    assert c.axle_h is hr and floor.adopt_axle_receptance(copy, track, grid, x, c)
    adopted, info_a = floor.axle_receptance(copy, track, grid, x, model=model)
    assert np.array_equal(adopted, hr) and adopted is not hr and info_a["wrap"] == info["wrap"]
    assert not floor.adopt_axle_receptance(copy, track, grid, x[:4], c)     # other axles: not that receptance
    floor.axle_receptance(copy, track, grid, x)
    key = id(copy)
    assert key in floor._AXLE_RECEPTANCES
    del copy
    gc.collect()
    assert key not in floor._AXLE_RECEPTANCES
