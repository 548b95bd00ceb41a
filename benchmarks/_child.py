"""One case per child process, so that each benchmark row starts cold (imports, numba caches in memory, BLAS).

The child prints one line ``RESULT {json}``; the parent reads the last such line.
"""
from __future__ import annotations

import json
import subprocess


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
