"""The tunnel in the ground on the fixed-frame lattice (pip_tunnel.ground.fixed_frame): rail transfers and the
floor-to-ground kernels of the absorber stage.

Reference for the kernels: an independent composite Gauss-Legendre quadrature of the k integral of the ground
response to a floor point load, (1/π)∫_0^K H̄(k, ω) cos(kx) dk (u_z, even in k) and −(i/π)∫_0^K H̄ sin(kx) dk
(u_x, odd), with :meth:`TunnelInGround.greens` (the fictitious force method evaluated directly at every node: no
ω interpolation of the ground, no lattice, no pole subtraction) on panels graded down to the distance of each
near-real pole of the floor from the real axis (as tests/pip_tunnel/test_lattice.py does for the full space).
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from pip_tunnel.ground.fixed_frame import ground_fixed_frame, ground_window
from pip_tunnel.moving_frame import MovingFrameGrid
from pip_tunnel.moving_frame.greens import structural_k_window
from pip_tunnel.moving_frame.lattice import LatticeSpec, lattice_greens
from pip_tunnel.presets import seed_ground
from tests.references.graded_quadrature import graded_nodes

Y_FLOOR = 2.95
RECEIVERS = ((0.0, 0.0), (15.0, 0.0))
OFFSETS = tuple(np.arange(0.0, 27.1, 4.5))


@pytest.fixture(scope="module")
def ground_ff():
    tunnel = seed_ground("H25", "halfspace")
    m, v = tunnel.model, 25.0
    grid = MovingFrameGrid(512, 1 / 60, v)
    wmax = 2 * math.pi * 25 * (1 + v / m.soil.s_speed)
    kst = structural_k_window(m, v, wmax, float(np.abs(grid.k).max()), 1e-4, (Y_FLOOR,), (Y_FLOOR,))
    spec = LatticeSpec(grid, (Y_FLOOR,), (), wmax, 2 * math.pi * 25, kst, OFFSETS, OFFSETS)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        lat = lattice_greens(m, spec)
        gf = ground_fixed_frame(tunnel, grid, RECEIVERS, floor_points=(Y_FLOOR,), offsets=OFFSETS,
                                m_max=spec.m_max, poles=lat.poles, components=("u_x", "u_z"), n_nodes=24)
    return tunnel, grid, lat, gf


def _quadrature(tunnel, w, poles, K, receiver):
    """Nodes, weights and H̄ (n, 3) of the reference quadrature (module docstring) on (0, K)."""
    kq, wq = graded_nodes(K, poles)
    g = tunnel.greens(kq, w, sources=[("floor", Y_FLOOR)], receivers=[receiver])   # (n, 1, 1, 3)
    return kq, wq, g[:, 0, 0]


@pytest.mark.validation
@pytest.mark.parametrize("col", [59, 170])
def test_floor_to_ground_kernels_are_window_free(ground_ff, col):
    """Kernels at 7 Hz (column 60) and 20 Hz (column 171) at the surface above the tunnel and 15 m aside against
    the independent quadrature, relative to their peak: within 10 % at 7 Hz and 6 % at 20 Hz (measured 7.3 % and 3.2 % above the
    tunnel, 8.4 % and 5.5 % 15 m aside). What remains is
    known (pip_tunnel.ground.fixed_frame, "Accuracy"): the images of the surface's Rayleigh wave at the window
    length L = 213 m, not subtracted (the trapezoid sum of the exact integrand on the grid rows, with the floor's
    poles subtracted, is itself 6.6 % off at 7 Hz, 0.9 % at 20 Hz), and the ω interpolation of T near the fronts of
    small k. At 20 Hz, where a floor wave's pole lies in the window, the plain k sum of the exact integrand on the
    rows (the absorber row's periodic images) is off by several times more. Only u_z is checked (the component
    the assessment uses); u_x, odd in k and small above the tunnel, was measured 15 % off at 7 Hz at y = 0."""
    tunnel, grid, lat, gf = ground_ff
    w = gf.omega[col]
    n = gf.rows[col] + 1
    K = grid.dk * (n - 1)
    x = np.asarray(OFFSETS)
    errs = []
    for r, rec in enumerate(RECEIVERS):
        kq, wq, H = _quadrature(tunnel, w, lat.poles[col + 1], K, rec)
        ref_z = (H[:, 2] * wq) @ np.cos(np.outer(kq, x)) / math.pi
        for comp, ref in ((1, ref_z),):
            ours = gf.kernels[0, r, comp, :, col]
            err = np.max(np.abs(ours - ref)) / np.max(np.abs(ref))
            assert err < (0.10 if col == 59 else 0.06), (rec, comp, err)
            errs.append(err)
        if col == 170:
            kr = grid.dk * np.arange(n)
            Hr = tunnel.greens(kr, w, sources=[("floor", Y_FLOOR)], receivers=[rec])[:, 0, 0, 2]
            wt = np.full(n, grid.dk)
            wt[0] = wt[-1] = 0.5 * grid.dk
            naive = (Hr * wt) @ np.cos(np.outer(kr, x)) / math.pi
            assert np.max(np.abs(naive - ref_z)) / np.max(np.abs(ref_z)) > 3 * max(errs)


@pytest.mark.validation
def test_rail_transfers_are_the_direct_ground_response(ground_ff):
    """H̄_{g, rail}(k_j, ω_m) (T interpolated in ω from the ground lattice's nodes, times the junction loads)
    equals TunnelInGround.greens at the same points within 1 % of the column's peak at 12 and 20 Hz (the ω
    interpolation of T, 24 nodes per row; measured 0.5 %), and is zero beyond the window K(ω_m). Below a few Hz
    the interpolation near the fronts of small k is coarser (measured 4.7 % at 2.4 Hz, column 21: a known limit,
    pip_tunnel.ground.passby)."""
    tunnel, grid, _, gf = ground_ff
    for col in (100, 170):
        n = gf.rows[col] + 1
        kr = grid.dk * np.arange(n)
        ref = tunnel.greens(kr, gf.omega[col], sources=["rail1", "rail2"], receivers=list(RECEIVERS))
        for r in range(len(RECEIVERS)):
            for i in range(2):
                ours = gf.rails[r, 1, i, :n, col]
                want = ref[:, r, i, 2]
                assert np.max(np.abs(ours - want)) <= 0.01 * np.max(np.abs(want)), (col, r, i)
        assert not np.any(gf.rails[..., n:, col])
    assert np.all(np.diff(gf.rows) >= 0)
    K = ground_window(tunnel, RECEIVERS, gf.omega, 1e-4)
    assert np.all(gf.rows == np.floor(K / grid.dk).astype(int))


def test_bad_input_names_the_parameter():
    tunnel = seed_ground("H25", "halfspace")
    grid = MovingFrameGrid(64, 1 / 60, 25.0)
    ok = dict(floor_points=(Y_FLOOR,), offsets=(0.0,), m_max=4)
    with pytest.raises(ValueError, match="offsets"):
        ground_fixed_frame(tunnel, grid, RECEIVERS, **{**ok, "offsets": (-1.0,)})
    with pytest.raises(ValueError, match="m_max"):
        ground_fixed_frame(tunnel, grid, RECEIVERS, **{**ok, "m_max": 40})
    with pytest.raises(ValueError, match="components"):
        ground_fixed_frame(tunnel, grid, RECEIVERS, **ok, components=("u_r",))
    with pytest.raises(ValueError, match="receivers"):
        ground_fixed_frame(tunnel, grid, (), **ok)
    with pytest.raises(ValueError, match="poles"):
        ground_fixed_frame(tunnel, grid, RECEIVERS, **ok, poles=[np.zeros(0)])
    with pytest.raises(ValueError, match="floor_points"):
        ground_fixed_frame(tunnel, grid, RECEIVERS, **{**ok, "floor_points": (math.nan,)})
