"""Interrupted command-line runs (subprocesses): Ctrl-C exits 130 with advice and keeps the finished chunks;
kill -9 at random moments never keeps a rerun from completing with the arrays of an uninterrupted run."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from pip_tunnel.store import Store

ROOT = Path(__file__).resolve().parents[2]
ENV = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
JOB_ARGS = {"pip": (["pip", "--quick"], "pip_point_load.npz"),
            "passby": (["passby", "--quick"], "passby_H25.npz"),
            "run": (["run", "--quick"], "results.npz")}


def _default_sigint() -> None:
    # a child of a background job inherits SIGINT ignored; the test needs the default (KeyboardInterrupt)
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(args, out: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "optim.cli", *args, "--out", str(out)], cwd=ROOT, env=ENV,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=_default_sigint)


def _run_to_end(args, out: Path) -> float:
    t = time.perf_counter()
    p = _start(args, out)
    so, se = p.communicate(timeout=900)
    assert p.returncode == 0, se[-3000:]
    return time.perf_counter() - t


def _arrays(path: Path) -> dict:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _assert_equal_arrays(a: dict, b: dict) -> None:
    assert set(a) == set(b)
    for k in a:
        x, y = a[k], b[k]
        assert x.dtype == y.dtype and x.shape == y.shape, k
        nan = x.dtype.kind in "fc"
        assert np.array_equal(x, y, equal_nan=nan), k


def test_ctrl_c_exits_130_and_keeps_finished_chunks(tmp_path):
    """SIGINT after the first chunk is on disk: 'interrupted; run the same command again to resume' on stderr,
    no traceback, exit status 130, and the finished chunk loads and verifies."""
    out = tmp_path / "o"
    p = _start(["pip", "--quick"], out)
    deadline = time.monotonic() + 600
    while not list(out.glob("cache/pip_point_load/*/chunk_*.npz")):
        assert p.poll() is None, p.communicate()[1][-3000:]
        assert time.monotonic() < deadline
        time.sleep(0.02)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=300)
    assert p.returncode == 130, err[-3000:]
    assert "interrupted; run the same command again to resume" in err and "Traceback" not in err
    s = Store(out / "cache" / "pip_point_load")
    assert s.entries() and all(s.load(k, n) is not None for k, n in s.entries())
    assert not (out / "pip_point_load.npz").exists()  # it did stop before the end


def _kill_trials(job: str, seeds, tmp_path: Path, kills_per_trial: int = 1) -> None:
    """Reference run; then per seed: kill -9 at moments drawn from default_rng(seed) within the reference's
    duration (several kills in a row if asked), rerun to the end, compare every array with the reference."""
    args, npz = JOB_ARGS[job]
    ref_dir = tmp_path / "ref"
    # the kill moments are drawn within the duration of a run whose numba kernels are already compiled: on a
    # fresh checkout the first run also compiles them, and the later runs could all end before their kill
    _run_to_end(args, tmp_path / "warm_up")
    duration = _run_to_end(args, ref_dir)
    ref = _arrays(ref_dir / npz)
    landed = 0
    for seed in seeds:
        out = tmp_path / f"seed{seed}"
        rng = np.random.default_rng(seed)
        for t_kill in rng.uniform(0.05, 0.95, kills_per_trial) * duration:
            p = _start(args, out)
            try:
                p.wait(timeout=t_kill)
            except subprocess.TimeoutExpired:
                p.send_signal(signal.SIGKILL)
                p.wait()
                landed += 1
        _run_to_end(args, out)
        _assert_equal_arrays(_arrays(out / npz), ref)
    assert landed >= 1  # at least one run was really killed midway


@pytest.mark.filterwarnings("ignore::UserWarning")
@pytest.mark.parametrize("job, seeds", [("pip", (0, 1)), ("passby", (2,)), ("run", (3,))])
def test_kill_9_then_rerun_equals_uninterrupted(job, seeds, tmp_path):
    """kill -9 at a random moment of ``tunnelvib pip --quick`` / ``passby --quick`` / ``run --quick`` (the main
    job: Green's functions, GA, final pass-by): the rerun completes and its arrays, the GA's design and history
    included, equal those of an uninterrupted run exactly (atomic cache files and GA checkpoints)."""
    _kill_trials(job, seeds, tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("job, seeds", [("pip", range(3, 9)), ("passby", range(3, 6)), ("run", range(4, 7))])
def test_kill_9_repeatedly_then_rerun_equals_uninterrupted(job, seeds, tmp_path):
    """Heavier variant: three kills in a row per seed before the rerun."""
    _kill_trials(job, seeds, tmp_path, kills_per_trial=3)
