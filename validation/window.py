"""Window independence of the energy objective: E, E′ and IL when the moving-frame window is doubled.

The moving-frame solution is periodic in x̃ with period L = NΔt·v: the grid's plain sums give the pass-by of a train
repeated every L. The seed's undamped concrete carries a tunnel/floor wave that decays over kilometres, so these
images are as large as the train's own field. By default (``FloorHostOptions.window_free``) the package removes
them: the absorber kernels subtract their near-real poles (pip_tunnel.moving_frame.lattice), the wheel/rail forces
integrate the rails' poles exactly (one train), and the expected sums lose the images of the responses' poles in
closed form (dva_coupling.hosts.pole_terms). E, E′ and IL must then change by less than 0.1 dB when N is doubled
at fixed Δt (issue 17, item 3). Run ``python validation/window.py [--case H25] [--quick] [--n N] [--periodic]
[--bands]``.

``--periodic`` gives the grid's periodic pass-by instead (``window_free=False``), for comparison.

Measured on the quick H25 grid, N = 512/1024/2048 (L = 160/320/640 m), the seed row (15 × 800 kg, y = −2.95 m,
l = 4.5 m): window-free E = 2.3397/2.3321/2.3159 J (−0.014, −0.030 dB per doubling), E′ = 1.6926/1.6915/1.6795 J
(−0.003, −0.031 dB), IL = 1.406/1.395/1.396 dB. Periodic: E = 1.871/1.942/2.024 J (+0.16, +0.18 dB per doubling,
not decaying); with one train's forces but the grid's response sums E = 2.839/2.374/2.270 J (−0.78, −0.19 dB).
Full grids, N = 2048 → 4096 (L = 213 → 427 m): H25 E = 3.17128 → 3.17166 J (+0.001 dB), E′ = 2.42923 → 2.42964 J
(+0.001 dB), IL = 1.158 → 1.157 dB, 2-Hz bands with ≥ 1 % of E within ±0.11 dB (11 minutes beside other jobs,
10.5 GB); S25 E = 1.34226 → 1.34154 J (−0.002 dB), E′ = 1.17829 → 1.17786 J, IL = 0.566 → 0.565 dB (19 minutes,
15.3 GB). The periodic pass-by of the full H25 grid moved E by +0.31 dB, E′ by +0.37 dB and single bands by up to
+2.1 dB.

``--bands`` also prints the energy without absorbers in 2-Hz bands (from the ESD of ``evaluate``) at both N.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
import warnings

from dva_coupling import Absorber, AbsorberRow, EnergyObjective
from dva_coupling.objective import QUICK
from pip_tunnel.moving_frame import MovingFrameGrid
from pip_tunnel.presets import seed_case, seed_case_speed

#: width of the bands of ``--bands`` [Hz]
BAND_HZ = 2.0


def energies(case: str, n: int, dt: float, f_max: float, floor_points, n_strip: int, row,
             bands: bool = False, window_free: bool = True) -> dict:
    """E, E′ [J] and IL [dB] with the expected excitation on the grid (n, dt); ``bands``: also the energy without
    absorbers per 2-Hz band [J] (``"bands"``, from 0 Hz); ``window_free`` False: the periodic pass-by."""
    v = seed_case_speed(case)
    from dva_coupling import FloorHostOptions, Strip

    options = FloorHostOptions(strip=Strip.upper_half(12.0, n_strip), floor_points=floor_points, f_max=f_max,
                               window_free=window_free)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        obj = EnergyObjective(seed_case(case), v, grid=MovingFrameGrid(n, dt, v), excitation="expected",
                              options=options)
    e0, e1 = obj.energy(), obj.energy(row)
    out = {"n": n, "L_m": n * dt * v, "E": e0, "E_with": e1, "IL": 10 * math.log10(e0 / e1)}
    if bands:
        import numpy as np

        f, esd = obj.frequency, obj.evaluate(row).esd                      # [Hz], [J/Hz]
        out["bands"] = np.bincount((f // BAND_HZ).astype(int), weights=esd * (f[1] - f[0]))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="H25", choices=("H20", "H25", "S20", "S25"))
    ap.add_argument("--quick", action="store_true", help="the quick grid (Δt = 1/80 s, 35 Hz, N = 512 → 1024)")
    ap.add_argument("--n", type=int, default=None, help="first N (default 2048, quick 512)")
    ap.add_argument("--periodic", action="store_true",
                    help="the grid's periodic pass-by (window_free=False), for comparison")
    ap.add_argument("--bands", action="store_true", help="also the energy without absorbers in 2-Hz bands")
    args = ap.parse_args(argv)
    if args.quick:
        dt, f_max, fp, ns, n0 = QUICK["dt"], QUICK["f_max"], QUICK["floor_points"], QUICK["n_strip"], 512
    else:
        from dva_coupling.objective import SEED_FLOOR_POINTS

        dt, f_max, fp, ns, n0 = 1 / 240, 80.0, SEED_FLOOR_POINTS, 21, 2048
    n0 = args.n or n0
    row = AbsorberRow(Absorber(800.0, 31.0, 20e3), y=-2.95, spacing=4.5, count=15)
    rows = []
    for n in (n0, 2 * n0):
        t = time.perf_counter()
        r = energies(args.case, n, dt, f_max, fp, ns, row, bands=args.bands, window_free=not args.periodic)
        rows.append(r)
        print(f"N = {n:5d} (window L = {r['L_m']:.0f} m): E = {r['E']:.6g} J, E' = {r['E_with']:.6g} J, "
              f"IL = {r['IL']:.3f} dB  ({time.perf_counter() - t:.0f} s)", flush=True)
    a, b = rows
    d_e = 10 * math.log10(b["E"] / a["E"])
    d_e1 = 10 * math.log10(b["E_with"] / a["E_with"])
    print(f"doubling N: ΔE = {d_e:+.3f} dB, ΔE' = {d_e1:+.3f} dB, ΔIL = {b['IL'] - a['IL']:+.3f} dB "
          f"(requirement: each below 0.1 dB in magnitude)")
    if args.bands:
        print(f"energy without absorbers per {BAND_HZ:g}-Hz band (bands with ≥ 1 % of E): N = {a['n']}, {b['n']} [J], "
              "change [dB]")
        for j, (x, y) in enumerate(zip(a["bands"], b["bands"])):
            if y >= 0.01 * b["E"]:
                print(f"  {j * BAND_HZ:4.0f}-{(j + 1) * BAND_HZ:<4.0f} Hz  {x:.4e}  {y:.4e}  "
                      f"{10 * math.log10(y / x):+.2f}")
    return 0 if max(abs(d_e), abs(d_e1), abs(b["IL"] - a["IL"])) < 0.1 else 1


if __name__ == "__main__":
    sys.exit(main())
