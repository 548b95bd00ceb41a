"""The absorber objective at the ground surface: the mean-square velocity at ground receivers with a layout.

:class:`SurfaceObjective` is the energy objective of :mod:`dva_coupling.objective` with the strip replaced by
ground receivers (:class:`pip_tunnel.ground.fixed_frame.GroundFixedFrame`: the tunnel in a layered half-space by
the fictitious force method). Per fixed-frame frequency ω_m the vertical displacement at receiver r is
u_r = u⁰_r + Σ_a A_{r,a} f_a, with u⁰ the train's field without absorbers (along the anti-diagonals of the
pass-by grid, as the strip's), A the fixed-frame floor-to-ground kernels at the absorbers' offsets and
f = D z⁰ the absorber forces of the weak coupling (seed 003 Eqs. 24-30 as corrected in docs/theory.md §10). The
objective is the mean over the receivers of the mean-square vertical velocity over the grid's window T in a
band [f_lo, f_hi],

    e = (1/n_r) Σ_{m in band} Σ_r (2Δf/T) ω_m² E|u_r(ω_m)|²   [(m/s)²],

the same quadratic form in f as the strip energy (weights W = diag(c), c_{m,r} = 2Δf ω_m²/(T n_r) in the band,
0 outside): P = AᴴWA, X = E[z⁰u⁰ᴴ]WA, C_zz, and the modal coupling of :mod:`dva_coupling.row_modes`, so one
evaluation costs what a strip evaluation costs, and the GA takes it as it takes the strip
(:meth:`insertion_loss`, :meth:`insertion_loss_many`). The IL is 10 log10(e/e′) [dB].

Checks: tests/dva_coupling/test_surface.py (a vanishing absorber gives IL → 0; the expected value equals the
mean of realisations within three standard errors; the tables agree with a plain per-bin computation).
"""
from __future__ import annotations

import math
from collections import OrderedDict

import numpy as np

from pip_tunnel import checks as chk
from pip_tunnel.ground.fixed_frame import GroundFixedFrame
from train.response import force_wavenumber_spectrum

from dva_coupling.coupling import couple
from dva_coupling.energy import velocity_band_levels
from dva_coupling.objective import EnergyObjective

__all__ = ["SurfaceObjective", "ground_antidiagonal"]


def ground_antidiagonal(case, ground: GroundFixedFrame, axle_positions) -> np.ndarray:
    """u⁰ at the ground receivers per moving-frame bin, (n_exc, n_rec, M, 2J + 1) [m s] (vertical, down):
    a(m, p) = (Δk/2π) Σ_i H̄_{g,i}(k_p, ω_m) G_i(k_p, ω̃_{m−p}) (seed 003 Eq. 8 along the anti-diagonals), rows
    |p| ≤ J of the ground's window (H̄ even in k for u_z), G_i the force spectra of the case's wheel/rail forces."""
    grid = case.grid
    n = grid.n
    c = ground.components.index("u_z")
    M = case.omega.size
    if ground.omega.size != M or abs(ground.omega[0] - case.omega[0]) > 1e-9 * case.omega[0]:
        raise ValueError("SurfaceObjective: the ground's fixed-frame columns differ from the objective's "
                         f"({ground.omega.size} vs {M})")
    J = min(ground.k.size - 1, (case.floor_resp.shape[-1] - 1) // 2)
    p = np.arange(-J, J + 1)
    m = np.arange(1, M + 1)
    q = m[:, None] - p[None, :]
    Q = case.lattice.spec.q_max
    valid = np.abs(q) <= Q
    qi = np.clip(q + n // 2, 0, n - 1)
    pi = p + n // 2
    H = np.asarray(ground.rails[:, c], complex)                     # (n_rec, 2, J_g + 1, M)
    Hp = H[:, :, np.abs(p)]                                         # (n_rec, 2, 2J + 1, M)
    scale = grid.dk / (2.0 * math.pi)
    x = np.asarray(axle_positions, float)
    out = np.zeros((case.forces.shape[0], H.shape[0], M, p.size), complex)
    for e in range(case.forces.shape[0]):
        g = force_wavenumber_spectrum(np.asarray(case.forces[e]), x, grid)
        gm = np.where(valid[None], g[:, pi[None, :], qi], 0.0) * scale            # (2, M, 2J + 1)
        out[e] = np.einsum("ripm,imp->rmp", Hp, gm)
    return out


class SurfaceObjective(EnergyObjective):
    """Mean-square vertical velocity at ground receivers in a band, with and without absorber rows (module
    docstring). Build with :meth:`from_objective`; ``energy`` is e [(m/s)²], ``insertion_loss`` 10 log10(e/e′)."""

    @classmethod
    def from_objective(cls, base: EnergyObjective, ground: GroundFixedFrame, *, axle_positions,
                       band=(1.0, 80.0)) -> "SurfaceObjective":
        """The surface objective of ``base``'s case (its forces, floor responses and floor kernels).

        Parameters
        ----------
        base : EnergyObjective
            Built or loaded (memory-mapped); its floor positions must be among ``ground.floor_points``.
        ground : GroundFixedFrame
            On the same grid and columns, with "u_z" and the offsets of ``base``'s kernel grid.
        axle_positions : sequence of float
            The train's axle positions [m] (``Train.axle_positions``) the forces were computed for.
        band : (float, float)
            [f_lo, f_hi] [Hz] of the mean square, 0 ≤ f_lo < f_hi (e.g. 1-80 Hz, DIN 4150-2 and ISO 14837-1's
            perception range).
        """
        if not isinstance(base, EnergyObjective):
            raise ValueError(f"SurfaceObjective: base must be an EnergyObjective, got {type(base).__name__}")
        if not isinstance(ground, GroundFixedFrame) or "u_z" not in ground.components:
            raise ValueError("SurfaceObjective: ground must be a GroundFixedFrame with the component 'u_z'")
        lo, hi = (chk.finite("SurfaceObjective band", b) for b in band)
        if not 0.0 <= lo < hi:
            raise ValueError(f"SurfaceObjective band must satisfy 0 <= f_lo < f_hi [Hz], got {band!r}")
        for y in base.floor_points:
            ground.floor_index(float(y))
        off = np.asarray(base.case.lattice.spec.offsets, float)
        if ground.offsets.size < off.size or np.max(np.abs(ground.offsets[:off.size] - off)) > 1e-9:
            raise ValueError("SurfaceObjective: the ground's kernel offsets must be the objective's offset grid")
        self = cls.__new__(cls)
        self.__dict__.update({k: v for k, v in base.__dict__.items() if k not in ("_geo", "_pool")})
        self._geo, self._zcache, self._qcache, self._pool = OrderedDict(), {}, {}, None
        self.ground, self.band, self._u0T = ground, (lo, hi), None
        self._iy_ground = np.array([ground.floor_index(float(y)) for y in base.floor_points])
        c = self.case
        f = c.omega / (2.0 * math.pi)
        n_rec = len(ground.receivers)
        fac = 2.0 * (c.grid.domega / (2.0 * math.pi)) / c.grid.duration
        self._w = np.where((f >= lo) & (f <= hi), fac * c.omega**2 / n_rec, 0.0)        # (M,)
        self._u0 = ground_antidiagonal(c, ground, axle_positions)                      # (n_exc, n_rec, M, n_p)
        J, Jg = (c.floor_resp.shape[-1] - 1) // 2, (self._u0.shape[-1] - 1) // 2
        self._sl = slice(J - Jg, J + Jg + 1)
        if self.excitation == "realisation":
            self._s0 = None
            self._u0x = self._u0[0].sum(axis=-1)                                       # (n_rec, M)
            self._c0 = self._w * np.sum(np.abs(self._u0x) ** 2, axis=0)
        else:
            self._c0 = self._w * np.einsum("emp,ermp->m", c.weight[:, :, self._sl], np.abs(self._u0) ** 2)
        return self

    # ---- the geometry tables (the strip's, with the ground's kernels and weights) --------------------------
    def _train_images(self):
        """None: the ground receivers' sums stay those of the grid, and so C_zz, to be consistent with them. Their
        images would need the residues of the ground model's rail-source responses at the column's poles (the
        strip's: :mod:`dva_coupling.hosts.pole_terms`), not computed yet; the surface's energies therefore keep
        the window dependence of a grid sum (docs/theory.md, convergence with the moving-frame window)."""
        return None

    def _kernels(self, iy, xd) -> np.ndarray:
        """A (M, n_rec, n_a): u_z at the receivers per unit absorber force (source at x_d, receiver at 0: the
        offset −x_d, even in x for u_z)."""
        c = self.ground.components.index("u_z")
        off = self._off_index(np.abs(xd))
        a = np.stack([self.ground.kernels[self._iy_ground[i], :, c, o] for i, o in zip(iy, off)], -1)
        return np.ascontiguousarray(np.moveaxis(a, 1, 0), dtype=complex)               # (M, n_rec, n_a)

    def _geometry(self, rows):
        key, g = self._cached(rows)
        if g is not None:
            return g
        xd, iy, H, zs = self._host(rows)
        A = self._kernels(iy, xd)
        WA = self._w[:, None, None] * A
        P = np.conj(np.swapaxes(A, 1, 2)) @ WA                                         # AᴴWA (M, n_a, n_a)
        g = {"xd": xd, "iy": iy, "H": H, "P": np.ascontiguousarray(P), "A": A}
        if self.excitation == "realisation":
            z0 = zs * np.stack([self._z0(i, x) for i, x in zip(iy, xd)], axis=-1)[0]  # (M, n_a)
            g["z0"] = np.ascontiguousarray(z0.astype(complex))
            g["b"] = np.ascontiguousarray(np.einsum("mra,rm->ma", np.conj(WA), self._u0x))   # (WA)ᴴ u⁰
        else:
            g["czz"] = self._czz_layout(self._row_slices(rows), iy, xd, zs)
            # the cross sums over the ground's bins, S = Σ w zs conj(z⁰_a) u⁰_r (M, n_a, n_rec), one batched
            # product: X = E[z⁰ u⁰ᴴ] W A = conj(S) W A here, G = Sᵀ in velocity_mean_square
            wz = self._weighted_z(iy, xd, self._sl)                                    # (n_exc, M, n_p, n_a)
            n_exc, M, n_p, n_a = wz.shape
            if self._u0T is None:   # u⁰ with frequency first, bins then receivers
                self._u0T = np.ascontiguousarray(self._u0.transpose(2, 0, 3, 1).reshape(M, n_exc * n_p, -1))
            g["S"] = np.ascontiguousarray(wz.transpose(1, 3, 0, 2).reshape(M, n_a, n_exc * n_p)) @ self._u0T
            g["X"] = np.conj(g["S"]) @ WA
        return self._keep(key, g, iy)

    # ---- per receiver ---------------------------------------------------------------------------------------
    def velocity_mean_square(self, layout):
        """Per frequency and receiver, the mean-square vertical velocity over the grid's window T,
        2|V(f_m)|²Δf/T [(m/s)²], without and with ``layout`` (expected: averaged over the profiles); shapes
        (M, n_rec), every frequency (not only the band). Sum over a band for its one-third-octave level."""
        g, ksolve, ks = self._geometry_and_stiffness(layout)
        c = self.case
        fac = 2.0 * (c.grid.domega / (2.0 * math.pi)) / c.grid.duration * c.omega[:, None] ** 2
        A = g["A"]
        if self.excitation == "realisation":
            f = ks * couple(g["H"], ksolve, g["z0"])
            u0 = self._u0x.T
            u1 = u0 + np.einsum("mra,ma->mr", A, f)
            return fac * np.abs(u0) ** 2, fac * np.abs(u1) ** 2
        ms0 = np.einsum("emp,ermp->mr", c.weight[:, :, self._sl], np.abs(self._u0) ** 2)
        # Y = Σ w u⁰ conj(f_a), Qf = Σ w f fᴴ from G = Σ w u⁰ conj(z⁰_b) = Sᵀ of the geometry's tables
        Y, Qf = self._force_moments(g, ksolve, ks, np.swapaxes(g["S"], 1, 2))
        ms1 = ms0 + 2.0 * np.real(np.einsum("mra,mra->mr", np.conj(A), Y)) \
            + np.real(np.einsum("mra,mab,mrb->mr", A, Qf, np.conj(A)))
        return fac * ms0, fac * ms1

    def levels(self, layout):
        """One-third-octave L_v [dB re 1e-9 m/s] of the vertical velocity at the receivers without and with
        ``layout``: (bands, without (n_rec, n_bands), with), bands from max(1 Hz, f_1) to f_M (IEC 61260-1)."""
        return velocity_band_levels(self.frequency, *self.velocity_mean_square(layout))

    def histories(self, layout, *, dt: float | None = None):
        """Vertical velocity histories at the receivers at x = 0 over one grid period, without and with
        ``layout`` (a realisation only): (t [s] (n_t,), v0, v1 (n_rec, n_t) [m/s]); band-limited to the
        objective's f_max (the fixed-frame columns m ≤ M): v(t) = 2Δf Re Σ_m V_m e^{iω_m t} (the package's
        e^{iωt}). ``dt`` [s]: the time step (default the grid's; a finer one interpolates the band-limited record
        exactly, e.g. for the 80 Hz band of DIN 4150-2), in (0, grid dt]."""
        if self.excitation != "realisation":
            raise ValueError("SurfaceObjective.histories: velocity histories are a property of one rail profile; "
                             "use an objective with excitation='realisation'")
        grid = self.case.grid
        step = grid.dt if dt is None else chk.in_range("SurfaceObjective.histories dt", dt, 0.0, grid.dt,
                                                        lo_open=True, unit="s")
        n_t = int(math.ceil(grid.duration / step - 1e-9))
        t = grid.t[0] + np.arange(n_t) * (grid.duration / n_t)
        g, ksolve, ks = self._geometry_and_stiffness(layout)
        f = ks * couple(g["H"], ksolve, g["z0"])
        u0 = self._u0x.T                                                               # (M, n_rec) [m s]
        u1 = u0 + np.einsum("mra,ma->mr", g["A"], f)
        df = grid.domega / (2.0 * math.pi)
        phase = np.exp(1j * np.outer(t, self.case.omega))                             # (n_t, M)
        return t, *(2.0 * df * np.real(phase @ (1j * self.case.omega[:, None] * u)).T for u in (u0, u1))

    def with_excitation(self, excitation: str, seed=None, reading=None):
        raise ValueError("SurfaceObjective.with_excitation: build the other excitation's EnergyObjective and "
                         "SurfaceObjective.from_objective(it, ground, ...)")

    def evaluate(self, layout):
        raise ValueError("SurfaceObjective has no strip: use velocity_mean_square, levels or histories")
