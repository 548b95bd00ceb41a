"""Shared by the benchmarks: the best-of-n timer, and one case per child process so that each benchmark row starts
cold (imports, numba caches in memory, BLAS); a child prints one line ``RESULT {json}``, the parent reads the last.
"""
from __future__ import annotations

import json
import subprocess
import time


def best(f, repeat: int = 3) -> float:
    """Shortest wall time of ``repeat`` calls of ``f()`` [s] (the least disturbed by other load)."""
    t = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        t.append(time.perf_counter() - t0)
    return min(t)


def emit(result: dict) -> None:
    """Print a child's result in the form :func:`run_child` reads."""
    print("RESULT " + json.dumps(result, default=float), flush=True)


def run_child(name: str, cmd: list[str], env: dict) -> dict | None:
    """Run ``cmd`` and return its result, or None after printing the child's exit code and stderr tail."""
    p = subprocess.run(cmd, env=env, capture_output=True, text=True)
    line = [ln for ln in p.stdout.splitlines() if ln.startswith("RESULT ")]
    if p.returncode or not line:
        print(f"{name}: FAILED (exit {p.returncode})\n{p.stderr[-3000:]}")
        return None
    return json.loads(line[-1][7:])
