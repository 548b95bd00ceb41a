"""Seed 003 Figs. 8, 9, 10, 16, 17: train pass-by on the 2.5D double-deck model.

Run ``python validation/passby.py [--cases H20 H25 S20 S25] [--quick] [--out DIR] [--seed N]``.

For each case: the moving-frame Green's functions of the model on the seed's grid (N = 2048, Δt = 1/240 s;
``--quick``: N = 1024, Δt = 1/120 s), FRA class-3 profiles on the two rails (uncorrelated, one seed), the
wheel/rail forces of the two-car train and the pass-by at x = 0 of rail 1 (Fig. 8: vertical velocity;
Fig. 17: one-third-octave levels re 1e-8 m/s), the soil receiver s10 (r = 12 m, θ = π/2: Fig. 9 radial velocity,
Fig. 10 its spectrum) and the contact forces (Fig. 16). Prints what the seed says beside what we get.

The Green's functions are cached under ``--out``/cache, so a rerun (or a crashed run) resumes.
"""
from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pip_tunnel.moving_frame import MovingFrameGrid  # noqa: E402
from pip_tunnel.presets import seed_case, seed_case_speed  # noqa: E402
from train import Train, plot_contact_forces, plot_third_octave, third_octave_velocity_levels  # noqa: E402
from train.case import run_passby  # noqa: E402

SOIL = ("soil", 12.0, np.pi / 2)


def run_case(name: str, *, quick: bool, seed: int, out: Path):
    v = seed_case_speed(name)
    grid = MovingFrameGrid(1024, 1 / 120, v) if quick else MovingFrameGrid.seed(v)
    t0 = time.perf_counter()

    def progress(done, total, sec):
        print(f"\r  {name}: Green's functions {done}/{total} points, {sec:.0f} s", end="", file=sys.stderr)

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        case = run_passby(seed_case(name), grid, receivers=["rail1", SOIL], seed=seed,
                          f_max=40.0 if quick else 80.0, soil_components=("u_r",),
                          cache_dir=out / "cache", progress=progress)
    print(file=sys.stderr)
    return case, time.perf_counter() - t0, sorted({str(w.message).split(";")[0] for w in caught})


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="+", default=["H20", "H25"], choices=["H20", "H25", "S20", "S25"])
    ap.add_argument("--quick", action="store_true", help="N = 1024, Δt = 1/120 s, band to 40 Hz")
    ap.add_argument("--seed", type=int, default=1, help="seed of the rail profiles")
    ap.add_argument("--out", type=Path, default=ROOT / "validation_out" / "passby")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    train = Train.preset("seed003")
    cases = {}
    for name in args.cases:
        case, sec, notes = run_case(name, quick=args.quick, seed=args.seed, out=args.out)
        cases[name] = case
        print(f"{name}: {sec:.1f} s; Green's functions: {case.greens.meta['points']} (k, ω̃) points, "
              f"structural |k| ≤ {case.greens.meta['k_max']:.3g} rad/m")
        for n in notes:
            print(f"  warning: {n}")
    fig8, ax8 = plt.subplots(len(cases), 1, figsize=(8, 2.6 * len(cases)), squeeze=False)
    fig9, ax9 = plt.subplots(len(cases), 1, figsize=(8, 2.6 * len(cases)), squeeze=False)
    fig10, ax10 = plt.subplots(figsize=(8, 4))
    fig16, ax16 = plt.subplots(len(cases), 1, figsize=(8, 2.6 * len(cases)), squeeze=False)
    levels, labels = [], []
    print("\nseed 003 statement                                  | ours")
    for i, (name, case) in enumerate(cases.items()):
        v = case.grid.speed
        tn = -np.asarray(train.axle_positions) / v
        rail = case.structural
        ax8[i, 0].plot(rail.t, rail.velocity[0], lw=0.6)
        ax8[i, 0].plot(tn, np.zeros_like(tn), "rv", ms=4, label="axle passages")
        ax8[i, 0].set(xlabel="time t [s]", ylabel="rail 1 velocity [m/s]", title=f"{name}: v = {v:g} m/s")
        ax8[i, 0].legend(fontsize="small")
        soil = case.soil["u_r"]
        ax9[i, 0].plot(soil.t, soil.velocity[0], lw=0.6)
        ax9[i, 0].set(xlabel="time t [s]", ylabel="soil radial velocity [m/s]",
                      title=f"{name}: r = 12 m, θ = π/2 (s10)")
        f = soil.frequency
        sel = (f > 0) & (f <= 80)
        ax10.plot(f[sel], np.abs(soil.velocity_spectrum[0, sel]), lw=0.7, label=name)
        plot_contact_forces(case.forces, case.grid, rail=0, axles=(0, 7), ax=ax16[i, 0])
        ax16[i, 0].set_title(f"{name}: v = {v:g} m/s")
        bands, lv = third_octave_velocity_levels(rail, 1.0, 80.0 if not args.quick else 40.0)
        levels.append(lv[0])
        labels.append(name)
        sel_t = (rail.t > -0.1) & (rail.t < tn.max() + 0.1)
        peak_f = f[sel][np.argmax(np.abs(soil.velocity_spectrum[0, sel]))]
        print(f"{name}: rail RMS velocity during passage                | {np.sqrt(np.mean(rail.velocity[0, sel_t]**2)):.3g} m/s")
        print(f"{name}: soil s10 spectrum: narrow dominant band (Fig. 10)   | peak at {peak_f:.1f} Hz")
    ax10.set(xlabel="frequency f [Hz]", ylabel="|soil radial velocity spectrum| [m s$^{-1}$ Hz$^{-1}$]",
             title="s10 (r = 12 m, θ = π/2)")
    ax10.legend()
    fig17 = plot_third_octave(bands, np.array(levels), labels=labels)
    fig17.axes[0].set_title("rail 1 vertical velocity, one-third octaves")
    for fig, nm in ((fig8, "fig08_rail_velocity"), (fig9, "fig09_soil_velocity"), (fig10, "fig10_soil_spectrum"),
                    (fig16, "fig16_contact_forces"), (fig17, "fig17_rail_third_octaves")):
        fig.tight_layout()
        fig.savefig(args.out / f"{nm}.png", dpi=110)
    if {"H20", "H25"} <= set(cases):
        r20 = np.sqrt(np.mean(cases["H20"].structural.velocity[0] ** 2))
        r25 = np.sqrt(np.mean(cases["H25"].structural.velocity[0] ** 2))
        print(f"'rail velocity grows with speed' (Fig. 8)            | RMS H25/H20 = {r25 / r20:.2f} "
              "(one seed; tests/test_case.py averages seeds)")
    print(f"figures in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
