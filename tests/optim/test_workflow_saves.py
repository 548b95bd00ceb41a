"""optim.workflow.BackgroundSaves: cache folders written while the job goes on, their errors never lost."""
from __future__ import annotations

import threading

import pytest

from optim.workflow import BackgroundSaves


def test_a_background_write_runs_beside_the_job_and_is_waited_for():
    started, release, done = threading.Event(), threading.Event(), []

    def write(x):
        started.set()
        release.wait(10)
        done.append(x)

    lines = []
    with BackgroundSaves(lines.append) as saves:
        saves.submit("Green's functions", write, 1)
        assert started.wait(10) and done == []  # the job goes on while the folder is written
        release.set()
    assert done == [1] and lines and "Green's functions: written to the cache in the background" in lines[0]


def test_an_error_of_a_background_write_is_raised_when_the_block_ends():
    def fail():
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        with BackgroundSaves() as saves:
            saves.submit("Green's functions", fail)


def test_a_disk_too_small_for_the_cache_is_reported_before_any_work(tmp_path, monkeypatch):
    """``objective_for`` with a cache on a disk without room for the case's Green's functions raises an
    OutputDirError naming the sizes before computing anything (the lattice would take a minute or more, and the
    write then fail with ENOSPC); with room, the size it checked is that of the lattice folder it then writes."""
    import shutil
    from collections import namedtuple

    import optim.workflow as wf
    from optim.cases.toml_io import load_case
    from optim.outputs import OutputDirError

    case = load_case("H25", quick=True)
    usage = namedtuple("usage", "total used free")
    seen = {}
    real = wf.check_free_space

    def spy(root, nbytes):
        seen["bytes"] = nbytes
        return real(root, nbytes)

    monkeypatch.setattr(shutil, "disk_usage", lambda p: usage(10**12, 10**12 - 10**6, 10**6))
    with pytest.raises(OutputDirError, match=r"needs about .* GB .* free"):
        wf.objective_for(case, cache_root=tmp_path / "cache")
    assert not (tmp_path / "cache" / "lattice").exists() or not any((tmp_path / "cache" / "lattice").iterdir())
    monkeypatch.undo()
    monkeypatch.setattr(wf, "check_free_space", spy)
    wf.objective_for(case, cache_root=tmp_path / "cache")
    folder = next((tmp_path / "cache" / "lattice").iterdir())
    written = sum(f.stat().st_size for f in folder.glob("*.npy"))
    # the .npy headers and the poles add kilobytes
    assert seen["bytes"] <= written <= seen["bytes"] + 2**20


def test_a_study_point_says_what_it_adds_to_the_cache(tmp_path):
    """The default evaluator's ``cache_needs`` (the study's disk check before its first point,
    optim.studies.run): a design point on an empty cache adds its Green's functions (lattice_nbytes, within
    1 MB of the folder then written) and its objective ((CACHE_PER_LATTICE_BYTE − 1) × that), named by their
    folders; a point of a fixed layout needs the Green's functions of its own floor position (another folder);
    once the objective is cached, nothing."""
    import optim.workflow as wf
    from optim.cases.toml_io import load_case

    case = load_case("H25", quick=True)
    root = tmp_path / "cache"
    need = wf.evaluate_point.cache_needs(case, "design", None, cache_root=root)
    lat, obj = root / "lattice" / wf.lattice_key(case), root / "objective" / wf.objective_key(case)
    assert set(need) == {str(lat), str(obj)}
    assert need[str(obj)] == pytest.approx((wf.CACHE_PER_LATTICE_BYTE - 1) * need[str(lat)])
    layout = {"y_d": case.design.positions[0], "l_d": 2.0, "f_d": 31.0, "c_d": 2e4, "m_d": 800.0, "count": 15}
    assert not set(wf.evaluate_point.cache_needs(case, "layout", layout, cache_root=root)) & set(need)
    wf.objective_for(case, cache_root=root)
    written = sum(f.stat().st_size for f in lat.glob("*.npy"))
    assert need[str(lat)] <= written <= need[str(lat)] + 2**20
    assert wf.evaluate_point.cache_needs(case, "design", None, cache_root=root) == {}
