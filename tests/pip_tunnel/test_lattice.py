"""The double-deck model on the fixed-frame lattice (pip_tunnel.moving_frame.lattice): values, symmetries, window-free kernels.

Reference for the kernels: an independent composite Gauss-Legendre quadrature of (1/π)∫_0^K H̄(k, ω) cos(kx) dk
with the model evaluated on panels of 0.01 rad/m graded down to the distance of each near-real pole from the
real axis (no pole subtraction, no lattice): it resolves the tunnel/floor waves of the undamped concrete that a
plain sum on the pass-by grid misses (at 20 Hz a pole at k = 0.3832 − 0.0006i rad/m, Δk = 0.029 rad/m).
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from pip_tunnel.moving_frame.lattice import SOIL_PARITY, LatticeSpec, lattice_greens
from pip_tunnel.moving_frame import MovingFrameGrid
from pip_tunnel.moving_frame.greens import moving_frame_greens, structural_k_window
from pip_tunnel.presets import seed_case
from tests.references.graded_quadrature import graded_nodes

YS = (2.95, -1.05, 0.25)
SEP = tuple(np.arange(0.0, 60.1, 4.5))


@pytest.fixture(scope="module")
def quick_lattice():
    m = seed_case("H25")
    v = 25.0
    grid = MovingFrameGrid(512, 1 / 60, v)
    wmax = 2 * math.pi * 25 * (1 + v / m.soil.s_speed)
    strip = tuple((12.0, t) for t in np.linspace(0, np.pi, 5))
    kst = structural_k_window(m, v, wmax, float(np.abs(grid.k).max()), 1e-4, YS, YS)
    spec = LatticeSpec(grid, YS, strip, wmax, 2 * math.pi * 25, kst, SEP, SEP[:7], naive_kernels=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return m, lattice_greens(m, spec)


def _reference(model, w, poles, K, x, receiver):
    kq, wq = graded_nodes(K, poles)
    g = model.greens(kq, np.full(kq.size, w), [("floor", 2.95)], [receiver])
    vals = g[receiver, ("floor", 2.95)]
    if vals.ndim > 1:
        return vals, kq, wq
    return (vals * wq) @ np.cos(np.outer(kq, x)) / math.pi


def test_lattice_values_are_model_values(quick_lattice):
    """Stored rail-source values equal direct evaluations (a direct and an interpolated row), and the moving-
    frame rail receptance assembled from the quadrant equals moving_frame_greens' on the same windows."""
    model, lg = quick_lattice
    g = lg.spec.grid
    for j, m in ((7, 40), (200, 150)):
        st, _ = model.evaluate(np.array([g.dk * j]), np.array([g.domega * m]), ["rail1", "rail2"],
                               ["rail1", ("floor", 2.95)])
        assert lg.struct[lg.struct_index("rail1", 0), j, m] == pytest.approx(st[0, 0, 0], rel=1e-4)
        assert lg.struct[lg.struct_index(("floor", 2.95), 1), j, m] == pytest.approx(st[1, 1, 0], rel=1e-4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        mg = moving_frame_greens(model, g, ["rail1", "rail2"], ["rail1", "rail2"],
                                 omega_tilde_max=lg.spec.omega_tilde_max, k_max=lg.spec.k_struct, tol=1e-4)
    a = lg.rails_h_tilde(model.track.rail, model.track.fastener)
    b = mg.rails_h_tilde(model.track.rail, model.track.fastener)
    assert np.max(np.abs(a - b)) / np.max(np.abs(b)) < 2e-4


def test_soil_parity(quick_lattice):
    """H̄(−k, ω) = P H̄(k, ω) with P = +1 for u_r, u_θ, t_r, t_θ and −1 for u_x, t_x (x → −x symmetry)."""
    model, _ = quick_lattice
    k = np.array([0.4, -0.4])
    g = model.greens(k, np.full(2, 2 * math.pi * 20), ["rail1"], [("soil", 12.0, 1.0)])
    v = g[("soil", 12.0, 1.0), "rail1"]
    assert np.allclose(v[1], SOIL_PARITY * v[0], rtol=1e-10)


@pytest.mark.validation
@pytest.mark.parametrize("f_col", [60, 171])
def test_fixed_frame_kernels_are_window_free(quick_lattice, f_col):
    """Floor-to-floor and floor-to-rail kernels at 7 Hz (column 60) and 20 Hz (column 171) agree with the
    independent quadrature within 1e-3 of their peak (measured 1e-4 and 3e-5); at 20 Hz the plain k-sum on the
    grid (periodic images of the row) is off by far more than that (measured ~900 %)."""
    model, lg = quick_lattice
    g = lg.spec.grid
    w = f_col * g.domega
    K = g.dk * (lg.spec.n_struct_rows - 1)
    x = np.asarray(SEP)
    for rec, idx in ((("floor", 2.95), 0), (("floor", -1.05), 1)):
        ref = _reference(model, w, lg.poles[f_col], K, x, rec)
        ours = lg.kernel_ff[idx, 0, f_col]
        assert np.max(np.abs(ours - ref)) / np.max(np.abs(ref)) < 1e-3
        if f_col == 171:
            naive = lg.kernel_ff_naive[idx, 0, f_col]
            assert np.max(np.abs(naive - ref)) / np.max(np.abs(ref)) > 0.1
    ref = _reference(model, w, lg.poles[f_col], K, x[:7], "rail1")
    assert np.max(np.abs(lg.kernel_rails[0, 0, f_col] - ref)) / np.max(np.abs(ref)) < 1e-3


@pytest.mark.validation
def test_strip_kernels_are_window_free(quick_lattice):
    """Floor-to-strip kernels (u_r even, t_x odd in k) at 20 Hz against the quadrature over the soil window.

    The strip responses carry the soil's branch points k_p, k_s; with the soil damping of Table 1 they lie
    |Im k_s| = ξ_s k_s ≈ 0.012 rad/m ≈ 0.4 Δk from the real axis and are left to the trapezoid sum
    (``SHARP_POLE_WIDTH`` = 0.5 Δk, pip_tunnel.config): their images cost a few 1e-3 (measured 4e-3 for t_x,
    1e-3 for u_r), the bound here; the guided-wave pole itself is subtracted."""
    model, lg = quick_lattice
    g = lg.spec.grid
    m = 171
    w = m * g.domega
    rec = ("soil", 12.0, float(np.linspace(0, np.pi, 5)[1]))
    decay = math.log(1.0 / lg.spec.tol) / (12.0 - model.radius)
    J_m = int(math.floor(math.sqrt((w / model.soil.s_speed) ** 2 + decay**2) / g.dk))
    K = g.dk * J_m
    vals, kq, wq = _reference(model, w, lg.poles[m], K, None, rec)
    x = np.asarray(SEP[:7])
    for comp, trig in ((0, np.cos), (5, np.sin)):
        ref = (vals[:, comp] * wq) @ trig(np.outer(kq, x)) / math.pi * (1 if comp == 0 else -1j)
        ours = lg.kernel_strip[0, 1, comp, m]
        assert np.max(np.abs(ours - ref)) / np.max(np.abs(ref)) < 6e-3


def test_saved_lattice_is_exact_and_a_damaged_one_is_recomputed(quick_lattice, tmp_path):
    """save_lattice/load_lattice give back every array bit for bit (memory-mapped) and the spec exactly; one flipped
    byte in a kernel file, or the floor positions reversed in header.json, is caught on load: load_cached (what a
    cache does) warns once naming the folder and removes it, and the lattice saved afresh loads equal again."""
    import dataclasses
    import json

    from pip_tunnel.moving_frame.lattice import load_lattice, save_lattice
    from pip_tunnel.store import CacheWarning, load_cached

    _, lg = quick_lattice
    path = save_lattice(lg, tmp_path / "lattice")

    def same(back):
        assert back.spec == lg.spec and back.struct_labels == lg.struct_labels
        for f in dataclasses.fields(lg):
            x, y = getattr(lg, f.name), getattr(back, f.name)
            if isinstance(x, np.ndarray):
                assert x.dtype == y.dtype and np.array_equal(x, y), f.name
        assert all(np.array_equal(a, b) for a, b in zip(lg.poles, back.poles))

    same(load_lattice(path))

    def flip(p):
        f = p / "kernel_ff.npy"
        data = bytearray(f.read_bytes())
        data[len(data) // 3] ^= 0x08
        f.write_bytes(bytes(data))

    def reverse_floor(p):
        h = json.loads((p / "header.json").read_text())
        h["content"]["floor_points"].reverse()
        (p / "header.json").write_text(json.dumps(h))

    for damage, reason in ((flip, "kernel_ff.npy: content does not match its sha256"),
                           (reverse_floor, "header content does not match")):
        damage(path)
        with pytest.warns(CacheWarning) as rec:
            assert load_cached(path, load_lattice, what="cached lattice") is None
        assert len(rec) == 1 and f"cached lattice {path}" in str(rec[0].message) and reason in str(rec[0].message)
        assert not path.exists()
        save_lattice(lg, path)
        same(load_lattice(path))


def test_smaller_chunks_change_only_the_last_bits(quick_lattice, monkeypatch):
    """A lattice evaluated in chunks of fewer columns (``SOIL_POINTS_PER_CHUNK``, which caps the soil points of
    one model call to bound the memory of soft-soil lattices) holds the same values to rounding: the chunks group
    the points of the model calls, not what is computed. Here 3 columns per chunk against 48."""
    import pip_tunnel.moving_frame.lattice as lattice

    m, lat = quick_lattice
    monkeypatch.setattr(lattice, "SOIL_POINTS_PER_CHUNK", 3 * (lat.meta["J_soil"] + 1))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        small = lattice_greens(m, lat.spec)
    assert small.meta["points"] == lat.meta["points"]
    for name in ("struct", "strip", "kernel_ff", "kernel_strip", "kernel_rails"):
        a, b = getattr(lat, name), getattr(small, name)
        scale = np.max(np.abs(a))
        # complex64 tables: a last-bit change of single precision; complex128: of double precision
        tol = 1e-6 if a.dtype == np.complex64 else 1e-12
        assert np.max(np.abs(a - b)) <= tol * scale, name
