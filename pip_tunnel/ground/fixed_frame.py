"""The tunnel in the ground on the fixed-frame lattice of a pass-by grid: what the absorber stage needs at ground
receivers.

The absorber stage (:mod:`dva_coupling.hosts.floor`) works at the fixed-frame frequencies ω_m = mΔω̃ of a
:class:`~pip_tunnel.moving_frame.MovingFrameGrid`, m = 1 … M, on its rows k_j = jΔk. At a ground receiver it needs

1. the transfer from each rail to the receiver, H̄_{g,i}(k_j, ω_m), on the rows |k_j| ≤ K(ω_m) of the ground's
   k window (the train's field without absorbers along the grid's anti-diagonals), and
2. the fixed-frame kernels from a vertical unit load at a floor point (an absorber) to the receiver at the
   offsets x = x_receiver − x_source of the absorber rows, h_g(x, ω_m) = (1/2π) ∫ H̄_{g,y}(k, ω_m) e^{−ikx} dk.

Both follow from the fictitious force method of :class:`~pip_tunnel.ground.TunnelInGround`:
H̄_{g,s}(k, ω) = Σ_l T_l(k, ω) L_{l,s}(k, ω), with L_{l,s} the floor's eight junction line loads per unit source
load s (:meth:`DoubleDeckTunnel.evaluate` with ``factored``: the rails, the floor and their sharp resonances,
evaluated at every lattice point) and T_l the ground displacement per unit line load
(:meth:`TunnelInGround.line_load_greens`: the lined cavity and the ground, smooth in ω; interpolated from a
:class:`~pip_tunnel.ground.passby.GroundLattice` on the same rows). The kernels take the near-real poles of the
floor-source responses out of the k sum exactly (:func:`pip_tunnel.moving_frame.kx_integrals.kernel_transform`
with the poles the absorber stage found for the column, the lattice's ``poles``): the field of ONE absorber row,
not of its periodic images at the grid's window length. The refinement points around a pole z span only
Re z ± 8|Im z| (≪ Δk), but the floor's poles lie close to the soil's shear front k_s = ω/c_s, where T is not
smooth on the scale Δk: T there is the quadratic through three direct evaluations per pole (a cubic in k through
the nearest rows was measured 16 % off the independent quadrature at 20 Hz, 15 m aside).

Accuracy (tests/pip_tunnel/ground/test_fixed_frame.py, against an independent quadrature of the direct ground
response): the poles of the ground itself (the surface's Rayleigh wave, lightly damped) are not subtracted, so
their periodic images at the window length L = 2π/Δk remain, as in the pass-by's own k sums at ground receivers:
they decay like e^{−ξ k_R L}, largest at low frequency.

The k window: the field of the tunnel at a ground receiver decays like e^{−√(k² − k_s²) D} beyond the shear
wavenumber k_s = ω/c_s of the tunnel's soil, D the shortest path from the shell to a receiver or to the top of
the tunnel's layer (:func:`train.pipeline.ground_proxy` states the same rule for the pass-by):
K(ω)² = (ω/c_s)² + (ln(1/tol)/D)².
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from pip_tunnel import checks as chk
from pip_tunnel.ground.passby import MIRROR_COMPONENTS, GroundLattice, ground_lattice, transfer_direct
from pip_tunnel.ground.tunnel import TunnelInGround
from pip_tunnel.moving_frame.grid import MovingFrameGrid
from pip_tunnel.moving_frame.kx_integrals import refinement_points
from pip_tunnel.moving_frame.lattice import _transform_family as transform_family

__all__ = ["GroundFixedFrame", "ground_fixed_frame", "ground_window", "COMPONENTS"]

#: ground displacement components (z down), the axis of the ground arrays
COMPONENTS = ("u_x", "u_y", "u_z")
#: largest product n_floor × n_receivers × n_components × n_offsets × M of the kernels (complex64, 8 bytes each)
MAX_KERNEL_VALUES = 2**28


def ground_window(tunnel: TunnelInGround, receivers, omega, tol: float) -> np.ndarray:
    """K(ω) [rad/m] of the module docstring for ground receivers ``(y, z)`` at fixed-frame ω [rad/s]."""
    R, d, a = tunnel.outer_radius, tunnel.axis_depth, tunnel.radius
    rec = np.asarray(receivers, float).reshape(-1, 2)
    tops = [0.0] + [float(z) for z in tunnel.ground.boundaries if z <= d - R]
    dist = min(float(np.hypot(rec[:, 0], rec[:, 1] - d).min()), d - max(tops))
    depth = max(dist, R) - a
    decay = math.log(1.0 / tol) / depth
    ks = np.abs(np.asarray(omega, float)) / tunnel.model.soil.s_speed
    return np.sqrt(ks * ks + decay * decay)


@dataclass(frozen=True)
class GroundFixedFrame:
    """The ground receivers of the absorber stage on the fixed-frame lattice (module docstring).

    Attributes
    ----------
    receivers : tuple of (float, float)
        (y, z) [m] of the ground receivers (z depth, ≥ 0).
    components : tuple of str
        Components kept, of :data:`COMPONENTS` (z down).
    floor_points : tuple of float
        Floor positions y [m] of the kernels' sources.
    offsets : ndarray(float), shape (n_off,)
        Offsets x = x_receiver − x_source ≥ 0 of the kernels [m]; a source at x_s > 0 of a receiver at 0 is the
        offset −x_s: the same value for u_y, u_z, its negative for u_x (the x-mirror).
    omega : ndarray(float), shape (M,)
        ω_m [rad/s], m = 1 … M.
    k : ndarray(float), shape (J + 1,)
        Rows k_j = jΔk [rad/m], j = 0 … J (the widest window).
    rows : ndarray(int), shape (M,)
        J_m: the last row of column m inside the window K(ω_m).
    rails : ndarray(complex64), shape (n_rec, n_comp, 2, J + 1, M)
        H̄_{g,i}(k_j, ω_m) per unit vertical load on rail i (down) [m²/N]; zero beyond J_m. Negative k by the
        x-mirror (:data:`pip_tunnel.ground.passby.MIRROR_COMPONENTS`).
    kernels : ndarray(complex64), shape (n_floor, n_rec, n_comp, n_off, M)
        h_g(x, ω_m) [m/N] per unit vertical load at the floor point (down).
    meta : dict
        Counts and timings (``seconds``, ``model_points``, ``refinement_points``, ``ground``: the ground
        lattice's meta).
    """

    receivers: tuple
    components: tuple
    floor_points: tuple
    offsets: np.ndarray
    omega: np.ndarray
    k: np.ndarray
    rows: np.ndarray
    rails: np.ndarray
    kernels: np.ndarray
    meta: dict = field(default_factory=dict)

    @property
    def parity(self) -> np.ndarray:
        """x-mirror sign of each kept component (−1 for u_x), shape (n_comp,)."""
        return np.array([MIRROR_COMPONENTS[COMPONENTS.index(c)] for c in self.components])

    def floor_index(self, y: float) -> int:
        d = np.abs(np.asarray(self.floor_points) - y)
        i = int(np.argmin(d))
        if d[i] > 1e-9:
            raise ValueError(f"GroundFixedFrame: no kernels from floor position y = {y} m; it has "
                             f"{[round(v, 6) for v in self.floor_points]}")
        return i


def _near_poles(tunnel, poles, kq, omega: float, rec, comps) -> np.ndarray:
    """T at the refinement points ``kq`` of ``poles`` (Re z + |Im z| t, |t| ≤ 8: a span of ±8|Im z| ≪ Δk): by the
    quadratic through direct evaluations at Re z and Re z ± 8|Im z| of the nearest pole, shape (len(kq), n_rec,
    n_comp, 8)."""
    t = np.array([-8.0, 0.0, 8.0])
    z = np.asarray(poles, complex)
    nodes = np.maximum(z.real[:, None] + np.abs(z.imag)[:, None] * t[None, :], 0.0)      # (n_poles, 3)
    Td = transfer_direct(tunnel, nodes.ravel(), omega, rec)[:, :, comps]
    Td = Td.reshape((z.size, 3) + Td.shape[1:])
    near = np.argmin(np.abs(kq[:, None] - z.real[None, :]), axis=1)
    out = np.empty((kq.size, len(rec), len(comps), 8), complex)
    for i, (q, p) in enumerate(zip(kq, near)):
        xs = nodes[p]
        w = [np.prod([(q - xs[b]) / (xs[a] - xs[b]) for b in range(3) if b != a]) for a in range(3)]
        out[i] = np.tensordot(np.array(w), Td[p], axes=(0, 0))
    return out


def ground_fixed_frame(tunnel: TunnelInGround, grid: MovingFrameGrid, receivers, *, floor_points, offsets,
                       m_max: int, poles=None, tol: float = 1e-4, components=("u_z",), n_nodes: int = 24,
                       workers: int = 1, progress=None) -> GroundFixedFrame:
    """Evaluate :class:`GroundFixedFrame` (module docstring).

    Parameters
    ----------
    tunnel : TunnelInGround
        With a :class:`~pip_tunnel.DoubleDeckTunnel` model.
    grid : MovingFrameGrid
        The pass-by grid (Δk, Δω̃ = vΔk).
    receivers : sequence of (y, z)
        Ground receivers [m], 1-400 of them, outside the lining (z depth ≥ 0).
    floor_points : sequence of float
        Floor positions y [m] of the absorbers (the model's floor must hold them).
    offsets : sequence of float
        Kernel offsets [m], ≥ 0 (the absorber stage's offset grid).
    m_max : int
        M, the last fixed-frame column, 1 ≤ M < N/2.
    poles : sequence of ndarray(complex), optional
        Near-real poles per column m = 0 … M [rad/m] (the lattice's ``poles``); None: none subtracted (a plain
        k sum: the kernels then carry the periodic images of the row at the window length, for tests).
    tol : float
        Truncation of the k window, in (0, 0.1].
    components : sequence of str
        Of :data:`COMPONENTS`.
    n_nodes : int
        Chebyshev nodes in ω of the ground lattice per row (:func:`~pip_tunnel.ground.passby.ground_lattice`),
        4-256.
    workers : int
        Processes for the ground lattice, 1-64.
    progress : callable(str), optional

    Returns
    -------
    GroundFixedFrame
        Cost: one ground evaluation (~0.1 s for 20 receivers) per node of the ground lattice, and one model
        evaluation per lattice point (J_m + 1 per column) and per refinement point.
    """
    if not isinstance(tunnel, TunnelInGround):
        raise ValueError(f"ground_fixed_frame.tunnel must be a TunnelInGround, got {type(tunnel).__name__}")
    if not isinstance(grid, MovingFrameGrid):
        raise ValueError(f"ground_fixed_frame.grid must be a MovingFrameGrid, got {type(grid).__name__}")
    rec = tuple((float(y), float(z)) for y, z in receivers)
    if not 1 <= len(rec) <= 400:
        raise ValueError(f"ground_fixed_frame.receivers: 1-400 (y, z) points, got {len(rec)}")
    chk.finite_array("ground_fixed_frame.receivers", rec)
    ys = tuple(float(y) for y in chk.finite_array("ground_fixed_frame.floor_points", floor_points).ravel())
    off = chk.finite_array("ground_fixed_frame.offsets", offsets).ravel()
    if off.size == 0 or np.any(off < 0):
        raise ValueError(f"ground_fixed_frame.offsets must be >= 1 values >= 0 m, got {offsets!r}")
    M = chk.integer("ground_fixed_frame.m_max", m_max, 1, grid.n // 2 - 1)
    tol = chk.in_range("ground_fixed_frame.tol", tol, 0.0, 0.1, lo_open=True)
    comps = tuple(components)
    for c in comps:
        chk.one_of("ground_fixed_frame.components", c, COMPONENTS)
    if poles is not None and len(poles) < M + 1:
        raise ValueError(f"ground_fixed_frame.poles: one array per column m = 0..{M}, got {len(poles)}")
    n_values = len(ys) * len(rec) * len(comps) * off.size * M
    if n_values > MAX_KERNEL_VALUES:
        raise ValueError(f"ground_fixed_frame: {n_values:.3g} kernel values ({8 * n_values / 2**30:.1f} GiB) exceed "
                         f"{MAX_KERNEL_VALUES:.3g}; use fewer receivers, floor points or offsets")
    t0 = time.perf_counter()
    model = tunnel.model
    dk = grid.dk
    omega = grid.domega * np.arange(1, M + 1)
    J_m = np.minimum(np.floor(ground_window(tunnel, rec, omega, tol) / dk).astype(int), grid.n // 2 - 1)
    J = int(J_m.max())
    kr = dk * np.arange(J + 1)
    ci = [COMPONENTS.index(c) for c in comps]
    par = MIRROR_COMPONENTS[ci]
    if progress:
        progress(f"ground on the fixed-frame lattice: {J + 1} k rows, {M} columns, {len(rec)} receivers, "
                 f"{len(ys)} floor points; ground lattice of {n_nodes} nodes per row on {workers} process(es)")

    def lat_progress(done, total, sec):
        if progress and (done == total or done % max(1, total // 10) < 1 + total // (10 * (J + 1))):
            left = sec * (total - done) / max(done, 1)
            progress(f"ground lattice: {done}/{total} evaluations, {sec:.0f} s, ~{left:.0f} s left")

    lat: GroundLattice = ground_lattice(tunnel, rec, kr, float(omega[-1]), n_nodes=n_nodes, workers=workers,
                                        progress=lat_progress)
    # T(k_j, ω_m) for every row and column, (J + 1, M, n_rec, n_comp, 8)
    T = np.stack([lat._positive(j, omega)[:, :, ci] for j in range(J + 1)])
    sources = ["rail1", "rail2"] + [("floor", y) for y in ys]
    probe_recv = [("soil", float(tunnel.outer_radius + 1.0), 0.5 * math.pi)]   # any soil receiver: loads only
    rails = np.zeros((len(rec), len(comps), 2, J + 1, M), np.complex64)
    kernels = np.zeros((len(ys), len(rec), len(comps), off.size, M), np.complex64)
    n_pts = n_ref = n_direct = 0
    chunk = max(1, 4096 // (J + 1))
    for c0 in range(0, M, chunk):
        cols = range(c0, min(c0 + chunk, M))
        jj = np.concatenate([np.arange(J_m[c] + 1) for c in cols])
        mm = np.concatenate([np.full(J_m[c] + 1, c) for c in cols])
        _, (_, loads) = model.evaluate(dk * jj, omega[mm], sources, probe_recv, factored=True)   # (8, nS, P)
        n_pts += jj.size
        start = 0
        for c in cols:
            n = J_m[c] + 1
            L = np.asarray(loads[:, :, start:start + n])                        # (8, nS, n)
            start += n
            Tc = T[:n, c]                                                       # (n, n_rec, n_comp, 8)
            F = np.einsum("jrcl,lsj->srcj", Tc, L)                              # (nS, n_rec, n_comp, n)
            rails[:, :, :, :n, c] = np.moveaxis(F[:2], 0, 2).astype(np.complex64)
            zs = np.asarray(poles[c + 1], complex) if poles is not None else np.zeros(0, complex)
            zs = zs[(zs.real > 0.5 * dk) & (zs.real < kr[n - 1] - 0.5 * dk)] if n >= 4 else zs[:0]
            ke = np.zeros(0)
            Fe = np.zeros((len(ys), len(rec), len(comps), 0), complex)
            if zs.size:
                ke = refinement_points(zs, 0.0, kr[n - 1]).ravel()
                ke = np.unique(ke[np.isfinite(ke)])
                ke = ke[ke > 0]
            if ke.size:
                _, (_, Le) = model.evaluate(ke, np.full(ke.size, omega[c]), sources[2:], probe_recv, factored=True)
                n_ref += ke.size
                Te = _near_poles(tunnel, zs, ke, float(omega[c]), rec, ci)      # (n_e, n_rec, n_comp, 8)
                n_direct += 3 * zs.size
                Fe = np.einsum("jrcl,lsj->srcj", Te, np.asarray(Le))
            for p in (1, -1):
                sel = np.flatnonzero(par == p)
                if not sel.size:
                    continue
                Ff = F[2:, :, sel].reshape(-1, n)
                h = transform_family(kr[:n], Ff, off, zs, ke, Fe[:, :, sel].reshape(Ff.shape[0], ke.size), p, dk)
                kernels[..., c][:, :, sel] = h.reshape(len(ys), len(rec), sel.size, off.size).astype(np.complex64)
        if progress:
            progress(f"ground kernels: columns {cols[-1] + 1}/{M}, {time.perf_counter() - t0:.0f} s")
    meta = {"seconds": time.perf_counter() - t0, "model_points": int(n_pts), "refinement_points": int(n_ref),
            "ground_direct_points": int(n_direct),
            "ground": {k: v for k, v in lat.meta.items() if isinstance(v, (int, float, str))}, "tol": tol,
            "n_nodes": n_nodes}
    return GroundFixedFrame(rec, comps, ys, off, omega, kr, J_m, rails, kernels, meta)
