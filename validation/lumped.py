"""Seeds 000, 001 and 002 (the lumped-DVA cases): each seed's reported numbers beside ours.

Run ``python validation/lumped.py [--seed 000|001|002] [--quick] [--spread [N]]``. Each seed's script
(``validation/lumped_seed00N.py``) explains its modelling choices and every difference; nothing is tuned
toward a paper number. Where a paper leaves an input open, the rows say that the value depends on it, and
how much where the package can measure it. ``--quick`` runs the GA-based rows with a small seeded GA (the
full ones take ~1-2 min); ``--spread`` adds seed 001's harvested-power spread over N inertia sets (default
60, about 8 s per set).
"""
from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # this checkout's packages (for the seed scripts), not an installed copy
SEEDS = {"000": "impact and particle absorbers", "001": "drive-train TVA and harvester", "002": "bolter miner"}


def _load(seed: str):
    spec = importlib.util.spec_from_file_location(f"lumped_seed{seed}", HERE / f"lumped_seed{seed}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def format_rows(rows) -> str:
    w0 = max(len(r[0]) for r in rows)
    lines = [f"{'quantity':<{w0}}  {'paper':>14}  {'ours':>14}  note"]
    for q, paper, ours, note in rows:
        lines.append(f"{q:<{w0}}  {_fmt(paper):>14}  {_fmt(ours):>14}  {note}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", choices=sorted(SEEDS), action="append", help="seed(s) to report (default: all)")
    ap.add_argument("--quick", action="store_true", help="small GA for the optimisation rows")
    ap.add_argument("--spread", nargs="?", type=int, const=60, default=None, metavar="N",
                    help="seed 001: sample the harvested power over N inertia sets (default 60)")
    args = ap.parse_args(argv)
    for seed in args.seed or sorted(SEEDS):
        mod = _load(seed)
        t0 = time.perf_counter()
        kwargs = {}
        if args.quick and seed in ("000", "002"):
            kwargs = dict(ga_population=16, ga_generations=12)
        if seed == "001":
            kwargs = dict(spread_sets=args.spread)
        rows = mod.report(**kwargs)
        print(f"\n== seed {seed}: {SEEDS[seed]} ({time.perf_counter() - t0:.1f} s) ==")
        print(format_rows(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
