"""The double-deck model on the fixed-frame lattice of a pass-by grid: what the absorber stage needs, nothing more.

A :class:`~pip_tunnel.moving_frame.MovingFrameGrid` samples k_j = jΔk and ω̃_q = qΔω̃ with Δω̃ = vΔk, so every
moving-frame point (k_p, ω̃_q) is the fixed-frame point (k_p, ω_{p+q}), ω_m = mΔω̃ (docs/theory.md §0.3, §4.2).
Two symmetries of the model (both tested in tests/pip_tunnel/test_double_deck.py and tests/pip_tunnel/test_lattice.py),

* H̄(−k, −ω) = conj H̄(k, ω) (real signals, hysteretic damping with sgn ω), and
* H̄(−k, ω) = P H̄(k, ω) with P = +1 for vertical rail and floor responses and for the soil components
  u_r, u_θ, t_r, t_θ, P = −1 for u_x and t_x (the structure is invariant under x → −x),

reduce every value the absorber stage uses to the quadrant j ≥ 0, m ≥ 0. One model evaluation at a quadrant
point, with the rails and the candidate floor positions as sources, serves both uses of that point:

1. **moving frame, rail sources** (forces and the pass-by of the train, seed 003 Eqs. 5-9): rails and floor
   points on the structural window (rows j ≤ J_struct), the soil strip on the points that can reach it,
   fixed-frame ω ≤ ω_strip and |k| ≤ K(ω) = sqrt((ω/c_s)² + (ln(1/tol)/(r − a))²) (beyond K the field at
   radius r has decayed below ``tol``);
2. **fixed frame, floor sources** (the absorbers, fixed in space, couple at fixed-frame ω with fixed-frame
   kernels in x, seed Eqs. 24-30 as corrected in docs/theory.md §10.11): per column ω_m ≤ ω_abs the k-samples
   of every floor-source response are reduced to x-kernels at the requested offsets by
   :func:`pip_tunnel.moving_frame.kx_integrals.kernel_transform`, with the column's near-real poles subtracted (found by
   AAA and refined with extra samples): the kernels are those of ONE absorber row, not of its periodic
   images at the window length L = NΔx̃ (which a plain k-sum gives, 10-40 % off for the seed's undamped
   concrete at 30 Hz; tests/pip_tunnel/test_lattice.py).

Rows beyond ``k_interp`` whose responses are smooth in ω (checked a posteriori on each row) are stored as
Chebyshev interpolants in ω (``QS_NODES`` nodes on (0, W_j] plus ω = 0), as in
:mod:`pip_tunnel.moving_frame.greens`; the rest are evaluated point by point.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pip_tunnel.moving_frame.windows import barycentric, chebyshev_nodes
from pip_tunnel.config import QS_K_MIN, QS_NODES, SHARP_POLE_WIDTH
from pip_tunnel.greens import label_str
from pip_tunnel.heap import release_heap
from pip_tunnel.moving_frame.kx_integrals import fit_residues, kernel_transform, near_real_poles, refine_poles, refinement_points
from pip_tunnel.moving_frame.grid import MovingFrameGrid
from pip_tunnel.track import kelvin_receptance

__all__ = ["LatticeSpec", "LatticeGreens", "lattice_greens", "lattice_nbytes", "SOIL_PARITY", "save_lattice",
           "load_lattice"]


#: k-parity P of the soil components (u_r, u_θ, u_x, t_r, t_θ, t_x) under x → −x
SOIL_PARITY = np.array([1, 1, -1, 1, 1, -1])
#: a posteriori check of an interpolated row: largest error at the check points relative to the row's peak
INTERP_TOL = 1e-4
#: lattice columns evaluated per model call, at most ...
COLUMNS_PER_CHUNK = 48
#: ... and fewer where their soil points would exceed this many: the factored soil output and the model's
#: temporaries grow with them. Measured on the soft-soil S25 lattice (309 soil rows per column): 24 columns
#: instead of 48 peak at 3.86 GB instead of 4.15 GB, 5 % slower (12 columns: 3.71 GB, 12 % slower); the hard-soil
#: lattices (74 soil rows) keep 48. The last bits of the strip values depend on the points grouped in one model
#: call, so the chunks are a function of the case alone: a case's lattice has the same bits whenever computed
SOIL_POINTS_PER_CHUNK = 7500


@dataclass(frozen=True)
class LatticeSpec:
    """What to evaluate on the lattice of ``grid``.

    Parameters
    ----------
    grid : MovingFrameGrid
    floor_points : tuple of float
        Candidate absorber positions y on the floor [m] (sources and receivers).
    strip : tuple of (float, float)
        Soil receivers (r [m], θ [rad]) of the energy strip (may be empty).
    omega_tilde_max : float
        Band of the forces |ω̃| ≤ ω̃_max [rad/s] (seed Eq. 32).
    omega_max : float
        Fixed-frame band of the absorber coupling and of the strip energy, 0 ≤ ω ≤ ω_max [rad/s].
    k_struct : float
        Structural window |k| ≤ k_struct [rad/m]; beyond it the rails see a rigid floor (Kelvin beam) and
        the floor responses are negligible (:func:`pip_tunnel.moving_frame.windows.structural_k_window`).
    separations : tuple of float
        Floor-to-floor kernel separations x ≥ 0 [m].
    offsets : tuple of float
        Floor-to-strip and floor-to-rail kernel offsets x ≥ 0 [m] (receiver at x = 0, source at ∓x).
    tol : float
        Truncation tolerance (soil k window, interpolation check), in (0, 0.1].
    k_interp : float
        Rows with |k| above this may be interpolated in ω [rad/m].
    naive_kernels : bool
        Also keep the kernels of the plain k-sums on the grid (no pole subtraction: the periodic images of the
        absorber row), for the comparison with the seed's Eq. 28 computed on the pass-by grid.
    """

    grid: MovingFrameGrid
    floor_points: tuple
    strip: tuple
    omega_tilde_max: float
    omega_max: float
    k_struct: float
    separations: tuple
    offsets: tuple
    tol: float = 1e-4
    k_interp: float = QS_K_MIN
    naive_kernels: bool = False

    @property
    def n_struct_rows(self) -> int:
        """J_struct + 1: lattice rows j = 0..J_struct [-]."""
        return int(math.floor(self.k_struct / self.grid.dk + 1e-9)) + 1

    @property
    def q_max(self) -> int:
        """Largest |q| of the force band [-]."""
        return int(math.floor(self.omega_tilde_max / self.grid.domega + 1e-9))

    @property
    def m_max(self) -> int:
        """Largest lattice column m of the fixed-frame band ω ≤ ω_max [-]."""
        return int(math.floor(self.omega_max / self.grid.domega + 1e-9))


@dataclass(frozen=True)
class LatticeGreens:
    """The model on the quadrant lattice (module docstring).

    Attributes
    ----------
    spec : LatticeSpec
    struct_labels : tuple of str
        Structural functions from rail sources, rows of ``struct``: ``"<receiver><-<rail>"`` (rails and floor
        points).
    struct : ndarray(complex64), shape (n_fun, J_struct + 1, m_struct + 1)
        Vertical displacement (down) per unit vertical load on a rail (down) [m²/N] at (k_j, ω_m), complete
        over rows j ≤ J_struct and columns m ≤ m_struct = J_struct + q_max (interpolated rows filled in).
    strip : ndarray(complex64), shape (n_strip, 6, 2, J_soil + 1, m_max + 1)
        Soil components (u_r, u_θ, u_x [m²/N], t_r, t_θ, t_x [1/m], t = σ·e_r) at the strip receivers per unit
        load on rail 1 and rail 2; zero beyond the soil window K(ω_m).
    kernel_ff : ndarray(complex64), shape (n_y, n_y, m_max + 1, n_sep)
        Fixed-frame floor-to-floor kernels h(x, ω_m) [m/N] (x = separations).
    kernel_strip : ndarray(complex64), shape (n_y, n_strip, 6, m_max + 1, n_off)
        Fixed-frame floor-to-strip kernels [m/N and Pa/N] at receiver offsets x (receiver at 0, source at −x;
        the source at +x follows from the parity :data:`SOIL_PARITY`).
    kernel_rails : ndarray(complex), shape (n_y, 2, m_max + 1, n_off)
        Fixed-frame floor-to-rail kernels [m/N].
    poles : list of ndarray(complex)
        Near-real poles subtracted in each column m ≤ m_max [rad/m].
    meta : dict
        Counts and timings.
    """

    spec: LatticeSpec
    struct_labels: tuple
    struct: np.ndarray
    strip: np.ndarray
    kernel_ff: np.ndarray
    kernel_strip: np.ndarray
    kernel_rails: np.ndarray
    poles: list
    meta: dict = field(default_factory=dict)
    kernel_ff_naive: np.ndarray | None = None
    kernel_strip_naive: np.ndarray | None = None
    kernel_rails_naive: np.ndarray | None = None

    # ---- the moving frame, rail sources -------------------------------------------------------------
    def struct_index(self, receiver, rail: int) -> int:
        return self.struct_labels.index(f"{label_str(receiver)}<-rail{rail + 1}")

    def rails_h_tilde(self, rail, fastener) -> np.ndarray:
        """H̃ between the rails on the whole grid (2, 2, N, N) [m²/N] for ``train.train_forces``: the lattice
        inside the structural window, the rigid-floor (Kelvin) receptance beyond, 0 outside the force band."""
        g, sp = self.spec.grid, self.spec
        n = g.n
        out = np.zeros((2, 2, n, n), complex)
        jq = g.j
        band = np.flatnonzero(np.abs(jq) <= sp.q_max)
        P, Q = np.meshgrid(np.arange(n), band, indexing="ij")
        jp, m = jq[P], jq[P] + jq[Q]
        kel = kelvin_receptance(rail, fastener, g.k[P], g.domega * m.astype(float))
        inside = np.abs(jp) < sp.n_struct_rows
        for a in range(2):
            for b in range(2):
                vals = kel.copy() if a == b else np.zeros_like(kel)
                i = self.struct_index(f"rail{a + 1}", b)
                vals[inside] = self.quadrant_value(self.struct[i], jp[inside], m[inside], parity=1)
                out[a, b][:, band] = vals
        return out

    @staticmethod
    def quadrant_value(table, jp, m, parity: int):
        """H̄(k_p, ω_m) from quadrant ``table[j, m]`` (j, m ≥ 0): parity for k < 0, conjugate for ω < 0."""
        jp, m = np.asarray(jp), np.asarray(m)
        v = table[np.abs(jp), np.abs(m)]
        flip = (jp < 0) ^ (m < 0)
        if parity != 1:
            v = np.where(flip, parity * v, v)
        return np.where(m < 0, np.conj(v), v)


# ---------------------------------------------------------------------------------------------------
def _labels(spec):
    rails = ("rail1", "rail2")
    floor = tuple(("floor", float(y)) for y in spec.floor_points)
    soil = tuple(("soil", float(r), float(t)) for r, t in spec.strip)
    return rails, floor, soil


def _strip_rows(model, spec):
    """K(ω_m) of the strip per column m = 0..M [rad/m] (:func:`_soil_window`) and the largest grid row it reaches,
    J_soil (−1 without strip receivers)."""
    ksoil = np.array([_soil_window(model, spec, m) for m in range(spec.m_max + 1)])
    J_soil = int(min(spec.n_struct_rows - 1, math.floor(ksoil.max() / spec.grid.dk))) if spec.strip else -1
    return ksoil, J_soil


def _tables(spec, J_soil) -> dict:
    """The tables :func:`lattice_greens` fills, ``{name: (shape in memory, dtype)}``: the kernels column-major
    (the fixed-frame column m first). complex64 where the values are stored only (rounding 6e-8, far below the
    truncation tolerances, tol ≥ 1e-6); the rail kernels complex128 (the forces' solves)."""
    n_y, n_s, n_r = len(spec.floor_points), len(spec.strip), 2 + len(spec.floor_points)
    J, Q, M = spec.n_struct_rows - 1, spec.q_max, spec.m_max
    n_sep, n_off = len(spec.separations), len(spec.offsets)
    out = {"struct": ((2 * n_r, J + 1, J + Q + 1), np.complex64),     # every structural receiver from each rail
           "strip": ((n_s, 6, 2, J_soil + 1, M + 1), np.complex64),
           "kernel_ff": ((M + 1, n_y, n_y, n_sep), np.complex64),
           "kernel_strip": ((M + 1, n_y, n_s, 6, n_off), np.complex64),
           "kernel_rails": ((M + 1, n_y, 2, n_off), np.complex128)}
    if spec.naive_kernels:
        out.update({f"{n}_naive": out[n] for n in ("kernel_ff", "kernel_strip", "kernel_rails")})
    return out


def lattice_nbytes(model, spec: LatticeSpec) -> int:
    """Bytes of the tables :func:`lattice_greens` computes for ``spec`` (and :func:`save_lattice` writes): what
    the lattice holds in memory, and about the size of its cache folder (the poles add kilobytes)."""
    if not isinstance(spec, LatticeSpec):
        raise ValueError(f"spec must be a LatticeSpec, got {type(spec).__name__}")
    tables = _tables(spec, _strip_rows(model, spec)[1])
    return sum(math.prod(shape) * np.dtype(dt).itemsize for shape, dt in tables.values())


def _interp_rows(model, spec, sources, receivers, progress):
    """Phase 1: Chebyshev node values of the rows that pass the smoothness check; returns
    (rows, W, node values (n_rows, nR, nS, QS_NODES + 1) with the ω = 0 value last)."""
    g = spec.grid
    j0 = int(math.ceil(spec.k_interp / g.dk))
    cand = np.arange(max(j0, 1), spec.n_struct_rows)
    if cand.size == 0:
        return np.zeros(0, int), np.zeros(0), None
    W = (cand + spec.q_max).astype(float) * g.domega
    W = np.maximum(W, spec.m_max * g.domega)
    nodes = chebyshev_nodes(W, QS_NODES)
    checks = 0.5 * (nodes[:, 2:11:4] + nodes[:, 3:12:4])  # three points between nodes
    kc = g.dk * cand
    kk = np.concatenate([np.repeat(kc, QS_NODES), kc, np.repeat(kc, checks.shape[1])])
    ww = np.concatenate([nodes.ravel(), np.zeros(cand.size), checks.ravel()])
    st, _ = model.evaluate(kk, ww, sources, receivers)
    n = cand.size
    vn = st[..., : n * QS_NODES].reshape(st.shape[:2] + (n, QS_NODES))
    v0 = st[..., n * QS_NODES: n * (QS_NODES + 1)]
    vc = st[..., n * (QS_NODES + 1):].reshape(st.shape[:2] + (n, checks.shape[1]))
    ok = np.ones(n, bool)
    for i in range(n):
        ip = barycentric(nodes[i], vn[:, :, i], checks[i])
        peak = np.maximum(np.max(np.abs(vn[:, :, i]), axis=-1), np.max(np.abs(vn)) * 1e-12)
        ok[i] = np.all(np.max(np.abs(ip - vc[:, :, i]), axis=-1) <= INTERP_TOL * peak)
    if progress:
        progress(f"lattice: {int(ok.sum())} of {n} rows beyond |k| = {spec.k_interp:g} rad/m interpolated in ω")
    # a failing row splits the interpolated set: keep only the rows above the last failure
    last_bad = np.flatnonzero(~ok)
    keep = np.arange(n) > (last_bad[-1] if last_bad.size else -1)
    vals = np.concatenate([vn, v0[..., None]], axis=-1)[:, :, keep]
    return cand[keep], W[keep], np.moveaxis(vals, 2, 0)


def _soil_field(lines, loads):
    """Soil field per source from the factored form: Σ_l lines (nQ, 6, 8, P) × loads (8, nS, P) → (nQ, 6, nS, P),
    as one batched matrix product over the points."""
    nq, nc, nl, n_p = lines.shape
    a = np.moveaxis(lines.reshape(nq * nc, nl, n_p), -1, 0)          # (P, nQ·6, 8)
    b = np.moveaxis(loads, -1, 0)                                     # (P, 8, nS)
    return np.moveaxis(a @ b, 0, -1).reshape(nq, nc, loads.shape[1], n_p)


def _soil_window(model, spec, m):
    """K(ω_m) [rad/m] of the strip (module docstring, item 1)."""
    if not spec.strip:
        return -1.0
    r_min = min(r for r, _ in spec.strip)
    decay = math.log(1.0 / spec.tol) / (r_min - model.radius)
    ks = m * spec.grid.domega / model.soil.s_speed
    return math.sqrt(ks * ks + decay * decay)


def lattice_greens(model, spec: LatticeSpec, *, progress=None) -> LatticeGreens:
    """Evaluate ``model`` on the lattice of ``spec`` (module docstring).

    Parameters
    ----------
    model : DoubleDeckTunnel
    spec : LatticeSpec
    progress : callable(str), optional
        Receives one line per stage and per tenth of the columns.

    Returns
    -------
    LatticeGreens
    """
    if not isinstance(spec, LatticeSpec):
        raise ValueError(f"spec must be a LatticeSpec, got {type(spec).__name__}")
    t0 = time.perf_counter()
    g = spec.grid
    rails, floor, soil = _labels(spec)
    sources = list(rails + floor)
    structural = list(rails + floor)
    n_y, n_s = len(floor), len(soil)
    nR = len(structural)
    J = spec.n_struct_rows - 1
    Q, M = spec.q_max, spec.m_max
    m_struct = J + Q
    rows_i, W_i, nodes_i = _interp_rows(model, spec, sources, structural, progress)
    interp_set = {int(j): n for n, j in enumerate(rows_i)}
    direct_rows = np.array([j for j in range(J + 1) if j not in interp_set], int)
    # rail-source functions kept for the moving frame: every structural receiver from each rail
    labels = tuple(f"{label_str(r)}<-rail{i + 1}" for r in structural for i in range(2))
    ksoil, J_soil = _strip_rows(model, spec)
    tables = _tables(spec, J_soil)
    struct, strip = (np.zeros(*tables[n]) for n in ("struct", "strip"))
    # kernels are written one column m at a time: column-major memory (m first), exposed in the documented
    # axis order as views
    axis = {"kernel_ff": 2, "kernel_strip": 3, "kernel_rails": 2}
    kernel_ff, kernel_strip, kernel_rails = (np.moveaxis(np.zeros(*tables[n]), 0, axis[n]) for n in axis)
    naive = (tuple(np.moveaxis(np.zeros(*tables[n]), 0, axis[n]) for n in axis) if spec.naive_kernels else None)
    poles_all = []
    n_points = n_refine = 0
    # interpolated rows on every column they cover
    wcols = g.domega * np.arange(m_struct + 1)
    for n, j in enumerate(rows_i):
        v = np.empty(nodes_i.shape[1:3] + (m_struct + 1,), complex)
        nodes = chebyshev_nodes(W_i[n:n + 1], QS_NODES)[0]
        pos = wcols > 0
        v[..., pos] = barycentric(nodes, nodes_i[n][..., :QS_NODES], np.minimum(wcols[pos], W_i[n]))
        v[..., ~pos] = nodes_i[n][..., QS_NODES:]
        struct[:, j] = v[:, :2].reshape(-1, m_struct + 1)
        # columns beyond W_n are outside the force band of that row: their values are never read
    kgrid = g.dk * np.arange(J + 1)
    cheb = chebyshev_nodes(W_i, QS_NODES) if rows_i.size else np.zeros((0, QS_NODES))
    per_chunk = max(1, min(COLUMNS_PER_CHUNK, SOIL_POINTS_PER_CHUNK // (J_soil + 1))) if n_s else COLUMNS_PER_CHUNK
    chunks = [range(c, min(c + per_chunk, m_struct + 1)) for c in range(0, m_struct + 1, per_chunk)]
    for ic, cols in enumerate(chunks):
        kcols = [m for m in cols if m <= M]
        # column buffers filled point by point: k first in memory (contiguous writes), used k last (views)
        buf_st = {m: np.moveaxis(np.zeros((J + 1, nR, len(sources)), complex), 0, -1) for m in kcols}
        lines = loads = None
        soil_cols = {}                       # column m -> its soil points' slice of the soil call (j ascending)
        pts, soil_pts = [], []
        for m in cols:
            js = direct_rows[(direct_rows >= max(0, m - Q)) & (direct_rows <= min(J, m + Q))]
            js_soil = np.arange(0, int(min(J_soil, math.floor(ksoil[m] / g.dk))) + 1) if (m <= M and n_s) else []
            js = np.setdiff1d(js, js_soil)
            pts += [(j, m) for j in js if not (j == 0 and m == 0)]
            soil_pts += [(j, m) for j in js_soil if not (j == 0 and m == 0)]
        for plist, with_soil in ((pts, False), (soil_pts, True)):
            if not plist:
                continue
            jj = np.array([p[0] for p in plist])
            mm = np.array([p[1] for p in plist])
            recs = structural + (list(soil) if with_soil else [])
            st, so = model.evaluate(g.dk * jj, g.domega * mm, sources, recs, factored=True)
            n_points += jj.size
            sel = np.flatnonzero([j not in interp_set for j in jj])
            struct[:, jj[sel], mm[sel]] = st[:, :2, sel].reshape(-1, sel.size)
            for i in np.flatnonzero(mm <= M):
                if jj[i] not in interp_set:
                    buf_st[mm[i]][:, :, jj[i]] = st[:, :, i]
            if with_soil:
                # the factored soil output, (nQ, 6, 8, P) and (8, nS, P), 8/nS of the field: the field of a
                # column's points is formed when its kernels are (the points of a column are contiguous)
                lines, loads = so
                starts = np.flatnonzero(np.r_[True, mm[1:] != mm[:-1]])
                for a, b in zip(starts, np.r_[starts[1:], mm.size]):
                    soil_cols[int(mm[a])] = (slice(int(a), int(b)), jj[a:b])
            del st, so  # the structural outputs are in the buffers: freed before the next model call
        if kcols and rows_i.size:  # interpolated rows at this chunk's kernel columns, one call per row
            wk = g.domega * np.array(kcols, float)
            for n, j in enumerate(rows_i):
                vals = np.empty(nodes_i.shape[1:3] + (len(kcols),), complex)
                pos = wk > 0
                if pos.any():
                    vals[..., pos] = barycentric(cheb[n], nodes_i[n][..., :QS_NODES], wk[pos])
                vals[..., ~pos] = nodes_i[n][..., QS_NODES:QS_NODES + 1]
                for c_, m in enumerate(kcols):
                    buf_st[m][:, :, j] = vals[..., c_]
        J_ms = {m: (int(min(J_soil, math.floor(ksoil[m] / g.dk))) if n_s else -1) for m in kcols}
        infos = {m: _column_poles(spec, m, kgrid, buf_st[m]) for m in kcols}
        ext = _refine_chunk(model, g, infos, J_ms, kgrid, sources, structural, soil, n_y)
        for m in kcols:
            n_refine += infos[m][1].size
            # the column's soil field from floor sources, k first in memory (the layout the kernels were always
            # given), and its rail-source part into the strip table
            so_m = np.moveaxis(np.zeros((J_soil + 1, n_s, 6, n_y), complex), 0, -1)
            if m in soil_cols:
                sl, js_m = soil_cols[m]
                field_ = _soil_field(lines[..., sl], loads[..., sl])  # (nQ, 6, nS, n_m)
                strip[:, :, :, js_m, m] = field_[:, :, :2].astype(np.complex64)
                so_m[..., js_m] = field_[:, :, 2:]
                del field_
            so_m = so_m[..., : J_ms[m] + 1]
            _column_kernels(spec, m, kgrid, J_ms[m], buf_st[m], so_m, infos[m],
                            ext[m][0], ext[m][1], kernel_ff, kernel_strip, kernel_rails, poles_all)
            if naive is not None:
                empty = (np.zeros(0, complex), np.zeros(0), None, None)
                _column_kernels(spec, m, kgrid, J_ms[m], buf_st[m], so_m, empty,
                                ext[m][0][..., :0], ext[m][1][..., :0], *naive, [])
            del so_m, buf_st[m]          # a column's buffers are freed as soon as its kernels are done
        # this chunk's samples are freed before the next chunk allocates its own buffers (else both live)
        del buf_st, lines, loads, infos, ext
        if progress and (ic + 1) % max(1, len(chunks) // 10) == 0:
            progress(f"lattice: columns {cols[-1] + 1}/{m_struct + 1}, {n_points} points, "
                     f"{time.perf_counter() - t0:.0f} s")
    del nodes_i, cheb
    release_heap()  # the chunks' buffers, freed, would otherwise stay in the process's heap (~0.3 GB for H25)
    meta = {"points": n_points, "refinement_points": n_refine, "interpolated_rows": int(rows_i.size),
            "direct_rows": int(direct_rows.size), "seconds": time.perf_counter() - t0, "J_soil": J_soil}
    return LatticeGreens(spec, labels, struct, strip, kernel_ff, kernel_strip, kernel_rails, poles_all, meta,
                         *(naive or (None, None, None)))


def _refine_chunk(model, g, infos, J_ms, kgrid, sources, structural, soil, n_y):
    """Evaluate the refinement points of every column of a chunk in two model calls (with and without the
    strip receivers); returns {m: (structural (nR, n_y, n_m), strip (n_s, 6, n_y, n_m))}."""
    n_s = len(soil)
    ks, ws, cols, with_soil = [], [], [], []
    for m, info in infos.items():
        ke = info[1]
        ks.append(ke)
        ws.append(np.full(ke.size, m * g.domega))
        cols.append(np.full(ke.size, m))
        with_soil.append((ke <= kgrid[J_ms[m]]) if (n_s and J_ms[m] >= 0) else np.zeros(ke.size, bool))
    k_all, w_all, c_all, s_all = (np.concatenate(a) if a else np.zeros(0) for a in (ks, ws, cols, with_soil))
    s_all = s_all.astype(bool)
    st_all = np.zeros((len(structural), n_y, k_all.size), complex)
    so_all = np.zeros((n_s, 6, n_y, k_all.size), complex)
    for sel, need in ((~s_all, False), (s_all, True)):
        idx = np.flatnonzero(sel)
        if not idx.size:
            continue
        recs = structural + (list(soil) if need else [])
        st, so = model.evaluate(k_all[idx], w_all[idx], sources[2:], recs, factored=need)
        st_all[..., idx] = st
        if need:
            so_all[..., idx] = _soil_field(so[0], so[1])
    return {m: (st_all[..., c_all == m], so_all[..., c_all == m]) for m in infos}


def _clusters(poles, dk):
    """Group poles whose real parts lie within 6Δk of each other (fitted jointly)."""
    out, cur = [], []
    for z in sorted(poles, key=lambda z: z.real):
        if cur and z.real - cur[-1].real > 6 * dk:
            out.append(cur)
            cur = []
        cur.append(z)
    if cur:
        out.append(cur)
    return [np.array(c) for c in out]


def _transform_family(k, F, x, poles, k_extra, F_extra, parity, dk):
    """Kernels of functions F (n_f, n_k) on grid k with the poles inside the grid subtracted; the residues are
    fitted per pole cluster on the extra samples plus the grid samples within 2.5Δk of the cluster."""
    inside = [z for z in poles if 0.5 * dk < z.real < k[-1] - 0.5 * dk]
    if not inside:
        return kernel_transform(k, F, x, parity=parity)
    zs, rs = [], []
    for cl in _clusters(inside, dk):
        near_k = np.any(np.abs(k[:, None] - cl.real[None, :]) < 2.5 * dk, axis=1)
        near_e = np.any(np.abs(k_extra[:, None] - cl.real[None, :]) < 2.5 * dk, axis=1)
        kl = np.concatenate([k[near_k], k_extra[near_e]])
        fl = np.concatenate([F[:, near_k], F_extra[:, near_e]], axis=1)
        zs.append(cl)
        rs.append(fit_residues(kl, fl, cl, parity=parity))
    z = np.concatenate(zs)
    r = np.concatenate(rs, axis=1)
    return kernel_transform(k, F, x, z, r, parity=parity)


def _column_poles(spec, m, kgrid, st):
    """Near-real poles of column m (from the floor-source samples ``st`` (nR, nS, J+1)), the refinement
    wavenumbers around them, and the probe and its normalisation (reused to sharpen the poles)."""
    g = spec.grid
    even = np.concatenate([st[2:, 2:].reshape(-1, kgrid.size), st[:2, 2:].reshape(-1, kgrid.size)])
    scale = np.max(np.abs(even), axis=1, keepdims=True)
    if m == 0:
        # ω = 0: static kernels; no pole lies near the real axis (static, damped soil)
        return np.zeros(0, complex), np.zeros(0), None, scale
    probe = np.sum(even / np.where(scale > 0, scale, 1.0), axis=0)
    # the strip responses share these poles (poles of the assembled system at this frequency)
    poles = near_real_poles(kgrid, probe, dk=g.dk, parity=1, width=SHARP_POLE_WIDTH)
    if not poles.size:
        return poles, np.zeros(0), probe, scale
    kr = refinement_points(poles, 0.0, kgrid[-1])
    k_extra = np.unique(kr[np.isfinite(kr)])
    return poles, k_extra[k_extra > 0], probe, scale


def _column_kernels(spec, m, kgrid, J_m, st, so, pole_info, ext_st, ext_so,
                    kernel_ff, kernel_strip, kernel_rails, poles_all) -> None:
    """Fixed-frame kernels of column m from the floor-source samples ``st`` (nR, nS, J+1) and ``so``
    (n_s, 6, n_y, J_m+1), and the refinement samples ``ext_st`` (nR, n_y, n_extra), ``ext_so``
    (n_s, 6, n_y, n_extra) at the wavenumbers of ``pole_info`` (:func:`_column_poles`)."""
    g = spec.grid
    dk = g.dk
    n_y, n_s = kernel_ff.shape[0], kernel_strip.shape[1]
    ff = st[2:, 2:]                                   # (n_y, n_y, J+1) floor <- floor
    fr = st[:2, 2:]                                   # (2, n_y, J+1)   rails <- floor
    iu, ju = np.triu_indices(n_y)                     # reciprocity: h_ab = h_ba, transform a <= b only
    poles, k_extra, probe, scale = pole_info
    sep = np.asarray(spec.separations, float)
    off = np.asarray(spec.offsets, float)
    ne = k_extra.size
    if ne:
        # sharpen the poles on the resolved probe (same normalisation as on the grid)
        ext_probe = np.sum(np.concatenate([ext_st[2:].reshape(n_y * n_y, ne), ext_st[:2].reshape(2 * n_y, ne)])
                           / np.where(scale > 0, scale, 1.0), axis=0)
        sharp = []
        for cl in _clusters(poles, dk):
            near_k = np.any(np.abs(kgrid[:, None] - cl.real[None, :]) < 2.5 * dk, axis=1)
            near_e = np.any(np.abs(k_extra[:, None] - cl.real[None, :]) < 2.5 * dk, axis=1)
            sharp.append(refine_poles(np.concatenate([kgrid[near_k], k_extra[near_e]]),
                                      np.concatenate([probe[near_k], ext_probe[near_e]]), cl))
        poles = np.concatenate(sharp)
    poles_all.append(poles)
    h = _transform_family(kgrid, ff[iu, ju], sep, poles, k_extra, ext_st[2:][iu, ju], 1, dk)
    kernel_ff[iu, ju, m] = h
    kernel_ff[ju, iu, m] = h
    hr = _transform_family(kgrid, fr.reshape(-1, kgrid.size), off, poles, k_extra,
                           ext_st[:2].reshape(2 * n_y, ne), 1, dk)
    kernel_rails[:, :, m] = np.moveaxis(hr.reshape(2, n_y, off.size), 0, 1)
    if n_s and J_m >= 1:
        ks = kgrid[: J_m + 1]
        in_s = k_extra <= ks[-1]
        for comps, par in (([0, 1, 3, 4], 1), ([2, 5], -1)):
            Fs = so[:, comps]                          # (n_s, nc, n_y, J_m+1)
            Fe = ext_so[:, comps][..., in_s] if ext_so.shape[-1] else np.zeros(Fs.shape[:3] + (0,), complex)
            hs = _transform_family(ks, Fs.reshape(-1, ks.size), off, poles, k_extra[in_s],
                                   Fe.reshape(Fs.shape[0] * Fs.shape[1] * Fs.shape[2], int(in_s.sum())), par, dk)
            hs = hs.reshape(n_s, len(comps), n_y, off.size)
            kernel_strip[:, :, comps, m] = np.moveaxis(hs, 2, 0).astype(np.complex64)


# ---- saving and loading (pip_tunnel.store.arrays: the package's folder format, verified on every load) ----------
_ARRAYS = ("struct", "strip", "kernel_ff", "kernel_strip", "kernel_rails",
           "kernel_ff_naive", "kernel_strip_naive", "kernel_rails_naive")
#: what a lattice folder holds and the layout of its content (change it when that changes)
KIND = "LatticeGreens v1"


def save_lattice(lat: LatticeGreens, path, *, overwrite: bool = True):
    """Write ``lat`` to folder ``path`` (:func:`pip_tunnel.store.save_arrays`: atomic; arrays as .npy, the spec
    and labels in the JSON header). ``overwrite``: replace a folder the package wrote at ``path`` (a cache
    refreshed by another process); anything else there raises :class:`pip_tunnel.store.ForeignFolderError`."""
    from pip_tunnel.store.arrays import save_arrays

    sp = lat.spec
    arrays = {n: np.asarray(getattr(lat, n)) for n in _ARRAYS if getattr(lat, n) is not None}
    counts = [p.size for p in lat.poles]
    arrays["poles"] = np.concatenate(lat.poles) if lat.poles else np.zeros(0, complex)
    header = {"grid": [sp.grid.n, sp.grid.dt, sp.grid.speed], "floor_points": list(sp.floor_points),
              "strip": [list(x) for x in sp.strip], "omega_tilde_max": sp.omega_tilde_max,
              "omega_max": sp.omega_max, "k_struct": sp.k_struct, "separations": list(sp.separations),
              "offsets": list(sp.offsets), "tol": sp.tol, "k_interp": sp.k_interp,
              "naive_kernels": sp.naive_kernels, "labels": list(lat.struct_labels), "pole_counts": counts,
              "meta": {k: v for k, v in lat.meta.items() if isinstance(v, (int, float, str))}}
    return save_arrays(path, arrays, header, kind=KIND, overwrite=overwrite)


def load_lattice(path, *, mmap: bool = True) -> LatticeGreens:
    """A :class:`LatticeGreens` from a folder written by :func:`save_lattice` (arrays memory-mapped), verified
    (:func:`pip_tunnel.store.load_arrays`); :class:`pip_tunnel.store.DamagedEntry` if it cannot be trusted."""
    from pip_tunnel.store.arrays import HEADER, load_arrays
    from pip_tunnel.store.integrity import DamagedEntry

    a, h = load_arrays(path, kind=KIND, mmap=mmap)
    try:
        spec = LatticeSpec(MovingFrameGrid(*h["grid"]), tuple(h["floor_points"]),
                           tuple(tuple(x) for x in h["strip"]), h["omega_tilde_max"], h["omega_max"],
                           h["k_struct"], tuple(h["separations"]), tuple(h["offsets"]), h["tol"], h["k_interp"],
                           h["naive_kernels"])
        poles, c0 = [], 0
        for n in h["pole_counts"]:
            poles.append(np.asarray(a["poles"][c0:c0 + n]))
            c0 += n
        return LatticeGreens(spec, tuple(h["labels"]), a["struct"], a["strip"], a["kernel_ff"], a["kernel_strip"],
                             a["kernel_rails"], poles, dict(h["meta"]), a.get("kernel_ff_naive"),
                             a.get("kernel_strip_naive"), a.get("kernel_rails_naive"))
    except (KeyError, TypeError, ValueError) as exc:  # a header of another content layout under the same kind
        raise DamagedEntry(Path(path) / HEADER, f"not a LatticeGreens header ({type(exc).__name__}: {exc})") from None
