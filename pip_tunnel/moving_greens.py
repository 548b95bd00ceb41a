"""Moving-frame Green's functions H̃(k, ω̃) = H̄(k, ω̃ + k v) of the double-deck model on a pass-by grid.

Seed 003 §2.2 and §5.2; DESIGN.md §3 (N = 2048, Δt = 1/240 s); PHYSICS.md §0.3, §4.2.

What is evaluated (each truncation is a stated tolerance, and ``tests/test_moving_greens.py`` compares it with
the untruncated result):

- the band |ω̃| ≤ ω̃_max of the force spectrum (seed Eq. 32: ω̃_max = ω_max (1 + v/c_s));
- half of it: H̃(−k, −ω̃) = conj H̃(k, ω̃) (real time signals, DESIGN.md §2) gives the rest;
- structural receivers (rails, floor) for |k| ≤ ``k_max`` (default: the whole grid; ``"auto"``: beyond it the
  rails see a rigid floor and the floor points are negligible, both to ``tol``, :func:`structural_k_window`);
- soil receivers for |k| ≤ K_soil, beyond which the field at the nearest receiver radius r has decayed below
  ``tol`` relative to its peak: K_soil² = k_s,max² + (ln(1/tol)/(r − a))², k_s,max = (ω̃_max + K_soil v)/c_s;
- the grid point k = ω̃ = 0 (a static 2D load, unbounded in a full space) is set to 0: the wheel/rail forces
  vanish there (unevenness profiles have no zero-wavenumber content).

Results are stored as ``complex128`` on the evaluated windows; a disk cache (``cache_dir``) keeps every finished
chunk, so an interrupted evaluation resumes where it stopped.
"""
from __future__ import annotations

import hashlib
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import _checks as chk
from .greens import label_str
from .moving_frame import MovingFrameGrid

#: flat (k, ω) points per cached chunk
CHUNK_POINTS = 16384


@dataclass(frozen=True)
class MovingFrameGreens:
    """H̃ of the double-deck model on windows of a moving-frame grid.

    Attributes
    ----------
    grid : MovingFrameGrid
    sources, structural_receivers, soil_receivers : tuple of str
        Canonical labels (:func:`pip_tunnel.greens.label_str`).
    q : ndarray(int)
        Indices into ``grid.omega`` of the evaluated ω̃ band.
    p_struct, p_soil : ndarray(int)
        Indices into ``grid.k`` of the structural and soil windows.
    structural : ndarray(complex), shape (n_struct, n_src, len(p_struct), len(q))
        Vertical displacement (down) per unit vertical point load (down) [m²/N].
    soil : ndarray(complex), shape (n_soil, 6, n_src, len(p_soil), len(q))
        (u_r, u_θ, u_x) [m²/N] and t = σ·e_r [1/m] at soil receivers.
    """

    grid: MovingFrameGrid
    sources: tuple
    structural_receivers: tuple
    soil_receivers: tuple
    q: np.ndarray
    p_struct: np.ndarray
    p_soil: np.ndarray
    structural: np.ndarray
    soil: np.ndarray
    meta: dict = field(default_factory=dict)

    def structural_block(self, receiver, source) -> np.ndarray:
        """H̃ for one structural receiver and source on (p_struct, q) [m²/N]."""
        return self.structural[self.structural_receivers.index(label_str(receiver)), self.sources.index(label_str(source))]

    def soil_block(self, receiver, source) -> np.ndarray:
        """H̃ for one soil receiver and source on (6, p_soil, q)."""
        return self.soil[self.soil_receivers.index(label_str(receiver)), :, self.sources.index(label_str(source))]

    def _full_band(self, block: np.ndarray) -> np.ndarray:
        """Embed (..., n_p, len(q)) into (..., n_p, N) with zeros outside the ω̃ band."""
        out = np.zeros(block.shape[:-1] + (self.grid.n,), complex)
        out[..., self.q] = block
        return out

    def rails_h_tilde(self, rail, fastener) -> np.ndarray:
        """H̃ between the rails on the whole grid, shape (2, 2, N, N) [m²/N], for ``train.train_forces``.

        Outside the structural k window the rails see a rigid floor (the window was chosen so, module
        docstring): the beam-on-Kelvin-foundation receptance 1/(EIk⁴ − mω² + k_f + iωc_f) on the diagonal,
        0 between the rails. Outside the ω̃ band: 0 (the forces are band-limited there).
        """
        names = ("rail1", "rail2")
        for r in names:
            if r not in self.sources or r not in self.structural_receivers:
                raise ValueError(f"rails_h_tilde needs {names} among the sources and receivers")
        g = self.grid
        out = np.zeros((2, 2, g.n, g.n), complex)
        P, Q = np.meshgrid(np.arange(g.n), self.q, indexing="ij")
        w = g.fixed_omega_at(P, Q)
        k = g.k[P]
        kelvin = 1.0 / (rail.bending_stiffness * k**4 - rail.mass_per_length * w**2 + fastener.stiffness
                        + 1j * w * fastener.damping)
        for i, ri in enumerate(names):
            for j, rj in enumerate(names):
                full = kelvin.copy() if i == j else np.zeros_like(kelvin)
                full[self.p_struct] = self.structural_block(ri, rj)
                out[i, j][:, self.q] = full
        return out

    def passby_blocks(self, receivers, component: int | None = None):
        """Blocks for :func:`train.passby`: per receiver (H̃ for loads on rail 1, rail 2 (2, n_k, N), k_start).

        Structural receivers use the structural window, soil receivers (with ``component`` 0-5 of
        (u_r, u_θ, u_x, t_r, t_θ, t_x)) the soil window; both windows are contiguous in k.
        """
        for rec in receivers:
            lab = label_str(rec)
            if lab in self.structural_receivers:
                block = np.stack([self.structural_block(rec, r) for r in ("rail1", "rail2")])
                p0 = int(self.p_struct[0])
            else:
                if component is None:
                    raise ValueError("passby_blocks: give component (0-5) for soil receivers")
                block = np.stack([self.soil_block(rec, r)[component] for r in ("rail1", "rail2")])
                p0 = int(self.p_soil[0])
            yield self._full_band(block), p0


def soil_k_window(model, speed: float, omega_tilde_max: float, r_min: float, tol: float) -> float:
    """K_soil [rad/m] of the module docstring (fixed point of the stated relation)."""
    depth = r_min - model.radius
    if depth <= 0:
        return math.inf
    decay = math.log(1.0 / tol) / depth
    K = 0.0
    for _ in range(50):
        ks = (omega_tilde_max + K * speed) / model.soil.s_speed
        K_new = math.sqrt(ks * ks + decay * decay)
        if abs(K_new - K) < 1e-12 * K_new:
            break
        K = K_new
    return K_new


def structural_k_window(model, speed: float, omega_tilde_max: float, k_nyquist: float, tol: float,
                        floor_points=(), floor_sources=()) -> float:
    """Smallest K [rad/m] beyond which, on a probe of ω̃ ∈ {0, ±ω̃_max/2, ±ω̃_max}, the rails' H̃ equals the
    rigid-floor (Kelvin) receptance and every requested floor point's H̃ (for loads on rail 1 and on each floor
    source) is negligible, both to ``tol`` × the largest |H̃| along k (so the left-out part of the k-integrals of
    seed Eqs. 5 and 8 is of that relative order). Returns k_nyquist when no such K exists on the grid."""
    rail, fast = model.track.rail, model.track.fastener
    k = np.linspace(0.0, k_nyquist, 257)[1:]
    K = 0.0
    recs = ["rail1", "rail2"] + [("floor", y) for y in floor_points]
    for wt in (0.0, 0.5 * omega_tilde_max, omega_tilde_max, -0.5 * omega_tilde_max, -omega_tilde_max):
        w = wt + speed * k
        w = np.where(np.abs(w) < 1e-9, 0.0, w)
        srcs = ["rail1"] + [("floor", y) for y in floor_sources]
        r = model.greens(k, w, srcs, recs)
        kel = 1.0 / (rail.bending_stiffness * k**4 - rail.mass_per_length * w**2 + fast.stiffness + 1j * w * fast.damping)
        errs = [np.abs(r["rail1", "rail1"] - kel) / np.abs(r["rail1", "rail1"]).max(),
                np.abs(r["rail2", "rail1"]) / np.abs(r["rail1", "rail1"]).max()]
        errs += [np.abs(r[("floor", y), s]) / np.abs(r[("floor", y), s]).max() for y in floor_points for s in srcs]
        bad = np.flatnonzero(np.max(errs, axis=0) > tol)
        if bad.size:
            K = max(K, k[min(bad[-1] + 1, k.size - 1)])
    return K if K < k[-1] else k_nyquist


def _half_points(p_idx, q_idx, grid):
    """Flat (p, q) index pairs to evaluate: ω̃ ≥ 0 (and ω̃ = 0 with j_p ≥ 0), plus those whose mirror is off-grid."""
    j = grid.j
    P, Q = np.meshgrid(p_idx, q_idx, indexing="ij")
    jp, jq = j[P], j[Q]
    mirror_in = (-jp >= j[0]) & (-jp <= j[-1]) & np.isin(-jq, j[q_idx]) & np.isin(-jp, j[p_idx])
    keep = (jq > 0) | ((jq == 0) & (jp >= 0)) | ~mirror_in
    keep &= ~((jp == 0) & (jq == 0))
    return P[keep], Q[keep]


def _fingerprint(model, grid, labels, extra) -> str:
    text = json.dumps([repr(model), repr(grid), labels, extra], sort_keys=True, default=str)
    return hashlib.sha1(text.encode()).hexdigest()[:16]


def moving_frame_greens(
    model,
    grid: MovingFrameGrid,
    sources=("rail1", "rail2"),
    receivers=("rail1", "rail2"),
    *,
    omega_tilde_max: float | None = None,
    f_max: float = 80.0,
    k_max: float | None = None,
    tol: float = 1e-4,
    cache_dir=None,
    progress=None,
) -> MovingFrameGreens:
    """Evaluate H̃(k, ω̃) = H̄(k, ω̃ + k v) on the windows of the module docstring.

    Parameters
    ----------
    model : DoubleDeckTunnel
    grid : MovingFrameGrid
        The pass-by grid (``MovingFrameGrid.seed(v)`` for the seed's cases).
    sources, receivers : sequence
        Labels as :meth:`DoubleDeckTunnel.greens`.
    omega_tilde_max : float, optional
        Band limit [rad/s]; default 2π f_max (1 + v/c_s) (seed Eq. 32), capped at the grid's Nyquist.
    f_max : float
        Highest fixed-frame frequency of interest [Hz] (seed: 80 Hz), used for the default band.
    k_max : float or "auto", optional
        Structural window |k| ≤ k_max [rad/m]; "auto" chooses it by ``tol`` (:func:`structural_k_window`,
        rails beyond it: :meth:`MovingFrameGreens.rails_h_tilde`); default (None) the whole grid.
    tol : float
        Relative tolerance of the soil-receiver k window, in (0, 0.1].
    cache_dir : path, optional
        Directory for resumable chunks (created; reused only when model, grid and labels match).
    progress : callable(done, total, elapsed_s), optional

    Returns
    -------
    MovingFrameGreens
    """
    if not isinstance(grid, MovingFrameGrid):
        raise ValueError(f"grid must be a MovingFrameGrid, got {type(grid).__name__}")
    tol = chk.in_range("tol", tol, 0.0, 0.1, lo_open=True)
    v = grid.speed
    if v >= model.soil.s_speed:
        raise ValueError(f"train speed {v} m/s must be below the soil's shear-wave speed {model.soil.s_speed:.4g} m/s")
    if omega_tilde_max is None:
        omega_tilde_max = 2 * math.pi * chk.positive("f_max", f_max, "Hz") * (1 + v / model.soil.s_speed)
    wmax = min(chk.positive("omega_tilde_max", omega_tilde_max, "rad/s"), float(np.max(np.abs(grid.omega))))
    q_idx = np.flatnonzero(np.abs(grid.omega) <= wmax)
    k = grid.k
    floor_pts = [float(r[1]) for r in receivers if not isinstance(r, str) and r[0] == "floor"]
    if k_max == "auto":
        floor_src = [float(s_[1]) for s_ in sources if not isinstance(s_, str)]
        kstr = structural_k_window(model, v, wmax, float(np.max(np.abs(k))), tol, floor_pts, floor_src)
    else:
        kstr = np.inf if k_max is None else chk.positive("k_max", k_max, "rad/m")
    p_struct = np.flatnonzero(np.abs(k) <= kstr)
    soil_labels = [r for r in receivers if not isinstance(r, str) and r[0] == "soil"]
    struct_labels = [r for r in receivers if isinstance(r, str) or r[0] != "soil"]
    if soil_labels:
        r_min = min(float(r[1]) for r in soil_labels)
        p_soil = np.flatnonzero(np.abs(k) <= soil_k_window(model, v, wmax, r_min, tol))
    else:
        p_soil = np.array([], int)
    # points: the union of the two windows, half by symmetry; soil receivers only where needed
    groups = []
    if struct_labels:
        groups.append(("structural", struct_labels, p_struct))
    if soil_labels:
        groups.append(("soil", soil_labels, p_soil))
    out = {}
    t0 = time.perf_counter()
    total = sum(_half_points(p, q_idx, grid)[0].size for _, _, p in groups)
    done = 0
    cache = Path(cache_dir) if cache_dir is not None else None
    for name, labels, p_idx in groups:
        Pp, Qq = _half_points(p_idx, q_idx, grid)
        kk = k[Pp]
        ww = grid.fixed_omega_at(Pp, Qq)  # exact on the lattice: Δω̃ (j_q + j_p)
        pos_p = {int(p): i for i, p in enumerate(p_idx)}
        pos_q = {int(q): i for i, q in enumerate(q_idx)}
        n_rec = len(labels)
        shape = (n_rec, len(sources)) if name == "structural" else (n_rec, 6, len(sources))
        arr = np.zeros(shape + (p_idx.size, q_idx.size), complex)
        fp = _fingerprint(model, grid, [list(map(label_str, sources)), list(map(label_str, labels))],
                          [name, float(wmax), float(kstr), tol])
        for c0 in range(0, kk.size, CHUNK_POINTS):
            sl = slice(c0, min(c0 + CHUNK_POINTS, kk.size))
            f = cache / f"{name}_{fp}_{c0}.npy" if cache is not None else None
            if f is not None and f.exists():
                vals = np.load(f, allow_pickle=False)
            else:
                res = model.greens(kk[sl], ww[sl], sources, labels)
                vals = res.structural if name == "structural" else res.soil
                if f is not None:
                    cache.mkdir(parents=True, exist_ok=True)
                    tmp = f.with_suffix(".tmp.npy")
                    np.save(tmp, vals, allow_pickle=False)
                    tmp.replace(f)
            ip = np.array([pos_p[int(p)] for p in Pp[sl]])
            iq = np.array([pos_q[int(q)] for q in Qq[sl]])
            arr[..., ip, iq] = vals
            done += vals.shape[-1]
            if progress is not None:
                progress(done, total, time.perf_counter() - t0)
        # mirror: H̃(−k, −ω̃) = conj H̃(k, ω̃)
        j = grid.j
        jp_all, jq_all = j[p_idx], j[q_idx]
        rows = {int(x): i for i, x in enumerate(jp_all)}
        cols = {int(x): i for i, x in enumerate(jq_all)}
        src_p = np.array([rows.get(-int(x), -1) for x in jp_all])
        src_q = np.array([cols.get(-int(x), -1) for x in jq_all])
        Pm, Qm = np.meshgrid(np.arange(p_idx.size), np.arange(q_idx.size), indexing="ij")
        computed = np.zeros((p_idx.size, q_idx.size), bool)
        computed[[pos_p[int(p)] for p in Pp], [pos_q[int(q)] for q in Qq]] = True
        need = ~computed & (src_p[Pm] >= 0) & (src_q[Qm] >= 0)
        arr[..., Pm[need], Qm[need]] = np.conj(arr[..., src_p[Pm[need]], src_q[Qm[need]]])
        out[name] = arr
    n_src = len(sources)
    return MovingFrameGreens(
        grid,
        tuple(label_str(s) for s in sources),
        tuple(label_str(r) for r in struct_labels),
        tuple(label_str(r) for r in soil_labels),
        q_idx,
        p_struct,
        p_soil,
        out.get("structural", np.zeros((0, n_src, p_struct.size, q_idx.size), complex)),
        out.get("soil", np.zeros((0, 6, n_src, p_soil.size, q_idx.size), complex)),
        {"omega_tilde_max": wmax, "k_max": kstr, "tol": tol, "points": total,
         "seconds": time.perf_counter() - t0},
    )
