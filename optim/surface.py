"""The ground surface in the design job: the case's tunnel in its [ground], the surface objective, levels and IL.

For a case with a ``[ground]`` section the main job (:mod:`optim.cli.run`) computes, beside the strip:

* :func:`ground_for`: the tunnel in the layered half-space on the fixed-frame lattice of the pass-by grid
  (:func:`pip_tunnel.ground.fixed_frame.ground_fixed_frame`): the rails' transfers and the floor-to-ground
  kernels at the receivers, every candidate floor position and the kernel offsets; kept in the job's cache;
* :func:`surface_objective`: the mean-square vertical surface velocity over the receivers in a band
  (:class:`dva_coupling.surface.SurfaceObjective`), which the GA minimises by default where the case has a
  ground;
* :func:`surface_summary`: both insertion losses of a design (strip energy and surface velocity), the
  one-third-octave L_v at the receivers with and without it (dB re 1e-9 m/s, ISO 1683), the IL per band.

Receivers: those of the case's ``[assessment]`` if it has one, else the ``[ground]`` surface receivers at z = 0.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from pip_tunnel.store import fingerprint

__all__ = ["surface_receivers", "ground_for", "surface_objective", "surface_summary", "surface_figure", "ground_design",
           "surface_lines", "assessment_files", "GroundOutcome", "OBJECTIVES"]

#: what the design job's GA may minimise
OBJECTIVES = ("strip", "surface")
#: Chebyshev nodes in ω per k row of the ground lattice (pip_tunnel.ground.passby; tests: 16-24 give the kernels
#: within a few per cent of an independent quadrature)
GROUND_NODES = 24


def surface_receivers(case) -> tuple:
    """(names, ((y, z), ...)) [m] of the case's ground receivers (module docstring); ValueError without [ground]."""
    if case.ground is None:
        raise ValueError(f"case {case.name!r} has no [ground]: the surface needs one")
    if case.assessment is not None:
        rec = case.assessment.receivers()
        return tuple(r[0] for r in rec), tuple((float(r[1]), float(r[2])) for r in rec)
    ys = tuple(float(y) for y in case.ground.surface_receivers)
    return tuple(f"y = {y:g} m" for y in ys), tuple((y, 0.0) for y in ys)


def ground_for(case, objective, *, store=None, key=None, workers: int = 1, progress=None):
    """The :class:`~pip_tunnel.ground.fixed_frame.GroundFixedFrame` of ``case`` for ``objective``'s lattice (its
    floor positions, offset grid, columns and poles), kept in ``store`` under ``key`` + the ground (a rerun
    loads it, verified)."""
    from pip_tunnel.ground.fixed_frame import GroundFixedFrame, ground_fixed_frame

    _, rec = surface_receivers(case)
    c = objective.case
    spec = c.lattice.spec
    tunnel = case.ground_tunnel()
    entry = None if store is None else fingerprint("ground-fixed-frame", key, case.ground, rec, GROUND_NODES)
    a = None if store is None else store.load(entry, "ground")
    if a is not None:
        if progress:
            progress("ground on the fixed-frame lattice: loaded from the cache")
        return GroundFixedFrame(rec, ("u_z",), tuple(spec.floor_points), np.asarray(a["offsets"]),
                                np.asarray(a["omega"]), np.asarray(a["k"]), np.asarray(a["rows"]), a["rails"],
                                a["kernels"], {"loaded": True})
    poles = list(getattr(c.lattice, "poles", None) or [])
    if len(poles) < c.omega.size + 1:
        raise ValueError("ground_for: the objective carries no poles of its columns (a cache written before they "
                         "were kept): run the job with --fresh")
    t0 = time.perf_counter()
    gf = ground_fixed_frame(tunnel, c.grid, rec, floor_points=spec.floor_points, offsets=spec.offsets,
                            m_max=c.omega.size, poles=poles, tol=spec.tol, n_nodes=GROUND_NODES,
                            workers=max(1, workers), progress=progress)
    if progress:
        progress(f"ground on the fixed-frame lattice: {time.perf_counter() - t0:.0f} s")
    if store is not None:
        store.save(entry, "ground", {"offsets": gf.offsets, "omega": gf.omega, "k": gf.k, "rows": gf.rows,
                                     "rails": gf.rails, "kernels": gf.kernels})
    return gf


def surface_objective(case, objective, ground):
    """The :class:`~dva_coupling.surface.SurfaceObjective` of ``objective`` at ``ground``'s receivers over
    1 Hz … f_max (the perception range of ISO 14837-1 within the case's band)."""
    from dva_coupling.surface import SurfaceObjective
    from train import Train

    train = case.train or Train.preset("seed003")
    return SurfaceObjective.from_objective(objective, ground, axle_positions=train.axle_positions,
                                           band=(1.0, case.f_max))


def surface_summary(surface, strip, layout, names) -> tuple[dict, dict]:
    """Both ILs of ``layout`` and the surface levels: (summary entries, arrays with units in their names).

    Summary: ``surface_insertion_loss_dB`` (mean-square surface velocity in the band, over the receivers),
    ``strip_insertion_loss_dB``, ``surface_band_Hz``, per receiver the overall L_v without/with and its IL.
    """
    bands, lv0, lv1 = surface.levels(layout)
    il_s = surface.insertion_loss(layout)
    il_e = strip.insertion_loss(layout)
    over0 = 10 * np.log10(np.sum(10 ** (lv0 / 10), axis=1))
    over1 = 10 * np.log10(np.sum(10 ** (lv1 / 10), axis=1))
    rec = surface.ground.receivers
    summary = {"surface_insertion_loss_dB": il_s, "strip_insertion_loss_dB": il_e,
               "surface_band_Hz": list(surface.band),
               "surface_receivers": [{"name": n, "y_m": y, "z_m": z, "L_v_without_dB": a, "L_v_with_dB": b,
                                      "insertion_loss_dB": a - b}
                                     for n, (y, z), a, b in zip(names, rec, over0, over1)]}
    arrays = {"surface_y_m": np.array([r[0] for r in rec]), "surface_z_m": np.array([r[1] for r in rec]),
              "surface_band_centre_Hz": bands.centres, "surface_level_dB_re_1e-9": lv0,
              "surface_level_with_dB_re_1e-9": lv1, "surface_overall_level_dB_re_1e-9": over0,
              "surface_overall_level_with_dB_re_1e-9": over1}
    return summary, arrays


def surface_figure(arrays, title: str):
    """Overall L_v against distance from the track centre and the IL per band (``surface_levels.png``)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9.0, 3.8), layout="constrained")
    ax, bx = fig.subplots(1, 2)
    y = arrays["surface_y_m"]
    o = np.argsort(y)
    ax.plot(y[o], arrays["surface_overall_level_dB_re_1e-9"][o], "o-", label="without absorbers")
    ax.plot(y[o], arrays["surface_overall_level_with_dB_re_1e-9"][o], "s-", label="with the design")
    ax.set_xlabel("distance y from the track centre [m]")
    ax.set_ylabel("overall $L_v$ [dB re 1e-9 m/s]")
    ax.legend(fontsize="small")
    ax.grid(True, alpha=0.3)
    il = arrays["surface_level_dB_re_1e-9"] - arrays["surface_level_with_dB_re_1e-9"]
    f = arrays["surface_band_centre_Hz"]
    for i in o:
        bx.semilogx(f, il[i], lw=0.8, alpha=0.7, label=f"y = {y[i]:g} m" if len(o) <= 6 else None)
    bx.semilogx(f, 10 * np.log10(np.mean(10 ** (arrays["surface_level_dB_re_1e-9"] / 10), axis=0)
                                 / np.mean(10 ** (arrays["surface_level_with_dB_re_1e-9"] / 10), axis=0)),
                "k", lw=2, label="over the receivers")
    bx.axhline(0.0, color="0.5", lw=0.5)
    bx.set_xlabel("one-third-octave band centre [Hz]")
    bx.set_ylabel("insertion loss at the surface [dB]")
    bx.legend(fontsize="x-small")
    bx.grid(True, alpha=0.3, which="both")
    fig.suptitle(title, fontsize="medium")
    return fig



@dataclass(frozen=True)
class GroundOutcome:
    """What the design job adds for a case with a ground (:func:`ground_design`).

    Attributes
    ----------
    surface : dva_coupling.surface.SurfaceObjective
    ground : pip_tunnel.ground.fixed_frame.GroundFixedFrame
    result : the GA result the job reports (the surface GA's for ``kind`` "surface", else the strip GA's)
    layout : tuple of dva_coupling.AbsorberRow, the chosen design
    summary : dict, entries of summary.json;  arrays : dict, arrays of results.npz (units in the names)
    names : tuple of str, the receivers;  e0 : float, the GA objective without absorbers;  kind : str
    """

    surface: object
    ground: object
    result: object
    layout: tuple
    summary: dict
    arrays: dict
    names: tuple
    e0: float
    kind: str


def ground_design(case, objective, problem, strip_result, *, kind: str, cache, key: str, checkpoint, fresh=False,
                  workers: int = 0, progress=None) -> GroundOutcome:
    """The surface part of the design job (module docstring).

    ``strip_result``: the GA on the strip energy (already run). ``kind`` "surface": a second GA, on the surface
    objective (serial: the workers of a pool memory-map the strip objective), chosen as the design; "strip": the
    strip design is kept. Both designs are evaluated on both objectives, so the summary says what each buys at the
    building and what the other would have given.
    """
    from pip_tunnel.store import Store

    from optim.workflow import run_ga

    if kind not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, got {kind!r}")
    names, _ = surface_receivers(case)
    store = Store(cache / "ground")
    if fresh:
        store.clear()
    gf = ground_for(case, objective, store=store, key=key, workers=max(2, workers), progress=progress)
    surf = surface_objective(case, objective, gf)
    lay_strip = problem.layout(strip_result.x)
    res, layout = strip_result, lay_strip
    if kind == "surface":
        from optim.workflow import problem_for

        if progress:
            progress("GA on the surface objective (mean-square surface velocity at the receivers, serial)")
        res = run_ga(case, problem_for(case, surf), surf, workers=0, checkpoint=checkpoint, fresh=fresh,
                     progress=progress)
        layout = problem.layout(res.x)
    summary, arrays = surface_summary(surf, objective, layout, names)
    other = lay_strip if kind == "surface" else None
    if other is not None:
        summary["strip_optimal_design"] = {
            "design": problem.values(strip_result.x),
            "surface_insertion_loss_dB": surf.insertion_loss(other),
            "strip_insertion_loss_dB": objective.insertion_loss(other),
            "surface_gain_of_the_surface_design_dB": summary["surface_insertion_loss_dB"] - surf.insertion_loss(other)}
    summary["optimised_for"] = ("expected mean-square vertical velocity at the surface receivers, "
                                f"{surf.band[0]:g}-{surf.band[1]:g} Hz, weak coupling" if kind == "surface" else
                                None)
    return GroundOutcome(surface=surf, ground=gf, result=res, layout=layout, summary=summary, arrays=arrays,
                         names=names, e0=surf.energy() if kind == "surface" else objective.energy(), kind=kind)


def surface_lines(s) -> list:
    """The lines of ``summary.txt`` on the surface (from ``summary.json``'s dict ``s``)."""
    lines = [f"  at the ground surface ({len(s['surface_receivers'])} receivers, {s['surface_band_Hz'][0]:g}-"
             f"{s['surface_band_Hz'][1]:g} Hz): IL = {s['surface_insertion_loss_dB']:.2f} dB of the mean-square "
             f"vertical velocity; strip IL {s['strip_insertion_loss_dB']:.2f} dB (surface_levels.png)"]
    o = s.get("strip_optimal_design")
    if o:
        lines.append(f"  the strip-optimal design gives {o['surface_insertion_loss_dB']:.2f} dB at the surface "
                     f"({o['strip_insertion_loss_dB']:.2f} dB strip): the surface design gains "
                     f"{o['surface_gain_of_the_surface_design_dB']:.2f} dB there")
    worst = max(s["surface_receivers"], key=lambda r: r["L_v_without_dB"])
    lines.append(f"  loudest receiver {worst['name']} (y = {worst['y_m']:g} m): overall L_v "
                 f"{worst['L_v_without_dB']:.1f} -> {worst['L_v_with_dB']:.1f} dB re 1e-9 m/s")
    return lines


def assessment_files(case, realisation, ground, layout, out_dir, *, source=None, progress=None) -> list:
    """The case's ``[assessment]`` for ``layout``: the metrics at its receivers from one rail-profile realisation
    (``realisation``: an :class:`~dva_coupling.EnergyObjective` with excitation "realisation"; DIN 4150-2 and VDV
    are properties of a time history), without and with the design, against the limits: ``assessment.csv``,
    ``assessment.txt``, ``fig_assessment_levels.png`` (:func:`optim.assessment.write_assessment`). The histories
    hold the fixed-frame band up to the case's f_max (the noise metric's note names the bands it sums)."""
    from optim.assessment import assessment_table, write_assessment

    spec = case.assessment
    surf = surface_objective(case, realisation, ground)
    # DIN 4150-2's KB band reaches 80 Hz: a time step of at most 1/200 s (the record is band-limited to f_max)
    t, v0, v1 = surf.histories(layout, dt=min(realisation.case.grid.dt, 1.0 / 200.0))
    bands, l0, l1 = surf.levels(layout)
    labels = [("ground", y, z) for y, z in ground.receivers]
    table = assessment_table(spec, labels, v0, v1, float(t[1] - t[0]), bands_hz=bands.centres, lv_without=l0,
                             lv_with=l1)
    if progress:
        progress(f"assessment at {len(labels)} receivers (profile seed {realisation.seed}): "
                 f"{len(table.rows)} rows")
    return write_assessment(out_dir, table, bands_hz=bands.centres, lv_without=l0, lv_with=l1, labels=labels,
                            lv_limit=spec.lv_limit, source=source)
