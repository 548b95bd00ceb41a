"""Job: a train pass-by over a seed-003 case on the 2.5D double-deck model (``tunnelvib passby``).

Orchestration only: the numerics are :func:`train.case.run_passby`; the figures :mod:`train.case_plots`.
Outputs in ``out_dir``: seed Figs. 8, 9, 10, 16, 17 as PNGs, ``passby_<case>.npz`` (time histories, spectra and
forces with their axes and units, no pickle) and a summary; the Green's functions are cached in
``out_dir/cache`` (a rerun, or a crashed run, resumes).
"""
from __future__ import annotations

import json
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TextIO

import numpy as np

from pip_tunnel import checks as chk

SOIL_S10 = ("soil", 12.0, float(np.pi / 2))


@dataclass(frozen=True)
class PassbyConfig:
    """A pass-by job.

    Parameters
    ----------
    case : {"H20", "H25", "S20", "S25"}
        Seed-003 case (soil and train speed).
    quick : bool
        Grid N = 1024, Δt = 1/120 s and a 40 Hz band instead of the seed's N = 2048, Δt = 1/240 s, 80 Hz.
    seed : int
        Seed of the FRA class-3 rail profiles, ≥ 0.
    track_class : int
        FRA class, 1-6.
    """

    case: str = "H25"
    quick: bool = False
    seed: int = 1
    track_class: int = 3

    def __post_init__(self):
        chk.one_of("PassbyConfig.case", self.case, ("H20", "H25", "S20", "S25"))
        chk.seed("PassbyConfig.seed", self.seed)
        chk.integer("PassbyConfig.track_class", self.track_class, 1, 6)


def seed_passby(cfg: PassbyConfig, out_dir, *, fresh: bool = False, log: TextIO | None = None):
    """Run the pass-by of ``cfg`` and write its figures, arrays and summary; returns the summary text."""
    from pip_tunnel.moving_frame import MovingFrameGrid
    from pip_tunnel.presets import seed_case, seed_case_speed
    from train import Train
    from train.case import run_passby
    from train.case_plots import passby_figures, passby_summary

    log = sys.stderr if log is None else log
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cache = out / "cache"
    if fresh and cache.exists():
        for f in cache.glob("*.npy"):
            f.unlink()
    v = seed_case_speed(cfg.case)
    grid = MovingFrameGrid(1024, 1 / 120, v) if cfg.quick else MovingFrameGrid.seed(v)
    f_max = 40.0 if cfg.quick else 80.0
    t0 = time.perf_counter()

    def progress(done, total, sec):
        print(f"\r{cfg.case}: Green's functions {done}/{total} (k, w) points, {sec:.0f} s", end="", file=log)

    train = Train.preset("seed003")
    case = run_passby(seed_case(cfg.case), grid, receivers=["rail1", ("floor", 3.55), SOIL_S10], train=train,
                      track_class=cfg.track_class, seed=cfg.seed, f_max=f_max, soil_components=("u_r", "t_r"),
                      cache_dir=cache, progress=progress)
    print(file=log)
    files = []
    for name, fig in passby_figures({cfg.case: case}, train.axle_positions, soil=SOIL_S10, f_max=f_max).items():
        p = out / f"{name}_{cfg.case}.png"
        fig.savefig(p, dpi=110)
        files.append(p)
    arrays = {
        "t": case.structural.t, "omega": case.structural.omega,
        "structural_displacement": case.structural.response, "structural_velocity": case.structural.velocity,
        "structural_velocity_spectrum": case.structural.velocity_spectrum,
        "soil_u_r_velocity": case.soil["u_r"].velocity, "soil_t_r": case.soil["t_r"].response,
        "forces_spectrum": case.forces, "contact_forces": case.contact_forces(),
    }
    units = {"t": "s", "omega": "rad/s (fixed frame at x = 0)", "structural_displacement": "m (down)",
             "structural_velocity": "m/s (down)", "structural_velocity_spectrum": "m (m/s per Hz·2π, continuous FT)",
             "soil_u_r_velocity": "m/s", "soil_t_r": "Pa (sigma . e_r)", "forces_spectrum": "N s (moving frame)",
             "contact_forces": "N (dynamic, per wheel)"}
    npz = out / f"passby_{cfg.case}.npz"
    np.savez(npz, **arrays, _units=np.array(json.dumps(units)), _config=np.array(json.dumps(asdict(cfg))),
             _receivers=np.array(json.dumps([list(case.greens.structural_receivers), list(case.greens.soil_receivers)])))
    files.append(npz)
    lines = [f"tunnelvib passby {cfg.case}: v = {v:g} m/s, grid N = {grid.n}, dt = {grid.dt:.5g} s, FRA class "
             f"{cfg.track_class}, profile seed {cfg.seed}; {time.perf_counter() - t0:.1f} s "
             f"({case.greens.meta['points']} (k, w) Green's-function points)"]
    lines += passby_summary({cfg.case: case}, train.axle_positions, soil=SOIL_S10, f_max=f_max)
    lines += [f"wrote {f}" for f in files]
    return "\n".join(lines)
