"""The numba kernels of the strong-coupling product (dva_coupling/_kernels.py: ``_floor_load_kernel``,
``_axle_field_kernel``) and the operator built on them (dva_coupling.strong._Operator) against plain NumPy twins.

The twins (tests/twins/naive_strong.py) are the NumPy code the kernels replaced (dva_coupling/strong.py at
c4af051: ``_floor_map`` and the ``delta_z`` closure of ``strong_coupling``): the line-load spectrum written into a
zero-padded buffer and read through a strided skew view (``_skew``, moved from strong.py to the twins),
elementwise products with complex128 copies of the tables, BLAS products over the axles; the absorber forces by
``couple`` and the contact forces by ``np.linalg.solve`` at every product. The benchmark
(benchmarks/bench_strong.py) times the kernels and the operator against them.
"""
from __future__ import annotations

import numpy as np
import pytest

from dva_coupling import strong
from dva_coupling._kernels import _axle_field_kernel, _floor_load_kernel
from tests.twins.naive_strong import TwinOperator, axle_field_twin, floor_load_twin

#: the quick H25 grid: N, J (n_p = 2J + 1), M, the band's first bin j0 and size n_q, q_max
QUICK = dict(n=512, J=255, M=224, j0=-241, n_q=483, q_max=241)
SCALE = 0.0123                       # Δk/2π of the kernels [1/m], any value


def _c(rng, *shape, dtype=complex):
    return (rng.standard_normal(shape) + 1j * rng.standard_normal(shape)).astype(dtype)


def _rel(a, b) -> float:
    """max |a − b| / max |b| (b not all zero)."""
    return float(np.abs(a - b).max() / np.abs(b).max())


# ---- kernels against twins ---------------------------------------------------------------------------------------
def _floor_case(rng, n, J, M, n_y, n_ax, dtype):
    return _c(rng, 2 * J + 1, n_ax), _c(rng, 2, n_ax, n), _c(rng, n_y, 2, 2 * J + 1, M, dtype=dtype)


@pytest.mark.parametrize("dtype", [np.complex64, np.complex128])
def test_floor_load_kernel_matches_its_numpy_twin(dtype):
    """Source: :func:`floor_load_twin` (strong._floor_map at c4af051). On the quick H25 shapes (n_p = 511, M = 224,
    N = 512, 8 axles, two floor positions; columns c0 = 1 + J + N/2, [c_lo, c_hi] = q_max ± N/2) and on the edge
    cases of the skew gather: the first and the last column of the spectra in the window (c_lo = 0, c_hi = N − 1),
    a window of one column, and windows that leave whole rows of zero padding; equal to 1e-12 relative, zero
    exactly where the twin's padding is."""
    rng = np.random.default_rng(1)
    q = QUICK
    n, J, M = q["n"], q["J"], q["M"]
    h = n // 2
    cases = [(1 + J + h, -q["q_max"] + h, q["q_max"] + h),      # the quick grid
             (1 + J + h, 0, n - 1),                              # first and last columns of the spectra
             (2 * J, 0, n - 1),                                  # column 0 exactly at m = 1, p = +J
             (J + 1, 0, n - 1),                                  # columns below 0 clipped
             (n - M, 0, n - 1),                                  # column N − 1 reached at m = M, p = −J
             (1 + J + h, h + 7, h + 7),                          # one column
             (1 + J + h, n - 3, n - 1)]                          # most rows all padding
    phase, forces, tab = _floor_case(rng, n, J, M, 2, 8, dtype)
    for c0, c_lo, c_hi in cases:
        acc = np.full((2, 2 * J + 1, M), np.nan + 0j)
        _floor_load_kernel(phase, forces, tab, SCALE, c0, c_lo, c_hi, acc)
        ref = floor_load_twin(phase, forces, tab, SCALE, c0, c_lo, c_hi)
        assert _rel(acc, ref) <= 1e-12, (c0, c_lo, c_hi)
        assert np.array_equal(acc == 0, ref == 0), (c0, c_lo, c_hi)
    # small shapes: every (c0, c_lo, c_hi) that keeps the window inside the spectra
    phase, forces, tab = _floor_case(rng, 12, 2, 3, 1, 3, dtype)
    for c0 in range(0, 12):
        for c_lo in range(12):
            for c_hi in range(c_lo, 12):
                ref = floor_load_twin(phase, forces, tab, SCALE, c0, c_lo, c_hi)
                acc = np.empty_like(ref)
                _floor_load_kernel(phase, forces, tab, SCALE, c0, c_lo, c_hi, acc)
                assert np.abs(acc - ref).max() <= 1e-12 * max(np.abs(ref).max(), 1.0), (c0, c_lo, c_hi)


def test_floor_load_kernel_refuses_columns_outside_the_spectra():
    """Source: the kernel's contract (0 ≤ c_lo, c_hi < N): it reads no memory outside the force spectra."""
    rng = np.random.default_rng(2)
    phase, forces, tab = _floor_case(rng, 16, 2, 3, 1, 2, np.complex64)
    acc = np.empty((1, 5, 3), complex)
    for c_lo, c_hi in ((-1, 10), (0, 16)):
        with pytest.raises(ValueError, match="outside the force spectra"):
            _floor_load_kernel(phase, forces, tab, SCALE, 8, c_lo, c_hi, acc)


@pytest.mark.parametrize("dtype", [np.complex64, np.complex128])
def test_axle_field_kernel_matches_its_numpy_twin(dtype):
    """Source: :func:`axle_field_twin` (the delta_z closure of strong.strong_coupling at c4af051). On the quick H25
    shapes (n_p = 511, n_q = 483, M = 224, j0 = −241, 8 axles, one and two floor positions) and on the edge cases of
    the skewed read: bands shifted so that the rows reach m = ±M exactly at their first or last column, bands where
    whole rows fall in the zero padding (|m| > M everywhere), and on small shapes every shift j0 from all padding
    on one side to all padding on the other (the m = 0 column, always zero, inside); equal to 1e-12 relative."""
    rng = np.random.default_rng(3)
    q = QUICK
    J, M, n_q = q["J"], q["M"], q["n_q"]
    n_p = 2 * J + 1
    ph = _c(rng, 8, n_p)
    for n_y, j0 in ((1, q["j0"]), (2, q["j0"]), (2, -M + J), (2, M - J - n_q + 1), (2, M + J - 3),
                    (2, -M - J - n_q + 4), (1, 0)):
        hy, tp = _c(rng, n_y, 2, n_p, n_q, dtype=dtype), _c(rng, n_y, n_p, M)
        out = np.zeros((2, 8, n_q), complex)
        _axle_field_kernel(ph, hy, SCALE, tp, j0, out)
        assert _rel(out, axle_field_twin(ph, hy, SCALE, tp, j0)) <= 1e-12, (n_y, j0)
    ph = _c(rng, 3, 5)
    for j0 in range(-12, 8):
        hy, tp = _c(rng, 2, 2, 5, 6, dtype=dtype), _c(rng, 2, 5, 3)
        out = _c(rng, 2, 3, 6)                                   # accumulates into what is there
        ref = out + axle_field_twin(ph, hy, SCALE, tp, j0)
        _axle_field_kernel(ph, hy, SCALE, tp, j0, out)
        assert np.abs(out - ref).max() <= 1e-12 * np.abs(ref).max(), j0


# ---- the operator against the code it replaced -------------------------------------------------------------------
def _operators(objective, rows):
    from dva_coupling.absorber import as_layout, dynamic_stiffness, layout_arrays

    c = objective.case
    rows = as_layout(rows)
    geo = objective._geometry(rows)
    xd, _, md, kd, cd, _ = layout_arrays(rows)
    args = (c, geo, geo["iy"], xd, dynamic_stiffness(md, kd, cd, c.omega), strong._floor_tables(c, geo["iy"]))
    return strong._Operator(*args), TwinOperator(*args)


@pytest.mark.validation
def test_the_product_is_the_numpy_code_it_replaced(quick_realisation):
    """Source: :class:`TwinOperator`, the product of strong.strong_coupling at c4af051 (skew views, per-product
    ``couple`` and contact solve, the absorber spectrum from the conjugated forces where the kernel uses the row
    −p). On the quick H25 realisation, for the job's row (15 absorbers at one floor position) and a layout over
    two floor positions, on random complex forces of the band: z⁰, δZ, the operator's T·δZ part and the whole
    product equal to 1e-12 relative (measured ≤ 6e-14: T formed once, cond ≈ 60)."""
    from dva_coupling import Absorber, AbsorberRow

    rng = np.random.default_rng(4)
    a, b = Absorber(800.0, 31.0, 20e3), Absorber(500.0, 25.0, 10e3)
    layouts = ([AbsorberRow(a, y=-2.95, spacing=2.0, count=15)],
               [AbsorberRow(a, y=-2.95, spacing=2.0, count=8), AbsorberRow(b, y=1.05, spacing=3.0, count=7)])
    for rows in layouts:
        op, twin = _operators(quick_realisation, rows)
        assert len(op.sel) == len(rows)
        for _ in range(3):
            vec = _c(rng, op.n_q * 2 * op.na)
            forces = op.unpack(vec)
            assert _rel(op.z0(forces), twin.z0(forces)) <= 1e-12
            dz, dz_twin = op.delta_z(forces), twin.delta_z(forces)
            assert _rel(dz, dz_twin) <= 1e-12
            assert _rel(op.contact(dz), twin.contact(dz_twin)) <= 1e-12
            assert _rel(op(vec), twin(vec)) <= 1e-12
