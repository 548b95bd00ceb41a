"""Issue 18, items 1-2: ``--fresh`` recomputes what a command would otherwise load, and the caches delete only
files the package wrote (a cache root pointed at a folder the user owns keeps every file of the user's).

The study tests use the fake evaluator of tests/optim/study_fakes.py (it keeps its "Green's functions" in the
study's Store); the main job's ``--fresh`` is checked on :func:`optim.workflow.objective_for` with its loaders and
the objective replaced by recorders, since the real quick objective takes tens of seconds to compute.
"""
from __future__ import annotations

import dataclasses
import os
import types

import numpy as np
import pytest

from pip_tunnel.store import Store, is_package_folder, is_store_file, save_arrays
from tests.optim.study_fakes import counts
from tests.optim.study_files import AXES_2x2, counter, run_quietly, study_file  # noqa: F401  (counter: a fixture)


def _user_files(root):
    """A folder the user owns, laid out like a cache: .npz files in key-like folders, a header.json that is not
    the package's in lattice/x/, a plain file; returns {path: bytes}."""
    files = {
        root / ("a" * 64) / "chunk_0000.npz": None,
        root / "data" / "measurements.npz": None,
        root / "lattice" / "x" / "header.json": b'{"written_by": "me", "arrays": {}}',
        root / "lattice" / "x" / "notes.txt": b"mine",
        root / "objective" / "y" / "header.json": b"not json",
        root / "README.txt": b"my folder",
    }
    for p, data in files.items():
        p.parent.mkdir(parents=True, exist_ok=True)
        if data is None:
            np.savez(p, x=np.arange(1000.0))
        else:
            p.write_bytes(data)
    return {p: p.read_bytes() for p in files}


def _assert_intact(files):
    for p, data in files.items():
        assert p.is_file() and p.read_bytes() == data, f"user file {p} was deleted or changed"


# ---- the keyed Store -------------------------------------------------------------------------------------
def test_store_clear_and_trim_delete_only_their_own_entries(tmp_path):
    user = _user_files(tmp_path)
    store = Store(tmp_path)
    ours = [store.save("b" * 64, f"e{i}", {"x": np.full(5000, float(i))}) for i in range(3)]
    assert all(is_store_file(p) for p in ours) and not is_store_file(tmp_path / "data" / "measurements.npz")
    for i, p in enumerate(ours):
        os.utime(p, (1e9 + i, 1e9 + i))  # least recently used first: e0, then e1
    assert store.size() == sum(p.stat().st_size for p in ours)  # the user's files are not counted
    assert store.trim(ours[2].stat().st_size) == 2 and [p.exists() for p in ours] == [False, False, True]
    _assert_intact(user)
    assert store.clear() >= 1 and not any(p.exists() for p in ours)
    _assert_intact(user)


# ---- the study runner: cache_dir pointing at the user's folder ------------------------------------------
def test_study_cache_dir_with_a_limit_and_fresh_keeps_the_users_files(tmp_path, counter):
    """A study file whose ``cache_dir = "../../x"`` names a folder of the user's, with ``cache_limit_GB`` and
    ``--fresh``: the package's entries are trimmed and cleared, every file of the user's stays."""
    mine = tmp_path / "x"
    user = _user_files(mine)
    (tmp_path / "a" / "b").mkdir(parents=True)
    s = study_file(tmp_path / "a" / "b", AXES_2x2, study='cache_dir = "../../x"\ncache_limit_GB = 1e-9')
    run_quietly(s, tmp_path / "out")
    _assert_intact(user)
    # the package's own saved folder (as optim.workflow keeps them) is trimmed and removed; the user's is not
    ours = save_arrays(mine / "lattice" / "ours", {"a": np.zeros(10)}, {}, kind="test")
    run_quietly(s, tmp_path / "out", fresh=True)
    assert not ours.exists()
    _assert_intact(user)
    assert len(counts(counter)["eval"]) == 8  # --fresh evaluated every point again


def test_study_fresh_in_its_own_cache_and_out_folder_removes_only_the_packages_files(tmp_path, counter):
    """``--fresh`` with the default cache OUT/cache: the Store's entries, the package's saved folders and each
    point's GA checkpoint are removed (nothing resumes from them); other files in OUT and OUT/cache stay."""
    s = study_file(tmp_path, AXES_2x2)
    out = tmp_path / "out"
    run_quietly(s, out)
    user = _user_files(out / "cache")
    (out / "points" / "0000" / "mine.npz").write_bytes(b"user data")
    ckpt = Store(out).save("c" * 64, "ga_checkpoint", {"x": np.zeros(3)})  # a verified store file
    ckpt = ckpt.rename(out / "points" / "0000" / "ga_checkpoint.npz")
    folder = save_arrays(out / "cache" / "objective" / "ours", {"a": np.zeros(10)}, {}, kind="test")
    assert is_package_folder(folder)
    r = run_quietly(s, out, fresh=True)
    assert r.extra["computed"] == 4 and len(counts(counter)["greens"]) == 8  # 4 sets, then 4 again
    assert not folder.exists() and not ckpt.exists()
    assert (out / "points" / "0000" / "mine.npz").read_bytes() == b"user data"
    _assert_intact(user)


# ---- the main job: --fresh loads nothing -----------------------------------------------------------------
def test_objective_for_fresh_calls_no_loader(tmp_path, monkeypatch):
    """``tunnelvib run --fresh``: :func:`optim.workflow.objective_for` reads neither the cached objective nor the
    cached lattice, computes both and replaces the folders; without ``fresh`` the cached objective is loaded."""
    import dva_coupling.objective as objective_mod
    import pip_tunnel.moving_frame.lattice as lattice_mod

    from optim import workflow
    from optim.cases import load_case

    calls = {"cached": [], "computed": 0, "saved": [], "loaded": 0}

    @dataclasses.dataclass
    class FakeLattice:
        kernel_ff: object = None
        kernel_strip: object = None
        kernel_rails: object = None
        struct: object = None
        strip: object = None

    names = ("struct", "strip", "kernel_ff", "kernel_strip", "kernel_rails")

    def fake_save_lattice(lat, path):  # the folder format's one file per array, which objective_for maps back
        calls["saved"].append(path)
        path.mkdir(parents=True, exist_ok=True)
        for n in names:
            np.save(path / f"{n}.npy", np.zeros(3))

    reloaded = types.SimpleNamespace(case=types.SimpleNamespace(lattice=FakeLattice("ff", "strip", "rails"),
                                                                strip_resp=np.zeros(3)))

    class FakeObjective:
        def __init__(self, *args, lattice=None, **kw):
            calls["computed"] += 1
            self.case = types.SimpleNamespace(lattice=FakeLattice())

        def save(self, path, lattice_folder=None):
            calls["saved"].append(path)
            calls["named"] = lattice_folder

    def fake_cached(path, load, progress, what):
        calls["cached"].append(path)
        return "cached objective" if "objective" in str(path) else None

    monkeypatch.setattr(workflow, "_cached", fake_cached)
    monkeypatch.setattr(objective_mod, "EnergyObjective", FakeObjective)
    monkeypatch.setattr(objective_mod, "load_objective", lambda path: calls.__setitem__("loaded", 1) or reloaded)
    import dva_coupling.hosts.floor as floor_mod

    def fake_lattice(*args, **kw):
        calls["computed"] += 1
        return FakeLattice()

    monkeypatch.setattr(lattice_mod, "save_lattice", fake_save_lattice)
    monkeypatch.setattr(floor_mod, "floor_host_lattice", fake_lattice)
    case = load_case("H25", quick=True)
    obj, path = workflow.objective_for(case, cache_root=tmp_path, fresh=True)
    # the lattice computed once, the objective on it (FakeObjective counts too)
    assert calls["cached"] == [] and calls["computed"] == 2 and obj is reloaded
    # the lattice first (written, mapped back and freed before the forces), then the objective
    assert [p.parent.name for p in calls["saved"]] == ["lattice", "objective"]
    assert calls["named"] == calls["saved"][0]  # the objective names the lattice folder for its kernels
    obj, _ = workflow.objective_for(case, cache_root=tmp_path)
    assert obj == "cached objective" and calls["computed"] == 2


def test_run_job_passes_fresh_to_the_objective_and_the_ga(tmp_path, monkeypatch):
    """``design_job(..., fresh=True)`` asks :func:`objective_for` for a fresh computation (and run_ga, which
    removes the GA checkpoint, gets ``fresh`` as before)."""
    from optim import workflow
    from optim.cases import load_case
    from optim.cli import load_jobs

    load_jobs()  # the jobs register in the order of JOB_MODULES (tests/cli/test_registry.py checks it)
    from optim.cli.run import DesignConfig, design_job

    seen = {}

    class Stop(Exception):
        pass

    def fake_objective_for(case, *, cache_root=None, progress=None, fresh=False, saves=None):
        seen["objective"] = fresh
        raise Stop

    monkeypatch.setattr(workflow, "objective_for", fake_objective_for)
    with open(os.devnull, "w") as log, pytest.raises(Stop):
        design_job(DesignConfig(load_case("H25", quick=True)), tmp_path / "out", fresh=True, log=log)
    assert seen == {"objective": True}
