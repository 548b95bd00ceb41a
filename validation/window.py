"""Window independence of the energy objective: E, E′ and IL when the moving-frame window is doubled.

The moving-frame solution is periodic in x̃ with period L = NΔt·v. The absorber kernels are window-free (one
row, near-real poles subtracted: pip_tunnel.moving_frame.lattice), the train side is the periodic pass-by of the grid. With
the deterministic (expected) excitation, E, E′ and IL must change by less than 0.1 dB when N is doubled at
fixed Δt (issue 10, item 8). Run ``python validation/window.py [--case H25] [--quick] [--n N] [--rail-poles]
[--bands]``.

``--rail-poles`` gives the forces of one train (issue 17, item 3; :func:`use_rail_poles`). Measured on the
quick H25 grid, N = 512/1024/2048: with the grid's periodic forces E = 1.871/1.942/2.024 J (a drift of
+0.16/+0.18 dB per doubling that does not decay: the images of the rails' guided wave, decay length 2.7 km);
with the forces of one train E = 2.839/2.374/2.270 J (−0.78/−0.19 dB: converging, Aitken limit 2.24 J), the
remaining error being the response sums over k of the periodic grid. IL changes ≤ 0.07 dB in both.

``--bands`` also prints the energy without absorbers in 2-Hz bands (from the ESD of ``evaluate``) at both N.
Measured on the full H25 grid, N = 2048 → 4096 (L = 213 → 427 m; 3.5 minutes, 10 GB): E +0.308 dB, E′ +0.365 dB,
IL −0.057 dB; the bands that hold most of E (30-36 Hz) +0.10 to +0.58 dB, others up to +2.1 dB (14-16, 42-44 Hz).
On the quick grid, N = 1024 → 2048 (L = 320 → 640 m; E +0.18 dB): 30-34 Hz +0.19 and +0.27 dB, 22-28 Hz +0.55 to
+0.79 dB. A band's energy converges more slowly with the window than E (docs/theory.md, convergence with the
moving-frame window).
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


def use_rail_poles() -> None:
    """Make the precomputation's wheel/rail forces those of ONE train: the near-real poles of the rails' H̃ per ω̃
    column subtracted and integrated exactly (:func:`pip_tunnel.moving_frame.moving_poles.moving_rail_poles`,
    ``train.forces.axle_rail_receptance(poles=...)``). A measurement (issue 17, item 3), not the default: the
    response sums over k stay those of the periodic grid, so forces and responses then belong to different
    problems (the report of that issue gives the numbers)."""
    import numpy as np

    import dva_coupling.hosts.floor as floor
    from pip_tunnel.moving_frame.moving_poles import moving_rail_poles
    from train.forces import axle_rail_receptance

    plain = floor._forces

    def forces(model, grid, train, lattice, excitation, track_class, seed, wmax):
        h = lattice.rails_h_tilde(model.track.rail, model.track.fastener)
        band = np.flatnonzero(np.abs(grid.omega) <= wmax)
        k_limit = (min(lattice.spec.n_struct_rows, grid.n // 2) - 0.5) * grid.dk
        rp = moving_rail_poles(model, grid, h, band, k_limit=k_limit)
        poles = [rp.of_column(q) for q in range(grid.n)]
        floor.axle_rail_receptance = lambda hh, k, x, **kw: axle_rail_receptance(hh, k, x, poles=poles, **kw)
        try:
            return plain(model, grid, train, lattice, excitation, track_class, seed, wmax)
        finally:
            floor.axle_rail_receptance = axle_rail_receptance

    floor._forces = forces


def energies(case: str, n: int, dt: float, f_max: float, floor_points, n_strip: int, row,
             bands: bool = False) -> dict:
    """E, E′ [J] and IL [dB] with the expected excitation on the grid (n, dt); ``bands``: also the energy without
    absorbers per 2-Hz band [J] (``"bands"``, from 0 Hz)."""
    v = seed_case_speed(case)
    from dva_coupling import FloorHostOptions, Strip

    options = FloorHostOptions(strip=Strip.upper_half(12.0, n_strip), floor_points=floor_points, f_max=f_max)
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
    ap.add_argument("--rail-poles", action="store_true",
                    help="forces of one train (rail poles treated exactly; a measurement, see use_rail_poles)")
    ap.add_argument("--bands", action="store_true", help="also the energy without absorbers in 2-Hz bands")
    args = ap.parse_args(argv)
    if args.rail_poles:
        use_rail_poles()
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
        r = energies(args.case, n, dt, f_max, fp, ns, row, bands=args.bands)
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
