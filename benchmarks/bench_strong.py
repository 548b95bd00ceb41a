"""Benchmark of the strong-coupling product (dva_coupling.strong._Operator): one GMRES product and one whole solve,
the numba kernels against the NumPy code they replaced.

Run: ``python benchmarks/bench_strong.py [--repeat 30] [--solves 3] [--full]`` (``--full``: the seed grid instead of
the quick one; a few minutes and ~6 GB to build).

On the quick H25 realisation (``EnergyObjective.seed_case("H25", quick=True, excitation="realisation", seed=1)``,
built in this process, ~20 s) and the row of 15 absorbers ``AbsorberRow(Absorber(800, 31, 20e3), y=-2.95,
spacing=2.0, count=15)``, in this process:

* the two kernels (``_floor_load_kernel``, ``_axle_field_kernel``) against their NumPy twins
  (tests/twins/naive_strong.py), on the operator's arrays;
* one product F ↦ F + T δZ(F) of the operator against the twin operator (the product as strong.py computed it
  before the kernels: skew views, BLAS, a solve per product), with the BLAS library's default threads and with
  one (threadpoolctl), and the largest relative difference of the two on random forces;
* one whole ``strong_coupling(obj, row, tol=1e-4)``, the operator against the twin operator (swapped in for the
  run), and the difference of their strong insertion losses [dB].

Noisy on a shared machine: the best of ``--repeat`` runs is reported, with the load average before and after.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import best  # noqa: E402  (the benchmarks folder is not a package)


def _load() -> str:
    return "load average " + " ".join(f"{x:.2f}" for x in os.getloadavg()) + f" on {os.cpu_count()} cores"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=30, help="runs per product timing (the best is kept)")
    ap.add_argument("--solves", type=int, default=3, help="runs per whole solve (the best is kept)")
    ap.add_argument("--full", action="store_true", help="the seed grid (N = 2048) instead of the quick one")
    args = ap.parse_args(argv)
    from threadpoolctl import threadpool_limits

    from dva_coupling import Absorber, AbsorberRow, EnergyObjective
    from dva_coupling import strong
    from tests.dva_coupling.test_strong_kernels import _operators
    from tests.twins.naive_strong import TwinOperator, axle_field_twin

    print(_load())
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        obj = EnergyObjective.seed_case("H25", quick=not args.full, excitation="realisation", seed=1)
    print(f"{'full' if args.full else 'quick'} H25 realisation objective built in {time.perf_counter() - t0:.1f} s")
    row = [AbsorberRow(Absorber(800.0, 31.0, 20e3), y=-2.95, spacing=2.0, count=15)]
    op, twin = _operators(obj, row)
    rng = np.random.default_rng(0)
    vec = rng.standard_normal(op.n_q * 2 * op.na) + 1j * rng.standard_normal(op.n_q * 2 * op.na)
    forces = op.unpack(vec)
    print(f"shapes: n_p = {2 * op.J + 1}, M = {op.M}, n_q = {op.n_q}, {op.na} axles, {op.d.shape[1]} absorbers")
    t0 = time.perf_counter()
    op(vec)                                                    # compile or load the kernels
    print(f"first product (numba load or compile) {time.perf_counter() - t0:.2f} s")

    tp = op.absorber_spectrum(op.absorber_forces(op.z0(forces)))
    rows = []
    for threads in (None, 1):
        with threadpool_limits(threads):
            label = "default" if threads is None else str(threads)
            k = {"floor load": (lambda: op.floor_load(forces), lambda: twin.floor_load(forces)),
                 "axle field": (lambda: op.axle_field(tp),
                                lambda: axle_field_twin(op.ph_axle, op.hy, op.scale, tp, op.j0)),
                 "product": (lambda: op(vec), lambda: twin(vec))}
            for name, (new, old) in k.items():
                t_new, t_old = best(new, args.repeat), best(old, args.repeat)
                rows.append((name, label, t_new, t_old))
    print(f"\n{'step':12s} {'BLAS threads':>12s} {'kernels [ms]':>13s} {'NumPy twin [ms]':>16s} {'ratio':>7s}")
    for name, label, t_new, t_old in rows:
        print(f"{name:12s} {label:>12s} {t_new * 1e3:13.3f} {t_old * 1e3:16.3f} {t_old / t_new:6.2f}x")
    diff = 0.0
    for _ in range(5):
        v = rng.standard_normal(vec.size) + 1j * rng.standard_normal(vec.size)
        a, b = op(v), twin(v)
        diff = max(diff, float(np.abs(a - b).max() / np.abs(b).max()))
    print(f"product: max |new − twin| / max |twin| over 5 random force vectors = {diff:.1e}")
    print(_load())

    def solve(cls):
        saved = strong._Operator
        strong._Operator = cls                                 # the twin swapped in for this run only
        try:
            return strong.strong_coupling(obj, row, tol=1e-4)
        finally:
            strong._Operator = saved

    print(f"\nwhole strong_coupling(tol = 1e-4), best of {args.solves}:")
    for threads in (None, 1):
        with threadpool_limits(threads):
            res = {}
            for name, cls in (("kernels", strong._Operator), ("NumPy twin", TwinOperator)):
                t = []
                for _ in range(args.solves):
                    t0 = time.perf_counter()
                    res[name] = solve(cls)
                    t.append(time.perf_counter() - t0)
                res[name + " s"] = min(t)
        a, b = res["kernels"], res["NumPy twin"]
        print(f"  BLAS threads {'default' if threads is None else threads}: kernels {res['kernels s']:.3f} s, "
              f"NumPy twin {res['NumPy twin s']:.3f} s, ratio {res['NumPy twin s'] / res['kernels s']:.2f}x "
              f"({a.iterations} and {b.iterations} products); IL strong {a.insertion_loss_strong:.9f} dB, "
              f"difference {a.insertion_loss_strong - b.insertion_loss_strong:.1e} dB")
    print(_load())
    return 0


if __name__ == "__main__":
    sys.exit(main())
