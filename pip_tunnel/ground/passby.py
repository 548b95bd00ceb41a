"""The ground part of a pass-by: the tunnel-in-ground transfer on a fixed-frame (k, ω) lattice, interpolated in ω.

The moving-frame Green's function at a ground receiver is H̃(k, ω̃) = Σ_l T_l(k, ω) F_l(k, ω̃), ω = ω̃ + kv:
F_l are the floor's eight junction line loads per rail load (the rails and the floor, with their sharp
resonances: exact at every grid point, from the moving-frame machinery), T_l the ground displacement per unit
line load (:meth:`TunnelInGround.line_load_greens`: the lined cavity, radiation damped, and the ground). Only T is
costly (a k_y integral per (k, ω)), and it is smooth in ω away from the wave fronts ω = |k| c of the ground,
so it is evaluated per grid row |k_p| ≥ 0 at Chebyshev nodes of the fixed-frame ω range (0, W] and interpolated
(barycentric) to the grid's ω = Δω̃ (j_p + j_q); negative k and ω follow from the x-mirror
T(−k, ω) = S T(k, ω) (u_x and F_x odd) and T(−k, −ω) = conj T(k, ω).

Accuracy: :func:`lattice_error` compares the interpolant with direct evaluation at sample points (the pass-by
reports it, ``meta["check"]``); docs/theory.md "Pass-by at the surface" gives measured values. Near the wave
fronts of small |k| (features of width ξ|k|c in ω, below the grid's Δω̃ for the first rows) the interpolant is
a smoothed version of T: the error there is large pointwise but its share of the k sum is small.
"""
from __future__ import annotations

import re
import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from pip_tunnel import checks as chk
from pip_tunnel.ground.spectral import radiate_spectral
from pip_tunnel.ground.tunnel import TunnelInGround
from pip_tunnel.moving_frame.windows import barycentric_matrix

__all__ = ["GroundLattice", "ground_lattice", "lattice_error", "MIRROR_COMPONENTS", "MIRROR_LOADS"]

#: rounding estimate of the cavity's basis [-] above which :func:`ground_lattice` warns: 1e-2, the size of the
#: lattice's own interpolation error near the fronts (docs/theory.md "Pass-by at the surface"); a smaller loss
#: (1e-4 - 1e-3 at the lowest ω nodes of the seed cases) changes nothing a user can see or act on, and is kept
#: in ``meta["cavity_rounding_max"]``
ROUNDING_WARN = 1e-2
#: x-mirror signs of (u_x, u_y, u_z) and of the line loads l = 4 e + (F_r, F_θ, F_x, M)
MIRROR_COMPONENTS = np.array([-1.0, 1.0, 1.0])
MIRROR_LOADS = np.tile([1.0, 1.0, -1.0, 1.0], 2)


def transfer_direct(tunnel: TunnelInGround, k, omega: float, receivers) -> np.ndarray:
    """T (n_k, n_rec, 3, 8) of :meth:`TunnelInGround.line_load_greens`, radiated by
    :func:`~pip_tunnel.ground.spectral.radiate_spectral` (the same numbers, faster for many receivers)."""
    k = np.atleast_1d(np.asarray(k, float))
    pts, F, rec = tunnel.line_load_forces(k, omega, receivers)
    return np.moveaxis(radiate_spectral(tunnel.ground, k, omega, pts, F, rec), 3, 2)


def wave_speeds(ground) -> np.ndarray:
    """The ground's wave speeds c_p, c_s and c_R (Viktorov's estimate) of every material [m/s], sorted, unique."""
    c = []
    for m in ground.materials:
        nu = m.poisson
        c += [m.p_speed, m.s_speed, m.s_speed * (0.862 + 1.14 * nu) / (1.0 + nu)]
    return np.unique(np.round(c, 9))


def row_panels(k_abs: float, omega_max: float, speeds, n_nodes: int, n_min: int) -> list:
    """Panels (lo, hi, n) of (0, W] for the row |k|: broken at the wave fronts ω = |k| c (c in ``speeds``), where
    T has its (damped) branch points and surface-wave poles; first-kind Chebyshev nodes cluster at each panel's
    ends, i.e. at the fronts. n = max(n_min, round(n_nodes × length / W))."""
    fronts = [k_abs * c for c in speeds if 0.0 < k_abs * c < omega_max * (1 - 1e-9)]
    br = np.unique(np.concatenate([[0.0], fronts, [omega_max]]))
    return [(float(a), float(b), max(n_min, int(round(n_nodes * (b - a) / omega_max)))) for a, b in zip(br[:-1], br[1:])]


@dataclass(frozen=True)
class GroundLattice:
    """T(k, ω) at ground receivers on rows |k| ≥ 0 × piecewise-Chebyshev nodes in ω ∈ (0, W].

    Attributes
    ----------
    tunnel : TunnelInGround
    receivers : tuple of (y, z)
        Ground receivers [m] (z depth, ≥ 0).
    k : ndarray(float), shape (n_rows,)
        Rows |k| [rad/m], ≥ 0, increasing.
    omega_max : float
        W [rad/s], the top of the fixed-frame range.
    panels : tuple
        Per row, the panels (lo, hi, n) of :func:`row_panels` [rad/s].
    values : tuple of ndarray(complex)
        Per row, T at the nodes, shape (n_row_nodes, n_rec, 3, 8) [m per unit line load]
        (:meth:`TunnelInGround.line_load_greens`), panels in order.
    meta : dict
        ``seconds``, ``evaluations`` and, after :func:`lattice_error`, ``check``.
    """

    tunnel: TunnelInGround
    receivers: tuple
    k: np.ndarray
    omega_max: float
    panels: tuple
    values: tuple
    meta: dict = field(default_factory=dict)

    def row(self, k_value: float) -> int:
        """Index of the row |k| = |k_value| (to 1e-9 relative)."""
        i = int(np.argmin(np.abs(self.k - abs(k_value))))
        if abs(self.k[i] - abs(k_value)) > 1e-9 * max(1.0, abs(k_value)):
            raise ValueError(f"GroundLattice: no row at |k| = {abs(k_value)} rad/m")
        return i

    def _positive(self, i: int, w: np.ndarray) -> np.ndarray:
        """T(|k_i|, w) for 0 ≤ w ≤ W, shape (n_w, n_rec, 3, 8)."""
        v = self.values[i]
        out = np.empty((w.size,) + v.shape[1:], complex)
        start = 0
        for n, (lo, hi, m) in enumerate(self.panels[i]):
            last = n == len(self.panels[i]) - 1
            sel = (w >= lo) & ((w < hi) if not last else (w <= hi * (1 + 1e-12)))
            if sel.any():
                B = barycentric_matrix(_cheb_panel(lo, hi, m), w[sel])
                out[sel] = np.tensordot(B, v[start:start + m], axes=(1, 0))
            start += m
        return out

    def transfer(self, k_value: float, omega) -> np.ndarray:
        """Interpolated T(k, ω) for one k (a row, either sign) at fixed-frame ω [rad/s] (either sign, |ω| ≤ W).

        Returns ndarray(complex), shape (n_omega, n_rec, 3, 8); ω = 0 gets the mean of the limits ω → 0± (real
        signals need T(k, 0) = conj T(−k, 0)), and k = ω = 0 gets 0 (the static 2D load, as the structural grid).
        """
        w = np.atleast_1d(np.asarray(omega, float))
        if np.any(np.abs(w) > self.omega_max * (1 + 1e-12)):
            raise ValueError(f"GroundLattice.transfer: |omega| must be <= {self.omega_max} rad/s")
        S = MIRROR_COMPONENTS[None, :, None] * MIRROR_LOADS[None, None, :]
        Tp = self._positive(self.row(k_value), np.abs(w))  # T(|k|, |ω|)
        if k_value < 0:
            Tp = Tp * S  # T(−|k|, |ω|)
        out = np.where((w < 0)[:, None, None, None], np.conj(Tp * S), Tp)  # T(k, −|ω|) = conj T(−k, |ω|)
        zero = w == 0
        if zero.any():
            out[zero] = 0.0 if k_value == 0 else 0.5 * (Tp[zero] + np.conj(Tp[zero] * S))
        return out


def _cheb_panel(lo: float, hi: float, n: int) -> np.ndarray:
    x = np.cos((2 * np.arange(n) + 1) * np.pi / (2 * n))
    return lo + 0.5 * (hi - lo) * (1.0 + x)


def ground_lattice(tunnel: TunnelInGround, receivers, k_rows, omega_max: float, *, n_nodes: int = 32,
                   n_min: int = 8, workers: int = 1, progress=None) -> GroundLattice:
    """Evaluate T on the rows ``k_rows`` (|k| ≥ 0) at the nodes of :func:`row_panels` on (0, ``omega_max``].

    Parameters
    ----------
    tunnel : TunnelInGround
        With a :class:`DoubleDeckTunnel` model.
    receivers : sequence of (y, z)
        Ground receivers [m].
    k_rows : array_like(float)
        Rows |k| [rad/m] (duplicates and signs are merged).
    omega_max : float
        W [rad/s], > 0.
    n_nodes : int
        Chebyshev nodes over the whole range (0, W], 4-256, shared by the panels in proportion to their length.
    n_min : int
        Fewest nodes of a panel, 2-64 (resolves the fronts at its ends).
    workers : int
        Processes for the rows (1: in this process).
    progress : callable(done, total, seconds), optional

    Returns
    -------
    GroundLattice
        Cost: one ground evaluation (:func:`transfer_direct`) per node of every row.
    """
    if not isinstance(tunnel, TunnelInGround):
        raise ValueError(f"ground_lattice.tunnel must be a TunnelInGround, got {type(tunnel).__name__}")
    rec = tuple((float(y), float(z)) for y, z in receivers)
    k = np.unique(np.abs(chk.finite_array("ground_lattice.k_rows", k_rows).ravel()))
    W = chk.positive("ground_lattice.omega_max", omega_max, "rad/s")
    n = chk.integer("ground_lattice.n_nodes", n_nodes, 4, 256)
    nm = chk.integer("ground_lattice.n_min", n_min, 2, 64)
    nw = chk.integer("ground_lattice.workers", workers, 1, 256)
    speeds = wave_speeds(tunnel.ground)
    panels = tuple(tuple(row_panels(float(kk), W, speeds, n, nm)) for kk in k)
    counts = [sum(m for _, _, m in row) for row in panels]
    total = sum(counts)
    vals, done, worst = [None] * k.size, 0, 0.0
    t0 = time.perf_counter()
    tasks = [(tunnel, float(kk), row, rec) for kk, row in zip(k, panels)]
    if nw == 1 or k.size == 1:
        for i, task in enumerate(tasks):
            vals[i], rnd = _row_values(*task)
            worst = max(worst, rnd)
            done += counts[i]
            if progress is not None:
                progress(done, total, time.perf_counter() - t0)
    else:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        # rows are independent: one task per row, in processes (the k_y sweeps hold the GIL)
        with ProcessPoolExecutor(min(nw, k.size), mp_context=multiprocessing.get_context("spawn")) as pool:
            futs = {pool.submit(_row_values, *task): i for i, task in enumerate(tasks)}
            for f in as_completed(futs):
                i = futs[f]
                vals[i], rnd = f.result()
                worst = max(worst, rnd)
                done += counts[i]
                if progress is not None:
                    progress(done, total, time.perf_counter() - t0)
    if worst > ROUNDING_WARN:
        warnings.warn(f"ground_lattice: the cavity's potential basis lost up to {worst:.2g} relative at the lowest "
                      "omega nodes (ill conditioned as omega -> 0)", stacklevel=2)
    return GroundLattice(tunnel, rec, k, W, panels, tuple(vals),
                         {"seconds": time.perf_counter() - t0, "evaluations": int(total), "workers": nw,
                          "cavity_rounding_max": worst})


_CAVITY_NOTE = re.compile(r"cavity: estimated relative rounding error up to ([0-9.eE+-]+)")


def _row_values(tunnel, k_abs, row, rec):
    """T at the nodes of one row's panels, shape (n_nodes, n_rec, 3, 8), and the largest rounding estimate of the
    cavity's potential basis at the row's lowest nodes (its warnings are gathered here: one per node would
    flood the log; :func:`ground_lattice` warns once if it matters)."""
    nodes = np.concatenate([_cheb_panel(lo, hi, m) for lo, hi, m in row])
    v = np.empty((nodes.size, len(rec), 3, 8), complex)
    worst = 0.0
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for j, w in enumerate(nodes):
            v[j] = transfer_direct(tunnel, [k_abs], float(w), rec)[0]
    for c in caught:
        m = _CAVITY_NOTE.search(str(c.message))
        if m:
            worst = max(worst, float(m.group(1)))
        else:
            warnings.warn_explicit(c.message, c.category, c.filename, c.lineno)
    return v, worst


def lattice_error(lattice: GroundLattice, n_samples: int = 4, seed: int = 0) -> dict:
    """Interpolant against direct evaluation at random (k row, ω) samples.

    Returns a dict: ``samples`` (k, ω) pairs, ``errors`` per sample the largest |T_interp − T| relative to the
    row's largest |T| at the nodes (per receiver, component and line load: the scale of its share of the k sum),
    ``rel_max`` and ``rel_median`` of them. Costs ``n_samples`` ground evaluations.
    """
    rng = np.random.default_rng(seed)
    n = chk.integer("lattice_error.n_samples", n_samples, 1, 64)
    rows = rng.integers(0, lattice.k.size, n)
    ws = rng.uniform(0.02, 1.0, n) * lattice.omega_max
    errs = []
    for r, w in zip(rows, ws):
        ref = transfer_direct(lattice.tunnel, [lattice.k[r]], float(w), lattice.receivers)[0]
        est = lattice.transfer(float(lattice.k[r]), [w])[0]
        scale = np.abs(lattice.values[r]).max(axis=0)  # per (receiver, component, load): the row's largest |T|
        errs.append(float((np.abs(est - ref) / np.maximum(scale, 1e-300)).max()))
    out = {"samples": [(float(lattice.k[r]), float(w)) for r, w in zip(rows, ws)], "rel_max": max(errs),
           "rel_median": float(np.median(errs)), "errors": errs}
    lattice.meta["check"] = out
    return out
