"""The absorber objective at the ground surface (dva_coupling.surface) on the quick H25 case, 20 m deep in a
half-space of its soil: limits, two computations of the same energy, the expected value against realisations,
Parseval for the histories."""
from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from dva_coupling import Absorber, AbsorberRow
from dva_coupling.surface import SurfaceObjective
from pip_tunnel.ground.fixed_frame import ground_fixed_frame
from pip_tunnel.presets import seed_ground
from train import Train

ROW = AbsorberRow(Absorber(800.0, 31.0, 20e3), y=-2.95, spacing=4.5, count=15)
RECEIVERS = ((0.0, 0.0), (10.0, 0.0), (25.0, 0.0))
AXLES = Train.preset("seed003").axle_positions


@pytest.fixture(scope="module")
def ground(quick_objective):
    c = quick_objective.case
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return ground_fixed_frame(seed_ground("H25", "halfspace"), c.grid, RECEIVERS,
                                  floor_points=tuple(c.floor_points), offsets=c.lattice.spec.offsets,
                                  m_max=c.omega.size, poles=c.lattice.poles, n_nodes=16)


@pytest.fixture(scope="module")
def surface(quick_objective, ground):
    return SurfaceObjective.from_objective(quick_objective, ground, axle_positions=AXLES)


def test_vanishing_absorbers_change_nothing(surface):
    """An absorber of vanishing mass leaves the surface velocity unchanged (IL → 0); the seed-size row does not."""
    tiny = AbsorberRow(Absorber(1e-6, 31.0, 20e3 * 1e-8), y=-2.95, spacing=4.5, count=15)
    assert abs(surface.insertion_loss(tiny)) < 1e-8
    assert abs(surface.insertion_loss(ROW)) > 0.05


def test_tables_equal_the_per_bin_sum(surface):
    """energy() (the geometry tables P, X, C_zz and the modal coupling), the direct solves (coupling "solve") and
    velocity_mean_square (per-frequency bin sums Y, Q) against the plain per-bin computation f = D z per
    moving-frame bin, u = u⁰ + A f, e = Σ_bins w Σ_m c_m |u|²: all four agree to 1e-8."""
    g, _, ks = surface._geometry_and_stiffness(ROW)
    c = surface.case
    n_a = ks.shape[1]
    D = ks[:, :, None] * np.linalg.inv(np.eye(n_a)[None] - g["H"] * ks[:, None, :])
    z = np.stack([c.floor_resp[:, i] * np.exp(-1j * c.k * x) for i, x in zip(g["iy"], g["xd"])], -1)
    ua = np.einsum("mra,empa->ermp", g["A"], np.einsum("mab,empb->empa", D, z))
    J, Jg = (c.floor_resp.shape[-1] - 1) // 2, (surface._u0.shape[-1] - 1) // 2
    u0 = np.zeros_like(ua)
    u0[..., J - Jg: J + Jg + 1] = surface._u0
    e_ref = np.einsum("emp,m,ermp->", c.weight, surface._w, np.abs(u0 + ua) ** 2)
    e0_ref = np.einsum("emp,m,ermp->", c.weight, surface._w, np.abs(u0) ** 2)
    assert surface.energy() == pytest.approx(e0_ref, rel=1e-8)
    assert surface.energy(ROW) == pytest.approx(e_ref, rel=1e-8)
    surface.coupling = "solve"
    try:
        assert surface.energy(ROW) == pytest.approx(e_ref, rel=1e-8)
    finally:
        surface.coupling = "modes"
    ms0, ms1 = surface.velocity_mean_square(ROW)
    fac = 2.0 * (c.grid.domega / (2 * math.pi)) / c.grid.duration * c.omega**2
    scale = surface._w * len(RECEIVERS) / fac
    assert np.sum(ms1 * scale[:, None]) / len(RECEIVERS) == pytest.approx(e_ref, rel=1e-8)
    assert np.sum(ms0 * scale[:, None]) / len(RECEIVERS) == pytest.approx(e0_ref, rel=1e-8)


@pytest.mark.validation
def test_expected_is_the_mean_of_realisations(quick_objective, ground, surface):
    """The mean over 16 profile realisations of e and e′ at the surface agrees with the expected values within
    three standard errors (bins of a stationary profile uncorrelated, rails independent), and one realisation's
    velocity histories satisfy Parseval: the time mean of v² over the period equals Σ_m 2|V_m|²Δf/T."""
    es, es1 = [], []
    for seed in range(1, 17):
        r = SurfaceObjective.from_objective(quick_objective.with_excitation("realisation", seed=seed), ground,
                                            axle_positions=AXLES)
        es.append(r.energy())
        es1.append(r.energy(ROW))
        if seed == 1:
            ms0, ms1 = r.velocity_mean_square(ROW)
            for dt in (None, r.case.grid.dt / 3):     # the grid's step, and a finer one (band-limited record)
                t, v0, v1 = r.histories(ROW, dt=dt)
                np.testing.assert_allclose(np.mean(v0**2, axis=1), ms0.sum(axis=0), rtol=1e-9)
                np.testing.assert_allclose(np.mean(v1**2, axis=1), ms1.sum(axis=0), rtol=1e-9)
            assert t[1] - t[0] == pytest.approx(r.case.grid.dt / 3, rel=1e-2)
    for sample, exp in ((np.array(es), surface.energy()), (np.array(es1), surface.energy(ROW))):
        se = sample.std(ddof=1) / math.sqrt(sample.size)
        assert abs(sample.mean() - exp) < 3 * se, (sample.mean(), exp, se)


def test_bad_input_is_refused(quick_objective, ground):
    with pytest.raises(ValueError, match="band"):
        SurfaceObjective.from_objective(quick_objective, ground, axle_positions=AXLES, band=(50.0, 10.0))
    with pytest.raises(ValueError, match="GroundFixedFrame"):
        SurfaceObjective.from_objective(quick_objective, None, axle_positions=AXLES)
    s = SurfaceObjective.from_objective(quick_objective, ground, axle_positions=AXLES)
    with pytest.raises(ValueError, match="one rail profile"):
        s.histories(ROW)
