"""The per-geometry tables of the energy objective (:class:`dva_coupling.objective.EnergyObjective` inherits them).

A geometry is the rows' (y, spacing, count, x0), whatever the absorbers: it fixes the receptance H between the
absorber positions, the strip field per unit absorber force A and P = AᴴWA, and, per excitation, z⁰ and b
(realisation) or X = E[z⁰ s⁰ᴴ] W A and C_zz (expected) — seed 003 Eqs. 26-30 as corrected in docs/theory.md §3.6
(notation of :mod:`dva_coupling.objective`). Tables are cached per geometry (LRU), and what does not depend on
the positions — z⁰ per (floor point, x), the C_zz weights per pair of floor lines — once for all geometries,
each computed on its own (one position, one pair of lines: fixed shapes), so that their bits never depend on what
was evaluated before. Products whose bits depend on
their batch (single-precision matrix products) are computed per row, never shared between geometries.
"""
from __future__ import annotations

import mmap
import os
import threading
from collections import OrderedDict
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from pip_tunnel import checks as chk
from pip_tunnel.moving_frame.lattice import SOIL_PARITY

from dva_coupling.absorber import layout_arrays

__all__ = ["GeometryTables", "map_frequency_blocks", "cross_bins", "take_bins", "CROSS_BIN_TOL", "FREQUENCY_BLOCKS",
           "GEOMETRY_CACHE", "GEOMETRY_BYTES", "ZZ_CACHE", "RESIDENT_FLOOR_POINTS", "release_pages", "ReleasingPages"]

#: geometries kept in the per-geometry cache (least recently used evicted): each ~12 MB for 15 absorbers on the
#: seed grid (expected excitation: H, P, X, C_zz and the modal T; ~8 MB for a realisation), the strip field per
#: unit force (20 MB more) only for the geometries evaluate() or strong coupling used ...
GEOMETRY_CACHE = 192
#: ... and at most this many bytes of them [B]: 192 geometries of the seed grid were 2.4 GB, most of the GA's
#: memory. Measured on the H25 GA (50 × 150, 159 distinct geometries): 1.2 GB builds 172 geometries, 0.6 GB 207
#: (each ~0.1-0.2 s); evicted geometries are built again with the same bits
GEOMETRY_BYTES = 1.0e9
#: floor points whose pages of the memory-mapped kernels and floor responses stay mapped after their geometry
#: tables are built (least recently used given back: :func:`release_pages`); a floor point's strip kernels are
#: 78 MB on the seed grid, all 20 of them 1.6 GB of resident memory that a GA over every floor point touches
RESIDENT_FLOOR_POINTS = 4
#: pairs of floor lines whose C_zz weights are kept (9 MB per line on the seed grid, 18 MB per pair of lines)
ZZ_CACHE = 24


#: bins of the expected cross sums kept per frequency (:func:`cross_bins`): every bin where the bound of some
#: receiver component's terms reaches this fraction of its largest value at that frequency. The bins left out
#: then sum to less than 617 × 1e-10 ≈ 6e-8 of it (S25's 617 soil bins), below the rounding of the sums'
#: single-precision products. Measured on the seed grid: S25 keeps 169 of its 617 soil bins per frequency, its
#: energies then equal those of the whole window to 1.4e-11, and the GA's cross sums cost 2.7 × less; H25 keeps
#: 128 of 147 (tests/dva_coupling/test_objective.py)
CROSS_BIN_TOL = 1e-10


#: frequency blocks of the per-geometry tables (the expected cross sums :meth:`GeometryTables._zs_cross`, the row
#: modes and their tables, :meth:`~dva_coupling.objective.EnergyObjective._modal`), one per core, on as many
#: threads (numpy's products, eigen-decompositions and solves release the GIL). At most 2: measured on 2 cores,
#: where BLAS's own threads on the many small products stall as soon as another process takes a core. Every
#: table is computed frequency by frequency (the batch is the frequency axis), so its bits do not depend on
#: the blocks (tests/dva_coupling/test_row_modes.py)
FREQUENCY_BLOCKS = max(1, min(2, os.cpu_count() or 1))
_POOL = None          # (pid, ThreadPoolExecutor)
_POOL_LOCK = threading.Lock()


def _block_count() -> int:
    """:data:`FREQUENCY_BLOCKS`, or 1 in a process told to use one thread (``NUMBA_NUM_THREADS=1``: the workers of
    ``optim.runners``, one per core already; two blocks each made the seed-cases study on 2 workers take 250 s
    instead of 225 s)."""
    return 1 if os.environ.get("NUMBA_NUM_THREADS") == "1" else FREQUENCY_BLOCKS


def map_frequency_blocks(fn, m: int, blocks: int | None = None) -> list:
    """``[fn(slice) for slice in the blocks]`` of the frequency axis 0..m − 1, the blocks on the threads of
    :data:`FREQUENCY_BLOCKS` (``blocks``: their count, default :func:`_block_count`; 1 calls ``fn`` here, on the
    whole axis). ``fn`` must not call this function itself (its blocks would wait for threads that wait)."""
    n = _block_count() if blocks is None else max(1, int(blocks))
    edges = np.linspace(0, m, min(n, max(m, 1)) + 1).astype(int)
    slices = [slice(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:]) if b > a] or [slice(0, m)]
    if len(slices) == 1:
        return [fn(slices[0])]
    global _POOL
    with _POOL_LOCK:
        # one pool per process: a forked child inherits the parent's pool object without its threads
        if _POOL is None or _POOL[0] != os.getpid():
            _POOL = (os.getpid(), ThreadPoolExecutor(FREQUENCY_BLOCKS, thread_name_prefix="frequency_block"))
        pool = _POOL[1]
    return list(pool.map(fn, slices))


class GeometryTables:
    """Mixin of :class:`~dva_coupling.objective.EnergyObjective`: the per-geometry tables and their caches. Needs
    the objective's ``case``, ``excitation``, ``reading``, ``speed``, ``_c`` (strip weights), ``_s0``
    (realisation) or ``_strip_T`` (expected), and the caches ``_geo``, ``_zcache``, ``_qcache``."""

    # ---- geometry caches -----------------------------------------------------------------------------
    def _grid_index(self, values, grid, what):
        """Indices of |values| on the uniform kernel grid ``grid`` (ValueError if off it)."""
        step = grid[1] - grid[0]
        i = np.rint(np.abs(values) / step).astype(int)
        if np.any(np.abs(np.abs(values) - i * step) > 1e-6) or np.any(i >= len(grid)):
            raise ValueError(f"absorber {what} must be multiples of {step} m up to {grid[-1]} m (the precomputed "
                             "kernel grid); rebuild the objective with a finer or longer grid")
        return i

    def _sep_index(self, d):
        return self._grid_index(d, self.case.lattice.spec.separations, "separations")

    def _off_index(self, x):
        return self._grid_index(x, self.case.lattice.spec.offsets, "positions x (offsets from the receiver section)")

    def _z0(self, iy, x):
        """Host displacement without absorbers at (x, floor point iy) per excitation: (n_exc, M) [m s]."""
        key = (iy, round(float(x), 9))
        if key not in self._zcache:
            ph = np.exp(-1j * self.case.k * x)
            self._zcache[key] = self.case.floor_resp[:, iy] @ ph.astype(np.complex64)
        return self._zcache[key]

    def _zs_cross(self, iy, xs, ms):
        """E[z⁰(x, floor point iy) s⁰ᴴ] per frequency of the block ``ms`` (a slice of the frequency axis) for the
        positions ``xs`` of one row, (m, n_x, 6 n_θ) (expected excitation): the sum over bins p and excitations e
        of weight · z⁰ · conj(s⁰), z⁰ per bin = floor_resp e^{−ik_p x}, over each frequency's kept bins
        (:func:`cross_bins`); one batched (n_x × n_w) @ (n_w × 6 n_θ) single-precision product per (e, m).
        Computed per row and not shared between geometries: the bits of a single-precision product depend on the
        batch (its size and the row's place in it, measured), so a value must come from the same batch whatever
        was evaluated before (a reloaded objective or a pool worker then gives the same energies to the last
        bit). Sharing per (floor point, x) was measured not to pay: the product is ≈ 2 M n_ps 6 n_θ
        multiply-adds per position whatever the batching, a batch-independent per-position kernel (fixed
        summation order, float64 accumulation) ran 4.5 × slower than the batched product, and a GA over the seed
        lattice (15 spacings of 1-8 m, 15 absorbers centred on x = 0) meets each (floor point, x) in 1.9
        geometries on average. (The left factor is rounded to single precision as it is formed, without a
        double-precision temporary: the same values, 1.5 × faster.) Less the periodic images of the guided wave
        (:meth:`~dva_coupling.hosts.pole_terms.TrainPoleTerms.images`, exponentials in x, elementwise: bits
        independent of the block too)."""
        c = self.case
        bins = self._cross_bins[ms]                                                              # (m, n_w)
        # e^{ik x} on each frequency's bins k_{p0} + jΔk: e^{ik_{p0} x} e^{ijΔk x}
        dk = c.k[1] - c.k[0]
        ph = np.exp(1j * np.outer(xs, c.k[bins[:, 0]]))[:, :, None] \
            * np.exp(1j * dk * np.outer(xs, np.arange(bins.shape[1])))[:, None, :]           # (n_x, m, n_w)
        cw = np.conj(take_bins(c.weight[:, ms], bins) * take_bins(c.floor_resp[:, iy, ms], bins))  # (n_exc, m, n_w)
        lhs = np.empty(cw.shape[:2] + (len(xs), cw.shape[2]), np.complex64)                      # (n_exc, m, n_x, n_w)
        np.multiply(cw[:, :, None, :], np.swapaxes(ph, 0, 1)[None], out=lhs, casting="same_kind")
        # Σ_p wz conj(s) = conj(Σ_p conj(wz) s); one product per (e, m): its bits do not depend on the block
        out = np.conj(np.sum(lhs @ self._strip_T[:, ms], axis=0))
        pt = self._train_images()
        if pt is not None:   # the periodic images of the guided wave, removed (dva_coupling.hosts.pole_terms)
            fy = slice(iy, iy + 1)
            img = pt.images(ms, pt.floor_res[:, ms, :, fy], pt.floor_val[:, ms, :, fy], pt.strip_res[:, ms],
                            pt.strip_val[:, ms], d=np.asarray(xs, float))                    # (m, n_x, 1, 6 n_θ)
            out -= img[:, :, 0].astype(out.dtype)
        return out

    def _train_images(self):
        """The case's :class:`~dva_coupling.hosts.pole_terms.TrainPoleTerms` whose images the expected sums lose,
        or None (a realisation, a periodic pass-by, or receivers they do not cover)."""
        return self.case.pole_terms

    def _strip_images(self, component=None) -> np.ndarray:
        """The periodic images in the expected strip sums without absorbers, per (m, θ) (M, n_θ): of the energy
        Re[c Σ_c u_c conj(t_c)] [J], or with ``component`` of |s_component|² [SI²]; zeros without pole terms."""
        pt = self._train_images()
        if pt is None:
            return np.zeros(self._c.shape)
        n_t = self._c.shape[1]
        rs = pt.strip_res.reshape(pt.strip_res.shape[:3] + (n_t, 6))
        vs = pt.strip_val.reshape(rs.shape)
        every = slice(None)
        if component is not None:
            return np.real(pt.images_diag(every, rs[..., component], vs[..., component], rs[..., component],
                                          vs[..., component]))
        img = pt.images_diag(every, rs[..., :3], vs[..., :3], rs[..., 3:], vs[..., 3:])      # (M, n_θ, 3)
        return np.real(self._c * np.sum(img, axis=-1))

    def _cross_tables(self, tol: float | None = None) -> None:
        """The expected cross sums' tables: ``_cross_bins``, each frequency's kept bins (:func:`cross_bins` with
        ``tol``, default :data:`CROSS_BIN_TOL`), and ``_strip_T``, the strip field on them with frequency and bin
        leading, (n_exc, M, n_w, 6 n_θ) complex64, filled 64 frequencies at a time. Clears the geometry cache."""
        c = self.case
        s = c.strip_resp
        n_exc, n_t, n_c, M, n_ps = s.shape
        bins = cross_bins(c.weight, c.floor_resp, s, CROSS_BIN_TOL if tol is None else tol)
        rel = bins - (c.floor_resp.shape[-1] - n_ps) // 2                  # into the soil window
        out = np.empty((n_exc, M, bins.shape[1], n_t * n_c), np.complex64)
        flat = s.reshape(n_exc, n_t * n_c, M, n_ps)
        for e in range(n_exc):
            for m0 in range(0, M, 64):
                out[e, m0:m0 + 64] = np.moveaxis(take_bins(flat[e, :, m0:m0 + 64], rel[m0:m0 + 64]), 0, -1)
        self._cross_bins, self._strip_T = bins, out
        self._geo.clear()

    def _czz_rows(self, ia, xa, ib, xb):
        """C_zz between the absorbers of two rows (floor points ia, ib at positions xa, xb), (M, n_a, n_b): the
        pair's Σ_e weight · z_a conj(z_b) (M, 2J + 1, kept per pair of floor lines: :meth:`_zz_weights`), then
        one product with the phases of the rows' distinct separations (per pair of rows, as :meth:`_zs_cross`,
        for the same reason)."""
        c = self.case
        d = np.round(np.subtract.outer(xa, xb), 9)
        ds, inv = np.unique(d, return_inverse=True)
        ph = np.exp(-1j * np.outer(c.k, ds))                                                     # (2J + 1, n_d)
        q = self._zz_weights(ia, ib)
        if q.dtype.kind == "f":
            # one line's real weights times the phases' real and imaginary parts (interleaved) in one real
            # product: half the multiplications of the complex one, and no complex copy of q (18 MB)
            vals = (q @ ph.view(float)).view(complex)                                             # (M, n_d)
        else:
            vals = q @ ph
        pt = self._train_images()
        if pt is not None:   # the periodic images of the guided wave, removed (dva_coupling.hosts.pole_terms)
            fa, fb = slice(ia, ia + 1), slice(ib, ib + 1)
            vals = vals - pt.images(slice(None), pt.floor_res[..., fa], pt.floor_val[..., fa], pt.floor_res[..., fb],
                                    pt.floor_val[..., fb], d=ds)[:, :, 0, 0]
        return vals[:, inv.reshape(d.shape)]

    def _zz_weights(self, ia, ib):
        """Σ_e weight · a(ia) conj(a(ib)) per (m, p), (M, 2J + 1) complex: what a pair of floor lines contributes
        to C_zz whatever the positions, kept per pair (elementwise, the same bits whenever computed). On one line
        its imaginary part is exactly zero (a·conj(a) in IEEE arithmetic), so only the real part is kept and
        returned (half the memory)."""
        key = (ia, ib)
        q = self._qcache.get(key)
        if q is None:
            c = self.case
            q = np.sum(c.weight * (c.floor_resp[:, ia] * np.conj(c.floor_resp[:, ib])), axis=0)
            if ia == ib and not np.any(q.imag):
                q = np.ascontiguousarray(q.real)
            if len(self._qcache) >= ZZ_CACHE:
                self._qcache.pop(next(iter(self._qcache)))
            self._qcache[key] = q
        return q

    def _cached(self, rows):
        """(key, the cached tables of the geometry of ``rows`` or None), the entry marked as the latest used."""
        key = tuple((r.y, r.spacing, r.count, r.x0) for r in rows)
        g = self._geo.get(key)
        if g is not None:
            self._geo.move_to_end(key)
        return key, g

    def _host(self, rows):
        """What every geometry's tables start from: the absorbers' positions x_d [m] and floor indices, the host
        receptance between them H (M, n_a, n_a) [m/N] (the reading's kernels), and the reading's scale of z⁰
        (Eq. 26 without 1/v: z⁰ v times larger)."""
        c = self.case
        xd, yd, *_ = layout_arrays(rows)
        iy = np.array([c.floor_index(y) for y in yd])
        sep = self._sep_index(xd[:, None] - xd[None, :])
        lat = c.lattice
        kff = lat.kernel_ff_naive if self.reading == "lattice_sum" else lat.kernel_ff
        H = kff[iy[:, None], iy[None, :], 1:, sep].astype(complex)    # (n_a, n_a, M)
        zs = self.speed if self.reading == "no_1_over_v" else 1.0
        return xd, iy, np.ascontiguousarray(np.moveaxis(H, -1, 0)), zs

    def _geometry(self, rows):
        key, g = self._cached(rows)
        if g is not None:
            return g
        c = self.case
        xd, iy, H, zs = self._host(rows)
        lat = c.lattice
        M = c.omega.size
        naive = self.reading == "lattice_sum"
        kst = lat.kernel_strip_naive if naive else lat.kernel_strip
        krl = lat.kernel_rails_naive if naive else lat.kernel_rails
        off = self._off_index(xd)

        def strip_field(ms=slice(None)):
            """A: the strip field per unit absorber force at the frequencies ``ms`` (a slice), (m, n_θ, 6, n_a)
            (source at x_d, receiver at 0: offset −x_d; the table holds offsets ≥ 0, the soil parity for the
            others)."""
            r = range(M)[ms]
            a = kst[iy, :, :, 1 + r.start:1 + r.stop, off]              # (n_a, n_θ, 6, m)
            sign = np.where(xd[:, None] > 0, SOIL_PARITY[None, :], 1)  # (n_a, 6)
            return np.ascontiguousarray(np.transpose(a * sign[:, None, :, None], (3, 1, 2, 0)), dtype=complex)

        n_a = xd.size
        P = np.empty((M, n_a, n_a), complex)
        geo = _Geometry(strip_field, xd=xd, iy=iy, H=H, P=P, Gr=np.moveaxis(krl[iy, :, 1:, off], 0, -1))  # (2, M, n_a)
        z0 = zs * np.stack([self._z0(i, x) for i, x in zip(iy, xd)], axis=-1)   # (n_exc, M, n_a)
        expected = self.excitation != "realisation"
        if expected:
            row_sl = self._row_slices(rows)
            geo["czz"] = self._czz_layout(row_sl, iy, xd, zs)
            geo["X"] = X = np.empty((M, n_a, n_a), complex)
        else:
            geo["z0"] = np.ascontiguousarray(z0[0].astype(complex))
            geo["b"] = bvec = np.empty((M, n_a), complex)
            s0 = np.moveaxis(self._s0, -1, 0)                             # (M, n_θ, 6)

        def block(ms):
            """P = AᴴWA and b = (WA)ᴴs⁰ or X = E[z⁰ s⁰ᴴ] W A at the frequencies ``ms``: products per frequency,
            so the same bits whatever the blocks."""
            A = strip_field(ms)
            m = A.shape[0]
            WA = weights_blocks(self._c[ms], A).reshape(m, -1, n_a)
            P[ms] = np.conj(np.swapaxes(A.reshape(m, -1, n_a), 1, 2)) @ WA
            if not expected:
                bvec[ms] = (np.conj(np.swapaxes(WA, 1, 2)) @ s0[ms].reshape(m, -1, 1))[:, :, 0]
                return
            # E[z⁰_a s⁰ᴴ] (m, n_a, 6 n_θ) computed for each row's positions in one batch
            R = np.empty((m, n_a, WA.shape[1]), complex)
            for sr in row_sl:
                R[:, sr] = self._zs_cross(iy[sr][0], xd[sr], ms)
            X[ms] = zs * (R @ WA)

        # the frequencies in blocks on the cores (map_frequency_blocks): the cross sums are the GA's largest cost
        # per geometry, and one BLAS thread per product (the GA's setting) leaves the splitting to the blocks
        map_frequency_blocks(block, M)
        return self._keep(key, geo, iy)

    def _weighted_z(self, iy, xd, sl) -> np.ndarray:
        """zs · w · conj(z⁰) per moving-frame bin of ``sl`` at the absorbers (floor indices ``iy``, positions
        ``xd`` [m]), shape (n_exc, M, n_p, n_a): the left factor of every cross sum Σ_bins w (response) conj(z⁰)
        of the expected pass-by (zs: the reading's scale of z⁰, :meth:`_host`). ``sl``: a slice of the bins, or
        each frequency's bins (M, n_p) (:func:`cross_bins`)."""
        c = self.case
        zs = self.speed if self.reading == "no_1_over_v" else 1.0
        if isinstance(sl, slice):  # the same bins at every frequency
            sl = np.broadcast_to(np.arange(c.k.size)[sl], (c.omega.size, len(range(c.k.size)[sl])))
        kk = c.k[sl]                                                                 # (M, n_p)
        wz = np.stack([np.conj(take_bins(c.floor_resp[:, i], sl) * np.exp(-1j * kk * x)) for i, x in zip(iy, xd)], -1)
        wz *= zs * take_bins(c.weight, sl)[..., None]
        return wz

    @staticmethod
    def _force_moments(g, ksolve, ks, G) -> tuple[np.ndarray, np.ndarray]:
        """The moments of the absorber forces f = D z⁰ per frequency, D = diag(k*)(I − H diag(k_solve))⁻¹:
        Y = conj(D) G (M, n_r, n_a), i.e. Σ w (response) conj(f_a) from G = Σ w (response) conj(z⁰_b)
        (M, n_r, n_b), and Q = Σ w f fᴴ = D C_zz Dᴴ (M, n_a, n_a)."""
        n_a = ks.shape[1]
        D = ks[:, :, None] * np.linalg.solve(np.eye(n_a)[None] - g["H"] * ksolve[:, None, :],
                                             np.broadcast_to(np.eye(n_a), g["H"].shape))
        return np.einsum("mab,mrb->mra", np.conj(D), G), D @ g["czz"] @ np.conj(np.swapaxes(D, 1, 2))

    @staticmethod
    def _row_slices(rows) -> list:
        """The absorbers of each row of a layout, as slices of the layout's absorber axis."""
        bounds = np.cumsum([0] + [r.count for r in rows])
        return [slice(bounds[i], bounds[i + 1]) for i in range(len(rows))]

    def _czz_layout(self, row_sl, iy, xd, zs: float) -> np.ndarray:
        """C_zz = E[z⁰ z⁰ᴴ] of a layout's absorbers, (M, n_a, n_a), row block by row block (``zs``: the reading's
        scale of z⁰)."""
        czz = np.empty((self.case.omega.size, xd.size, xd.size), complex)
        for s1 in row_sl:
            for s2 in row_sl:
                czz[:, s1, s2] = zs**2 * self._czz_rows(iy[s1][0], xd[s1], iy[s2][0], xd[s2])
        return czz

    def _keep(self, key, geo, iy):
        """Cache ``geo`` under ``key`` within the count and byte limits; returns it."""
        self._geo[key] = geo
        total = sum(_nbytes(v) for v in self._geo.values())
        while len(self._geo) > 1 and (len(self._geo) > GEOMETRY_CACHE or total > GEOMETRY_BYTES):
            total -= _nbytes(self._geo.popitem(last=False)[1])
        self._release_floor_points(np.unique(iy))
        return geo

    def _release_floor_points(self, used):
        """Keep the pages of the memory-mapped tables of the :data:`RESIDENT_FLOOR_POINTS` floor points used last
        mapped, give back those of the others (the strip and rail kernels and the floor responses of a floor
        point; the values are read again from the page cache or the file when needed: the same bits)."""
        lru = self.__dict__.setdefault("_resident", OrderedDict())
        for i in used:
            lru[int(i)] = None
            lru.move_to_end(int(i))
        c = self.case
        lat = c.lattice
        while len(lru) > RESIDENT_FLOOR_POINTS:
            i = lru.popitem(last=False)[0]
            for a in (lat.kernel_strip, lat.kernel_rails, getattr(lat, "kernel_strip_naive", None),
                      getattr(lat, "kernel_rails_naive", None)):
                release_pages(a, i)
            for e in range(c.floor_resp.shape[0]):
                release_pages(c.floor_resp[e], i)


    def release_tables(self) -> None:
        """Drop every cached geometry table (the GA's; they are rebuilt on demand, with the same values) and give
        back the pages of the memory-mapped case arrays: for a caller that goes on to other work with the
        objective kept (e.g. the main job's strong-coupling check after its GA)."""
        self._geo.clear()
        self._zcache.clear()
        self._qcache.clear()
        self.__dict__.pop("_resident", None)
        c = self.case
        for a in (c.lattice.kernel_ff, c.lattice.kernel_strip, c.lattice.kernel_rails, c.floor_resp, c.strip_resp):
            release_pages(a)


class _Geometry(dict):
    """One geometry's tables. The strip field per unit absorber force "A" (the largest: 20 MB on the seed grid for
    15 absorbers) is built again on first access (evaluate, velocity_mean_square, dva_coupling.strong) and kept
    then, so the GA's geometries, which only need the energies, do not hold it."""

    def __init__(self, strip_field, **tables):
        super().__init__(**tables)
        self._strip_field = strip_field

    def __missing__(self, key):
        if key != "A":
            raise KeyError(key)
        self["A"] = a = self._strip_field()
        return a


def take_bins(a, bins) -> np.ndarray:
    """``a[..., m, bins[m]]``: the last axis of ``a`` (..., m, K) at each frequency's bins ``bins`` (m, n_w)."""
    return np.take_along_axis(np.asarray(a), np.broadcast_to(bins, np.shape(a)[:-2] + bins.shape), axis=-1)


def cross_bins(weight, floor_resp, strip, tol: float = CROSS_BIN_TOL) -> np.ndarray:
    """The bins of the expected cross sums Σ_p w z⁰ conj(s⁰) per frequency: (M, n_w) indices into the floor
    response's bins, the same number n_w at every frequency, consecutive, inside the soil window.

    Kept at frequency m: the extent of the bins p where, for some strip component r, the bound
    b_r(m, p) = max_e w(e, m, p) · max_y |z⁰(e, y, m, p)| · |s⁰_r(e, m, p)| of the sum's terms reaches ``tol``
    times its largest value over p (``tol`` = 0 keeps the whole soil window; a frequency where every bound is
    zero keeps one bin, of zero terms); n_w is the widest extent, each frequency's window centred on its extent and
    moved inside the soil window.

    Parameters
    ----------
    weight : ndarray, shape (n_exc, M, 2J + 1)
        E|Ê|² per bin [m² s²].
    floor_resp : ndarray(complex), shape (n_exc, n_y, M, 2J + 1)
        The floor points' response per bin [m s].
    strip : ndarray(complex), shape (n_exc, n_θ, 6, M, 2J_s + 1)
        The strip field per bin, the soil window p = −J_s..J_s [m s, Pa s].
    tol : float
        In [0, 1).
    """
    tol = chk.in_range("cross_bins tol", tol, 0.0, 1.0, hi_open=True)
    n_exc, n_t, n_c, M, n_ps = strip.shape
    J, Js = (floor_resp.shape[-1] - 1) // 2, (n_ps - 1) // 2
    sl = slice(J - Js, J + Js + 1)
    keep = np.zeros((M, n_ps), bool)
    if tol == 0.0:
        keep[:] = True
    else:
        zw = np.zeros((n_exc, M, n_ps))
        for e in range(n_exc):
            for y in range(floor_resp.shape[1]):
                np.maximum(zw[e], np.abs(np.asarray(floor_resp[e, y, :, sl])), out=zw[e])
        zw *= weight[:, :, sl]
        for t in range(n_t):
            for r in range(n_c):
                b = np.max(zw * np.abs(np.asarray(strip[:, t, r])), axis=0)                   # (M, n_ps)
                top = np.max(b, axis=1, keepdims=True)
                keep |= (b >= tol * top) & (top > 0)        # a component that is zero at m adds no bins
    has = keep.any(axis=1)
    lo = np.where(has, np.argmax(keep, axis=1), 0)
    hi = np.where(has, n_ps - 1 - np.argmax(keep[:, ::-1], axis=1), 0)
    n_w = int(np.max(hi - lo + 1))
    p0 = np.clip((lo + hi + 1 - n_w) // 2, 0, n_ps - n_w)
    return (J - Js) + p0[:, None] + np.arange(n_w)


def weights_blocks(c, A):
    """W A per frequency for A (M, n_θ, 6, n_a) and strip weights c (M, n_θ)."""
    out = np.empty_like(A)
    out[:, :, :3] = 0.5 * np.conj(c)[:, :, None, None] * A[:, :, 3:]
    out[:, :, 3:] = 0.5 * c[:, :, None, None] * A[:, :, :3]
    return out


def _nbytes(geo) -> int:
    """Bytes of one geometry's tables (arrays, and the arrays of the modal tables kept with it)."""
    n = 0
    for v in geo.values():
        if isinstance(v, np.ndarray):
            n += v.nbytes
        elif isinstance(v, tuple):
            n += sum(_nbytes_of(x) for x in v)
    return n


def _nbytes_of(x) -> int:
    if isinstance(x, np.ndarray):
        return x.nbytes
    return sum(a.nbytes for a in x if isinstance(a, np.ndarray)) if isinstance(x, tuple) else 0


def release_pages(a, index=None) -> bool:
    """Give back the resident pages of a read-only memory-mapped array ``a`` (``numpy.load(mmap_mode="r")``), or
    of its sub-array ``a[index]`` along the first axis (C order), to the kernel (``madvise(MADV_DONTNEED)``): they
    leave the process's resident memory and are read again from the page cache (or the file) on the next access,
    with the same bytes (the mapping is shared and read-only). Anything else (an array in memory, a writable or
    copy-on-write map, no madvise on this system) is left alone. Returns whether pages were given back."""
    mm = getattr(a, "_mmap", None)
    if mm is None or getattr(a, "mode", None) != "r" or not hasattr(mm, "madvise") or a.size == 0:
        return False
    if not a.flags.c_contiguous:
        return False
    try:
        base = np.frombuffer(mm, np.uint8).ctypes.data
        start = a.ctypes.data - base
        stop = start + a.nbytes
        if index is not None:
            step = a.strides[0]
            start, stop = start + int(index) * step, start + (int(index) + 1) * step
        page = mmap.PAGESIZE
        lo, hi = (start // page) * page, min(-(-stop // page) * page, len(mm))
        if hi > lo:
            mm.madvise(mmap.MADV_DONTNEED, lo, hi - lo)
        return True
    except (AttributeError, OSError, ValueError, TypeError):
        return False


class ReleasingPages:
    """While open, give back the pages of the read-only memory-mapped ``arrays`` every ``period`` seconds, and
    once more on leaving (:func:`release_pages`): a reader that goes through them once (writing them elsewhere)
    then adds at most what it reads in one period to the process's resident memory, not all of them."""

    def __init__(self, arrays, period: float = 0.2):
        self.arrays = [a for a in arrays if getattr(a, "_mmap", None) is not None]
        self.period, self._stop, self._thread = period, threading.Event(), None

    def _run(self):
        while not self._stop.wait(self.period):
            for a in self.arrays:
                release_pages(a)

    def __enter__(self):
        for a in self.arrays:
            release_pages(a)
        if self.arrays:
            self._thread = threading.Thread(target=self._run, name="tunnelvib release pages", daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        for a in self.arrays:
            release_pages(a)
        return False
