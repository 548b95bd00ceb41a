"""Strong coupling: the absorbers also change the rails under the wheels, and the forces are solved again.

The seed computes the wheel/rail forces once, without absorbers (weak coupling, seed 003 §5.4: "the DVAs hardly
change the rail response"). Strongly coupled, the rail displacement under axle n contains the field of the
absorber forces f_d(ω) at their fixed positions x_d (a fixed source seen from a moving wheel, at ω̃ = ω − kv):

    δZ_{i,n}(ω̃_q) = (Δk/2π) Σ_p H̄_{r_i, y_d}(k_p, ω_{p+q}) e^{−ik_p x̃_n} Σ_d f_d(ω_{p+q}) e^{ik_p x_d}

(H̄_{r_i, y} = H̄_{y, r_i} by reciprocity), and the contact condition (seed Eqs. 6-7) becomes
F = (H_v + H_r + k_H⁻¹ I)⁻¹ (E_r − δZ). Since f_d depends on F through the host displacement Z⁰ at the
absorbers, the coupled problem couples every ω̃ bin; it is solved by fixed-point iteration from the weak forces
by GMRES on the forces of every bin (a fixed-point iteration from the weak forces diverges for seed-size
absorbers; restarted GMRES with twice-applied classical Gram-Schmidt, :func:`_gmres`; the operator's
anti-diagonal sums over the bins are numba kernels over the live bins, :class:`_Operator`). One profile
realisation per rail (the expected excitation would need every pair of bins).

:func:`strong_insertion_loss` repeats this over several profile realisations and estimates the insertion loss of
the expected energies, weak and strong, with standard errors (:class:`StrongInsertionLoss`): what the design
job reports beside the weak IL it optimised (issue 20, item 4).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from pip_tunnel import checks as chk
from train.response import force_wavenumber_spectrum

from dva_coupling._kernels import _axle_field_kernel, _floor_load_kernel
from dva_coupling.absorber import as_layout, dynamic_stiffness, layout_arrays
from dva_coupling.coupling import couple
from dva_coupling.hosts.floor import axle_receptance, rail_tail_at_x0

__all__ = ["StrongCoupling", "strong_coupling", "StrongInsertionLoss", "strong_insertion_loss", "check_seeds",
           "MAX_SEEDS"]

#: GMRES restart length [operator products]
_RESTART = 250


@dataclass(frozen=True)
class StrongCoupling:
    """Weak against strong coupling for one layout and one realisation.

    Attributes
    ----------
    forces_weak, forces_strong : ndarray(complex), shape (2, n_axles, N)  wheel/rail forces [N s]
    iterations : int
    energy, energy_weak, energy_strong : float  E without absorbers, E′ weak, E′ strong [J]
    rail_velocity : ndarray(float), shape (3, 2, M)  mean-square rail velocity per frequency at x = 0 without
        absorbers, with them (weak), with them (strong) [(m/s)²], frequencies ``frequency`` [Hz]
    frequency : ndarray(float), shape (M,)
    """

    forces_weak: np.ndarray
    forces_strong: np.ndarray
    iterations: int
    energy: float
    energy_weak: float
    energy_strong: float
    rail_velocity: np.ndarray
    frequency: np.ndarray

    @property
    def insertion_loss_weak(self) -> float:
        return 10 * math.log10(self.energy / self.energy_weak)

    @property
    def insertion_loss_strong(self) -> float:
        return 10 * math.log10(self.energy / self.energy_strong)

    @property
    def force_change(self) -> float:
        """‖F_strong − F_weak‖ / ‖F_weak‖ [-]."""
        return float(np.linalg.norm(self.forces_strong - self.forces_weak) / np.linalg.norm(self.forces_weak))


def _bins(c, forces, train):
    """The axle forces (2, n_axles, N) as one moving line load on the bins of the floor response:
    gm[r, m, p] = (Δk/2π) G_r(k_p, ω_m − k_p v) (zero outside the moving-frame band), shape (2, M, n_p), and
    the full G (2, N, N) (:func:`train.response.force_wavenumber_spectrum`)."""
    lat, g = c.lattice, c.grid
    n = g.n
    J = (c.k.size - 1) // 2
    p = np.arange(-J, J + 1)
    m = np.arange(1, c.omega.size + 1)
    q = m[:, None] - p[None, :]
    valid = np.abs(q) <= lat.spec.q_max
    qi = np.clip(q + n // 2, 0, n - 1)
    gfull = force_wavenumber_spectrum(forces, np.asarray(train.axle_positions, float), g)
    gm = np.where(valid[None], gfull[:, p[None, :] + n // 2, qi], 0.0) * (g.dk / (2 * math.pi))
    return gm, gfull


def _gmres(matvec, b, x0, rtol, restart, max_cycles):
    """Restarted GMRES for A x = b, A given by ``matvec``: Arnoldi with classical Gram-Schmidt applied twice
    (CGS2: two matrix-vector products with the basis per step instead of a loop over its vectors; as stable
    as modified Gram-Schmidt, Giraud et al. 2005), the small least-squares problem solved with the Hessenberg
    matrix at each step (its residual is the GMRES residual). Stops when ‖b − A x‖ ≤ rtol ‖b‖, the true
    residual checked after each cycle as scipy.sparse.linalg.gmres does. Returns (x, products, converged)."""
    x = np.array(x0, dtype=complex)
    bnorm = np.linalg.norm(b)
    products = 0
    if bnorm == 0:
        return np.zeros_like(x), products, True
    for _ in range(max_cycles):
        r = b - matvec(x)
        products += 1
        beta = np.linalg.norm(r)
        if beta <= rtol * bnorm:
            return x, products, True
        V = np.empty((restart + 1, b.size), complex)
        H = np.zeros((restart + 1, restart), complex)
        V[0] = r / beta
        y = np.zeros(0, complex)
        for j in range(restart):
            w = matvec(V[j])
            products += 1
            basis = V[:j + 1]
            h = np.conj(basis) @ w
            w -= h @ basis
            h2 = np.conj(basis) @ w
            w -= h2 @ basis
            H[:j + 1, j] = h + h2
            H[j + 1, j] = hn = np.linalg.norm(w)
            rhs = np.zeros(j + 2, complex)
            rhs[0] = beta
            y = np.linalg.lstsq(H[:j + 2, :j + 1], rhs, rcond=None)[0]
            res = np.linalg.norm(rhs - H[:j + 2, :j + 1] @ y)
            if res <= rtol * bnorm or hn <= 1e-14 * np.linalg.norm(H[:j + 2, j]):
                break
            V[j + 1] = w / hn
        x = x + y @ V[:y.size]
    r = b - matvec(x)
    return x, products + 1, bool(np.linalg.norm(r) <= rtol * bnorm)


class _Operator:
    """F ↦ F + T δZ(F), the operator of :func:`strong_coupling` on the band's forces packed as one vector
    (:meth:`pack`; calling the operator is one GMRES product), with all that does not depend on the forces formed
    once per layout: T = (I + Z_v (H_r + k_H⁻¹ I))⁻¹ Z_v per ω̃, the absorber forces' map K*(I − H K*)⁻¹ per ω,
    the phases and the receptance tables in the kernels' layouts (:mod:`dva_coupling._kernels`).

    A product: z⁰ at the absorbers (:meth:`floor_load`, then one product over the bins per floor position), the
    absorber forces (:meth:`absorber_forces`), their spectrum (:meth:`absorber_spectrum`), δZ under the axles
    (:meth:`axle_field`) and T δZ (:meth:`contact`): methods, so that the NumPy twin
    (tests/twins/naive_strong.py, the code the kernels replaced) can swap them one by one.
    """

    def __init__(self, c, geo, iy, xd, ks, tabs):
        lat, g, train, track = c.lattice, c.grid, c.train, c.model.track
        x = np.asarray(train.axle_positions, float)
        self.na = na = x.size
        self.n, self.M, self.J = g.n, c.omega.size, (c.k.size - 1) // 2
        n, M, J = self.n, self.M, self.J
        p = np.arange(-J, J + 1)
        # contact system per ω̃: F = (I + Z_v (H_r + k_H⁻¹ I))⁻¹ Z_v (E_r − δZ)
        # the one the weak forces were computed with (one train's: the rails' poles integrated exactly)
        hr = axle_receptance(lat, track, g, x, model=c.model if c.meta.get("one_train") else None)[0]
        zv = np.zeros((n, 2 * na, 2 * na), complex)
        zv[:, :na, :na] = zv[:, na:, na:] = train.wheel_impedance(g.omega)
        kh = {car.contact_stiffness for car in train.cars}.pop()
        self.band = band = np.abs(g.omega) <= lat.spec.omega_tilde_max
        eye = np.eye(2 * na)
        self.a_mat, self.zv = eye[None] + zv[band] @ (hr[band] + eye / kh), zv[band]
        # formed once: T·x is then the per-product solve to cond(a_mat) ε ≈ 1e-14 (cond ≈ 60 on H25)
        self.t_contact = np.linalg.solve(self.a_mat, self.zv)
        self.H, self.ks = geo["H"], ks
        eye_a = np.broadcast_to(np.eye(xd.size, dtype=complex), self.H.shape)
        self.d = ks[:, :, None] * couple(self.H, ks, eye_a)                 # f = d z⁰; singular layouts raise
        # z⁰: the bins q = m − p, |q| <= q_max, read from columns 1 + J + n/2 + m − p of the force spectra
        self.scale = g.dk / (2 * math.pi)
        self.qlo, self.qhi = max(1 - J, -lat.spec.q_max), min(M + J, lat.spec.q_max)
        self.phase = np.exp(1j * np.outer(g.k[p + n // 2], x))              # (n_p, n_axles)
        ys = sorted(tabs)                                                    # floor positions of the layout
        self.sel = [np.flatnonzero(iy == i) for i in ys]
        self.tab = np.ascontiguousarray(np.stack([np.swapaxes(tabs[i], 1, 2) for i in ys]))  # (n_y, 2, n_p, M)
        self.e_t = [np.exp(-1j * np.outer(xd[s], c.k)) for s in self.sel]   # (n_sel, n_p)
        # δZ kernels H̄_{y_d, r}(k_p, ω_{p+q}) on (p in window, q in band), as stored (complex64)
        qb = np.flatnonzero(band)
        jq = g.j[qb]
        self.n_q, self.j0 = qb.size, int(jq[0])
        assert np.array_equal(jq, self.j0 + np.arange(self.n_q)), "the moving-frame band is contiguous"
        mm = jq[:, None] + p[None, :]                                         # (n_q, n_p)
        live = np.abs(mm) <= M
        pp, mq = np.broadcast_to(p, mm.shape), np.where(live, mm, 0)
        self.hy = np.ascontiguousarray(np.stack([[np.where(live, lat.quadrant_value(
            lat.struct[lat.struct_index(("floor", float(lat.spec.floor_points[i])), r)], pp, mq, 1), 0).T
            for r in range(2)] for i in ys]))                                 # (n_y, 2, n_p, n_q)
        self.ph_axle = np.ascontiguousarray(np.exp(-1j * np.outer(p, x) * g.dk).T)   # (n_axles, n_p)
        self.ph_abs = [np.exp(1j * np.outer(p * g.dk, xd[s])) for s in self.sel]     # (n_p, n_sel)

    def pack(self, forces):
        return forces[:, :, self.band].reshape(2 * self.na, -1).T.ravel()

    def unpack(self, vec):
        out = np.zeros((2, self.na, self.n), complex)
        out[:, :, self.band] = vec.reshape(-1, 2 * self.na).T.reshape(2, self.na, -1)
        return out

    def floor_load(self, forces):
        """Σ_r (Δk/2π) H̄_{y_i, r}(k_p, ω_m) G_r(k_p, ω_m − k_p v) per floor position i, shape (n_y, n_p, M) [m s],
        for contiguous axle forces (2, n_axles, N) [N s]: the line load only at the bins used."""
        acc = np.empty(self.tab.shape[:1] + self.tab.shape[2:], complex)
        h = self.n // 2
        _floor_load_kernel(self.phase, forces, self.tab, self.scale, 1 + self.J + h, self.qlo + h, self.qhi + h, acc)
        return acc

    def z0(self, forces):
        """Host displacement at the absorbers without them, (M, n_a) [m s], for axle forces (2, n_axles, N) [N s]."""
        acc = self.floor_load(np.ascontiguousarray(forces, dtype=complex))
        out = np.zeros((self.M, self.d.shape[1]), complex)
        for k, (e, s) in enumerate(zip(self.e_t, self.sel)):
            out[:, s] = (e @ acc[k]).T
        return out

    def absorber_forces(self, z0):
        """f = K*(I − H K*)⁻¹ z⁰, (M, n_a) [N s] for z⁰ (M, n_a) [m s] (seed Eq. 29 with K_d*)."""
        return (self.d @ z0[:, :, None])[:, :, 0]

    def absorber_spectrum(self, f):
        """t_i[p, m] = Σ_d f_d(ω_m) e^{ik_p x_d} over the absorbers at each floor position i, m = 1..M, shape
        (n_y, n_p, M) [N s] (m < 0: the conjugate of row −p, in :func:`_axle_field_kernel`)."""
        tp = np.empty((len(self.sel), 2 * self.J + 1, self.M), complex)
        for k, (ph, s) in enumerate(zip(self.ph_abs, self.sel)):
            np.matmul(ph, f[:, s].T, out=tp[k])                             # in place: no stacked copy
        return tp

    def axle_field(self, tp):
        """δZ under the axles from the absorber spectrum ``tp`` (n_y, n_p, M), shape (2, n_axles, n_q) [m s]."""
        out = np.zeros((2, self.na, self.n_q), complex)
        _axle_field_kernel(self.ph_axle, self.hy, self.scale, tp, self.j0, out)
        return out

    def delta_z(self, forces):
        """Rail displacement under the wheels from the absorbers driven by ``forces`` (2, n_axles, N) [N s]: on the
        band, (n_q, 2 n_axles) [m s]."""
        tp = self.absorber_spectrum(self.absorber_forces(self.z0(forces)))
        return self.axle_field(tp).reshape(2 * self.na, -1).T

    def contact(self, dz):
        """T·dz for every ω̃ of the band, (n_q, 2 n_axles)."""
        return (self.t_contact @ dz[:, :, None])[:, :, 0]

    def __call__(self, vec):
        return vec + self.contact(self.delta_z(self.unpack(vec))).ravel()


def _floor_tables(c, iy):
    """H̄_{y, r}(k_p, ω_m) of the structure lattice for each floor position index in ``iy`` and rail r,
    {i: (2, M, n_p)}: gathered once per layout (they do not depend on the forces)."""
    lat = c.lattice
    J = (c.k.size - 1) // 2
    ap = np.abs(np.arange(-J, J + 1))
    m = np.arange(1, c.omega.size + 1)
    out = {}
    for i in np.unique(iy):
        y = float(lat.spec.floor_points[i])
        out[int(i)] = np.stack([lat.struct[lat.struct_index(("floor", y), r)][ap[None, :], m[:, None]]
                                for r in range(2)])
    return out


def _floor_at_absorbers(c, gm, tabs, iy, xd):
    """Host displacement at the absorbers without them, z⁰ (M, n_a): per floor position one product over the
    bins for all its absorbers, Σ_p (Σ_r H̄_{y,r} gm_r) e^{−ik_p x_d}."""
    z0 = np.zeros((c.omega.size, xd.size), complex)
    for i, tab in tabs.items():
        sel = np.flatnonzero(iy == i)
        acc = tab[0] * gm[0] + tab[1] * gm[1]                                # (M, n_p)
        z0[:, sel] = acc @ np.exp(-1j * np.outer(c.k, xd[sel]))
    return z0


def _responses(c, forces, iy, xd, train, tabs=None):
    """Host displacement at the absorbers (M, n_a), the strip field s⁰ (M, n_θ, 6) and the rails at x = 0
    (2, M) for the forces (2, n_axles, N) (the anti-diagonal sums of dva_coupling.hosts.floor)."""
    from pip_tunnel.moving_frame.lattice import SOIL_PARITY

    lat, g = c.lattice, c.grid
    J = (c.k.size - 1) // 2
    Js = (c.strip_resp.shape[-1] - 1) // 2
    p = np.arange(-J, J + 1)
    m = np.arange(1, c.omega.size + 1)
    gm, gfull = _bins(c, forces, train)
    ap = np.abs(p)
    z0 = _floor_at_absorbers(c, gm, _floor_tables(c, iy) if tabs is None else tabs, iy, xd)
    rails = np.stack([sum(lat.struct[lat.struct_index(f"rail{rr + 1}", r)][ap[None, :], m[:, None]] * gm[r]
                          for r in range(2)).sum(axis=1) for rr in range(2)])
    rails = rails + rail_tail_at_x0(c.model.track, g, gfull, m, lat.spec.q_max, J)
    ps = np.arange(-Js, Js + 1)
    sel = slice(J - Js, J + Js + 1)
    par = np.where(ps[None, None, :] < 0, SOIL_PARITY[:, None, None], 1)
    s0 = np.zeros((c.strip_resp.shape[1], 6, m.size), complex)
    for r in range(2):
        g_r = gm[r][:, sel][None]
        for t in range(s0.shape[0]):  # one strip receiver at a time: (6, M, n_ps) temporaries, not n_θ times that
            tab = lat.strip[t, :, r][:, np.abs(ps)[None, :], m[:, None]]
            s0[t] += np.sum(tab * par * g_r, axis=-1)
    return z0, np.moveaxis(s0, -1, 0), rails


def strong_coupling(objective, layout, *, tol: float = 1e-8, max_iter: int = 100) -> StrongCoupling:
    """Solve the strongly coupled train-track-absorber problem for ``layout`` (module docstring).

    Parameters
    ----------
    objective : EnergyObjective
        Built in this process with ``excitation="realisation"`` (it needs the lattice tables, the model and the
        train; a loaded objective does not keep them).
    layout : AbsorberRow or sequence of AbsorberRow
    tol : float
        GMRES relative residual at which to stop, in (0, 1e-2].
    max_iter : int
        GMRES restart cycles (of up to 250 operator products each), in [1, 1000].

    Returns
    -------
    StrongCoupling
    """
    c = objective.case
    if objective.excitation != "realisation" or c.model is None or not hasattr(c.lattice, "struct"):
        raise ValueError("strong_coupling needs an EnergyObjective built in this process with excitation='realisation'")
    tol = chk.in_range("tol", tol, 0.0, 1e-2, lo_open=True)
    max_iter = chk.integer("max_iter", max_iter, 1, 1000)
    rows = as_layout(layout)
    geo = objective._geometry(rows)
    xd, _, md, kd, cd, _ = layout_arrays(rows)
    iy = geo["iy"]
    train, g = c.train, c.grid
    omega = c.omega
    ks = dynamic_stiffness(md, kd, cd, omega)
    tabs = _floor_tables(c, iy)
    op = _Operator(c, geo, iy, xd, ks, tabs)
    F_weak = c.forces[0]
    # (I + T L) F = F_weak, with L: F → δZ(F): a linear system over every bin, solved by GMRES (a plain
    # fixed-point iteration diverges for seed-size absorbers: the operator's spectral radius exceeds 1)
    b = op.pack(F_weak)
    # restart length: the solve takes 100-160 products on the H25 cases; GMRES(100) restarted needs up to 400
    sol, it, ok = _gmres(op, b, b, tol, min(b.size, _RESTART), max_iter)
    if not ok:
        raise ValueError(f"strong_coupling: GMRES did not reach rtol = {tol:g} in {it} products; raise max_iter")
    F = op.unpack(sol)

    def energy_and_rails(forces, with_abs, responses=None):
        z0, s0, rails = _responses(c, forces, iy, xd, train, tabs) if responses is None else responses
        if with_abs:
            fa = ks * couple(geo["H"], ks, z0)
            s0 = s0 + np.einsum("mtca,ma->mtc", geo["A"], fa)
            rails = rails + np.einsum("rma,ma->rm", geo["Gr"], fa)
        e = np.real(objective._c[:, :, None] * s0[:, :, :3] * np.conj(s0[:, :, 3:])).sum()
        df = g.domega / (2 * math.pi)
        return float(e), 2 * df / g.duration * np.abs(omega[None, :] * rails) ** 2

    weak = _responses(c, F_weak, iy, xd, train, tabs)
    e_ref, r0 = energy_and_rails(F_weak, False, weak)
    e_w, r_w = energy_and_rails(F_weak, True, weak)
    e_s, r_s = energy_and_rails(F, True)
    return StrongCoupling(F_weak, F, it, e_ref, e_w, e_s, np.stack([r0, r_w, r_s]), omega / (2 * math.pi))


#: most profile realisations :func:`strong_insertion_loss` takes (each costs one GMRES solve)
MAX_SEEDS = 64

_LN10 = math.log(10.0)


def _ratio_se_db(a, b) -> float:
    """Standard error [dB] of 10 log10(Σa/Σb) over paired samples (a_i, b_i), by the delta method: with
    d_i = a_i/ā − b_i/b̄, Var ln(ā/b̄) ≈ s_d²/n (s_d the sample standard deviation, ddof = 1), so
    SE = (10/ln 10) s_d/√n; NaN for one sample."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.size < 2:
        return float("nan")
    d = a / a.mean() - b / b.mean()
    return float(10.0 / _LN10 * d.std(ddof=1) / math.sqrt(a.size))


@dataclass(frozen=True)
class StrongInsertionLoss:
    """Weak and strong coupling of one layout over ``n`` rail-profile realisations.

    Per realisation i (profile seed ``seeds[i]``, both rails): E_i without absorbers, E′_w,i with them under
    weak coupling (forces computed without absorbers, seed 003 §5.4, what the GA optimises) and E′_s,i under
    strong coupling (forces solved again with the absorbers, :func:`strong_coupling`), all [J] through the strip.

    The estimates are insertion losses of the mean energies, IL = 10 log10(ΣE_i/ΣE′_i) [dB]: the sample means
    estimate the expected energies over profiles, so the weak one estimates the IL of the expected energy (the
    GA's objective) and the strong one its strongly coupled counterpart. (The mean of the per-realisation ILs
    estimates another quantity, E[IL_i], lower by Jensen's inequality; the per-realisation values are kept,
    ``il_weak_dB``, ``il_strong_dB``.) Standard errors by the delta method on the ratio of means with the
    pairing kept (:func:`_ratio_se_db`): d_i = E_i/Ē − E′_i/Ē′, SE = (10/ln 10) s_d/√n, s_d with ddof = 1; NaN
    for n = 1. The strong-minus-weak difference is 10 log10(ΣE′_w,i/ΣE′_s,i) (E cancels), with the paired SE
    of the same form: the profile scatter that both couplings share cancels in it.

    Attributes
    ----------
    seeds : tuple of int  profile seeds
    energy_J, energy_weak_J, energy_strong_J : ndarray(float), shape (n,)  E, E′ weak, E′ strong [J]
    iterations : ndarray(int), shape (n,)  GMRES operator products of each strong solve [-]
    force_change : ndarray(float), shape (n,)  ‖F_strong − F_weak‖/‖F_weak‖ [-]
    tol : float  GMRES relative residual [-]
    """

    seeds: tuple
    energy_J: np.ndarray
    energy_weak_J: np.ndarray
    energy_strong_J: np.ndarray
    iterations: np.ndarray
    force_change: np.ndarray
    tol: float

    @property
    def n(self) -> int:
        return len(self.seeds)

    @property
    def il_weak_dB(self) -> np.ndarray:
        """Per realisation 10 log10(E_i/E′_w,i) [dB], shape (n,)."""
        return 10.0 * np.log10(self.energy_J / self.energy_weak_J)

    @property
    def il_strong_dB(self) -> np.ndarray:
        """Per realisation 10 log10(E_i/E′_s,i) [dB], shape (n,)."""
        return 10.0 * np.log10(self.energy_J / self.energy_strong_J)

    @property
    def insertion_loss_weak_dB(self) -> float:
        """10 log10(ΣE_i/ΣE′_w,i) [dB]."""
        return float(10.0 * math.log10(self.energy_J.sum() / self.energy_weak_J.sum()))

    @property
    def insertion_loss_strong_dB(self) -> float:
        """10 log10(ΣE_i/ΣE′_s,i) [dB]."""
        return float(10.0 * math.log10(self.energy_J.sum() / self.energy_strong_J.sum()))

    @property
    def insertion_loss_weak_se_dB(self) -> float:
        return _ratio_se_db(self.energy_J, self.energy_weak_J)

    @property
    def insertion_loss_strong_se_dB(self) -> float:
        return _ratio_se_db(self.energy_J, self.energy_strong_J)

    @property
    def strong_minus_weak_dB(self) -> float:
        """IL strong − IL weak = 10 log10(ΣE′_w,i/ΣE′_s,i) [dB]."""
        return float(10.0 * math.log10(self.energy_weak_J.sum() / self.energy_strong_J.sum()))

    @property
    def strong_minus_weak_se_dB(self) -> float:
        return _ratio_se_db(self.energy_weak_J, self.energy_strong_J)

    def strong_from_weak(self, il_weak_dB: float) -> tuple:
        """(IL strong, its SE) [dB] of the expected energy from its exact weak IL ``il_weak_dB`` (the expected
        objective's, :meth:`~dva_coupling.EnergyObjective.insertion_loss`): IL_s = IL_w + 10 log10(E[E′_w]/E[E′_s])
        holds exactly for expected energies, so only the coupling term is estimated, by
        :attr:`strong_minus_weak_dB` with its paired SE (the profile scatter of E and E′, which dominates the
        SE of :attr:`insertion_loss_strong_dB`, drops out). SE NaN for n = 1."""
        il = chk.finite("il_weak_dB", il_weak_dB)
        return il + self.strong_minus_weak_dB, self.strong_minus_weak_se_dB

    def summary(self) -> dict:
        """The estimates as plain floats, keys with units (NaN standard errors as None, for JSON)."""
        nan = lambda v: None if not math.isfinite(v) else v  # noqa: E731
        return {"strong_realisations": self.n, "profile_seeds": list(self.seeds),
                "insertion_loss_weak_dB": self.insertion_loss_weak_dB,
                "insertion_loss_weak_se_dB": nan(self.insertion_loss_weak_se_dB),
                "insertion_loss_strong_dB": self.insertion_loss_strong_dB,
                "insertion_loss_strong_se_dB": nan(self.insertion_loss_strong_se_dB),
                "strong_minus_weak_dB": self.strong_minus_weak_dB,
                "strong_minus_weak_se_dB": nan(self.strong_minus_weak_se_dB),
                "gmres_rtol": self.tol}

    def table(self) -> dict:
        """The per-realisation arrays, names with units: ``profile_seed``, ``energy_J``, ``energy_weak_J``,
        ``energy_strong_J``, ``il_weak_dB``, ``il_strong_dB``, ``gmres_products``, ``force_change``."""
        return {"profile_seed": np.asarray(self.seeds, np.int64), "energy_J": self.energy_J,
                "energy_weak_J": self.energy_weak_J, "energy_strong_J": self.energy_strong_J,
                "il_weak_dB": self.il_weak_dB, "il_strong_dB": self.il_strong_dB,
                "gmres_products": np.asarray(self.iterations, np.int64), "force_change": self.force_change}

    @staticmethod
    def units() -> dict:
        """Unit of each attribute and property."""
        return {"seeds": "-", "energy_J": "J", "energy_weak_J": "J", "energy_strong_J": "J", "iterations": "-",
                "force_change": "-", "tol": "-", "n": "-", "il_weak_dB": "dB", "il_strong_dB": "dB",
                "insertion_loss_weak_dB": "dB", "insertion_loss_strong_dB": "dB",
                "insertion_loss_weak_se_dB": "dB", "insertion_loss_strong_se_dB": "dB",
                "strong_minus_weak_dB": "dB", "strong_minus_weak_se_dB": "dB"}


def check_seeds(seeds) -> tuple:
    """Profile seeds as a tuple of int: 1 to :data:`MAX_SEEDS` distinct non-negative integers."""
    if isinstance(seeds, (str, bytes)) or not hasattr(seeds, "__iter__"):
        raise ValueError(f"seeds must be a sequence of 1 to {MAX_SEEDS} distinct non-negative integers, got "
                         f"{seeds!r}")
    out = tuple(chk.seed(f"seeds[{i}]", s) for i, s in enumerate(seeds))
    if not 1 <= len(out) <= MAX_SEEDS:
        raise ValueError(f"seeds must hold 1 to {MAX_SEEDS} profile seeds, got {len(out)}")
    dup = sorted({s for s in out if out.count(s) > 1})
    if dup:
        raise ValueError(f"seeds must be distinct, got {dup[0]} more than once")
    return out


def strong_insertion_loss(objective, layout, seeds, *, tol: float = 1e-6, max_iter: int = 100,
                          progress=None) -> StrongInsertionLoss:
    """Weak and strong insertion loss of ``layout`` over the profile realisations ``seeds``.

    Parameters
    ----------
    objective : EnergyObjective
        Built in this process (expected or realisation excitation, reading "corrected"): for each seed a
        realisation objective is built from it with
        :meth:`~dva_coupling.EnergyObjective.with_excitation`, reusing its Green's functions (a realisation
        objective with that seed is used as it is).
    layout : AbsorberRow or sequence of AbsorberRow
    seeds : sequence of int
        1 to :data:`MAX_SEEDS` distinct non-negative profile seeds.
    tol, max_iter : float, int
        Of each GMRES solve (:func:`strong_coupling`). The default 1e-6 moves the quick H25 IL by 2e-6 dB
        from 1e-8 and takes about 60 % of the operator products.
    progress : callable(str), optional
        One line per realisation: its ILs, the GMRES products, the time and the ETA of the rest.

    Returns
    -------
    StrongInsertionLoss
    """
    seeds = check_seeds(seeds)
    reading = getattr(objective, "reading", "corrected")
    if reading != "corrected":
        raise ValueError(f"strong_insertion_loss couples with the corrected equations only; the objective has the "
                         f"reading {reading!r}")
    c = objective.case
    if c.model is None or not hasattr(c.lattice, "struct") or getattr(objective, "model", None) is None:
        raise ValueError("strong_insertion_loss needs an EnergyObjective built in this process (a loaded one keeps "
                         "neither the model nor the lattice tables; optim.workflow.strong_coupling_check builds one "
                         "from the cached Green's functions)")
    rows = as_layout(layout)
    res = []
    t0 = time.perf_counter()
    for i, s in enumerate(seeds):
        same = objective.excitation == "realisation" and objective.seed == s
        real = objective if same else objective.with_excitation("realisation", seed=s)
        r = strong_coupling(real, rows, tol=tol, max_iter=max_iter)
        res.append(r)
        del real
        if progress is not None:
            el = time.perf_counter() - t0
            eta = el / (i + 1) * (len(seeds) - i - 1)
            progress(f"strong coupling: realisation {i + 1}/{len(seeds)} (profile seed {s}): IL "
                     f"{r.insertion_loss_weak:.2f} dB weak, {r.insertion_loss_strong:.2f} dB strong, "
                     f"{r.iterations} GMRES products; {el:.0f} s, ETA {eta:.0f} s")
    return StrongInsertionLoss(seeds, np.array([r.energy for r in res]), np.array([r.energy_weak for r in res]),
                               np.array([r.energy_strong for r in res]), np.array([r.iterations for r in res]),
                               np.array([r.force_change for r in res]), float(tol))
