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
    back = load_objective(path)
    assert back.energy() == quick_objective.energy()
    assert back.energy(ROW) == pytest.approx(quick_objective.energy(ROW), rel=1e-12)
    # the images of the one train's pass-by and the rails' receptance its forces used come along
    assert back.case.pole_terms is not None and back.case.meta["one_train"]
    assert np.array_equal(back.case.pole_terms.strip_res, quick_objective.case.pole_terms.strip_res)
    assert np.array_equal(back.case.axle_h, quick_objective.case.axle_h)
    # evaluate's bin sums of complex64 tables (storage rounding 6e-8 per value; measured 6e-11 apart)
    assert back.evaluate(ROW).energy_with == pytest.approx(quick_objective.evaluate(ROW).energy_with, rel=1e-8)


def test_layouts_off_the_kernel_grid_are_refused(quick_objective):
    with pytest.raises(ValueError, match="not a precomputed floor position"):
        quick_objective.energy(AbsorberRow(Absorber(800.0, 31.0, 2e4), y=-2.45, spacing=4.5, count=15))
    with pytest.raises(ValueError, match="multiples of"):
        quick_objective.energy(AbsorberRow(Absorber(800.0, 31.0, 2e4), y=-2.95, spacing=4.3, count=15))


@pytest.mark.validation
def test_floor_host_rails_equal_the_pass_by_pipeline(quick_realisation):
    """The floor host's rail response at x = 0 (lattice rows, anti-diagonal sums and the rigid-floor Kelvin tail
    beyond the structural window, dva_coupling.hosts.floor) equals the pass-by pipeline's on the moving-frame
    Green's functions (train.pipeline.passby_responses: H̃ on the (k, ω̃) grid, its own windows), for the same
    wheel/rail forces: two implementations of seed Eq. 8 at the fixed-frame ω_m. Compared for f_m ≤ 2.5 Hz
    (m ≤ 16): the pipeline's spectrum is the DFT of a history sampled at Δt = 1/80 s, and the rails' high-k tail
    (the deflection bowl, k up to ~10 rad/m, ω̃ + kv beyond π/Δt) aliases into the upper bins (5-8 % near 35 Hz
    on this grid, `aliased_fraction` 0.8 %); below m = 16 no alias partner j_p + j_q = m − N lies in the band,
    so there the two must agree to the windows' tolerance (measured 7e-5). Without the Kelvin tail a sum over a
    structural window misses the local deflection under the wheels (asserted: beyond the pipeline's window the
    tail's share is > 1e-2 of the response; the pipeline's rail outputs once stopped at that window)."""
    import warnings

    from dva_coupling.hosts.floor import rail_tail_at_x0
    from train.response import force_wavenumber_spectrum
    from train.pipeline import passby_greens, passby_responses

    c = quick_realisation.case
    g = c.grid
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        mg = passby_greens(c.model, g, f_max=c.meta["omega_tilde_max"] / (2 * math.pi * (1 + g.speed / c.model.soil.s_speed)))
        pc = passby_responses(mg, c.forces[0], c.train, x=0.0, soil_components=())
    m = np.arange(1, 17)
    cols = np.array([np.flatnonzero(g.j == mm)[0] for mm in m])
    ref = pc.structural.response_spectrum[[pc.structural_index("rail1"), pc.structural_index("rail2")]][:, cols]
    ours = c.rail_resp[0][:, : m.size]
    assert np.max(np.abs(ours - ref)) <= 1e-3 * np.max(np.abs(ref))
    # the pipeline's structural window (rails only, 1.9 rad/m) is much narrower than the lattice's (floor points
    # too: the whole grid here): beyond it the pipeline's rails are the Kelvin tail, which matters
    J_pipe = int(np.max(np.abs(g.j[mg.p_struct])))
    gfull = force_wavenumber_spectrum(c.forces[0], np.asarray(c.train.axle_positions, float), g)
    tail = rail_tail_at_x0(c.model.track, g, gfull, m, c.lattice.spec.q_max, J_pipe)
    assert np.max(np.abs(tail)) > 1e-2 * np.max(np.abs(ref))


def test_energies_do_not_depend_on_what_was_evaluated_before(quick_objective):
    """The geometry tables are built per row in fixed batches (single-precision products depend on the batch):
    a fresh objective that first evaluates other rows gives the same energy to the last bit, as a pool worker or
    a reloaded objective must for the GA to be deterministic serially and in parallel."""
    fresh = quick_objective.with_excitation("expected")
    for y, l in ((-2.95, 1.5), (0.05, 4.5), (-2.95, 8.0)):
        fresh.energy(AbsorberRow(Absorber(800.0, 31.0, 20e3), y=y, spacing=l, count=15))
    assert fresh.energy(ROW) == quick_objective.energy(ROW)


@pytest.mark.parametrize("reading", ["K_d", "no_1_over_v"])
def test_evaluate_agrees_with_energy_for_every_reading(quick_objective, reading):
    """evaluate() (bin sums Y, Q = D C_zz Dᴴ of the expected pass-by) and energy() (the geometry tables) are two
    computations of E′: they agree to 1e-8 for the readings of the seed's equations too (no_1_over_v scales the
    floor response by v in both)."""
    obj = quick_objective.with_excitation("expected", reading=reading)
    r = obj.evaluate(ROW)
    assert r.energy == pytest.approx(obj.energy(), rel=1e-10)
    assert r.energy_with == pytest.approx(obj.energy(ROW), rel=1e-8)


def test_expected_velocity_mean_square_equals_the_per_bin_sum(quick_objective):
    """velocity_mean_square (per-frequency bin sums, the images of the guided wave removed through c0, C_zz and the
    cross sums) against the plain per-bin computation: the absorber forces f = D z of every moving-frame bin,
    u = u⁰ + A f at the strip, E|V|² = Σ_bins w |ω u|² (2Δf/T), less the images of u's poles formed directly from
    u's residues and mirror values, ρ_u = ρ_u⁰ + A D (ρ_z e^{−ipx}) and u(p̄) = u⁰(p̄) + A D (z(p̄) e^{−ip̄x}) (u is
    linear in the responses), with the closed form of dva_coupling.hosts.pole_terms."""
    obj = quick_objective
    ms0, ms1 = obj.velocity_mean_square(ROW)
    g, _, ks = obj._geometry_and_stiffness(ROW)
    c = obj.case
    J, Js = (c.floor_resp.shape[-1] - 1) // 2, (c.strip_resp.shape[-1] - 1) // 2
    n_a = ks.shape[1]
    D = ks[:, :, None] * np.linalg.inv(np.eye(n_a)[None] - g["H"] * ks[:, None, :])
    z = np.stack([c.floor_resp[:, i] * np.exp(-1j * c.k * x) for i, x in zip(g["iy"], g["xd"])], -1)
    ua = np.einsum("mta,empa->etmp", g["A"][:, :, 0], np.einsum("mab,empb->empa", D, z))
    u0 = np.zeros_like(ua)
    u0[..., J - Js: J + Js + 1] = c.strip_resp[:, :, 0]
    fac = 2.0 * (c.grid.domega / (2 * math.pi)) / c.grid.duration * c.omega[:, None] ** 2
    pt = c.pole_terms
    assert pt is not None                                                # the default: one train
    p, n_t = pt.poles, ms0.shape[1]
    xd = np.asarray(g["xd"], float)
    rz = pt.floor_res[..., g["iy"]] * np.exp(-1j * p[None, :, :, None] * xd)            # (e, M, n_p, n_a)
    vz = pt.floor_val[..., g["iy"]] * np.exp(-1j * np.conj(p)[None, :, :, None] * xd)
    r0 = pt.strip_res.reshape(pt.strip_res.shape[:3] + (n_t, 6))[..., 0]                # (e, M, n_p, n_θ) u_r
    v0 = pt.strip_val.reshape(r0.shape[:3] + (n_t, 6))[..., 0]
    A0 = g["A"][:, :, 0]                                                                  # (M, n_θ, n_a)
    r1 = r0 + np.einsum("mta,mab,emjb->emjt", A0, D, rz)
    v1 = v0 + np.einsum("mta,mab,emjb->emjt", A0, D, vz)
    cp, cpb = pt.c_p[..., None], pt.c_pb[..., None]

    def images(r, v):
        return np.real(np.sum(cp * r * np.conj(v) + cpb * v * np.conj(r), axis=(0, 2)))  # (M, n_θ)

    ref0 = fac * (np.einsum("emp,etmp->mt", c.weight, np.abs(u0) ** 2) - images(r0, v0))
    ref1 = fac * (np.einsum("emp,etmp->mt", c.weight, np.abs(u0 + ua) ** 2) - images(r1, v1))
    # 1e-8: the tables sum complex64 products in another order (storage rounding 6e-8 per value)
    assert np.max(np.abs(ms0 - ref0)) <= 1e-8 * np.max(ref0)
    assert np.max(np.abs(ms1 - ref1)) <= 1e-8 * np.max(ref1)
    assert np.max(np.abs(ms1 - ms0)) > 1e-3 * np.max(ref0)   # the row changes the levels
    assert np.max(np.abs(images(r1, v1))) * np.max(fac) > 1e-2 * np.max(ref1)   # and the images count


def test_release_tables_changes_no_value(quick_objective, tmp_path):
    """release_tables (the main job before its strong-coupling check) drops the geometry tables and gives back
    the pages of the memory-mapped arrays: the next evaluations rebuild them from the same bytes, bit for bit."""
    obj = quick_objective.load(quick_objective.save(tmp_path / "o"))
    before = (obj.energy(), obj.energy(ROW))
    assert obj._geo
    obj.release_tables()
    assert not obj._geo
    assert (obj.energy(), obj.energy(ROW)) == before


def test_the_cross_sums_leave_out_only_bins_that_do_not_count(quick_objective):
    """The expected cross sums run over each frequency's kept bins (objective_tables.cross_bins, default
    tolerance CROSS_BIN_TOL = 1e-10 of the frequency's largest term). Against the whole soil window (tol = 0), on
    one and two rows and through both computations of E′ (energy(): the geometry tables; evaluate(): the bin
    sums): the default gives the same energies to 1e-12 with fewer bins, and even tol = 1e-3, which drops more
    than a third of the quick grid's bins, stays within 1e-7 (measured: 3e-9; the default on the full S25 grid,
    169 of 617 bins: 1.4e-11)."""
    from collections import OrderedDict
    import copy

    def with_tol(tol):
        o = copy.copy(quick_objective)
        o._geo = OrderedDict()
        o._cross_tables(tol=tol)
        return o

    full, coarse = with_tol(0.0), with_tol(1e-3)
    n_ps = quick_objective.case.strip_resp.shape[-1]
    assert full._cross_bins.shape[1] == n_ps
    assert quick_objective._cross_bins.shape[1] < n_ps
    assert coarse._cross_bins.shape[1] < 0.65 * n_ps
    two = [ROW, AbsorberRow(Absorber(500.0, 45.0, 10e3), y=1.05, spacing=2.0, count=5)]
    for layout in (ROW, two, AbsorberRow(Absorber(800.0, 28.0, 40e3), y=0.05, spacing=8.0, count=15)):
        ref = full.energy(layout)
        assert quick_objective.energy(layout) == pytest.approx(ref, rel=1e-12)
        assert coarse.energy(layout) == pytest.approx(ref, rel=1e-7)
        assert coarse.energy(layout) != ref
    ref = full.evaluate(ROW).energy_with
    assert quick_objective.evaluate(ROW).energy_with == pytest.approx(ref, rel=1e-12)
    assert coarse.evaluate(ROW).energy_with == pytest.approx(ref, rel=1e-7)


def test_cross_bins_hold_every_bin_above_the_tolerance():
    """cross_bins on a synthetic sum whose terms are a Gaussian in the bin at each frequency (centre and width
    varying with the frequency): the kept bins are consecutive, as many at every frequency, inside the soil
    window, and hold every bin whose term reaches tol times the frequency's largest; tol = 0 keeps the whole
    window; a component that is zero adds no bins; a tolerance outside [0, 1) is refused."""
    from dva_coupling.objective_tables import cross_bins

    M, J, Js = 6, 40, 25
    p = np.arange(-J, J + 1)
    centre, width = np.linspace(-10, 12, M), np.linspace(2.0, 4.0, M)
    g = np.exp(-0.5 * ((p[None] - centre[:, None]) / width[:, None]) ** 2)        # (M, 2J + 1)
    weight = np.stack([g, 0.5 * g])
    floor = np.ones((2, 3, M, 2 * J + 1), complex)
    strip = np.ones((2, 2, 6, M, 2 * Js + 1), complex)
    strip[:, 1, 4] *= 1e-30                                                          # another unit: judged alone
    strip[:, :, 5] = 0.0                                                             # zero: adds no bins
    tol = 1e-6
    bins = cross_bins(weight, floor, strip, tol)
    assert bins.shape[0] == M and np.all(np.diff(bins, axis=1) == 1)
    assert bins.min() >= J - Js and bins.max() <= J + Js
    for m in range(M):
        need = np.flatnonzero(g[m, J - Js: J + Js + 1] >= tol * g[m, J - Js: J + Js + 1].max()) + J - Js
        assert set(need) <= set(bins[m])
    widest = max(np.ptp(np.flatnonzero(g[m, J - Js: J + Js + 1] >= tol * g[m, J - Js: J + Js + 1].max())) + 1
                 for m in range(M))
    assert bins.shape[1] == widest
    assert np.array_equal(cross_bins(weight, floor, strip, 0.0), np.broadcast_to(np.arange(J - Js, J + Js + 1),
                                                                                   (M, 2 * Js + 1)))
    weight[:, 2] = 0.0                                    # a frequency without terms keeps no more than the others
    assert cross_bins(weight, floor, strip, tol).shape[1] <= bins.shape[1]
    with pytest.raises(ValueError, match=r"tol must be in \[0.0, 1.0\)"):
        cross_bins(weight, floor, strip, 1.0)
