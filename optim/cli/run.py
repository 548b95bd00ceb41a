"""Job ``tunnelvib run [CASE]``, the main job: design absorber rows for a case end to end.

Green's functions and forces (:func:`optim.workflow.objective_for`: :class:`dva_coupling.EnergyObjective`, cached
on disk and memory-mapped), the GA over the discrete design space of seed 003 §4.1
(:func:`optim.workflow.problem_for`, :func:`optim.workflow.run_ga`, checkpointed every generation), and the final
pass-by with and without the optimum (:func:`optim.workflow.final_passby`): seed Figs. 11-14 (Fig. 11, P(t), only
for a realisation: it is a property of one rail profile, not of the expected energy), the one-third-octave velocity
levels at the soil receivers (dB re 1e-9 m/s, ISO 1683), the GA convergence, the resolved case file, a
self-describing results file, ``summary.json`` and the Table 7 row of the case. A killed or interrupted run resumes
from its cache (objective, GA checkpoint, final pass-by) when the same command is run again; the Green's functions
are written to the cache for other cases while the GA runs.

Numerics are imported inside the functions (the CLI imports this module to build its parser).
"""
from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from typing import TextIO

from optim.cli.argtypes import nonnegative_int
from optim.cli.kernels import RUN_KERNELS
from optim.cli.registry import Job
from optim.outputs import JobResult, Progress, prepare_out_dir, save_figure, save_npz, write_text

__all__ = ["DesignConfig", "design_job", "default_strong_realisations"]

# ---- strong-coupling check (issue 20 item 4): default realisations, chosen by cost (docs/design.md §5) ----
#: realisations of the check on a quick grid (N ≤ QUICK_GRID_N) and on a full one: one strong solve is ~100-170
#: GMRES products, ~1.2 s on the quick H25 grid and ~15-25 s on the full one on 2 idle cores (~35-85 s with the
#: cores shared by 5-10 processes); 2 is the fewest that give a standard error
STRONG_REALISATIONS_QUICK, STRONG_REALISATIONS_FULL, QUICK_GRID_N = 8, 2, 1024


def default_strong_realisations(case) -> int:
    """The default number of profile realisations of the strong-coupling check for ``case``'s grid."""
    return STRONG_REALISATIONS_QUICK if case.grid_n <= QUICK_GRID_N else STRONG_REALISATIONS_FULL


def _realisations(text: str) -> int:
    """argparse ``type=`` of ``--strong-realisations``: an integer in [0, 64]."""
    import argparse

    try:
        v = int(text)
    except (TypeError, ValueError):
        v = -1
    if not 0 <= v <= 64:
        raise argparse.ArgumentTypeError(f"must be an integer in [0, 64] (0 skips the check), got {text!r}")
    return v
# ---- end strong-coupling check ----


@dataclass(frozen=True)
class DesignConfig:
    """The main job: a case (values) and how to run its GA.

    Parameters
    ----------
    case : optim.cases.Case
    workers : int
        0: serial; ≥ 1: a local process pool of that many workers for the GA populations (each worker
        memory-maps the saved objective; the designs are identical to a serial run).
    strong_realisations : int or None
        Profile realisations of the strong-coupling check of the optimum (0: none; at most 64; None: the
        default of the case's grid, :func:`default_strong_realisations`).
    objective : {"strip", "surface"} or None
        What the GA minimises: the seed's energy through the strip, or the expected mean-square vertical velocity
        at the ground receivers (:mod:`optim.surface`; needs the case's [ground]). None: "surface" where the
        case has a ground, else "strip".
    """

    case: object
    workers: int = 0
    strong_realisations: int | None = None
    objective: str | None = None

    def __post_init__(self):
        from pip_tunnel import checks as chk

        from optim.cases import Case

        if not isinstance(self.case, Case):
            raise ValueError(f"DesignConfig.case must be an optim.cases.Case, got {type(self.case).__name__}")
        chk.set_fields(self, workers=chk.integer("DesignConfig.workers", self.workers, 0, 64))
        if self.strong_realisations is not None:
            chk.set_fields(self, strong_realisations=chk.integer("DesignConfig.strong_realisations",
                                                                 self.strong_realisations, 0, 64))
        if self.objective is not None:
            chk.one_of("DesignConfig.objective", self.objective, ("strip", "surface"))
            if self.objective == "surface" and self.case.ground is None:
                raise ValueError(f"DesignConfig.objective = 'surface' needs a case with [ground]; case "
                                 f"{self.case.name!r} has none")

    @property
    def objective_kind(self) -> str:
        """The objective the GA minimises (``objective``, or its default for the case)."""
        return self.objective or ("surface" if self.case.ground is not None else "strip")


def design_job(cfg: DesignConfig, out_dir, *, fresh: bool = False, log: TextIO | None = None) -> JobResult:
    """Run the main job of ``cfg`` into ``out_dir`` (module docstring). The moving-frame window's figure is
    reported in the summary (``moving_frame_window``); the pass-by is that of one train (window-free:
    ``FloorHostOptions.window_free``), so nothing warns about the window."""
    return _design_job(cfg, out_dir, fresh=fresh, log=log)


def _design_job(cfg: DesignConfig, out_dir, *, fresh: bool, log: TextIO | None) -> JobResult:
    import numpy as np

    from dva_coupling.plots import energy_figures, plot_velocity_levels
    from pip_tunnel.store import Store, fingerprint, package_version

    from optim.cases import case_to_toml
    from optim.workflow import (SEED_TABLE7, BackgroundSaves, final_passby, objective_for, objective_key, problem_for,
                                run_ga)

    case = cfg.case
    out = prepare_out_dir(out_dir)
    progress = Progress(log)
    cache = out / "cache"
    t_all = time.perf_counter()
    files = [write_text(out / "case.toml", case_to_toml(case))]
    progress(f"case {case.name}: v = {case.speed:g} m/s, grid N = {case.grid_n}, dt = {case.grid_dt:.5g} s, "
             f"{case.f_max:g} Hz, excitation {case.excitation}; GA {case.ga.population} x {case.ga.generations}")
    # the Green's functions are written to the cache (for other cases) while the GA runs, not before it
    with BackgroundSaves(progress) as saves:
        with progress.stage("Green's functions and forces"):
            obj, path = objective_for(case, cache_root=cache, progress=progress, fresh=fresh, saves=saves)
        problem = problem_for(case, obj)
        progress(f"design space: {problem.size:.3g} designs ({problem.rows} row(s) of {problem.count})")
        key = objective_key(case)
        ckpt = cache / "ga" / f"{key[:16]}_{fingerprint(case.design, case.ga)[:16]}.npz"
        res = run_ga(case, problem, obj, path=path, workers=cfg.workers, checkpoint=ckpt, fresh=fresh,
                     progress=progress)
        layout = problem.layout(res.x)
        ground = None
        if case.ground is not None:  # the surface (optim.surface): its objective, maybe its GA, both ILs
            from optim.surface import ground_design

            with progress.stage(f"the ground surface (GA objective: {cfg.objective_kind})"):
                ground = ground_design(case, obj, problem, res, kind=cfg.objective_kind, cache=cache, key=key,
                                       checkpoint=ckpt.with_name(ckpt.stem + "_surface.npz"), fresh=fresh,
                                       workers=cfg.workers, progress=progress)
            res, layout = ground.result, ground.layout
        with progress.stage("final pass-by with and without the optimum"):
            store = Store(cache / "passby")
            if fresh:
                store.clear()
            ev, bands, lv0, lv1 = final_passby(obj, layout, store=store, key=key, progress=progress)
    # ---- strong-coupling check of the optimum (issue 20 item 4; after the background saves: it reads the
    # Green's functions from the cache) ----
    n_strong = default_strong_realisations(case) if cfg.strong_realisations is None else cfg.strong_realisations
    strong, strong_error = None, None
    if n_strong:
        from optim.workflow import strong_coupling_check

        obj.release_tables()  # the GA's geometry tables (up to 1 GB) are not needed by the check

        with progress.stage(f"strong coupling of the optimum over {n_strong} profile realisations"):
            try:
                strong = strong_coupling_check(case, obj, layout, n_strong, cache_root=cache, store=store, key=key,
                                               progress=progress)
            except ValueError as exc:  # e.g. GMRES not converged: the design and the weak IL stand, say so
                strong_error = str(exc)
                progress(f"strong coupling: not computed ({exc})")
    # ---- end strong-coupling check ----
    design = problem.values(res.x)
    e0, e1 = ev.energy, ev.energy_with
    il = 10 * math.log10(e0 / e1)
    seed_row = SEED_TABLE7.get(case.name)
    seed_eval = None
    if seed_row is not None and len(design) == 1:
        from dva_coupling import Absorber, AbsorberRow

        try:
            lay7 = (AbsorberRow(Absorber(800.0, seed_row[2], seed_row[3]), seed_row[0], seed_row[1], 15),)
            seed_eval = obj.insertion_loss(lay7)
        except ValueError:
            seed_eval = None  # the seed's position is not among this case's candidate positions
    prov = {"package_version": package_version(), "ga_seed": case.ga.seed, "profile_seed": case.profile_seed,
            "excitation": case.excitation, "inputs_hash": fingerprint(case)}
    summary = {"case": case.name, "insertion_loss_dB": il,
               "design": [{"y_d": d["y_d"], "l_d": d["l_d"], "f_d": d["f_d"], "c_d": d["c_d"], "m_d": d["m_d"],
                           "count": d["count"]} for d in design],
               "energy_J": {"without": e0, "with": e1}, "provenance": prov,
               "seed_table7": None if seed_row is None else {
                   "y_d": seed_row[0], "l_d": seed_row[1], "f_d": seed_row[2], "c_d": seed_row[3],
                   "insertion_loss_dB": seed_row[4], "insertion_loss_on_this_model_dB": seed_eval},
               "ga": {"evaluations": int(res.n_evaluations), "generations": int(res.history.shape[0] - 1)},
               "moving_frame_window": _window_summary(obj),
               "seconds": time.perf_counter() - t_all}
    # ---- strong-coupling check: summary.json ----
    summary.update(_strong_summary(case, il, n_strong, strong, strong_error))
    # ---- end strong-coupling check ----
    if ground is not None:
        summary.update({k: v for k, v in ground.summary.items() if v is not None})
    if len(design) == 1:
        summary["design"] = summary["design"][0]
    files.append(write_text(out / "summary.json", json.dumps(summary, indent=2, default=float)))
    d0 = design[0]
    files.append(write_text(out / "table7_row.csv",
                            "case,y_d_m,l_d_m,f_d_Hz,c_d_kNs_per_m,IL_dB\n"
                            f"{case.name},{d0['y_d']:.2f},{d0['l_d']:.1f},{d0['f_d']:.2f},{d0['c_d'] / 1e3:.2f},"
                            f"{il:.2f}\n"))
    arrays = {"frequency_Hz": ev.frequency, "esd_J_per_Hz": ev.esd, "esd_with_J_per_Hz": ev.esd_with,
              "theta_rad": ev.theta, "e_theta_J_per_rad": ev.e_theta, "e_theta_with_J_per_rad": ev.e_theta_with,
              "band_centre_Hz": bands.centres, "band_energy_J": ev.band_energy,
              "band_energy_with_J": ev.band_energy_with,
              "velocity_level_dB_re_1e-9": lv0, "velocity_level_with_dB_re_1e-9": lv1,
              "ga_best_J": res.history[:, 0], "ga_mean_J": res.history[:, 1], "design_index": res.x}
    if ev.t is not None:
        arrays.update(t_s=ev.t, power_W=ev.power, power_with_W=ev.power_with)
    # ---- strong-coupling check: the per-realisation table in results.npz and strong_coupling.csv ----
    if strong is not None:
        arrays.update({f"strong_{k}": v for k, v in strong.table().items()})
        files.append(write_text(out / "strong_coupling.csv", _strong_csv(strong)))
    else:  # a rerun without the check leaves no table of an earlier run in the folder
        (out / "strong_coupling.csv").unlink(missing_ok=True)
    # ---- end strong-coupling check ----
    if ground is not None:
        arrays.update(ground.arrays)
    meta = {"units": "suffixes of the array names; energies through the strip of length Δx at x_e = 0",
            "provenance": prov, "case": case.name}
    files.append(save_npz(out / "results.npz", {**arrays, "_meta": np.array(json.dumps(meta, default=float))}))
    for name, fig in energy_figures(ev, case.name).items():
        files.append(save_figure(fig, out / f"{name}.png"))
    labels = [f"θ = {math.degrees(t):.0f}°" for t in ev.theta]
    pick = sorted({0, len(labels) // 2, len(labels) - 1})
    files.append(save_figure(plot_velocity_levels(bands, lv0[pick], lv1[pick], [labels[i] for i in pick],
                                                  f"{case.name}: radial soil velocity at r = {case.strip.radius:g} m"),
                             out / "velocity_levels.png"))
    files.append(save_figure(_ga_figure(res, ev.energy if ground is None else ground.e0, case.name),
                             out / "ga_convergence.png"))
    if ground is not None:
        from optim.surface import assessment_files, surface_figure

        files.append(save_figure(surface_figure(ground.arrays, f"{case.name}: vertical velocity at the ground "
                                                f"surface, with and without the design"), out / "surface_levels.png"))
        if case.assessment is not None:
            from optim.workflow import realisation_objective

            with progress.stage("assessment at the [assessment] receivers"):
                real = realisation_objective(case, obj, case.profile_seed, cache_root=cache, progress=progress)
                files += assessment_files(case, real, ground.ground, layout, out, source=case.name,
                                          progress=progress)
    text = _summary_text(summary, files)
    files.append(write_text(out / "summary.txt", text))
    return JobResult(out, files, arrays, text, extra={"summary": summary})


def _window_summary(obj) -> dict | None:
    """The window figures of :func:`optim.workflow.window_figures` with the tolerance the rails' receptance is
    compared with, or None."""
    from pip_tunnel.config import WRAP_TOL

    from optim.workflow import window_figures

    w = window_figures(obj)
    return None if w is None else dict(w, tolerance=WRAP_TOL)


def _window_line(w) -> list:
    """The summary's line on the window when the rails' response has not decayed within it."""
    if not w or w["rail_receptance_at_half_window"] <= w["tolerance"]:
        return []
    if w.get("one_train"):
        return [f"  moving-frame window L = {w['length_m']:.0f} m: the pass-by of one train (the grid's periodic "
                "images of the tunnel's guided wave removed); what the rails' poles leave on the grid at L/2 is "
                f"{w['rail_receptance_at_half_window']:.2f} of the receptance's peak, near the wave's cut-on: E, E' "
                "and the IL change by hundredths of a dB when the grid's N doubles (docs/theory.md, convergence "
                "with the moving-frame window)"]
    return [f"  moving-frame window L = {w['length_m']:.0f} m: the rails' receptance at L/2 is "
            f"{w['rail_receptance_at_half_window']:.2f} of its peak (guided waves of the tunnel that decay more "
            "slowly than the window, periodic pass-by): E and E' move by a few tenths of a dB when the grid's N "
            "doubles, the IL by less than 0.1 dB (docs/theory.md, convergence with the moving-frame window)"]


def _ga_figure(res, e0, name):
    """The GA convergence: IL of the best and of the mean of each generation (``ga_convergence.png``)."""
    import numpy as np
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.0, 3.6), layout="constrained")
    ax = fig.add_subplot()
    g = np.arange(res.history.shape[0])
    ax.plot(g, 10 * np.log10(e0 / res.history[:, 0]), label="best of the generation")
    ax.plot(g, 10 * np.log10(e0 / res.history[:, 1]), label="mean of the generation")
    ax.set_xlabel("generation")
    ax.set_ylabel("insertion loss IL [dB]")
    ax.set_title(f"{name}: GA convergence", fontsize="medium")
    ax.legend(fontsize="small")
    ax.grid(True, alpha=0.3)
    return fig


# ---- strong-coupling check: the summary's keys and lines ----
def _strong_summary(case, il, n, strong, error) -> dict:
    """The keys of ``summary.json`` that say what the GA optimised and the optimum's IL under strong coupling."""
    what = ("expected energy, weak coupling" if case.excitation == "expected" else
            f"energy of one profile realisation (seed {case.profile_seed}), weak coupling")
    out = {"optimised_for": what, "strong_realisations": n, "insertion_loss_strong_dB": None,
           "insertion_loss_strong_se_dB": None, "strong_coupling": None}
    if strong is not None:
        d = strong.summary()
        if case.excitation == "expected":
            v, se = strong.strong_from_weak(il)
            how = ("insertion_loss_dB (the expected energy, weak coupling, exact) + strong_minus_weak_dB; SE: that "
                   "of strong_minus_weak_dB")
        else:  # the first seed is the profile the GA optimised on (optim.workflow.strong_coupling_check)
            v, se = float(strong.il_strong_dB[0]), float("nan")
            how = f"one strong solve on the profile the GA optimised on (seed {strong.seeds[0]}): no sampling error"
        out.update(insertion_loss_strong_dB=v, insertion_loss_strong_se_dB=se if math.isfinite(se) else None)
        out["strong_coupling"] = {
            "insertion_loss_strong_estimator": how, **d,
            "realisation_estimators": "10 log10(sum E / sum E') over the realisations (weak, strong), "
                                      "strong_minus_weak = 10 log10(sum E'_weak / sum E'_strong); SE by the delta "
                                      "method on the ratio of means, pairs kept, ddof 1"}
    elif error is not None:
        out["strong_coupling"] = {"error": error}
    return out


def _strong_csv(strong) -> str:
    """``strong_coupling.csv``: one line per profile realisation."""
    t = strong.table()
    lines = ["profile_seed,energy_J,energy_weak_J,energy_strong_J,il_weak_dB,il_strong_dB,gmres_products,"
             "force_change"]
    for i in range(strong.n):
        lines.append(f"{t['profile_seed'][i]},{t['energy_J'][i]:.8g},{t['energy_weak_J'][i]:.8g},"
                     f"{t['energy_strong_J'][i]:.8g},{t['il_weak_dB'][i]:.4f},{t['il_strong_dB'][i]:.4f},"
                     f"{t['gmres_products'][i]},{t['force_change'][i]:.4g}")
    return "\n".join(lines) + "\n"


def _strong_lines(s) -> list:
    """The lines of ``summary.txt`` on the coupling (from ``summary.json``'s dict ``s``)."""
    pm = lambda v, se: f"{v:.2f}" + ("" if se is None else f" ± {se:.2f}")  # noqa: E731
    lines = [f"  the GA optimised the {s['optimised_for']} (wheel/rail forces computed once, without absorbers)"]
    d = s.get("strong_coupling")
    if d is None:
        lines.append("  strong coupling (forces solved again with the absorbers): not computed "
                     "(--strong-realisations 0)")
    elif "error" in d:
        lines.append(f"  strong coupling: not computed ({d['error']})")
    else:
        seeds = d["profile_seeds"]
        lines.append(f"  strip IL under strong coupling (forces solved again with the absorbers) = "
                     f"{pm(s['insertion_loss_strong_dB'], s['insertion_loss_strong_se_dB'])} dB (± SE), beside "
                     f"{s['insertion_loss_dB']:.2f} dB weak: {d['insertion_loss_strong_estimator']}")
        lines.append(f"  over {d['strong_realisations']} profile realisations (seeds {seeds[0]}-{seeds[-1]}), IL of "
                     f"the mean energies ± SE: {pm(d['insertion_loss_weak_dB'], d['insertion_loss_weak_se_dB'])} dB "
                     f"weak, {pm(d['insertion_loss_strong_dB'], d['insertion_loss_strong_se_dB'])} dB strong; "
                     f"strong - weak = {pm(d['strong_minus_weak_dB'], d['strong_minus_weak_se_dB'])} dB (paired; "
                     "per realisation: strong_coupling.csv)")
    return lines
# ---- end strong-coupling check ----


def _summary_text(s, files) -> str:
    """``summary.txt`` of the main job, from ``summary.json``'s dict ``s`` and the files written."""
    d = s["design"] if isinstance(s["design"], list) else [s["design"]]
    lines = [f"tunnelvib run {s['case']}: insertion loss IL = {s['insertion_loss_dB']:.2f} dB "
             f"(E = {s['energy_J']['without']:.4g} J without, E' = {s['energy_J']['with']:.4g} J with absorbers)"]
    for i, r in enumerate(d):
        lines.append(f"  row {i + 1}: y_d = {r['y_d']:.2f} m, l_d = {r['l_d']:.1f} m, f_d = {r['f_d']:.2f} Hz, "
                     f"c_d = {r['c_d'] / 1e3:.2f} kN s/m, m_d = {r['m_d']:.0f} kg x {r['count']}")
    t7 = s.get("seed_table7")
    if t7:
        on = t7["insertion_loss_on_this_model_dB"]
        lines.append(f"  seed Table 7: y_d = {t7['y_d']} m, l_d = {t7['l_d']} m, f_d = {t7['f_d']} Hz, "
                     f"c_d = {t7['c_d'] / 1e3:.2f} kN s/m, IL = {t7['insertion_loss_dB']} dB (seed); on this model "
                     + (f"{on:.2f} dB" if on is not None else "n/a (position not among the candidates)"))
    if s["provenance"]["excitation"] == "expected":
        lines.append("  no Fig. 11: P(t) is a property of one rail-profile realisation, the design minimises the "
                     "expected energy (--excitation realisation draws it)")
    lines += _window_line(s.get("moving_frame_window"))
    lines += _strong_lines(s)  # strong-coupling check
    if "surface_insertion_loss_dB" in s:
        from optim.surface import surface_lines

        lines += surface_lines(s)
    lines.append(f"  GA: {s['ga']['evaluations']} evaluations, {s['ga']['generations']} generations; "
                 f"{s['seconds']:.0f} s in all; package {s['provenance']['package_version']}")
    lines += [f"  wrote {f}" for f in files]
    return "\n".join(lines)


# ---- the command line -------------------------------------------------------------------------------------
def _arguments(p) -> None:
    p.add_argument("case", nargs="?", default="H25", metavar="CASE",
                   help="a preset (H20, H25, S20, S25; default H25) or a .toml case file (tunnelvib case --example)")
    p.add_argument("--quick", action="store_true", help="with a preset: its coarse variant and a short GA (< 1 min)")
    p.add_argument("--excitation", choices=("expected", "realisation"), default=None,
                   help="override the case's excitation: the expected energy over random profiles (default of the "
                   "presets) or the seed's single profile realisation")
    p.add_argument("--workers", type=nonnegative_int, default=0, metavar="N",
                   help="local worker processes for the GA populations (default 0: serial)")
    # ---- strong-coupling check (issue 20 item 4) ----
    p.add_argument("--strong-realisations", type=_realisations, default=None, metavar="N",
                   help="profile realisations over which the optimum's IL is also computed under strong coupling "
                   f"(forces solved again with the absorbers; 0 skips; default {STRONG_REALISATIONS_QUICK} on a "
                   f"grid of at most {QUICK_GRID_N} samples, --quick, else {STRONG_REALISATIONS_FULL})")
    # ---- end strong-coupling check ----
    p.add_argument("--objective", choices=("strip", "surface"), default=None,
                   help="what the GA minimises: the energy through the strip (seed 003) or the mean-square vertical "
                   "velocity at the ground receivers (needs [ground]); default surface with a [ground], else strip")


def _config_from_args(args) -> DesignConfig:
    from optim.cases import load_case

    case = load_case(args.case, quick=args.quick)
    if args.excitation:
        case = case.with_(excitation=args.excitation)
    return DesignConfig(case, workers=args.workers, strong_realisations=args.strong_realisations,
                        objective=args.objective)


#: this command, registered by :func:`optim.cli.load_jobs` in the order of :data:`optim.cli.JOB_MODULES`
JOB = Job(
    "run", DesignConfig, design_job,
    help="design absorber rows for a case end to end: Green's functions, forces, GA, final pass-by (main job)",
    description="The main job: the energy radiated upwards through the strip with and without absorber rows "
    "on the tunnel floor (seed 003 §3-§5), a GA over the design space of the case, and the final pass-by with "
    "and without the optimum (Figs. 11-14, Fig. 11 for a realisation only; one-third-octave velocity levels, the "
    "Table 7 row, summary.json). "
    "Green's functions and the GA are cached in OUT/cache; a killed run resumes.",
    add_arguments=_arguments, config_from_args=_config_from_args, kernels=RUN_KERNELS,
)
