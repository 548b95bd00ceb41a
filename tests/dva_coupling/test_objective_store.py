"""EnergyObjective.save / load in the package's folder format (pip_tunnel.store.arrays): a damaged saved objective
is recomputed, never used; a folder of user files is never replaced."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from dva_coupling.objective import load_objective
from pip_tunnel.store import CacheWarning, ForeignFolderError, load_cached


def test_damaged_saved_objective_warns_and_is_rebuilt(quick_objective, tmp_path):
    """One flipped byte in a saved array (the forces) is caught on a plain load: load_cached warns once naming the
    folder and removes it; the objective saved afresh loads, without a warning, with the same energy."""
    path = quick_objective.save(tmp_path / "obj")
    f = path / "forces.npy"
    data = bytearray(f.read_bytes())
    data[-5] ^= 0x01
    f.write_bytes(bytes(data))
    with pytest.warns(CacheWarning) as rec:
        assert load_cached(path, load_objective, what="cached energy objective") is None
    assert len(rec) == 1 and str(path) in str(rec[0].message) and "forces.npy" in str(rec[0].message)
    assert not path.exists()
    quick_objective.save(path)
    with warnings.catch_warnings():
        warnings.simplefilter("error", CacheWarning)
        back = load_cached(path, load_objective)
    assert back.energy() == quick_objective.energy()


def test_save_over_user_files_is_refused(quick_objective, tmp_path):
    """EnergyObjective.save onto a folder of user files raises ForeignFolderError naming it; the files stay."""
    user = tmp_path / "my_results"
    user.mkdir()
    (user / "thesis.tex").write_text("chapter 1")
    np.save(user / "data.npy", np.arange(3))
    with pytest.raises(ForeignFolderError, match="my_results"):
        quick_objective.save(user)
    assert (user / "thesis.tex").read_text() == "chapter 1" and np.array_equal(np.load(user / "data.npy"), np.arange(3))
    path = quick_objective.save(tmp_path / "obj")
    assert quick_objective.save(path) == path  # a folder the package wrote is replaced (a refreshed cache)


def test_objective_names_the_lattice_folder_of_its_kernels(quick_objective, tmp_path):
    """``save(lattice_folder=...)`` (what ``optim.workflow.objective_for`` does): the objective's folder holds no
    kernel files, names the lattice folder its mapped kernels come from, and loads with the same kernels and
    energies as a self-contained save. A lattice folder that was replaced since (another header hash), or is gone,
    makes the objective damaged (recomputed by a cache), never silently used; a folder that is not where the
    kernels are mapped from is refused at save time."""
    import copy
    import dataclasses

    from dva_coupling import Absorber, AbsorberRow
    from pip_tunnel.moving_frame.lattice import load_lattice, save_lattice
    from pip_tunnel.store.integrity import DamagedEntry

    lpath = save_lattice(quick_objective.case.lattice, tmp_path / "lattice" / "L")
    obj = copy.copy(quick_objective)
    obj.case = dataclasses.replace(quick_objective.case, lattice=load_lattice(lpath))
    path = obj.save(tmp_path / "objective" / "O", lattice_folder=lpath)
    assert not any((path / f"{n}.npy").exists() for n in ("kernel_ff", "kernel_strip", "kernel_rails"))
    whole = quick_objective.save(tmp_path / "whole")
    named, alone = load_objective(path), load_objective(whole)
    for n in ("kernel_ff", "kernel_strip", "kernel_rails"):
        assert np.array_equal(getattr(named.case.lattice, n), getattr(alone.case.lattice, n))
    row = AbsorberRow(Absorber(800.0, 31.0, 20e3), y=-2.95, spacing=4.5, count=15)
    assert named.energy(row) == alone.energy(row) and named.energy() == alone.energy()
    with pytest.raises(ValueError, match="not where the objective's kernel_ff is mapped from"):
        obj.save(tmp_path / "objective" / "P", lattice_folder=whole)
    lat2 = dataclasses.replace(quick_objective.case.lattice, meta=dict(quick_objective.case.lattice.meta, again=1))
    save_lattice(lat2, lpath)  # the same key recomputed: other header, same kernels
    with pytest.raises(DamagedEntry, match="not the folder this entry was written against"):
        load_objective(path)
    import shutil

    shutil.rmtree(lpath)
    with pytest.raises(DamagedEntry, match="is gone"):
        load_objective(path)
