"""Benchmark of a whole seed case through the main job (``tunnelvib run CASE``): time and peak memory per stage.

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_case.py [--cases H25 ...] [--quick] [--excitation E]
[--workers W] [--warm] [--new-design] [--strong-realisations N] [--out DIR]``.

Each case runs :func:`optim.cli.run.design_job` into a fresh folder ``--out``/CASE (its cache removed first,
so the Green's functions, forces, GA 50 × 150 and the final pass-by are all computed), one case per child
process so that the peak memory is that case's alone. ``--warm`` runs the same command a second time into the
same folder (the rerun of a finished or killed job: the cached objective is memory-mapped, the GA checkpoint and
the final pass-by are loaded). ``--new-design`` then runs it once more in the same folder with the next GA seed:
a new design on the cached Green's functions and objective (the GA runs again; the final pass-by and the
strong-coupling check come from the cache when the optimum is the same, else they are computed).

The child samples its resident memory (``/proc/self/status``: VmRSS, anonymous memory and the pages of the
memory-mapped cache it touched, and RssAnon, the anonymous part alone) every 20 ms and timestamps the job's
progress lines; the stages are cut at the lines that end them (:data:`STAGES`), and for each the wall time, the
peak resident and anonymous memory and the final resident memory are printed, with the process's
``ru_maxrss``. Budgets (issue 17): H20/H25 ≤ 120 s and ≤ 4 GB from a cold cache, S20/S25 ≤ 180 s and
≤ 5 GB, ≤ 30 s on a warm cache, on 2 cores; this machine is shared, so the 1-minute load average is printed
beside the times. ``--quick``: the coarse preset (N = 512, 35 Hz, GA 16 × 12), seconds.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import emit, run_child  # noqa: E402  (the benchmarks folder is not a package)

#: budget of a whole case from a cold start: (seconds, GB) (issue 17)
BUDGET = {"H20": (120.0, 4.0), "H25": (120.0, 4.0), "S20": (180.0, 5.0), "S25": (180.0, 5.0)}
#: budget of a rerun on a warm cache [s]
WARM_BUDGET_S = 30.0

#: the stages of the main job, each ended by the last progress line matching its pattern (a stage whose line
#: is missing, e.g. the Green's functions of a warm run, is not listed; the time before it goes to the next)
STAGES = (
    ("Green's functions (lattice)", r"lattice: columns (\d+)/\1,"),
    ("lattice: write to cache, memory-map", r"Green's functions written to the cache and memory-mapped"),
    ("wheel/rail forces", r"wheel/rail forces"),
    ("objective tables", r"Green's functions and forces: \d+ s$"),
    ("objective: write to cache, memory-map", r"energy objective written to the cache"),
    ("objective: load from cache", r"energy objective .*loaded from the cache"),
    ("GA (geometry tables on first use)", r"GA generation (\d+)/\1:"),
    ("final pass-by", r"final pass-by with and without the optimum: |final pass-by: loaded from the cache"),
    ("strong-coupling check (issue 20)", r"strong coupling of the optimum over \d+ profile realisations: |"
                                         r"strong coupling \(\d+ realisations\): loaded from the cache"),
    ("figures and files", None),
)


class _TimedLog:
    """A text stream that keeps each progress line with the time it arrived (the clock of the RSS samples)."""

    def __init__(self, fh, t0):
        self.fh, self.t0, self.lines, self._buf = fh, t0, [], ""

    def write(self, s):
        self.fh.write(s)
        self._buf += s
        while "\n" in self._buf:
            line, self._buf = self._buf.split("\n", 1)
            self.lines.append((time.perf_counter() - self.t0, line))
        return len(s)

    def flush(self):
        self.fh.flush()


def _rss() -> tuple[int, int]:
    """Resident memory of this process and its anonymous part [bytes] (Linux; zeros elsewhere): the rest are
    pages of files, mostly the memory-mapped cache (clean, given back by the kernel under memory pressure)."""
    try:
        with open("/proc/self/status") as fh:
            kb = {k: int(v.split()[0]) for k, v in (ln.split(":", 1) for ln in fh) if k in ("VmRSS", "RssAnon")}
        return kb["VmRSS"] * 1024, kb["RssAnon"] * 1024
    except (OSError, ValueError, KeyError):
        return 0, 0


def stage_table(lines, samples, total) -> list[dict]:
    """Stages of the job from its timestamped progress ``lines`` and RSS ``samples`` [(t, (rss, anonymous))]."""
    ends = []
    for name, pat in STAGES:
        if pat is None:
            ends.append((name, total))
            continue
        hits = [t for t, line in lines if re.search(pat, line.split("] ", 1)[-1])]
        if hits:
            ends.append((name, hits[-1]))
    rows, start = [], 0.0
    for name, end in ends:
        seg = [r for t, r in samples if start <= t <= end] or [(0, 0)]
        rows.append({"stage": name, "s": end - start, "peak_GB": max(r for r, _ in seg) / 1e9,
                     "peak_anon_GB": max(a for _, a in seg) / 1e9, "end_GB": seg[-1][0] / 1e9})
        start = end
    return rows


def run_one(name: str, *, quick: bool, excitation: str, workers: int, out: Path, warm: bool,
            strong: int | None = None, new_design: bool = False) -> dict:
    """The main job of one case in this process; returns the stage table, peak memory [GB] and the result.
    ``new_design`` (with ``warm``): the next GA seed, in the same folder."""
    import resource
    from dataclasses import replace

    from optim.cases import Case
    from optim.cli.run import DesignConfig, design_job

    case = Case.preset(name, quick=quick).with_(excitation=excitation)
    if new_design:
        case = case.with_(ga=replace(case.ga, seed=case.ga.seed + 1))
    folder = out / name
    if not warm:
        if folder.exists():
            shutil.rmtree(folder)                            # cold start: no objective cache, no GA checkpoint
        folder.mkdir(parents=True)
    samples, done = [], threading.Event()
    t0 = time.perf_counter()

    def sample():
        while not done.is_set():
            samples.append((time.perf_counter() - t0, _rss()))
            done.wait(0.02)

    th = threading.Thread(target=sample, daemon=True)
    th.start()
    log_name = "progress_new_design.log" if new_design else "progress_warm.log" if warm else "progress.log"
    with open(folder / log_name, "w") as fh:
        log = _TimedLog(fh, t0)
        extra = {} if strong is None else {"strong_realisations": strong}
        res = design_job(DesignConfig(case, workers=workers, **extra), folder, log=log)
    total = time.perf_counter() - t0
    done.set()
    th.join()
    bg = [line.split("] ", 1)[-1] for _, line in log.lines if "in the background" in line]
    s = res.extra["summary"]
    return {"case": name, "quick": quick, "warm": warm, "new_design": new_design, "excitation": excitation,
            "workers": workers, "ga_seed": case.ga.seed,
            "total_s": total, "stages": stage_table(log.lines, samples, total), "background": bg,
            "peak_rss_GB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6,
            "IL_dB": s["insertion_loss_dB"], "design": s["design"], "evaluations": s["ga"]["evaluations"],
            "load_1min": os.getloadavg()[0], "strong_realisations": strong}


def _print(r: dict) -> None:
    sec, gb = (WARM_BUDGET_S, None) if r["warm"] else BUDGET[r["case"]]
    what = (f"new design on a warm cache, GA seed {r['ga_seed']}" if r.get("new_design") else
            "warm rerun" if r["warm"] else "cold cache")
    print(f"{r['case']} ({what}{', quick preset' if r['quick'] else ''}): total {r['total_s']:.1f} s, peak resident "
          f"memory {r['peak_rss_GB']:.2f} GB (ru_maxrss); budget {sec:.0f} s"
          + (f" and {gb:.0f} GB" if gb else "") + f"; load {r['load_1min']:.1f}")
    print(f"    {'stage':<40} {'time [s]':>9} {'peak [GB]':>10} {'anonymous':>10} {'end [GB]':>9}")
    for row in r["stages"]:
        print(f"    {row['stage']:<40} {row['s']:9.1f} {row['peak_GB']:10.2f} {row['peak_anon_GB']:10.2f} "
              f"{row['end_GB']:9.2f}")
    for line in r["background"]:
        print(f"    ({line})")
    d = r["design"] if isinstance(r["design"], dict) else r["design"][0]
    print(f"    IL = {r['IL_dB']:.2f} dB at y_d = {d['y_d']:.2f} m, l_d = {d['l_d']:.1f} m, f_d = {d['f_d']:.2f} Hz, "
          f"c_d = {d['c_d'] / 1e3:.2f} kN s/m ({r['evaluations']} evaluations)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="+", default=["H25"], choices=list(BUDGET))
    ap.add_argument("--quick", action="store_true", help="the coarse preset (N = 512, 35 Hz, GA 16 x 12)")
    ap.add_argument("--excitation", default="expected", choices=["expected", "realisation"])
    ap.add_argument("--workers", type=int, default=0, help="GA process pool (0: serial, as the default job)")
    ap.add_argument("--warm", action="store_true", help="then rerun each case in its folder (warm cache)")
    ap.add_argument("--new-design", action="store_true",
                    help="then run each case in its folder with the next GA seed (a new design, warm cache)")
    ap.add_argument("--strong-realisations", type=int, default=None,
                    help="profile realisations of the job's strong-coupling check (default: the job's; 0: none)")
    ap.add_argument("--out", type=Path, default=Path("/tmp/tunnelvib_bench_case"))
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--child-warm", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--child-new-design", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        emit(run_one(args.child, quick=args.quick, excitation=args.excitation, workers=args.workers, out=args.out,
                     warm=args.child_warm, strong=args.strong_realisations, new_design=args.child_new_design))
        return 0
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", PYTHONPATH=str(ROOT))
    print(f"bench_case: {'quick' if args.quick else 'full'} preset, excitation {args.excitation}, "
          f"workers {args.workers}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}")
    rows, wanted = [], 0
    for name in args.cases:
        runs = [(False, False)] + ([(True, False)] if args.warm else []) + ([(True, True)] if args.new_design else [])
        for warm, new in runs:
            wanted += 1
            cmd = [sys.executable, __file__, "--child", name, "--excitation", args.excitation, "--workers",
                   str(args.workers), "--out", str(args.out)] + (["--quick"] if args.quick else []) \
                + (["--child-warm"] if warm else []) + (["--child-new-design"] if new else []) \
                + ([] if args.strong_realisations is None else ["--strong-realisations", str(args.strong_realisations)])
            r = run_child(name, cmd, env)
            if r is None:
                break
            rows.append(r)
            _print(r)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "bench_case.json").write_text(json.dumps(rows, indent=2, default=float))
    return 0 if len(rows) == wanted else 1


if __name__ == "__main__":
    sys.exit(main())
