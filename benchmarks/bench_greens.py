"""Benchmark: the double-deck Green's functions of one seed case (issue 3 budget: ≤ 60 s, ≤ 4 GB).

Prints, in one run:

1. time per (k, ω) point of ``DoubleDeckTunnel.greens`` for the seed case's channel set (rails + 20 floor
   points as sources; rails, 20 floor points and 21 soil receivers at 12 m with tractions as receivers), for
   points inside the soil receivers' k window (all receivers) and outside it (structural receivers only);
2. the same points through the NumPy twin of the assembly (tests/naive_double_deck.py) and the ratio;
3. the point counts of the moving-frame evaluation on the seed grid (N = 2048, Δt = 1/240 s) after the
   truncations of :mod:`pip_tunnel.moving_greens`, and the extrapolated wall time and storage.

Run: ``python benchmarks/bench_greens.py [--case H25] [--points 512]``.
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from pip_tunnel.moving_frame import MovingFrameGrid  # noqa: E402
from pip_tunnel.moving_greens import _half_points, soil_k_window, structural_k_window  # noqa: E402
from pip_tunnel.presets import seed_case, seed_case_speed  # noqa: E402


def _labels():
    ys = [round(-4.95 + 0.5 * j, 2) for j in range(20)]
    src = ["rail1", "rail2"] + [("floor", y) for y in ys]
    struct = ["rail1", "rail2"] + [("floor", y) for y in ys]
    soil = [("soil", 12.0, j * np.pi / 20) for j in range(21)]
    return src, struct, soil


def _time(fn, repeat=2):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="H25", choices=["H20", "H25", "S20", "S25"])
    ap.add_argument("--points", type=int, default=512, help="sample points per region")
    args = ap.parse_args(argv)
    from tests import naive_double_deck

    model = seed_case(args.case)
    v = seed_case_speed(args.case)
    grid = MovingFrameGrid.seed(v)
    src, struct, soil = _labels()
    wmax = 2 * np.pi * 80.0 * (1 + v / model.soil.s_speed)
    q = np.flatnonzero(np.abs(grid.omega) <= wmax)
    K_soil = soil_k_window(model, v, wmax, 12.0, 1e-4)
    p_soil = np.flatnonzero(np.abs(grid.k) <= K_soil)
    n_soil_pts = _half_points(p_soil, q, grid)[0].size

    rng = np.random.default_rng(0)
    ys = [float(s_[1]) for s_ in src if not isinstance(s_, str)]
    k_nyq = float(np.max(np.abs(grid.k)))
    print(f"seed grid {args.case}: N = {grid.n}, dk = {grid.dk:.4g} rad/m, band |f~| <= {wmax / 2 / np.pi:.1f} Hz "
          f"({q.size} columns), soil k window |k| <= {K_soil:.3g} rad/m ({p_soil.size} rows)")
    for what, sources in (("rail sources (the pass-by)", src[:2]), ("rail + 20 floor sources", src)):
        floor_src = [float(s_[1]) for s_ in sources if not isinstance(s_, str)]
        K = structural_k_window(model, v, wmax, k_nyq, 1e-4, ys, floor_src)
        p_st = np.flatnonzero(np.abs(grid.k) <= K)
        n_st = max(_half_points(p_st, q, grid)[0].size - n_soil_pts, 0)
        times = {}
        for region, p_idx, recs in (("soil", p_soil, struct + soil), ("structural", p_st, struct)):
            pp = rng.choice(p_idx, args.points)
            qq = rng.choice(q, args.points)
            k = grid.k[pp]
            w = grid.fixed_omega_at(pp, qq)
            keep = w != 0
            k, w = k[keep], w[keep]
            model.greens(k[:4], w[:4], sources, recs)  # compile / warm
            times[region] = _time(lambda: model.greens(k, w, sources, recs)) / k.size
            st = [r for r in recs if isinstance(r, str) or r[0] == "floor"]
            so = [(float(r[1]), float(r[2])) for r in recs if not isinstance(r, str) and r[0] == "soil"]
            y_fr = [float(r[1]) for r in st if not isinstance(r, str)]
            sub = slice(0, min(48, k.size))
            n_j = int(model._modes_per_point(k[sub], soil=bool(so)).max())
            a = (n_j, model.track.rail_positions, floor_src, y_fr, sources, st, so)
            t_t = _time(lambda: naive_double_deck.solve(model, k[sub], w[sub], *a), repeat=1)
            t_kk = _time(lambda: model._solve(k[sub], w[sub], *a))
            print(f"  {what}, {region} points: greens {times[region] * 1e6:7.1f} us/point; assembly kernel vs "
                  f"NumPy twin {t_t / t_kk:5.1f}x")
        est = n_soil_pts * times["soil"] + n_st * times["structural"]
        mem = 16 * (len(struct) * len(sources) * p_st.size * q.size + len(soil) * 6 * len(sources) * p_soil.size * q.size)
        print(f"{what}: structural window |k| <= {K:.3g} rad/m ({p_st.size} rows); points (half grid, "
              f"H(-k,-w) = conj H): {n_soil_pts} soil + {n_st} structural-only; extrapolated wall time "
              f"{est:.0f} s (budget 60 s); stored {mem / 2**30:.2f} GiB complex128 (budget 4 GB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
