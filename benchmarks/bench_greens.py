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
from pip_tunnel.moving_greens import _half_points, soil_k_window  # noqa: E402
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
    p_all = np.arange(grid.n)
    n_soil_pts = _half_points(p_soil, q, grid)[0].size
    n_struct_pts = _half_points(p_all, q, grid)[0].size

    rng = np.random.default_rng(0)
    results = {}
    for region, p_idx, recs in (("soil window (all receivers)", p_soil, struct + soil),
                                ("structural, |k| <= 8 rad/m", np.flatnonzero(np.abs(grid.k) <= 8.0), struct)):
        pp = rng.choice(p_idx, args.points)
        qq = rng.choice(q, args.points)
        k = grid.k[pp]
        w = grid.fixed_omega_at(pp, qq)
        keep = w != 0
        k, w = k[keep], w[keep]
        model.greens(k[:4], w[:4], src, recs)  # compile / warm
        t_k = _time(lambda: model.greens(k, w, src, recs)) / k.size
        # the twin, on a subset and the same per-point mode counts
        sub = slice(0, min(64, k.size))
        st = [r for r in recs if isinstance(r, str) or r[0] == "floor"]
        so = [(float(r[1]), float(r[2])) for r in recs if not isinstance(r, str) and r[0] == "soil"]
        y_fs = [float(s[1]) for s in src if not isinstance(s, str)]
        y_fr = [float(r[1]) for r in st if not isinstance(r, str)]
        n_j = int(model._modes_per_point(k[sub], soil=bool(so)).max())
        t_t = _time(lambda: naive_double_deck.solve(model, k[sub], w[sub], n_j, model.track.rail_positions,
                                                     y_fs, y_fr, src, st, so), repeat=1) / k[sub].size
        t_kk = _time(lambda: model._solve(k[sub], w[sub], n_j, model.track.rail_positions, y_fs, y_fr, src, st, so),
                     repeat=2) / k[sub].size
        results[region] = t_k
        print(f"{region:32s}: greens {t_k * 1e6:8.1f} us/point; assembly kernel {t_kk * 1e6:8.1f} us/point, "
              f"NumPy twin {t_t * 1e6:8.1f} us/point, ratio {t_t / t_kk:5.1f}x")
    t_soil = results["soil window (all receivers)"]
    t_struct = results["structural, |k| <= 8 rad/m"]
    est = n_soil_pts * t_soil + (n_struct_pts - n_soil_pts) * t_struct
    n_ch_struct = len(struct) * len(src)
    n_ch_soil = len(soil) * 6 * len(src)
    mem = 16 * (n_ch_struct * p_all.size * q.size + n_ch_soil * p_soil.size * q.size)
    print(f"\nseed grid {args.case}: N = {grid.n}, dk = {grid.dk:.4g} rad/m, band |f~| <= {wmax / 2 / np.pi:.1f} Hz "
          f"({q.size} columns), soil k window |k| <= {K_soil:.3g} rad/m ({p_soil.size} rows)")
    print(f"points to evaluate (half grid by H(-k,-w) = conj H): soil window {n_soil_pts}, structural "
          f"{n_struct_pts}")
    print(f"extrapolated wall time on this machine: {est:.0f} s (budget 60 s); stored result "
          f"{mem / 2**30:.1f} GiB complex128 (budget 4 GB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
