"""The steps of an absorber design for a case, as the main job and the batch studies call them.

A case (:class:`optim.cases.Case`) is turned into its energy objective (:func:`objective_for`: Green's functions
and forces, :class:`dva_coupling.EnergyObjective`, cached on disk under two fingerprints, :func:`lattice_key`
and :func:`objective_key`, and memory-mapped when read), its discrete design space of seed 003 §4.1
(:func:`problem_for`, :class:`optim.design.DesignProblem`) and a GA over it (:func:`run_ga`,
:func:`optim.ga.minimize`, checkpointed every generation). :func:`final_passby` is the final pass-by with and
without a layout (:meth:`~dva_coupling.EnergyObjective.evaluate` and :func:`velocity_levels`, the one-third-octave
velocity levels at the soil receivers, dB re 1e-9 m/s, ISO 1683), kept in the cache's :class:`pip_tunnel.store.Store`
so that a rerun after a crash in the writing, or of a finished job, does not compute it again.
:class:`BackgroundSaves` writes cache folders that the rest of the job does not read (the Green's functions,
kept for other cases) in a thread while the GA runs. :func:`evaluate_point` is
the point evaluator of a batch study (:mod:`optim.studies`, the default ``Hooks.evaluator``). The main job
``tunnelvib run`` (:mod:`optim.cli.run`) writes its files from these steps.
"""
from __future__ import annotations

import math
import threading
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from pip_tunnel.store import fingerprint

from optim.outputs import OutputDirError, Progress, free_bytes

__all__ = ["SEED_TABLE7", "BackgroundSaves", "lattice_key", "objective_key", "objective_for", "problem_for",
           "run_ga", "velocity_levels", "final_passby", "evaluate_point", "strong_coupling_check", "window_figures",
           "check_free_space",
           "floor_options", "realisation_objective"]

#: seed 003 Table 7: y_d [m], l_d [m], f_d [Hz], c_d [N s/m], IL [dB]; 15 absorbers of 800 kg
SEED_TABLE7 = {"H20": (3.55, 7.5, 31.52, 14.09e3, 6.2), "H25": (-2.45, 4.5, 28.83, 27.07e3, 6.6),
               "S20": (1.05, 7.0, 31.17, 20.65e3, 5.3), "S25": (-3.45, 6.0, 31.6, 27.76e3, 5.8)}


def _strip(case):
    from dva_coupling import Strip

    s = case.strip
    return Strip(s.radius, tuple(float(t) for t in s.thetas), s.length, s.quadrature)


def _kernel_grid(design):
    """(max separation, max offset, offset step) [m] of the fixed-frame kernels the design space needs."""
    span = (design.count - 1) * design.spacing_max
    step = design.spacing_step / (2.0 if design.count % 2 == 0 else 1.0)
    return max(span, design.spacing_step), max(0.5 * span, step), step


def lattice_key(case) -> str:
    """Fingerprint of what the Green's functions of ``case`` depend on: model, speed, grid, band, strip,
    candidate floor positions and the kernel grid (not the train, the unevenness, the design or the GA)."""
    sep, off, step = _kernel_grid(case.design)
    return fingerprint("lattice", case.model, case.grid, case.f_max, case.strip, tuple(case.design.positions),
                       case.tol, sep, off, step)


def objective_key(case) -> str:
    """Fingerprint of everything the energy objective of ``case`` depends on (not the design or the GA)."""
    seed = case.profile_seed if case.excitation == "realisation" else None
    return fingerprint("energy-objective", lattice_key(case), case.train, case.excitation, case.track_class, seed)


def _cached(path, load, progress, what):
    """``load(path)`` from the cache, or None (absent, or damaged: one CacheWarning, removed, recomputed)."""
    from pip_tunnel.store import load_cached

    obj = load_cached(path, load, what=f"cached {what}")
    if obj is not None and progress:
        progress(f"{what}: loaded from the cache ({path})")
    return obj


class BackgroundSaves:
    """Cache folders written in one background thread while the job goes on (a context manager).

    Only for folders the rest of the job does not read: the Green's functions of the lattice, kept for other
    cases that share them, are written while the GA runs instead of before it. Leaving the ``with`` block waits
    for the writes and raises the first error of one (a cache folder is never silently missing); a job killed
    meanwhile leaves no folder (the writes are atomic), only what a rerun does not need.

    Parameters
    ----------
    progress : callable(str), optional
        Told when each write is done and how long it took.
    """

    def __init__(self, progress=None):
        self.progress = progress
        self._threads, self._errors = [], []

    def submit(self, what: str, fn, *args) -> None:
        """Run ``fn(*args)`` in a thread (``what``: the progress line's name of the folder)."""
        def run():
            t0 = time.perf_counter()
            try:
                fn(*args)
            except BaseException as exc:  # noqa: BLE001  re-raised in the job's thread by wait()
                self._errors.append(exc)
                return
            if self.progress:
                self.progress(f"{what}: written to the cache in the background ({time.perf_counter() - t0:.0f} s)")

        th = threading.Thread(target=run, name=f"tunnelvib save {what}")
        th.start()
        self._threads.append(th)

    def wait(self) -> None:
        """Wait for every write; raise the first error of one."""
        for th in self._threads:
            th.join()
        self._threads = []
        if self._errors:
            exc, self._errors = self._errors[0], []
            raise exc

    def __enter__(self):
        return self

    def __exit__(self, kind, exc, tb):
        if kind is KeyboardInterrupt:  # the user stops the job: do not make them wait for a cache write
            return False
        self.wait()
        return False


def objective_for(case, *, cache_root=None, progress=None, fresh=False, saves=None):
    """The :class:`~dva_coupling.EnergyObjective` of ``case`` and its cache folder.

    Two cache levels under ``cache_root`` (folders of .npy arrays written atomically, memory-mapped when read):
    ``lattice/<key>`` holds the Green's functions (shared by every case that differs only in train,
    unevenness, excitation, design or GA) and ``objective/<key>`` the objective (adds the forces).
    ``fresh``: load neither level; compute both and replace the cached folders (the CLI's ``--fresh``: a cache
    that is damaged in a way its checks cannot see is never read). ``saves``: accepted for the callers of a
    :class:`BackgroundSaves`; nothing is left to it any more (the lattice folder is written as soon as it is
    computed, before the forces, so that its memory is freed: docs/design.md §5).

    The objective is returned memory-mapped from its folder, also when just computed, and the computed arrays
    are dropped: the job holds only what it touches, and the last bits of the energies do not depend on whether
    the run was resumed (they depend on the arrays' memory through the BLAS kernels). Memory: the computed
    Green's functions (2.7 GB for a seed case, most of it the kernels that only the objective's folder needs
    again) are written, mapped back and freed before the forces and the anti-diagonal sums; the pages of the
    mapped arrays are given back once read (:func:`dva_coupling.objective_tables.release_pages`).
    """
    from dva_coupling.hosts.floor import floor_host_lattice
    from dva_coupling.objective import EnergyObjective, load_objective
    from dva_coupling.objective_tables import ReleasingPages, release_pages
    from pip_tunnel.heap import release_heap
    from pip_tunnel.moving_frame.lattice import load_lattice, save_lattice

    root = None if cache_root is None else Path(cache_root)
    path = None if root is None else root / "objective" / objective_key(case)
    what = "energy objective (Green's functions and forces)"
    obj = None if fresh else _cached(path, load_objective, progress, what)
    if obj is not None:
        return obj, path
    lpath = None if root is None else root / "lattice" / lattice_key(case)
    lat = None if fresh else _cached(lpath, load_lattice, progress, "Green's functions")
    t0 = time.perf_counter()
    options = floor_options(case)
    names = ("struct", "strip", "kernel_ff", "kernel_strip", "kernel_rails")
    if lat is None and lpath is not None:
        computed = floor_host_lattice(case.model, case.grid, options, progress=progress,
                                      before=lambda nbytes: check_free_space(root, nbytes))
        t1 = time.perf_counter()
        save_lattice(computed, lpath)
        # the folder just written, mapped: its files hold the computed arrays byte for byte (one <name>.npy per
        # array, pip_tunnel.store.arrays); a later job verifies them when it loads the folder
        lat = replace(computed, **{n: np.load(lpath / f"{n}.npy", mmap_mode="r") for n in names})
        computed = None
        release_heap()
        if progress:
            progress(f"Green's functions written to the cache and memory-mapped ({time.perf_counter() - t1:.0f} s)")
    obj = EnergyObjective(case.model, case.speed, grid=case.grid, seed=case.profile_seed,
                          excitation=case.excitation, options=options, lattice=lat, progress=progress)
    if progress:
        progress(f"Green's functions and forces: {time.perf_counter() - t0:.0f} s")
    if path is None:
        return obj, path
    t0 = time.perf_counter()
    # the objective's folder names the lattice folder for the kernels instead of copying them (2.1 GB and ~6 s
    # for a seed case); the pages of the lattice's mapped arrays that the forces and tables read are given back
    with ReleasingPages([getattr(lat, n) for n in names]):
        obj.save(path, lattice_folder=lpath)
    obj = lat = None  # the computed objective is freed before the saved one is mapped (else both live)
    release_heap()
    obj = load_objective(path)
    # the strip field per bin was copied into the objective's own layout when mapped: its pages are given back
    release_pages(obj.case.strip_resp)
    if progress:
        progress(f"energy objective written to the cache and memory-mapped ({time.perf_counter() - t0:.0f} s)")
    return obj, path


#: a case's cache over its Green's functions alone: the objective (forces, responses per bin), the GA checkpoint and
#: the results add 22 % (H25: 3.24 GB in all, 2.66 GB of Green's functions) to 40 % (S25: 4.34 and 3.09 GB), measured
CACHE_PER_LATTICE_BYTE = 1.5


def check_free_space(root, lattice_bytes: int) -> None:
    """Raise :class:`~optim.outputs.OutputDirError` before any work if the disk under the cache folder ``root``
    cannot hold a case's cache: its Green's functions, ``lattice_bytes`` [B], and the rest
    (:data:`CACHE_PER_LATTICE_BYTE`). A full disk found only when the Green's functions are written would throw
    away a minute or more of computing."""
    free = free_bytes(root)
    need = CACHE_PER_LATTICE_BYTE * lattice_bytes
    if free < need:
        raise OutputDirError(f"the cache {root} needs about {need / 1e9:.1f} GB for this case (its Green's functions "
                             f"{lattice_bytes / 1e9:.1f} GB, then the objective and results), and the disk has "
                             f"{free / 1e9:.1f} GB free: free some space or choose another output or cache folder")


def problem_for(case, objective):
    """The :class:`~optim.design.DesignProblem` of ``case``: its design space, the absorber frequencies on the
    grid's fixed-frame frequencies inside [f_min, f_max] (seed §5.4, item 6)."""
    from optim.design import DesignProblem

    d = case.design
    f = objective.frequency
    band = f[(f >= d.f_min - 1e-9) & (f <= d.f_max + 1e-9)]
    if band.size == 0:
        raise ValueError(f"design frequency band [{d.f_min}, {d.f_max}] Hz holds no grid frequency")
    return DesignProblem(tuple(d.positions), tuple(d.spacings), tuple(band), tuple(d.dampings), mass=d.mass,
                         count=d.count, rows=d.rows, mass_budget=d.mass_budget)


def run_ga(case, problem, objective, *, path=None, workers=0, checkpoint=None, fresh=False, progress=None):
    """GA over ``problem`` (seed §5.4 settings from ``case.ga``); returns the GAResult."""
    from optim.design import ObjectiveFunction
    from optim.ga import minimize

    g = case.ga
    fn = ObjectiveFunction(problem, objective=objective) if workers == 0 else ObjectiveFunction(problem, path=path)
    # serial too through a runner, i.e. with one BLAS thread (optim.runners.one_thread): the same energies to the
    # last bit as the pool's workers, and robust on a busy machine; the cores are used by the geometry tables'
    # frequency blocks instead (objective_tables.map_frequency_blocks). H25 GA on a warm objective: 16 s on an idle
    # machine (26.4 s with the cross sums alone in blocks, 43.8 s with OpenBLAS's two threads, which stall on the
    # small products as soon as another process takes a core: 89.7 s beside one busy process)
    from optim.runners import ProcessRunner, SerialRunner

    runner = ProcessRunner(workers=workers) if workers else SerialRunner()
    t0 = time.perf_counter()
    e0 = objective.energy()

    def report(gen, x, f):
        if progress is None:
            return
        el = time.perf_counter() - t0
        # mean time per generation so far: early generations meet new geometries (their tables are built then
        # cached), so the estimate errs long and shortens as the GA converges
        eta = f"{el / gen * (g.generations - gen):.0f} s" if gen else "after generation 1"
        il = 10 * math.log10(e0 / f) if np.isfinite(f) and f > 0 else float("nan")
        progress(f"GA generation {gen}/{g.generations}: best IL {il:.2f} dB, {el:.0f} s, ETA {eta}")

    if fresh and checkpoint is not None and Path(checkpoint).exists():
        Path(checkpoint).unlink()
    return minimize(fn, problem.bounds, seed=g.seed, population=g.population, generations=g.generations,
                    crossover_rate=g.crossover_fraction, mutation_rate=g.mutation_rate, elitism=g.elite,
                    tournament=g.tournament, runner=runner, progress=report, checkpoint=checkpoint,
                    resume=checkpoint is not None, integer_mask=problem.integer_mask)


def velocity_levels(objective, layout):
    """One-third-octave levels of the radial soil velocity on the strip without and with ``layout``.

    Parameters
    ----------
    objective : dva_coupling.EnergyObjective
    layout : tuple of dva_coupling.AbsorberRow

    Returns
    -------
    bands : train.bands.Bands
        The bands from max(1 Hz, the first frequency) to the last one.
    without, with_ : ndarray, shape (n_receivers, n_bands)
        Velocity levels [dB re 1e-9 m/s] at the strip's receivers.
    """
    from dva_coupling.energy import velocity_band_levels

    return velocity_band_levels(objective.frequency, *objective.velocity_mean_square(layout))


#: the arrays of :class:`dva_coupling.energy.EnergyResult` kept by :func:`final_passby` (``t`` and the powers only
#: for a realisation)
_PASSBY_FIELDS = ("frequency", "esd", "esd_with", "theta", "e_theta", "e_theta_with", "band_energy",
                  "band_energy_with")


def final_passby(objective, layout, *, store=None, key=None, progress=None):
    """The final pass-by with and without ``layout``: :meth:`~dva_coupling.EnergyObjective.evaluate` and
    :func:`velocity_levels`.

    Parameters
    ----------
    objective : dva_coupling.EnergyObjective
    layout : tuple of dva_coupling.AbsorberRow
    store : pip_tunnel.store.Store, optional
        Where the result is kept under ``key`` (verified; a rerun loads it, bit for bit, instead of computing
        it again). None: computed every time.
    key : str, optional
        Fingerprint of the objective (e.g. :func:`objective_key`); the layout is added to it here.
    progress : callable(str), optional

    Returns
    -------
    ev : dva_coupling.energy.EnergyResult
    bands : train.bands.Bands
    without, with_ : ndarray, shape (n_receivers, n_bands)
        Velocity levels [dB re 1e-9 m/s] (:func:`velocity_levels`).
    """
    from dva_coupling.energy import EnergyResult
    from train.bands import third_octave_bands

    entry = None if store is None else fingerprint("final-passby", key, tuple(layout))
    a = None if store is None else store.load(entry, "final_passby")
    if a is not None:
        if progress:
            progress("final pass-by: loaded from the cache")
        f = a["frequency"]
        bands = third_octave_bands(max(1.0, f[0]), f[-1])  # as EnergyObjective.evaluate and velocity_levels
        realisation = objective.excitation == "realisation"
        ev = EnergyResult(**{n: a[n] for n in _PASSBY_FIELDS}, energy=float(a["energy"]),
                          energy_with=float(a["energy_with"]), bands=bands,
                          t=a["t"] if realisation else None, power=a["power"] if realisation else None,
                          power_with=a["power_with"] if realisation else None,
                          excitation=objective.excitation)
        return ev, bands, a["levels"], a["levels_with"]
    ev = objective.evaluate(layout)
    bands, lv0, lv1 = velocity_levels(objective, layout)
    if store is not None:
        a = {n: getattr(ev, n) for n in _PASSBY_FIELDS}
        a.update(energy=np.float64(ev.energy), energy_with=np.float64(ev.energy_with), levels=lv0, levels_with=lv1)
        if ev.t is not None:
            a.update(t=ev.t, power=ev.power, power_with=ev.power_with)
        store.save(entry, "final_passby", a)
    return ev, bands, lv0, lv1


def window_figures(objective) -> dict | None:
    """The moving-frame window of ``objective``'s case: ``{"length_m": L [m], "rail_receptance_at_half_window":
    |H_r(L/2)|/|H_r(0)| [-], "one_train": bool}`` (:func:`train.forces.axle_rail_receptance`: for one train, the
    default, what is left on the grid once the rails' near-real poles are integrated exactly; for the periodic
    pass-by, its images), or None for an objective saved without them."""
    meta = objective.case.meta
    if "rail_wrap" not in meta:
        return None
    return {"length_m": 2.0 * float(meta["half_window_m"]), "rail_receptance_at_half_window": float(meta["rail_wrap"]),
            "one_train": bool(meta.get("one_train", False))}


def evaluate_point(case, kind, layout, out_dir, *, cache_root=None, seed=None, log=None) -> dict:
    """One point of a batch study: the IL of a fixed layout (``kind="layout"``) or a GA design (``"design"``).

    ``layout``: dict of y_d, l_d, f_d, c_d, m_d, count (kind "layout"); ``seed`` overrides the profile and GA
    seeds. Returns scalars with units in their names.
    """
    from dva_coupling import Absorber, AbsorberRow

    t0 = time.perf_counter()
    case = _point_case(case, kind, layout, seed)
    progress = None if log is None else Progress(log)
    obj, path = objective_for(case, cache_root=cache_root, progress=progress)   # window-free: nothing to warn
    e0 = obj.energy()
    if kind == "layout":
        lay = (AbsorberRow(Absorber(layout["m_d"], layout["f_d"], layout["c_d"]), layout["y_d"], layout["l_d"],
                           int(layout["count"])),)
        e1 = obj.energy(lay)
        out = {"insertion_loss_dB": 10 * math.log10(e0 / e1), "energy_without_J": e0, "energy_with_J": e1}
    elif kind == "design":
        problem = problem_for(case, obj)
        ck = None if out_dir is None else Path(out_dir) / "ga_checkpoint.npz"
        res = run_ga(case, problem, obj, path=path, checkpoint=ck)
        v = problem.values(res.x)[0]
        out = {"insertion_loss_dB": 10 * math.log10(e0 / res.f), "energy_without_J": e0, "energy_with_J": res.f,
               "y_d_m": v["y_d"], "l_d_m": v["l_d"], "f_d_Hz": v["f_d"], "c_d_Ns_per_m": v["c_d"], "m_d_kg": v["m_d"]}
    else:
        raise ValueError(f"evaluate_point kind must be 'layout' or 'design', got {kind!r}")
    w = window_figures(obj)
    if w is not None:
        out["window_length_m"] = w["length_m"]
        out["rail_receptance_at_half_window"] = w["rail_receptance_at_half_window"]
    out["seconds"] = time.perf_counter() - t0
    # what the point freed goes back to the system, not to this process's heap: a study's worker starts its next
    # point from it (1.44 GB still resident after an H25 design point, 0.12 GB after the trim, measured; the
    # soft-soil points that follow in the seed-cases study peaked 0.2-0.3 GB higher than alone)
    obj = problem = res = None
    from pip_tunnel.heap import release_heap

    release_heap()
    return out


def _point_case(case, kind, layout, seed):
    """The case a study point evaluates: ``seed`` as its profile and GA seeds; for a fixed layout, the layout's
    floor position as the only candidate (its Green's functions are those of its own row only)."""
    if seed is not None:
        case = case.with_(profile_seed=int(seed), ga=replace(case.ga, seed=int(seed)))
    if kind == "layout":
        case = case.with_(design=replace(case.design, positions=(float(layout["y_d"]),)))
    return case


_LATTICE_BYTES = {}  # lattice_key -> lattice_nbytes: a study's points share their Green's functions


def _cache_needs(case, kind, layout, *, cache_root, seed=None) -> dict:
    """What a study point would add to the cache ``cache_root`` [B], per cache folder it would write and that is
    not there yet: ``{folder: bytes}``, its Green's functions (``lattice_nbytes``, from their spec: about a second
    of model evaluations per new set) and its objective with the GA's files ((:data:`CACHE_PER_LATTICE_BYTE` − 1)
    times that). The study runner sums it over the points to do, each folder once, and checks the disk before
    the first point (:func:`optim.studies.run.run_study`); each point checks again for itself
    (:func:`check_free_space`)."""
    from dva_coupling.hosts.floor import floor_host_lattice_nbytes

    case = _point_case(case, kind, layout, seed)
    root, key = Path(cache_root), lattice_key(case)
    lpath, opath = root / "lattice" / key, root / "objective" / objective_key(case)
    if opath.is_dir() and lpath.is_dir():  # (an objective whose lattice a cache limit evicted is built again)
        return {}
    if key not in _LATTICE_BYTES:
        _LATTICE_BYTES[key] = floor_host_lattice_nbytes(case.model, case.grid, floor_options(case))
    n = _LATTICE_BYTES[key]
    need = {} if lpath.is_dir() else {str(lpath): float(n)}
    if not opath.is_dir():
        need[str(opath)] = (CACHE_PER_LATTICE_BYTE - 1.0) * n
    return need


#: the study runner's disk check before the first point (optim.studies.run)
evaluate_point.cache_needs = _cache_needs


def strong_coupling_check(case, objective, layout, n, *, cache_root=None, store=None, key=None, progress=None):
    """The insertion loss of ``layout`` under weak and strong coupling over ``n`` rail-profile realisations
    (:func:`dva_coupling.strong.strong_insertion_loss`): what the main job reports beside the IL the GA
    optimised (weak coupling, issue 20 item 4).

    The profile seeds are p, ..., p + n − 1, p = ``case.profile_seed``: with the excitation "realisation" the
    first is the profile the GA optimised on, whose strong IL is then computed exactly. The realisations need
    the Green's functions in this process: taken from ``objective`` if it was built here, else loaded from
    ``cache_root/lattice/<lattice_key(case)>`` (computed again, with a progress line, if the cache has lost
    them) with the floor-host options of :func:`objective_for`.

    Parameters
    ----------
    case : optim.cases.Case
    objective : dva_coupling.EnergyObjective
        The job's objective (expected or realisation; loaded from the cache or built in this process).
    layout : tuple of dva_coupling.AbsorberRow
    n : int
        Realisations, 0 to :data:`dva_coupling.strong.MAX_SEEDS`; 0: nothing computed, None returned.
    cache_root : path-like, optional
        The job's cache root (where :func:`objective_for` keeps the Green's functions).
    store : pip_tunnel.store.Store, optional
        Where the result is kept (a rerun loads it instead of solving again); None: computed every time.
    key : str, optional
        Fingerprint of the objective (e.g. :func:`objective_key`); layout, seeds and tolerance are added here.
    progress : callable(str), optional
        A line per realisation with its ILs, time and the ETA of the rest.

    Returns
    -------
    dva_coupling.strong.StrongInsertionLoss or None
    """
    from pip_tunnel import checks as chk

    from dva_coupling.strong import MAX_SEEDS, StrongInsertionLoss, strong_insertion_loss

    n = chk.integer("strong realisations", n, 0, MAX_SEEDS)
    if n == 0:
        return None
    seeds = tuple(range(case.profile_seed, case.profile_seed + n))
    # GMRES to 1e-4 of the weak forces: the strong IL is then within 2e-4 dB of the 1e-6 solve (86 against 104
    # products, 6.2 against 7.9 s per realisation, H25 full grid, measured), far below the realisations' SE
    tol = 1e-4
    entry = None if store is None else fingerprint("strong-insertion-loss", key, tuple(layout), seeds, tol)
    a = None if store is None else store.load(entry, "strong_il")
    if a is not None:
        if progress:
            progress(f"strong coupling ({n} realisations): loaded from the cache")
        return StrongInsertionLoss(tuple(int(s) for s in a["seeds"]), a["energy_J"], a["energy_weak_J"],
                                   a["energy_strong_J"], a["iterations"], a["force_change"], float(a["tol"]))
    base = objective
    if getattr(objective, "model", None) is None or not hasattr(objective.case.lattice, "struct"):
        base = realisation_objective(case, objective, seeds[0], cache_root=cache_root, progress=progress)
    from dva_coupling.objective_tables import ReleasingPages

    # the realisations read the memory-mapped Green's functions again and again: their pages are given back as
    # they go (clean pages of the page cache, read again when needed), so the check adds little resident memory
    with ReleasingPages(_mapped_tables(base)):
        res = strong_insertion_loss(base, layout, seeds, tol=tol, progress=progress)
    if store is not None:
        store.save(entry, "strong_il", {"seeds": np.asarray(seeds, np.int64), "energy_J": res.energy_J,
                                        "energy_weak_J": res.energy_weak_J, "energy_strong_J": res.energy_strong_J,
                                        "iterations": np.asarray(res.iterations, np.int64),
                                        "force_change": res.force_change, "tol": np.float64(tol)})
    return res


def floor_options(case):
    """The :class:`~dva_coupling.hosts.floor.FloorHostOptions` of ``case`` (strip, candidate positions, band,
    kernel grids, FRA class, train): what :func:`objective_for` builds its objective with."""
    from dva_coupling.hosts.floor import FloorHostOptions

    sep, off, step = _kernel_grid(case.design)
    return FloorHostOptions(strip=_strip(case), floor_points=case.design.positions, f_max=case.f_max, tol=case.tol,
                            max_separation=sep, offset_step=step, max_offset=off, track_class=case.track_class,
                            train=case.train)


def realisation_objective(case, objective, seed: int, *, cache_root=None, progress=None):
    """The objective of ``case`` for one rail-profile realisation (profile ``seed``), reusing the Green's
    functions: those of ``objective`` if it was built in this process, else the lattice in
    ``cache_root/lattice/<lattice_key(case)>`` (computed again, with a progress line, if the cache lost it)."""
    from dva_coupling.objective import EnergyObjective
    from pip_tunnel.moving_frame.lattice import load_lattice

    if getattr(objective, "model", None) is not None and hasattr(objective.case.lattice, "struct"):
        return objective.with_excitation("realisation", seed=seed)
    lpath = None if cache_root is None else Path(cache_root) / "lattice" / lattice_key(case)
    lat = None if lpath is None else _cached(lpath, load_lattice, progress, "Green's functions")
    if lat is None and progress:
        progress("the Green's functions are not in the cache; computing them again")
    from dva_coupling.hosts.floor import adopt_axle_receptance
    from dva_coupling.objective_tables import release_pages
    from train import Train

    if lat is not None:   # the rails' receptance the objective's forces used: not computed again, the same bits
        train = case.train or Train.preset("seed003")
        adopt_axle_receptance(lat, case.model.track, case.grid, train.axle_positions, objective.case)

    out = EnergyObjective(case.model, case.speed, grid=case.grid, seed=seed, excitation="realisation",
                          options=floor_options(case), lattice=lat, progress=progress if lat is None else None)
    for a in _mapped_tables(out):  # read once for the forces and sums: their pages are given back
        release_pages(a)
    return out


def _mapped_tables(objective) -> list:
    """The memory-mapped arrays of ``objective``'s Green's functions (those of a lattice loaded from the cache)."""
    lat = objective.case.lattice
    names = ("struct", "strip", "kernel_ff", "kernel_strip", "kernel_rails")
    return [a for a in (getattr(lat, n, None) for n in names) if getattr(a, "_mmap", None) is not None]
