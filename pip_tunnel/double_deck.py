"""The assembled double-deck model: rails on fasteners, floor strip, rigid or pinned junction, PiP tunnel.

Seed 003 §2.1 (after Clot et al., TUST 59, 2016). Per (k, ω) the model is solved by substructures:

1. ring-mode receptances of the shell in the soil, H_f(n) (:meth:`PipTunnel.mode_receptance`);
2. the 8×8 junction compliance J between the two junction lines, with the Kummer tail of the 1/n² series
   (:mod:`pip_tunnel.junction`, PHYSICS.md §3.4, §3.5b);
3. the floor strip: edge stiffness K, clamped reactions F0, clamped receptance G and edge shape functions S
   (:mod:`pip_tunnel.floor`);
4. compatibility at the junction (rigid: d_floor = R d_shell; pinned: translations only, no moment) and
   equilibrium (forces on the shell = −Rᵀ (K d_floor + F0 p)), giving the floor-on-tunnel receptance;
5. the rails, Euler-Bernoulli beams on spring-dashpot fasteners (PHYSICS.md §3.2), coupled to the floor at
   their abscissae, solved together with the fastener forces for every source;
6. soil receivers from the junction line loads through the ring-mode field of the cavity.

At ω = 0 (the anti-diagonal of a moving-frame grid) the potentials of the cavity become degenerate; those
points are evaluated at ω_ε = 1e-4 |k| c_s with every damping switched off (the static response is that of the
undamped moduli, sgn 0 = 0), a relative perturbation of order 1e-8.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from . import _checks as chk
from ._floor_kernel import floor_batch
from .config import RING_MODE_TOL
from .floor import Floor
from .greens import GreensResult, label_str
from .junction import _obs_split, edge_rotation, junction_angles, junction_compliance
from .materials import Soil, Tunnel
from .pip import N_MODES_MAX, PipTunnel, _angular
from .track import Track

#: flat (k, ω) points solved at once (bounds the ring-mode intermediates to ~50 MB)
CHUNK = 512
#: junction ring-mode count: N = JUNCTION_MODES_MIN + ⌈JUNCTION_MODES_PER_KA · |k| a⌉, capped at N_MODES_MAX. With the
#: Kummer tail the Green's functions then agree with N = 400 to ~1e-4 relative for 0 ≤ k ≤ 15 rad/m
#: (tests/test_double_deck.py::test_ring_mode_rule); the terms reach their 1/n² asymptote only for n ≫ |k| a.
JUNCTION_MODES_MIN = 100
JUNCTION_MODES_PER_KA = 2.0
#: relative size of the ω used in place of ω = 0 (see module docstring)
STATIC_OMEGA = 1e-4

_T = [0, 1, 2, 4, 5, 6]  # translational dofs of the two lines (floor: u, v, w; shell: r, θ, x)
_ROT = [3, 7]


def _parse(labels, allowed, name):
    out = []
    for lab in labels:
        kind = lab if isinstance(lab, str) else (lab[0] if isinstance(lab, (tuple, list)) and lab else None)
        if kind not in allowed:
            raise ValueError(f"{name}: unknown label {lab!r}; use 'rail1', 'rail2', ('floor', y)"
                             + (" or ('soil', r, theta)" if "soil" in allowed else ""))
        if kind == "floor" and len(lab) != 2:
            raise ValueError(f"{name}: floor labels are ('floor', y), got {lab!r}")
        if kind == "soil" and len(lab) != 3:
            raise ValueError(f"{name}: soil labels are ('soil', r, theta), got {lab!r}")
        out.append(lab)
    if not out:
        raise ValueError(f"{name}: give at least one label")
    return out


@dataclass(frozen=True)
class DoubleDeckTunnel:
    """Track–floor–tunnel–soil model of a double-deck tunnel in a full space.

    Parameters
    ----------
    soil : Soil
    tunnel : Tunnel
    floor : Floor
        Interior floor; its ``junction`` selects rigid or pinned, its ``depth`` (or None) the position.
    track : Track
        Two rails on fasteners; both rails must lie on the floor.
    n_modes : int or None
        Ring modes of the junction series (None: the rule ``JUNCTION_MODES_MIN + 2 |k| a``). Soil receivers
        use at least the count of :meth:`PipTunnel.modes_needed`.
    ring_tol : float
        Tolerance of the soil-receiver ring-mode rule [-] (PipTunnel).

    References
    ----------
    Seed 003 §2.1 and Tables 1-5; DESIGN.md §3; PHYSICS.md §3.
    """

    soil: Soil
    tunnel: Tunnel
    floor: Floor
    track: Track
    n_modes: int | None = None
    ring_tol: float = RING_MODE_TOL

    def __post_init__(self):
        for name, cls in (("soil", Soil), ("tunnel", Tunnel), ("floor", Floor), ("track", Track)):
            if not isinstance(getattr(self, name), cls):
                raise ValueError(f"DoubleDeckTunnel.{name} must be a {cls.__name__}, got {type(getattr(self, name)).__name__}")
        if self.n_modes is not None:
            object.__setattr__(self, "n_modes", chk.integer("DoubleDeckTunnel.n_modes", self.n_modes, 3, N_MODES_MAX))
        half = 0.5 * self.floor.width
        for i, y in enumerate(self.track.rail_positions):
            if abs(y) >= half:
                raise ValueError(
                    f"DoubleDeckTunnel.track: rail {i + 1} at y = {y} m is off the floor (|y| < {half} m); "
                    "reduce Track.gauge or move Track.centre"
                )
        junction_angles(self.tunnel.mean_radius, self.floor.width, self.depth)  # raises if off the shell

    # ---- derived geometry ------------------------------------------------------------------------
    @property
    def radius(self) -> float:
        """Shell mid-surface radius a [m]."""
        return self.tunnel.mean_radius

    @property
    def depth(self) -> float:
        """Floor mid-plane depth below the tunnel axis [m]."""
        return self.floor.resolved_depth(self.radius)

    @property
    def junction_thetas(self) -> tuple[float, float]:
        """(θ_left, θ_right) of the junction lines [rad]."""
        return junction_angles(self.radius, self.floor.width, self.depth)

    @property
    def pip(self) -> PipTunnel:
        return PipTunnel(self.soil, self.tunnel, ring_tol=self.ring_tol)

    def junction_modes(self, k) -> int:
        """Junction ring-mode count for wavenumbers up to max|k| (the rule in the class docstring)."""
        if self.n_modes is not None:
            return self.n_modes
        kmax = float(np.max(np.abs(k))) if np.size(k) else 0.0
        return min(N_MODES_MAX, JUNCTION_MODES_MIN + math.ceil(JUNCTION_MODES_PER_KA * kmax * self.radius))

    def _undamped(self) -> "DoubleDeckTunnel":
        return replace(
            self,
            soil=replace(self.soil, damping_p=0.0, damping_s=0.0),
            tunnel=replace(self.tunnel, loss_factor=0.0),
            floor=replace(self.floor, loss_factor=0.0),
        )

    # ---- public ----------------------------------------------------------------------------------
    def greens(self, k, omega, sources=("rail1", "rail2"), receivers=("rail1", "rail2")) -> GreensResult:
        """2.5D Green's functions for unit vertical point loads (down) at ``sources``.

        Parameters
        ----------
        k : array_like(float)
            Axial wavenumber [rad/m].
        omega : array_like(float)
            Fixed-frame angular frequency [rad/s], any sign, broadcast with k. The single point k = ω = 0
            (static 2D load on a full space, unbounded) is rejected.
        sources : sequence
            ``"rail1"``, ``"rail2"``, ``("floor", y)`` (y in m on the floor).
        receivers : sequence
            As sources plus ``("soil", r, theta)`` (r ≥ a in m, θ in rad from the horizontal, π/2 up).

        Returns
        -------
        GreensResult
            ``result[receiver, source]``: vertical displacement [m²/N] at rails/floor points; for soil
            receivers (u_r, u_θ, u_x [m²/N], t_r, t_θ, t_x [1/m]) with t = σ·e_r, trailing axis 6.
        """
        src = _parse(sources, ("rail1", "rail2", "floor"), "DoubleDeckTunnel.greens sources")
        rec = _parse(receivers, ("rail1", "rail2", "floor", "soil"), "DoubleDeckTunnel.greens receivers")
        half = 0.5 * self.floor.width
        for lab in src + rec:
            if not isinstance(lab, str) and lab[0] == "floor":
                y = chk.finite("floor y", lab[1])
                if abs(y) > half:
                    raise ValueError(f"floor position y = {y} m is off the floor (|y| <= {half} m)")
            if not isinstance(lab, str) and lab[0] == "soil":
                r = chk.finite("soil r", lab[1])
                chk.finite("soil theta", lab[2])
                if r < self.radius:
                    raise ValueError(f"soil receiver r = {r} m is inside the tunnel (r >= a = {self.radius} m)")
        k = chk.finite_array("DoubleDeckTunnel.greens k", k)
        omega = chk.finite_array("DoubleDeckTunnel.greens omega", omega)
        kb, wb = np.broadcast_arrays(k, omega)
        if np.any((kb == 0) & (wb == 0)):
            raise ValueError("DoubleDeckTunnel.greens: k = 0 with omega = 0 is singular (static 2D load); exclude it")
        shape = kb.shape
        kf, wf = kb.ravel().astype(float), wb.ravel().astype(float)

        rails = self.track.rail_positions
        y_fs = [float(l[1]) for l in src if not isinstance(l, str)]
        y_fr = [float(l[1]) for l in rec if not isinstance(l, str) and l[0] == "floor"]
        soil_rec = [(float(l[1]), float(l[2])) for l in rec if not isinstance(l, str) and l[0] == "soil"]
        struct_rec = [l for l in rec if isinstance(l, str) or l[0] == "floor"]
        n_s = len(src)
        structural = np.empty((len(struct_rec), n_s, kf.size), complex)
        soil = np.empty((len(soil_rec), 6, n_s, kf.size), complex)
        static = wf == 0.0
        quiet = self._undamped() if np.any(static) else None
        for s0 in range(0, kf.size, CHUNK):
            sl = slice(s0, s0 + CHUNK)
            for mask, model in ((~static[sl], self), (static[sl], quiet)):
                if not np.any(mask):
                    continue
                idx = np.arange(s0, min(s0 + CHUNK, kf.size))[mask]
                kk, ww = kf[idx], wf[idx]
                wk = ww if model is self else STATIC_OMEGA * np.abs(kk) * self.soil.s_speed
                st, so = model._solve(kk, ww, wk, rails, y_fs, y_fr, src, struct_rec, soil_rec)
                structural[..., idx] = st
                soil[..., idx] = so
        return GreensResult(
            kb.copy(), wb.copy(), tuple(label_str(s) for s in src), tuple(label_str(r) for r in rec),
            structural.reshape(structural.shape[:2] + shape), soil.reshape(soil.shape[:3] + shape),
            {"model": repr(self), "junction": self.floor.junction},
        )

    # ---- the per-chunk solve -----------------------------------------------------------------------
    def _solve(self, kk, ww, wk, rails, y_fs, y_fr, src, struct_rec, soil_rec):
        """Solve P points; ww is the true ω (damping signs, inertia), wk the ω used by the soil/floor."""
        P = kk.size
        a = self.radius
        pip = self.pip
        th = np.array(self.junction_thetas)
        n_j = self.junction_modes(kk)
        n_soil = 0
        if soil_rec:
            n_soil = min(N_MODES_MAX, pip.modes_needed(min(r for r, _ in soil_rec), wk))
        n_max = max(n_j, n_soil)
        H = pip._receptance_flat(kk, wk, n_max)  # (P, M, 2, 3, 3)
        J = junction_compliance(H[:, : n_j + 1], a, th)  # (P, 8, 8)

        # floor strip: loads at rails then floor sources; observation at rails then floor receivers
        fl = self.floor
        y_l = np.array(list(rails) + y_fs, float)
        y_o = np.array(list(rails) + y_fr, float)
        nL, nO = y_l.size, y_o.size
        E = fl.young * (1.0 + 1j * fl.loss_factor * np.sign(ww))
        Kf = np.empty((P, 8, 8), complex)
        F0 = np.empty((P, 8, nL), complex)
        G = np.empty((P, nO, nL), complex)
        S = np.empty((P, nO, 8), complex)
        status = np.zeros(P, np.int64)
        floor_batch(kk, wk, E, fl.poisson, fl.density, fl.thickness, fl.width, y_l, y_o, Kf, F0, G, S, status)
        if np.any(status):
            raise FloatingPointError("DoubleDeckTunnel: singular floor edge matrix")

        R = np.zeros((8, 8))
        R[:4, :4] = edge_rotation(th[0])
        R[4:, 4:] = edge_rotation(th[1])
        if fl.junction == "rigid":
            Kt = R.T @ Kf @ R
            A = np.eye(8) + J @ Kt
            Ds = -np.linalg.solve(A, J @ (R.T @ F0))  # shell line displacements per floor load (P, 8, nL)
            df = R @ Ds
        else:
            Kpp = Kf[:, _ROT][:, :, _ROT]
            Kpt = Kf[:, _ROT][:, :, _T]
            Ktp = Kf[:, _T][:, :, _ROT]
            Kc = Kf[:, _T][:, :, _T] - Ktp @ np.linalg.solve(Kpp, Kpt)
            F0c = F0[:, _T] - Ktp @ np.linalg.solve(Kpp, F0[:, _ROT])
            R3 = R[np.ix_(_T, _T)]
            Jt = J[:, _T][:, :, _T]
            A = np.eye(6) + Jt @ (R3.T @ Kc @ R3)
            Dt = -np.linalg.solve(A, Jt @ (R3.T @ F0c))
            df = np.zeros((P, 8, nL), complex)
            df[:, _T] = R3 @ Dt
            df[:, _ROT] = -np.linalg.solve(Kpp, Kpt @ df[:, _T] + F0[:, _ROT])
        Hfl = G + S @ df  # floor-on-tunnel receptance (P, nO, nL)
        Fshell = -(R.T @ (Kf @ df + F0))  # line loads on the shell per floor load (P, 8, nL)
        if fl.junction == "pinned":
            Fshell[:, _ROT] = 0.0  # rounding only: the condensed floor transmits no moment

        # rails on fasteners, solved with the fastener forces for every source
        rail = self.track.rail
        Zr = rail.bending_stiffness * kk**4 - rail.mass_per_length * ww**2
        kfd = self.track.fastener.dynamic_stiffness(ww)
        n_s = len(src)
        Msys = np.zeros((P, 4, 4), complex)
        Msys[:, [0, 1], [0, 1]] = Zr[:, None]
        Msys[:, [0, 1], [2, 3]] = 1.0
        Msys[:, [2, 3], [0, 1]] = -kfd[:, None]
        Msys[:, 2:, 2:] = np.eye(2) + kfd[:, None, None] * Hfl[:, :2, :2]
        rhs = np.zeros((P, 4, n_s), complex)
        ptot = np.zeros((P, nL, n_s), complex)
        jf = 2
        for s, lab in enumerate(src):
            if isinstance(lab, str):
                rhs[:, int(lab[-1]) - 1, s] = 1.0
            else:
                rhs[:, 2:, s] = -kfd[:, None] * Hfl[:, :2, jf]
                ptot[:, jf, s] = 1.0
                jf += 1
        X = np.linalg.solve(Msys, rhs)
        U, pr = X[:, :2], X[:, 2:]
        ptot[:, :2] = pr
        W = Hfl @ ptot  # (P, nO, n_s)

        structural = np.empty((len(struct_rec), n_s, P), complex)
        jo = 2
        for i, lab in enumerate(struct_rec):
            if isinstance(lab, str):
                structural[i] = U[:, int(lab[-1]) - 1].T
            else:
                structural[i] = W[:, jo].T
                jo += 1
        soil = np.empty((len(soil_rec), 6, n_s, P), complex)
        if soil_rec:
            soil[:] = self._soil_field(kk, wk, H[:, : n_soil + 1], Fshell @ ptot, th, soil_rec)
        return structural, soil

    def _soil_field(self, kk, wk, H, Fline, th, soil_rec):
        """Soil receivers from junction line loads Fline (P, 8, n_s): returns (n_rec, 6, n_s, P)."""
        a = self.radius
        P, M = H.shape[0], H.shape[1]
        n = np.arange(M)
        eps_a = np.where(n == 0, 1.0, 2.0) / (2.0 * np.pi * a)
        # modal loads Q_f(n) = ε_n/(2πa) Σ_e O_f(n, θ_e)ᵀ F_e
        Q = np.zeros((P, M, 2, 3, Fline.shape[-1]), complex)
        for e in range(2):
            for m in n:
                o = _obs_split(int(m), a)  # (f, part, 4, 3)
                O = np.cos(m * th[e]) * o[:, 0] + np.sin(m * th[e]) * o[:, 1]  # (f, 4, 3)
                Q[:, m] += eps_a[m] * np.einsum("fiu,pis->pfus", O, Fline[:, 4 * e: 4 * e + 4])
        Uw = np.einsum("pnfuv,pnfvs->pnfus", H, Q)  # wall displacement amplitudes
        out = np.empty((len(soil_rec), 6, Fline.shape[-1], P), complex)
        radii = sorted({r for r, _ in soil_rec})
        for r in radii:
            Fd = self.pip._field_flat(kk, wk, M - 1, r)  # (P, M, 2, 6, 3)
            Y = np.einsum("pnfrj,pnfjs->pnfrs", Fd, Uw)
            sel = [i for i, (ri, _) in enumerate(soil_rec) if ri == r]
            ang = _angular(n, np.array([soil_rec[i][1] for i in sel]))[..., [0, 1, 2, 0, 1, 2]]  # (q, f, n, 6)
            out[sel] = np.einsum("pnfrs,qfnr->qrsp", Y, ang)
        return out
