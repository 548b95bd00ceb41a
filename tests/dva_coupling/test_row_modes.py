"""The coupling of identical absorbers diagonalised (dva_coupling/row_modes.py, issue 17): the modal kernel against
its twin, the guard on a defective H, the energies against the direct solve on random layouts (quick grid here,
the full seed grid in a slow test), and the GA against the solve-based path."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from dva_coupling import Absorber, AbsorberRow
from dva_coupling.absorber import as_layout
from dva_coupling._kernels import _energy_modal_kernel
from dva_coupling.row_modes import modal_tables_expected, row_modes
from tests.twins.naive_coupling import energy_expected, energy_modal

RTOL = 1e-10


def _crandn(rng, *shape):
    return rng.standard_normal(shape) + 1j * rng.standard_normal(shape)


def _complex_symmetric(rng, M, n, scale=0.01):
    h = _crandn(rng, M, n, n) * scale
    return 0.5 * (h + np.swapaxes(h, 1, 2))


def _hermitian_psd(rng, M, n):
    a = _crandn(rng, M, n, n)
    return a @ np.conj(np.swapaxes(a, 1, 2))


def test_modal_kernel_equals_its_twin():
    """_energy_modal_kernel (upper triangle of the Hermitian T) equals the plain full-matrix twin; NaN where not ok."""
    rng = np.random.default_rng(3)
    M, n = 40, 9
    lam = _crandn(rng, M, n) * 1e-3
    ks = _crandn(rng, M) * 50.0
    t = _hermitian_psd(rng, M, n)
    beta = _crandn(rng, M, n)
    c0 = rng.random(M) * 1e3
    ok = rng.random(M) > 0.2
    out = np.empty(M)
    status = np.zeros(M, np.int64)
    for ksolve in (ks, np.full(M, 40.0 + 0j)):                 # k_s = k* and the reading "K_d"
        _energy_modal_kernel(lam, ksolve, ks, c0, beta, t, ok, out, status)
        ref = energy_modal(lam, ksolve, ks, c0, beta, t, ok)
        assert np.array_equal(np.isnan(out), ~ok) and not status.any()
        np.testing.assert_allclose(out[ok], ref[ok], rtol=1e-13)


def test_row_modes_decompose_and_the_centrosymmetric_split():
    """H = V Λ V⁻¹ to rounding for random complex symmetric H, with the guard passing; a symmetric Toeplitz H (one
    row on one floor line) takes the half-size even/odd split and gives the same eigenvalues as the full problem."""
    rng = np.random.default_rng(4)
    for n in (1, 5, 8, 15):
        h = _complex_symmetric(rng, 30, n)
        m = row_modes(h)
        assert m.ok.all() and m.residual.max() < 1e-13
        np.testing.assert_allclose(m.v * m.lam[:, None, :] @ m.u, h, atol=1e-14)
        # symmetric Toeplitz: H_ab = t(|a − b|)
        col = _crandn(rng, 30, n) * 0.01
        i = np.arange(n)
        ht = col[:, np.abs(i[:, None] - i[None, :])]
        m = row_modes(ht)
        assert m.ok.all()
        ref = np.linalg.eigvals(ht)
        for w in range(30):
            np.testing.assert_allclose(np.sort_complex(m.lam[w]), np.sort_complex(ref[w]), atol=1e-15)
        np.testing.assert_allclose(m.v * m.lam[:, None, :] @ m.u, ht, atol=1e-14)


def _defective(rng, M, n, bad):
    """Complex symmetric H per frequency; at the indices ``bad`` with a Jordan block of size 2 (defective): Qᵀ(λ₀I +
    N ⊕ diag) Q with Q real orthogonal and N = [[1, i], [i, −1]] (nilpotent, its eigenvector (1, i) has vᵀv = 0)."""
    h = _complex_symmetric(rng, M, n)
    for w in bad:
        q, _ = np.linalg.qr(rng.standard_normal((n, n)))
        core = np.diag(_crandn(rng, n) * 0.01).astype(complex)
        core[:2, :2] = 0.004 * (1 + 1j) * np.eye(2) + 0.003 * np.array([[1, 1j], [1j, -1]])
        h[w] = q.T @ core @ q
    return h


def test_a_defective_h_takes_the_fallback():
    """At frequencies where H is defective the guard refuses the modal form (κ₁(V) ≳ 1e7 there); the energies of the
    modal form elsewhere and of the solve there equal the solve everywhere to 1e-10, while the modal form taken
    unguarded at the defective frequencies would miss by far more."""
    rng = np.random.default_rng(5)
    M, n, bad = 24, 6, [3, 11, 17]
    h = _defective(rng, M, n, bad)
    m = row_modes(h)
    assert np.array_equal(np.flatnonzero(~m.ok), bad)
    assert np.all(m.cond[bad] > 1e6) and np.all(m.cond[m.ok] < 1e3)
    p, czz = _hermitian_psd(rng, M, n), _hermitian_psd(rng, M, n)
    xm = _crandn(rng, M, n, n)
    ks = np.full(M, 30.0 + 5j)
    c0 = np.full(M, 1e4)
    tab = modal_tables_expected(m, xm, p, czz)
    out = np.empty(M)
    status = np.zeros(M, np.int64)
    _energy_modal_kernel(tab.lam, ks, ks, c0, tab.beta, tab.t, tab.ok, out, status)
    kk = np.broadcast_to(ks[:, None], (M, n))
    ref = energy_expected(h, kk, c0, xm, p, czz)
    out[bad] = energy_expected(h[bad], kk[bad], c0[bad], xm[bad], p[bad], czz[bad])
    np.testing.assert_allclose(out, ref, rtol=RTOL)
    loose = row_modes(h, cond_max=1e300, residual_max=1e300)
    tl = modal_tables_expected(loose, xm, p, czz)
    _energy_modal_kernel(tl.lam, ks, ks, c0, tl.beta, tl.t, tl.ok, out, status)
    assert np.max(np.abs(out[bad] - ref[bad]) / np.abs(ref[bad])) > 1e3 * RTOL


def random_layouts(obj, rng, n):
    """``n`` random one-row layouts on the objective's floor points (odd counts, or even counts on whole metres,
    which keeps the positions on the 0.5 m kernel grid), plus two of several rows."""
    fp = obj.floor_points
    out = []
    for _ in range(n):
        count = int(rng.integers(1, 16))
        steps = np.arange(0.5, 8.01, 0.5) if count % 2 else np.arange(1.0, 8.01, 1.0)
        ab = Absorber(rng.uniform(100.0, 1600.0), rng.uniform(5.0, 34.0), rng.uniform(2e3, 5e5))
        out.append(AbsorberRow(ab, float(rng.choice(fp)), float(rng.choice(steps)), count))
    ab = Absorber(800.0, 30.0, 2e4)
    out.append((AbsorberRow(ab, float(fp[1]), 2.0, 7), AbsorberRow(ab, float(fp[4]), 3.0, 9)))   # same absorber
    out.append((AbsorberRow(ab, float(fp[1]), 2.0, 7),
                AbsorberRow(Absorber(600.0, 25.0, 4e4), float(fp[4]), 3.0, 9)))                    # different
    return out


def _against_solve(obj, layouts, rtol=RTOL, all_modal=True):
    """Max relative difference of E′ (and of the per-frequency energies, relative to their largest) modal vs solve."""
    worst = worst_m = 0.0
    for lay in layouts:
        d = obj.coupling_diagnostics(lay)
        modal = obj._per_frequency(lay)
        obj.coupling = "solve"
        try:
            direct = obj._per_frequency(lay)
            e_solve = obj.energy(lay)
        finally:
            obj.coupling = "modes"
        assert d["modal"] == (not isinstance(lay, tuple) or len({r.absorber for r in lay}) == 1)
        if d["modal"] and all_modal:
            assert d["solved"].size == 0, "the guard refused a physical layout"
        worst = max(worst, abs(d["energy"] - e_solve) / e_solve)
        worst_m = max(worst_m, np.max(np.abs(modal - direct)) / np.max(np.abs(direct)))
    assert worst <= rtol and worst_m <= rtol, (worst, worst_m)
    return worst, worst_m


@pytest.mark.parametrize("which", ["quick_objective", "quick_realisation"])
def test_modal_energies_equal_the_solve_on_random_layouts(which, request):
    """Random layouts (y among the floor points, l, count, m_d, f_d, c_d) on the quick grid: E′ of the modal form
    equals the direct solve to 1e-10 relative (measured ~3e-16), per frequency too; a layout of two rows of one
    absorber is modal, one of different absorbers takes the solve."""
    obj = request.getfixturevalue(which)
    _against_solve(obj, random_layouts(obj, np.random.default_rng(11), 12))


def test_a_lowered_guard_solves_those_frequencies(quick_objective):
    """With the threshold lowered below κ₁(V) at some frequencies (public ``cond_max``), exactly those are solved
    and the energy still equals the solve; restoring the threshold restores the all-modal form."""
    obj = quick_objective
    row = AbsorberRow(Absorber(800.0, 31.0, 2e4), y=-2.95, spacing=4.5, count=15)
    cond = obj.coupling_diagnostics(row)["cond"]
    thr = float(np.median(cond))
    obj.cond_max = thr
    try:
        d = obj.coupling_diagnostics(row)
        assert np.array_equal(d["solved"], np.flatnonzero(cond > thr)) and 0 < d["solved"].size < cond.size
        _against_solve(obj, [row], all_modal=False)
    finally:
        obj.cond_max = type(obj).cond_max
    assert obj.coupling_diagnostics(row)["solved"].size == 0


def test_serial_parallel_and_order_give_the_same_bits(quick_objective, quick_realisation):
    """insertion_loss_many on 1 and 2 threads, and a fresh objective that first evaluated other geometries, give the
    same energies to the last bit (modal tables are per geometry, built from that geometry's tables only)."""
    rng = np.random.default_rng(2)
    for obj in (quick_objective, quick_realisation):
        lays = [AbsorberRow(Absorber(800.0, rng.uniform(20, 34), rng.uniform(5e3, 5e5)), -2.95, 4.5, 15)
                for _ in range(6)]
        a = obj.insertion_loss_many(lays, threads=1)
        b = obj.insertion_loss_many(lays, threads=2)
        assert np.array_equal(a, b)
        fresh = obj.with_excitation(obj.excitation, seed=obj.seed)
        fresh.energy(AbsorberRow(Absorber(800.0, 31.0, 2e4), y=0.05, spacing=1.5, count=9))
        assert fresh.energy(lays[0]) == obj.energy(lays[0])


@pytest.mark.parametrize("blocks", [2, 3])
def test_frequency_blocks_give_the_same_bits(quick_objective, quick_realisation, monkeypatch, blocks):
    """The per-geometry tables and the modal tables computed in frequency blocks on threads (the serial GA, the
    main job) and in one block (the pool's workers, ``NUMBA_NUM_THREADS=1``) are the same to the last bit, so
    are the energies: every product is per frequency (dva_coupling.objective_tables.map_frequency_blocks). Two
    rows (a cross sum per row, one C_zz block per pair of rows) and one row; both excitations."""
    import dva_coupling.objective_tables as ot

    ab = Absorber(800.0, 29.0, 3e4)
    lays = [AbsorberRow(ab, -2.95, 2.5, 13), (AbsorberRow(ab, -3.95, 1.5, 5), AbsorberRow(ab, 1.05, 3.0, 7))]
    for obj in (quick_objective, quick_realisation):
        tables = {}
        for n in (1, blocks):
            monkeypatch.setattr(ot, "_block_count", lambda n=n: n)
            fresh = obj.with_excitation(obj.excitation, seed=obj.seed)
            tables[n] = [(fresh._geometry(as_layout(lay)), fresh.energy(lay)) for lay in lays]
            for lay in lays:
                fresh._modal(fresh._geometry(as_layout(lay)))
        for (g1, e1), (g2, e2) in zip(tables[1], tables[blocks]):
            assert e1 == e2
            for name in ("P", "X", "czz", "z0", "b"):
                if name in g1:
                    assert np.array_equal(g1[name], g2[name]), name
            for f1, f2 in zip(g1["modes"][1], g2["modes"][1]):
                assert np.array_equal(f1, f2)


def test_ga_design_and_history_agree_with_the_solve(quick_objective):
    """The GA (optim.ga.minimize on optim.design's problem, the quick H25 objective, one seed) finds the same design
    and final population with the modal coupling as with the solve. The histories (best and mean per generation)
    are not bit-identical: the two paths' energies differ in the last bits (~2e-16 relative, measured), which the
    mean over a population shows; the GA's selection compares values that differ by far more, so the designs and
    populations are identical. Asserted: the histories agree to 1e-10 relative."""
    from optim.design import DesignProblem, ObjectiveFunction
    from optim.ga import minimize

    obj = quick_objective
    f = obj.frequency
    prob = DesignProblem(positions=tuple(float(y) for y in obj.floor_points), spacings=tuple(np.arange(1.0, 8.01, 0.5)),
                         frequencies=tuple(f[(f > 20) & (f < 35)]), dampings=tuple(np.geomspace(5e3, 5e5, 40)),
                         mass=800.0, count=15)
    fn = ObjectiveFunction(prob, objective=obj)
    kw = dict(seed=3, population=16, generations=8, integer_mask=prob.integer_mask)
    modal = minimize(fn, prob.bounds, **kw)
    obj.coupling = "solve"
    try:
        direct = minimize(fn, prob.bounds, **kw)
    finally:
        obj.coupling = "modes"
    assert np.array_equal(modal.x, direct.x) and np.array_equal(modal.population, direct.population)
    assert modal.f == pytest.approx(direct.f, rel=RTOL)
    np.testing.assert_allclose(modal.history, direct.history, rtol=RTOL)
    np.testing.assert_allclose(modal.fitness, direct.fitness, rtol=RTOL)


@pytest.mark.slow
def test_modal_energies_equal_the_solve_on_the_full_seed_grid():
    """As the quick-grid test, on the seed's full H25 grid (M = 682, 20 floor points), both excitations."""
    from dva_coupling import EnergyObjective

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        obj = EnergyObjective.seed_case("H25", seed=1, excitation="realisation")
    rng = np.random.default_rng(12)
    for o in (obj, obj.with_excitation("expected")):
        _against_solve(o, random_layouts(o, rng, 8))
