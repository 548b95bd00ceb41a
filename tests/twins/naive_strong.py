"""Plain-NumPy twins of the strong-coupling product (dva_coupling/_kernels.py: ``_floor_load_kernel``,
``_axle_field_kernel``; dva_coupling.strong._Operator): the NumPy code the kernels replaced (dva_coupling/strong.py
at c4af051: ``_floor_map`` and the ``delta_z`` closure of ``strong_coupling``), used by
tests/dva_coupling/test_strong_kernels.py and benchmarks/bench_strong.py."""
from __future__ import annotations

import numpy as np

from dva_coupling import strong
from dva_coupling.coupling import couple


def _skew(buf, offset, shape, step):
    """The read-only view v[a, b] = buf.flat[offset + a (row + step) + b] of a C-ordered 2-D buffer: its rows
    read the buffer's rows shifted by ``step`` columns per row (an anti-diagonal gather without copying)."""
    from numpy.lib.stride_tricks import as_strided

    it = buf.itemsize
    return as_strided(buf.reshape(-1)[offset:], shape=shape, strides=((buf.shape[1] + step) * it, it),
                      writeable=False)


def floor_load_twin(phase, forces, tab, scale, c0, c_lo, c_hi):
    """Twin of :func:`_floor_load_kernel`, as ``strong._floor_map`` computed it: G[r, p, c] = Σ_n phase[p, n]
    forces[r, n, c] on the columns [c_lo, c_hi] by one BLAS product per rail, written into a buffer padded with
    zeros whose skewed view is G[r, p, c0 + m − p], times (Δk/2π) H̄ in complex128."""
    n_y, _, n_p, M = tab.shape
    first, width = c0 - (n_p - 1), M + n_p - 1             # the buffer's columns: c0 − (n_p − 1) .. c0 + M − 1
    cols = np.arange(max(c_lo, first), min(c_hi, first + width - 1) + 1)
    gpad = np.zeros((2, n_p, width), complex)
    views = []
    for r in range(2):
        gpad[r][:, cols - first] = phase @ forces[r][:, cols]
        views.append(_skew(gpad[r], n_p - 1, (n_p, M), -1))
    tab = np.asarray(tab, complex) * scale
    return np.stack([tab[i, 0] * views[0] + tab[i, 1] * views[1] for i in range(n_y)])


def axle_field_twin(ph, hy, scale, tp, j0):
    """Twin of :func:`_axle_field_kernel`, as the ``delta_z`` closure computed it: the absorber spectrum of the bins
    m = −M..M (m < 0 the conjugate of row −p) in a zero-padded buffer read through the skewed view s[p, q] =
    t[p, j0 + q + p], the product with (Δk/2π) H̄ in complex128, and one BLAS product over p per rail."""
    n_y, _, n_p, n_q = hy.shape
    M = tp.shape[2]
    J = (n_p - 1) // 2
    o = max(0, J - j0 - M)
    tpad = np.zeros((n_p, max(o + 2 * M + 1, j0 + n_q + J + M + o)), complex)
    s_view = _skew(tpad, j0 - J + M + o, (n_p, n_q), 1)
    out = np.zeros((2, ph.shape[0], n_q), complex)
    for i in range(n_y):
        tpad[:, o + M + 1:o + 2 * M + 1] = tp[i]
        tpad[:, o:o + M] = np.conj(tp[i][::-1, ::-1])
        for r in range(2):
            out[r] += ph @ (scale * np.asarray(hy[i, r], complex) * s_view)
    return out


class TwinOperator(strong._Operator):
    """:class:`dva_coupling.strong._Operator` with the product computed as strong.py did before the kernels
    (c4af051): z⁰ by :func:`floor_load_twin`, the absorber forces by ``couple`` (an LU solve per frequency), their
    spectrum on m = −M..M from the conjugated forces, δZ through the skewed view with BLAS, and the contact forces
    by ``np.linalg.solve`` of every ω̃ at every product."""

    def __init__(self, *args):
        super().__init__(*args)
        J, M, j0, n_q = self.J, self.M, self.j0, self.n_q
        self.hy128 = self.scale * self.hy.astype(complex)
        self.o = o = max(0, J - j0 - M)
        self.tpad = np.zeros((2 * J + 1, max(o + 2 * M + 1, j0 + n_q + J + M + o)), complex)
        self.s_view = _skew(self.tpad, j0 - J + M + o, (2 * J + 1, n_q), 1)

    def floor_load(self, forces):
        h = self.n // 2
        return floor_load_twin(self.phase, forces, self.tab, self.scale, 1 + self.J + h, self.qlo + h, self.qhi + h)

    def absorber_forces(self, z0):
        return self.ks * couple(self.H, self.ks, z0)

    def delta_z(self, forces):
        f = self.absorber_forces(self.z0(forces))
        M, o = self.M, self.o
        fm = np.zeros((2 * M + 1, f.shape[1]), complex)                      # m = −M..M: conj for m < 0
        fm[M + 1:] = f
        fm[:M][::-1] = np.conj(f)
        out = np.zeros((2, self.na, self.n_q), complex)
        for k, s in enumerate(self.sel):
            self.tpad[:, o:o + 2 * M + 1] = self.ph_abs[k] @ fm[:, s].T
            for r in range(2):
                out[r] += self.ph_axle @ (self.hy128[k, r] * self.s_view)
        return out.reshape(2 * self.na, -1).T

    def contact(self, dz):
        return np.linalg.solve(self.a_mat, self.zv @ dz[:, :, None])[:, :, 0]
