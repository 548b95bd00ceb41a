"""The energy objective of the absorber design: E′ radiated upwards with a layout, and the insertion loss.

Built once per case (:func:`dva_coupling.hosts.floor.precompute_floor_host`); per layout the work is, for each
fixed-frame frequency ω_m ≤ ω_max, one n_a × n_a complex solve (seed Eq. 29 with K_d*) and a quadratic form:
with s⁰ the strip field without absorbers, A the strip field per unit absorber force (fixed-frame kernels from
the absorbers to x_e = 0), f = D z⁰ the absorber forces, D = K* (I − H K*)⁻¹, and W the strip's energy form
(:mod:`dva_coupling.energy`),

* realisation (the seed's: one random profile per rail):  e_m = s⁰ᴴWs⁰ + 2 Re(bᴴ f) + fᴴ P f,
  b = AᴴW s⁰, P = AᴴWA;
* expected over the random profiles (beyond the seed; deterministic): e_m = E[s⁰ᴴWs⁰] + 2 Re tr(D X) +
  tr(Dᴴ P D C_zz), X = E[z⁰ s⁰ᴴ] W A, C_zz = E[z⁰ z⁰ᴴ] (bins of the moving-frame spectrum uncorrelated, the two
  rails independent).

Everything that depends only on the geometry (rows' y, spacing, count, x0) — H, P, b or X and C_zz, z⁰ — is
cached per geometry (:mod:`dva_coupling.objective_tables`). When all absorbers of a layout are the same (one row,
or rows of one absorber), K* = k* I and the coupling is diagonal in the eigenbasis of H
(:mod:`dva_coupling.row_modes`): per geometry and frequency H = VΛV⁻¹ and the tables β, T, then per layout
e_m = c0 + 2 Re Σ β_i g_i + gᴴTg with g_i = k*/(1 − k*λ_i), O(n²) per frequency without a solve, guarded
(κ₁(V) ≤ 1e5 and small residuals, else the solve at that frequency). Layouts with different absorbers, and
``coupling = "solve"``, take the per-frequency solves (they are also the modal form's fallback).
"""
from __future__ import annotations

import math
import os
import re
from collections import OrderedDict
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace
from pathlib import Path

import numpy as np

from pip_tunnel import checks as chk
from pip_tunnel.moving_frame import MovingFrameGrid
from pip_tunnel.presets import SEED_CASES, SEED_FLOOR_POINTS, seed_case, seed_case_speed
from train.bands import third_octave_bands

from dva_coupling._kernels import _energy_modal_kernel, _energy_realisation_kernel
from dva_coupling.absorber import AbsorberRow, as_layout, dynamic_stiffness, layout_arrays
from dva_coupling.coupling import couple
from dva_coupling.energy import EnergyResult, Strip, band_energies, insertion_loss
from dva_coupling.hosts.floor import FloorHostOptions, precompute_floor_host
from dva_coupling.hosts.pole_terms import POLE_TERM_ARRAYS, TrainPoleTerms
from dva_coupling.objective_tables import GeometryTables, map_frequency_blocks
from dva_coupling.row_modes import (COND_MAX, ModalTables, modal_tables_expected, modal_tables_realisation,
                                    row_modes)

__all__ = ["EnergyObjective", "SEED_FLOOR_POINTS", "QUICK", "seed_options", "save_objective", "load_objective"]

# the seed's 20 candidate floor positions y_i = −4.95 + 0.5 i [m] (seed 003 §5.2): pip_tunnel.presets
#: the coarse case for tests and smoke runs: grid, band, floor positions, strip receivers
QUICK = {"n": 512, "dt": 1.0 / 80.0, "f_max": 35.0, "floor_points": SEED_FLOOR_POINTS[::2], "n_strip": 11}
#: readings of the seed's coupling equations (docs/theory.md §10 items 3 and 11): ours, and three ways of
#: taking them as printed — Eq. 28 summed on the pass-by grid (the absorber row's periodic images at the window
#: length), K_d for K_d* in the solve of Eq. 29, and Eq. 26 without its 1/v
READINGS = ("corrected", "lattice_sum", "K_d", "no_1_over_v")
#: how identical absorbers are coupled: in the eigenbasis of H (guarded, the default) or by the direct solves
COUPLINGS = ("modes", "solve")


def seed_options(quick: bool = False, **changes) -> FloorHostOptions:
    """The floor-host options of the seed's setup (:class:`~dva_coupling.hosts.floor.FloorHostOptions`
    defaults) or, ``quick``, those of :data:`QUICK` (its band, floor positions and strip receivers); ``changes``
    replace fields (e.g. ``strip=Strip.upper_half(12.0, 41)``)."""
    base = FloorHostOptions(strip=Strip.upper_half(12.0, QUICK["n_strip"]), floor_points=QUICK["floor_points"],
                            f_max=QUICK["f_max"]) if quick else FloorHostOptions()
    return replace(base, **changes) if changes else base


class EnergyObjective(GeometryTables):
    """Energy radiated through the strip with and without absorber layouts, for one case.

    Parameters
    ----------
    model : DoubleDeckTunnel
    speed : float
        Train speed [m/s].
    grid : MovingFrameGrid, optional
        Pass-by grid (default the seed's, N = 2048, Δt = 1/240 s; ``quick``: :data:`QUICK`).
    seed : int, optional
        Profile seed (required for ``excitation="realisation"``).
    excitation : {"realisation", "expected"}
        The seed's single random profile per rail, or the expected energy over the random profiles.
    quick : bool
        Coarse grid (:data:`QUICK`) for tests, and, without ``options``, QUICK's band and receiver sets.
    options : FloorHostOptions, optional
        Train, FRA class, strip, floor positions, band, tolerance and kernel grids
        (:class:`~dva_coupling.hosts.floor.FloorHostOptions`); default :func:`seed_options` (``quick``): the
        seed's, kernels on 0.5 m grids for an odd count of absorbers at multiples of 0.5 m (an even count
        needs ``offset_step=0.25``).
    lattice : LatticeGreens, optional
        Reuse Green's functions of the same case (:meth:`with_excitation`).
    progress : callable(str), optional
        Progress lines of the precomputation.

    References
    ----------
    Seed 003 §3-§4 (Eqs. 10-31, 37-39) with the corrections of docs/theory.md §10 items 3, 5, 11.
    """

    #: guard of the modal coupling: largest κ₁(V) used (:data:`dva_coupling.row_modes.COND_MAX`; lower it to
    #: force the solve at more frequencies)
    cond_max = COND_MAX
    _coupling = "modes"

    def __init__(self, model, speed, *, grid=None, seed=None, excitation="realisation", quick=False, options=None,
                 lattice=None, reading="corrected", progress=None):
        chk.one_of("excitation", excitation, ("realisation", "expected"))
        self.reading = chk.one_of("reading", reading, READINGS)
        if excitation == "realisation":
            if seed is None:
                raise ValueError("EnergyObjective: excitation='realisation' needs a profile seed (a non-negative integer)")
            seed = chk.integer("seed", seed, 0)
        speed = chk.positive("speed", speed, "m/s")
        if grid is None:
            grid = MovingFrameGrid(QUICK["n"], QUICK["dt"], speed) if quick else MovingFrameGrid.seed(speed)
        if not isinstance(grid, MovingFrameGrid) or abs(grid.speed - speed) > 1e-12 * speed:
            raise ValueError(f"grid must be a MovingFrameGrid with speed = {speed} m/s")
        options = seed_options(quick) if options is None else options
        self.model, self.speed, self.excitation, self.seed = model, speed, excitation, seed
        self.case = precompute_floor_host(model, grid, options, excitation=excitation, seed=seed or 0,
                                          lattice=lattice, naive_kernels=reading == "lattice_sum", progress=progress)
        self._init_args = dict(grid=grid, options=options)
        c = self.case
        self._c = c.c                                        # (M, n_θ)
        self._geo = OrderedDict()
        self._zcache, self._qcache = {}, {}
        # the strip without absorbers: s⁰ (realisation) and c0 (both), per frequency
        s = c.strip_resp                                     # (n_exc, n_θ, 6, M, n_ps)
        if excitation == "realisation":
            self._s0 = s[0].sum(axis=-1).astype(complex)    # (n_θ, 6, M)
            self._c0 = np.real(np.einsum("mt,tcm,tcm->m", self._c, self._s0[:, :3], np.conj(self._s0[:, 3:])))
        else:
            J, Js = (c.floor_resp.shape[-1] - 1) // 2, (s.shape[-1] - 1) // 2
            ws = c.weight[:, :, J - Js: J + Js + 1]          # (n_exc, M, n_ps)
            e = np.einsum("mt,etcmp,etcmp->emp", self._c, s[:, :, :3], np.conj(s[:, :, 3:]))
            # the bin sums less the periodic images of the guided wave (one train: dva_coupling.hosts.pole_terms)
            self._c0 = np.real(np.sum(ws * e, axis=(0, 2))) - np.sum(self._strip_images(), axis=1)
            # the strip field on the bins of the cross sums, for the geometry products
            self._cross_tables()
        self._pool = None

    # ---- construction --------------------------------------------------------------------------------
    @classmethod
    def seed_case(cls, name: str, *, seed=None, quick: bool = False, excitation: str = "realisation", **kwargs):
        """The seed's §5 setup for case ``name`` ("H20" | "H25" | "S20" | "S25")."""
        chk.one_of("EnergyObjective.seed_case name", name, tuple(SEED_CASES))
        return cls(seed_case(name), seed_case_speed(name), seed=seed, quick=quick, excitation=excitation, **kwargs)

    def save(self, path, *, overwrite: bool = True, lattice_folder=None):
        """Save to folder ``path`` (:func:`save_objective`)."""
        return save_objective(self, path, overwrite=overwrite, lattice_folder=lattice_folder)

    @staticmethod
    def load(path, *, mmap: bool = True) -> "EnergyObjective":
        """Load from a folder written by :meth:`save`, verified (:func:`load_objective`)."""
        return load_objective(path, mmap=mmap)

    def with_excitation(self, excitation: str, seed=None, reading=None) -> "EnergyObjective":
        """The same case with another excitation, profile seed or reading, reusing the Green's functions."""
        out = EnergyObjective(self.model, self.speed, seed=seed, excitation=excitation,
                              lattice=self.case.lattice, reading=reading or self.reading, **self._init_args)
        out.coupling, out.cond_max = self.coupling, self.cond_max
        return out

    @property
    def coupling(self) -> str:
        """How layouts of identical absorbers are coupled: ``"modes"`` (the eigenbasis of H, guarded; default) or
        ``"solve"`` (the per-frequency solve every layout of different absorbers takes). Settable."""
        return self._coupling

    @coupling.setter
    def coupling(self, value: str):
        self._coupling = chk.one_of("coupling", value, COUPLINGS)

    @property
    def frequency(self) -> np.ndarray:
        """Fixed-frame frequencies of the energy sums f_m = mΔf, m = 1..M [Hz]."""
        return self.case.omega / (2.0 * math.pi)

    @property
    def floor_points(self) -> np.ndarray:
        return self.case.floor_points

    # ---- evaluation ----------------------------------------------------------------------------------
    def _stiffness(self, rows):
        """(k_s, k*) per frequency [N/m]: shapes (M,) when all absorbers are the same and the coupling is modal,
        (M, n_a) otherwise (k_s = k* but for the reading "K_d", where k_s = k_d)."""
        _, _, md, kd, cd, _ = layout_arrays(rows)
        one = self._coupling == "modes" and np.all(md == md[0]) and np.all(kd == kd[0]) and np.all(cd == cd[0])
        if one:
            md, kd, cd = md[:1], kd[:1], cd[:1]
        ks = np.ascontiguousarray(dynamic_stiffness(md, kd, cd, self.case.omega))
        ksolve = np.ascontiguousarray(np.broadcast_to(kd.astype(complex), ks.shape)) if self.reading == "K_d" else ks
        return (ksolve[:, 0].copy(), ks[:, 0].copy()) if one else (ksolve, ks)

    def _modal(self, g):
        """The geometry's :class:`~dva_coupling.row_modes.ModalTables`, built on first use (per guard threshold)."""
        cached = g.get("modes")
        if cached is not None and cached[0] == self.cond_max:
            return cached[1]

        def block(sl):
            modes = row_modes(g["H"][sl], cond_max=self.cond_max)
            if self.excitation == "realisation":
                return modal_tables_realisation(modes, g["z0"][sl], g["b"][sl], g["P"][sl])
            return modal_tables_expected(modes, g["X"][sl], g["P"][sl], g["czz"][sl])

        # frequency by frequency, so in blocks on the cores (the GA's second largest cost per geometry after the
        # cross sums: the eigen-decompositions)
        parts = map_frequency_blocks(block, g["H"].shape[0])
        tab = parts[0] if len(parts) == 1 else ModalTables(*(np.concatenate(f) for f in zip(*parts)))
        g["modes"] = (self.cond_max, tab)
        return tab

    def _solved(self, g, idx, ksolve, ks):
        """Energies at the frequencies ``idx`` (index array or slice) by the direct solves (seed Eq. 29 with K_d*;
        the fallback of the modal form) and their singular flags; ``ksolve``, ``ks`` (M, n_a), or (M,) for
        identical absorbers."""
        n_a = g["H"].shape[1]
        pick = lambda a: np.ascontiguousarray(a[idx])  # noqa: E731
        kso, kst = pick(ksolve), pick(ks)
        if kst.ndim == 1:
            kso, kst = (np.ascontiguousarray(np.broadcast_to(k[:, None], (k.size, n_a))) for k in (kso, kst))
        h, c0, p = pick(g["H"]), pick(self._c0), pick(g["P"])
        if self.excitation == "realisation":
            out = np.empty(c0.size)
            status = np.zeros(c0.size, np.int64)
            _energy_realisation_kernel(h, kso, kst, pick(g["z0"]), c0, pick(g["b"]), p, out, status)
            return out, status
        return _energy_expected(h, kso, kst, c0, pick(g["X"]), p, pick(g["czz"]))

    def _per_frequency(self, layout, *, diagnostics=False):
        """Energy per fixed-frame frequency m = 1..M with the layout [J], shape (M,) (``diagnostics``: and the
        indices of the frequencies solved directly: all when the coupling is not modal, else where the guard
        refused the modal form)."""
        rows = as_layout(layout)
        if any(r.periodic for r in rows):
            raise ValueError("EnergyObjective takes finite rows (count >= 1)")
        g = self._geometry(rows)
        ksolve, ks = self._stiffness(rows)
        M = ks.shape[0]
        if ks.ndim == 1:                                   # identical absorbers: the modal form, guarded
            tab = self._modal(g)
            out = np.empty(M)
            status = np.zeros(M, np.int64)
            _energy_modal_kernel(tab.lam, ksolve, ks, self._c0, tab.beta, tab.t, tab.ok, out, status)
            solved = np.flatnonzero(~tab.ok)
            if solved.size:
                out[solved], status[solved] = self._solved(g, solved, ksolve, ks)
        else:
            out, status = self._solved(g, slice(None), ksolve, ks)
            solved = np.arange(M)
        if np.any(status):
            raise ValueError("EnergyObjective: the host-absorber system is singular at "
                             f"f = {self.frequency[np.flatnonzero(status)[0]]:.4g} Hz (undamped absorber at an undamped "
                             "host resonance)")
        return (out, solved) if diagnostics else out

    def coupling_diagnostics(self, layout) -> dict:
        """How :meth:`energy` couples ``layout``: ``{"modal": bool, "solved": indices of the frequencies solved
        directly (all if not modal; where the guard refused the modal form otherwise), "cond": κ₁(V) per
        frequency (NaN if not modal), "energy": E′ [J]}``."""
        out, solved = self._per_frequency(layout, diagnostics=True)
        modal = self._stiffness(as_layout(layout))[1].ndim == 1
        cond = self._modal(self._geometry(as_layout(layout))).cond if modal else np.full(out.size, np.nan)
        return {"modal": modal, "solved": solved, "cond": cond, "energy": float(np.sum(out))}

    def energy(self, layout=None) -> float:
        """E′ [J] with ``layout`` (None: E without absorbers), fixed-frame band 0 < f ≤ f_max."""
        if layout is None:
            return float(np.sum(self._c0))
        return float(np.sum(self._per_frequency(layout)))

    def insertion_loss(self, layout) -> float:
        """IL = 10 log10(E/E′) [dB] (seed Eq. 37)."""
        return insertion_loss(self.energy(None), self.energy(layout))

    def insertion_loss_many(self, layouts, *, threads: int = 2) -> np.ndarray:
        """IL [dB] of each layout, shape (n,); the per-frequency kernels release the GIL, so ``threads``
        evaluate layouts in parallel, each thread one contiguous share of them (a modal evaluation is ~0.1 ms, so
        one task per layout would cost more in hand-overs than it saves); geometry caches and modal tables are
        filled serially first, so the values do not depend on ``threads``."""
        if isinstance(layouts, AbsorberRow):
            raise ValueError("insertion_loss_many takes a sequence of layouts, e.g. [row]; for one layout use "
                             "insertion_loss")
        layouts = list(layouts)
        for lay in layouts:
            rows = as_layout(lay)
            g = self._geometry(rows)
            if self._coupling == "modes" and len({(r.absorber.mass, r.absorber.stiffness, r.absorber.damping)
                                                  for r in rows}) == 1:
                self._modal(g)
        e0 = self.energy(None)
        threads = chk.integer("threads", threads, 1, 64)
        run = lambda share: [insertion_loss(e0, self.energy(lay)) for lay in share]  # noqa: E731
        if threads == 1 or len(layouts) < 2:
            return np.array(run(layouts))
        if self._pool is None:
            self._pool = ThreadPoolExecutor(max_workers=threads)
        bounds = np.linspace(0, len(layouts), min(threads, len(layouts)) + 1).astype(int)
        shares = [layouts[a:b] for a, b in zip(bounds[:-1], bounds[1:])]
        return np.array([il for part in self._pool.map(run, shares) for il in part])

    def _geometry_and_stiffness(self, layout):
        """The layout's cached geometry products, the stiffness of the coupled solve and the absorbers' k*(ω_m),
        both (M, n_a) [N/m] (the same but for the reading "K_d", whose solve takes k_d)."""
        rows = as_layout(layout)
        if any(r.periodic for r in rows):
            raise ValueError("EnergyObjective takes finite rows (count >= 1); a periodic row (count=None) is for "
                             "periodic_beam_passby")
        _, _, md, kd, cd, _ = layout_arrays(rows)
        ks = dynamic_stiffness(md, kd, cd, self.case.omega)
        ksolve = np.broadcast_to(kd.astype(complex), ks.shape) if self.reading == "K_d" else ks
        return self._geometry(rows), ksolve, ks

    def evaluate(self, layout) -> EnergyResult:
        """E, E′, E(θ), ESD, one-third-octave energies and (realisation) P(t), with and without ``layout``."""
        g, ksolve, ks = self._geometry_and_stiffness(layout)
        c = self.case
        df = c.grid.domega / (2 * math.pi)
        th = np.asarray(c.strip.thetas)
        wt = c.strip.weights
        if self.excitation == "realisation":
            f = ks * couple(g["H"], ksolve, g["z0"])                         # (M, n_a) absorber forces [N s]
            s1 = np.moveaxis(self._s0, -1, 0) + np.einsum("mtca,ma->mtc", g["A"], f)
            s0 = np.moveaxis(self._s0, -1, 0)
            e0 = np.real(self._c[:, :, None] * s0[:, :, :3] * np.conj(s0[:, :, 3:])).sum(-1)    # (M, n_θ)
            e1 = np.real(self._c[:, :, None] * s1[:, :, :3] * np.conj(s1[:, :, 3:])).sum(-1)
            t, p0, p1 = self._power_history(s0, s1)
        else:
            e0, e1 = self._expected_by_theta(g, ksolve, ks)
            t = p0 = p1 = None
        bands = third_octave_bands(max(1.0, self.frequency[0]), self.frequency[-1])
        return EnergyResult(
            frequency=self.frequency, esd=e0.sum(1) / df, esd_with=e1.sum(1) / df, theta=th,
            e_theta=e0.sum(0) / wt, e_theta_with=e1.sum(0) / wt, energy=float(e0.sum()), energy_with=float(e1.sum()),
            bands=bands, band_energy=band_energies(self.frequency, e0.sum(1), bands),
            band_energy_with=band_energies(self.frequency, e1.sum(1), bands), t=t, power=p0, power_with=p1,
            excitation=self.excitation)

    def velocity_mean_square(self, layout):
        """Per frequency and strip receiver, the contribution to the mean-square radial soil velocity over the
        grid's window T, 2|V_r(f_m)|² Δf / T [(m/s)²], without and with ``layout`` (expected: averaged over
        the profiles); shapes (M, n_θ). Sum over a band for its one-third-octave level."""
        g, ksolve, ks = self._geometry_and_stiffness(layout)
        c, w = self.case, self.case.omega
        df = c.grid.domega / (2 * math.pi)
        fac = 2.0 * df / c.grid.duration
        if self.excitation == "realisation":
            f = ks * couple(g["H"], ksolve, g["z0"])
            u0 = np.moveaxis(self._s0, -1, 0)[:, :, 0]                       # (M, n_θ) u_r [m s]
            u1 = u0 + np.einsum("mta,ma->mt", g["A"][:, :, 0], f)
            return fac * np.abs(w[:, None] * u0) ** 2, fac * np.abs(w[:, None] * u1) ** 2
        sl = self._soil_bins()
        ms0 = np.einsum("emp,etmp->mt", c.weight[:, :, sl], np.abs(c.strip_resp[:, :, 0].astype(complex)) ** 2)
        ms0 = ms0 - self._strip_images(component=0)
        Y, Q = self._expected_sums(g, ksolve, ks)
        A0 = g["A"][:, :, 0]                                                  # (M, n_θ, n_a) u_r per unit force
        # E|u⁰ + A f|² = E|u⁰|² + 2 Re Σ_a conj(A_a) E[u⁰ conj(f_a)] + Aᵀ E[f fᴴ] conj(A)
        ms1 = ms0 + 2.0 * np.real(np.einsum("mta,mta->mt", np.conj(A0), Y[:, :, 0])) \
            + np.real(np.einsum("mta,mab,mtb->mt", A0, Q, np.conj(A0), optimize=True))
        return fac * w[:, None] ** 2 * ms0, fac * w[:, None] ** 2 * ms1

    def _soil_bins(self):
        """The moving-frame bins of the soil window inside the full band of the floor response (a slice)."""
        J, Js = (self.case.floor_resp.shape[-1] - 1) // 2, (self.case.strip_resp.shape[-1] - 1) // 2
        return slice(J - Js, J + Js + 1)

    def _expected_sums(self, g, ksolve, ks):
        """The bin sums of the expected pass-by with absorbers, per frequency (no array over bins × receivers):
        with f = D z the absorber forces per bin (D = diag(k*)(I − H diag(k*))⁻¹, z the floor response at the
        absorbers), Y[m, t, c, a] = Σ_{e, p in the soil window} w s⁰ conj(f_a) (M, n_θ, 6, n_a) and
        Q = Σ_{e, all p} w f fᴴ = D C_zz Dᴴ (M, n_a, n_a), C_zz of the geometry's tables."""
        wz = self._weighted_z(g["iy"], g["xd"], self._cross_bins)            # (n_exc, M, n_w, n_a)
        # Σ w s⁰ conj(z_b) over the bins of the cross sums (the geometry tables' X), from the strip field with
        # frequency first, 32 frequencies per product: no complex128 copy of the whole strip field
        n_exc, M, _, n_r = self._strip_T.shape                             # (n_exc, M, n_w, 6 n_θ)
        n_a = wz.shape[-1]
        G = np.zeros((M, n_r, n_a), complex)
        for e in range(n_exc):
            for m0 in range(0, M, 32):
                st = np.swapaxes(self._strip_T[e, m0:m0 + 32], 1, 2).astype(complex)   # (m, 6 n_θ, n_w)
                G[m0:m0 + 32] += st @ wz[e, m0:m0 + 32]
        pt = self._train_images()
        if pt is not None:   # the periodic images of the guided wave, removed (dva_coupling.hosts.pole_terms)
            zs = self.speed if self.reading == "no_1_over_v" else 1.0
            iy, xd = np.asarray(g["iy"]), np.asarray(g["xd"], float)
            p = pt.poles[None, :, :, None]                                         # the absorbers' sections as
            rz = pt.floor_res[..., iy] * np.exp(-1j * p * xd)                      # phases of their residues and
            vz = pt.floor_val[..., iy] * np.exp(-1j * np.conj(p) * xd)             # mirror values (n_exc, M, n_p, n_a)
            G -= zs * pt.images(slice(None), pt.strip_res, pt.strip_val, rz, vz)   # (M, 6 n_θ, n_a)
        Y, Q = self._force_moments(g, ksolve, ks, G)
        return Y.reshape(M, -1, 6, n_a), Q                                   # Y (M, n_θ, 6, n_a)

    def _expected_by_theta(self, g, ksolve, ks):
        """Expected energy per (m, θ) with and without absorbers (for evaluate only): E[s¹ conj(s¹)] with
        s¹ = s⁰ + A f from the bin sums of :meth:`_expected_sums` (cross and quadratic terms)."""
        c = self.case
        sl = self._soil_bins()
        w = c.weight[:, :, sl]
        e0 = np.empty((c.omega.size, c.strip_resp.shape[1]))
        for t in range(e0.shape[1]):                                      # one receiver at a time (memory)
            s = c.strip_resp[:, t].astype(complex)                        # (n_exc, 6, M, n_ps)
            e0[:, t] = np.einsum("emp,m,ecmp,ecmp->m", w, self._c[:, t], s[:, :3], np.conj(s[:, 3:])).real
        del s
        e0 -= self._strip_images()
        Y, Q = self._expected_sums(g, ksolve, ks)
        A = g["A"]                                                        # (M, n_θ, 6, n_a)
        cross = (np.einsum("mtca,mtca->mt", np.conj(A[:, :, 3:]), Y[:, :, :3])
                 + np.einsum("mtca,mtca->mt", A[:, :, :3], np.conj(Y[:, :, 3:])))
        quad = np.einsum("mtca,mab,mtcb->mt", A[:, :, :3], Q, np.conj(A[:, :, 3:]), optimize=True)
        return e0, e0 + np.real(self._c * (cross + quad))

    def _power_history(self, s0, s1):
        """P(t) = r Δx Σ_θ w_θ v·τ [W] without and with absorbers on the grid's time axis (seed Eq. 38)."""
        c = self.case
        g = c.grid
        n = g.n

        def hist(spec_m):                                                  # (M, ...) positive m -> real history
            full = np.zeros((n,) + spec_m.shape[1:], complex)
            full[n // 2 + 1: n // 2 + 1 + spec_m.shape[0]] = spec_m
            full[n // 2 - 1: n // 2 - 1 - spec_m.shape[0]: -1] = np.conj(spec_m)
            return np.real(g.history(full, axis=0))

        out = []
        for s in (s0, s1):
            v = hist(1j * c.omega[:, None, None] * s[:, :, :3])
            tr = hist(s[:, :, 3:])
            out.append(-c.strip.radius * c.strip.length * np.einsum("ntc,ntc,t->n", v, tr, c.strip.weights))
        return g.t, out[0], out[1]


def _energy_expected(h, ksolve, kstar, c0, xm, p, czz):
    """Expected energy per frequency with absorbers: c0 + 2 Re tr(D X) + Re tr(Dᴴ P D C_zz),
    D = diag(k*) (I − H diag(k_solve))⁻¹ (module docstring). Batched LAPACK/BLAS over the frequencies: for
    15 × 15 systems it is 4× faster than a scalar numba loop (benchmarks/bench_objective.py), so this hot path is
    NumPy; tests/twins/naive_coupling.py::energy_expected is its plain per-frequency twin."""
    n_a = kstar.shape[1]
    a = np.eye(n_a)[None] - h * ksolve[:, None, :]
    status = np.zeros(kstar.shape[0], np.int64)
    try:
        d = kstar[:, :, None] * np.linalg.solve(a, np.broadcast_to(np.eye(n_a), a.shape))
    except np.linalg.LinAlgError:
        bad = [i for i in range(a.shape[0]) if np.linalg.matrix_rank(a[i]) < n_a]
        status[bad] = 1
        return np.full(kstar.shape[0], np.nan), status
    cross = np.einsum("mij,mji->m", d, xm).real
    quad = np.einsum("mij,mji->m", np.conj(np.swapaxes(d, 1, 2)) @ (p @ d), czz).real
    return c0 + 2.0 * cross + quad, status


# ---- saving and loading (pool workers memory-map the folder) ------------------------------------------
_SAVED = ("omega", "k", "floor_resp", "strip_resp", "rail_resp", "weight", "forces", "c")


#: what an objective folder holds and the layout of its content (change it when that changes)
OBJECTIVE_KIND = "EnergyObjective v3"


#: the kernel arrays an objective folder holds, or takes from the lattice folder it was written against
_KERNELS = ("kernel_ff", "kernel_strip", "kernel_rails")
#: a lattice folder named by an objective folder: relative, at most two levels up, plain names (containment)
_LATTICE_REF = re.compile(r"^(\.\./){0,2}[A-Za-z0-9_.-]+(/[A-Za-z0-9_.-]+)?$")


def save_objective(obj: EnergyObjective, path, *, overwrite: bool = True, lattice_folder=None) -> "Path":
    """Write what :meth:`EnergyObjective.energy` and :meth:`~EnergyObjective.evaluate` need to folder ``path``
    (the package's folder format, :func:`pip_tunnel.store.save_arrays`: npy arrays + JSON header, no pickle,
    atomic). ``overwrite``: replace a folder the package wrote at ``path``; a path holding anything else raises
    :class:`pip_tunnel.store.ForeignFolderError` and is left untouched.

    ``lattice_folder``: the folder (:func:`pip_tunnel.moving_frame.lattice.save_lattice`) whose memory-mapped
    kernels the objective holds. They are then not copied (2.1 GB and 6 s for a seed case, docs/design.md §5):
    the objective's header names that folder (relative to ``path``, at most two levels up) and its header hash,
    and :func:`load_objective` takes the kernels from it, verified, refusing a folder recomputed since. Without
    it the folder is self-contained."""
    from dataclasses import asdict

    from pip_tunnel.store.arrays import save_arrays

    c = obj.case
    sp = c.lattice.spec
    arrays = {name: getattr(c, name) for name in _SAVED}
    arrays["c0"] = obj._c0
    ref = None
    if lattice_folder is None:
        arrays.update({n: getattr(c.lattice, n) for n in _KERNELS})
    else:
        ref = _lattice_reference(c.lattice, Path(lattice_folder), Path(path))
    if obj.excitation == "realisation":
        arrays["s0"] = obj._s0
    if c.pole_terms is not None:
        arrays.update({f"pt_{n}": v for n, v in c.pole_terms.arrays().items()})
    if c.axle_h is not None:
        arrays["axle_h"] = c.axle_h
    poles = list(getattr(c.lattice, "poles", None) or [])
    arrays["poles"] = np.concatenate(poles) if poles else np.zeros(0, complex)   # per column (ground kernels)
    header = {
        "excitation": obj.excitation, "seed": obj.seed, "speed": obj.speed, "reading": obj.reading,
        "grid": [c.grid.n, c.grid.dt, c.grid.speed],
        "strip": [c.strip.radius, list(c.strip.thetas), c.strip.length, c.strip.quadrature],
        "spec": {"floor_points": list(sp.floor_points), "strip": [list(s) for s in sp.strip],
                 "omega_tilde_max": sp.omega_tilde_max, "omega_max": sp.omega_max, "k_struct": sp.k_struct,
                 "separations": list(sp.separations), "offsets": list(sp.offsets), "tol": sp.tol,
                 "k_interp": sp.k_interp},
        "pole_counts": [int(p.size) for p in poles], "model": asdict(obj.model), "meta": {k: v for k, v in c.meta.items() if isinstance(v, (int, float, str))},
        "lattice": ref,
    }
    return save_arrays(path, arrays, header, kind=OBJECTIVE_KIND, overwrite=overwrite)


def _lattice_reference(lattice, folder: Path, path: Path) -> dict:
    """The header entry naming the lattice ``folder`` whose files the objective's kernels are mapped from."""
    from pip_tunnel.moving_frame.lattice import KIND as LATTICE_KIND
    from pip_tunnel.store.arrays import folder_header_sha256

    for n in _KERNELS:
        fn = getattr(getattr(lattice, n), "filename", None)
        if fn is None or Path(fn).resolve() != (folder / f"{n}.npy").resolve():
            raise ValueError(f"save_objective: lattice_folder {folder} is not where the objective's {n} is mapped "
                             "from; pass the folder its lattice was loaded from, or None to copy the kernels")
    rel = os.path.relpath(folder.resolve(), path.resolve()).replace(os.sep, "/")
    if not _LATTICE_REF.match(rel):
        raise ValueError(f"save_objective: lattice_folder must be within two levels above the objective folder "
                         f"(a relative path of plain names), got {rel!r}")
    return {"folder": rel, "header_sha256": folder_header_sha256(folder, LATTICE_KIND)}


def _referenced_kernels(path: Path, ref: dict, mmap: bool) -> dict:
    """The kernels of the lattice folder an objective folder names, verified (:func:`load_objective`)."""
    from pip_tunnel.moving_frame.lattice import KIND as LATTICE_KIND
    from pip_tunnel.store.arrays import HEADER, load_arrays
    from pip_tunnel.store.integrity import DamagedEntry

    rel = ref.get("folder") if isinstance(ref, dict) else None
    if not isinstance(rel, str) or not _LATTICE_REF.match(rel) or not isinstance(ref.get("header_sha256"), str):
        raise DamagedEntry(path / HEADER, f"names its Green's functions folder as {rel!r} (refused)")
    folder = path / rel
    try:
        a, _ = load_arrays(folder, kind=LATTICE_KIND, mmap=mmap, names=_KERNELS,
                           header_sha256_of=ref["header_sha256"])
    except FileNotFoundError:
        raise DamagedEntry(path, f"its Green's functions folder {folder} is gone") from None
    return a


def load_objective(path, *, mmap: bool = True) -> EnergyObjective:
    """An :class:`EnergyObjective` from a folder written by :func:`save_objective` (arrays memory-mapped),
    verified (:func:`pip_tunnel.store.load_arrays`); :class:`pip_tunnel.store.DamagedEntry` if it cannot be
    trusted."""
    from types import SimpleNamespace

    from pip_tunnel.moving_frame.lattice import LatticeSpec
    from pip_tunnel.store.arrays import HEADER, load_arrays
    from pip_tunnel.store.integrity import DamagedEntry

    from dva_coupling.hosts.floor import FloorHostCase

    a, h = load_arrays(path, kind=OBJECTIVE_KIND, mmap=mmap)
    try:  # the header is verified; a KeyError etc. means another content layout under the same kind
        grid = MovingFrameGrid(*h["grid"])
        r, th, length, quad = h["strip"]
        strip = Strip(r, tuple(th), length, quad)
        s = h["spec"]
        spec = LatticeSpec(grid, tuple(s["floor_points"]), tuple(tuple(x) for x in s["strip"]),
                           s["omega_tilde_max"], s["omega_max"], s["k_struct"], tuple(s["separations"]),
                           tuple(s["offsets"]), s["tol"], s["k_interp"])
    except (KeyError, TypeError, ValueError) as exc:
        raise DamagedEntry(Path(path) / HEADER, f"not an EnergyObjective header ({type(exc).__name__}: {exc})") \
            from None
    if h.get("lattice") is not None:
        a = dict(a, **_referenced_kernels(Path(path), h["lattice"], mmap))
    counts = h.get("pole_counts", [])
    bounds = np.cumsum([0] + list(counts))
    poles = [np.asarray(a["poles"][b0:b1]) for b0, b1 in zip(bounds[:-1], bounds[1:])] if "poles" in a else []
    lat = SimpleNamespace(spec=spec, kernel_ff=a["kernel_ff"], kernel_strip=a["kernel_strip"],
                          kernel_rails=a["kernel_rails"], poles=poles)
    terms = (TrainPoleTerms(**{n: np.asarray(a[f"pt_{n}"]) for n in POLE_TERM_ARRAYS})
             if f"pt_{POLE_TERM_ARRAYS[0]}" in a else None)
    case = FloorHostCase(lat, grid, strip, h["excitation"], *(a[name] for name in _SAVED), dict(h["meta"]),
                         pole_terms=terms, axle_h=a.get("axle_h"))
    obj = EnergyObjective.__new__(EnergyObjective)
    obj.model, obj.speed, obj.excitation, obj.seed = None, h["speed"], h["excitation"], h["seed"]
    obj.reading = h.get("reading", "corrected")
    if obj.reading == "lattice_sum":
        raise DamagedEntry(path, "objectives with reading 'lattice_sum' are not saved with their naive kernels")
    obj.case, obj._c, obj._c0 = case, np.asarray(a["c"]), np.asarray(a["c0"])
    obj._s0 = np.asarray(a["s0"]) if "s0" in a else None
    obj._geo, obj._zcache, obj._qcache, obj._pool = OrderedDict(), {}, {}, None
    if obj.excitation == "expected":
        obj._cross_tables()
    obj._init_args = {}
    return obj
