"""Batch studies (optim.studies) with the fake evaluator of tests/optim/study_fakes.py; the command line
`tunnelvib study`: tests/cli/test_study_cli.py.

The fake is a closed form of the case values that keeps a "Green's function" array in the study's Store and
appends a line per evaluation (and per Green's-function set computed) to a counter file, so these tests count
what was computed, not just what came out.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import warnings

import numpy as np
import pytest

from optim.outputs import InputError
from optim.runners import ProcessRunner, SerialRunner
from optim.studies import StudyError, dry_run_text, load_study, load_table, run_study, write_report
from optim.studies.run import RESULT_ENTRY
from pip_tunnel.store import CacheWarning, Store, fingerprint
from tests.optim.study_fakes import counts
from tests.optim.study_files import (  # noqa: F401  (counter: a fixture)
    AXES_2x2,
    HOOKS,
    LAYOUT,
    MALFORMED_STUDIES,
    ROOT,
    counter,
    fake_env,
    run_quietly,
    study_file,
    table_text,
)

# ---- runners: one table whatever runs the points -------------------------------------------------------
def test_same_table_serially_and_on_two_local_workers(tmp_path, counter):
    """A 2 × 2 study: the table of 2 spawned workers equals the serial one (order, values, seeds)."""
    s = study_file(tmp_path, AXES_2x2)
    r1 = run_quietly(s, tmp_path / "serial", runner=SerialRunner())
    with ProcessRunner(2) as pool:
        r2 = run_quietly(s, tmp_path / "pool", runner=pool)
    a, b = table_text(tmp_path / "serial"), table_text(tmp_path / "pool")
    assert a == b and a.count("\n") == 5 and ",ok," in a
    assert r1.extra["counts"] == r2.extra["counts"] == {"ok": 4, "failed": 0, "missing": 0}
    c = counts(counter)
    assert len(c["eval"]) == 8 and len(set(c["eval"])) == 4  # each point once per study
    il = np.load(tmp_path / "pool" / "results.npz", allow_pickle=False)["insertion_loss_dB"]
    assert il.shape == (2, 2) and np.all(np.isfinite(il)) and il[0, 0] != il[1, 0]


def test_same_table_on_a_dask_local_cluster(tmp_path, counter):
    """The same 2 × 2 study on a real dask.distributed LocalCluster started here (2 single-threaded workers)."""
    distributed = pytest.importorskip("distributed", reason="dask.distributed is not installed "
                                      "(pip install 'tunnelvib[cluster]'); the cluster runner is not tested")
    from optim.runners import WORKER_ENV, DaskRunner

    s = study_file(tmp_path, AXES_2x2)
    run_quietly(s, tmp_path / "serial")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None, env={**WORKER_ENV, "PYTHONPATH": str(ROOT),
                                                               "STUDY_FAKE_COUNTER": str(counter)}) as cluster, \
            distributed.Client(cluster) as client:
        with DaskRunner(client=client) as runner:
            run_quietly(s, tmp_path / "dask", runner=runner)
            pids = {p for p in client.run(os.getpid).values()}
    assert table_text(tmp_path / "serial") == table_text(tmp_path / "dask")
    done_by = {json.loads(p.read_text())["pid"] for p in (tmp_path / "dask" / "points").glob("*.json")}
    assert done_by <= pids and os.getpid() not in done_by  # evaluated on the cluster's workers


# ---- resume ----------------------------------------------------------------------------------------
def test_a_failed_point_is_recorded_and_the_study_goes_on(tmp_path, counter):
    s = study_file(tmp_path, '"soil.young_modulus_Pa" = [1.0e8, 2.0e8]\n"fake.fail" = [false, true]')
    r = run_quietly(s, tmp_path / "out")
    assert r.extra["counts"] == {"ok": 2, "failed": 2, "missing": 0}
    t = load_table(tmp_path / "out")
    bad = [row for row in t.rows if row["status"] == "failed"]
    assert [row["fake.fail"] for row in bad] == [True, True]
    assert all(row["error"].startswith("RuntimeError: fake failure at soil.young") for row in bad)
    assert "failed,RuntimeError: fake failure" in t.csv_text()
    assert "point 1 failed: RuntimeError" in r.summary
    assert np.isnan(np.load(tmp_path / "out" / "results.npz")["insertion_loss_dB"][0, 1])
    n = len(counts(counter)["eval"])
    run_quietly(s, tmp_path / "out")  # failed points are kept as recorded ...
    assert len(counts(counter)["eval"]) == n
    run_quietly(s, tmp_path / "out", retry_failed=True)  # ... unless asked to retry them
    assert len(counts(counter)["eval"]) == n + 2


# ---- the cache -------------------------------------------------------------------------------------
def test_second_run_recomputes_nothing_and_another_study_reuses_the_cache(tmp_path, counter):
    s = study_file(tmp_path, AXES_2x2, study=f'cache_dir = "{tmp_path / "cache"}"')
    r1 = run_quietly(s, tmp_path / "a")
    r2 = run_quietly(s, tmp_path / "a")
    c = counts(counter)
    assert (r1.extra["computed"], r2.extra["computed"], r2.extra["reused"]) == (4, 0, 4)
    assert len(c["eval"]) == 4 and len(c["greens"]) == 4
    r3 = run_quietly(s, tmp_path / "b")  # new study folder, same cache: every result from the result cache
    c = counts(counter)
    assert len(c["eval"]) == 4 and len(c["greens"]) == 4
    assert (r3.extra["computed"], r3.extra["from_cache"]) == (0, 4)
    assert table_text(tmp_path / "a") == table_text(tmp_path / "b")
    assert all(json.loads(p.read_text())["from_cache"] for p in (tmp_path / "b" / "points").glob("*.json"))
    r4 = run_quietly(s, tmp_path / "c", fresh=True)  # --fresh: no result is taken from the cache
    assert r4.extra["computed"] == 4 and len(counts(counter)["eval"]) == 8
    assert table_text(tmp_path / "a") == table_text(tmp_path / "c")


def _with_case_table(path, changes: str):
    path.write_text(path.read_text().replace("[study]", f"[case]\n{changes}\n[study]"))
    return path


@pytest.mark.parametrize("change", ["axis value", "case table", "study seed", "layout", "kind", "evaluator",
                                    "package version"])
def test_any_change_of_a_points_inputs_evaluates_it_again(tmp_path, counter, monkeypatch, change):
    """The result cache is keyed on everything a point's result depends on: a study in a new folder on the same
    cache evaluates again exactly the points whose inputs changed (the others come from the cache)."""
    from optim.studies import Hooks

    cache = f'cache_dir = "{tmp_path / "cache"}"'
    run_quietly(study_file(tmp_path, AXES_2x2, study=cache), tmp_path / "first")
    assert len(counts(counter)["eval"]) == 4
    hooks, again = HOOKS, 4
    if change == "axis value":  # the two points at 1e8 Pa are the same points (index, seed, case): reused
        s, again = study_file(tmp_path, AXES_2x2.replace("2.0e8", "3.0e8"), study=cache, name="t.toml"), 2
    elif change == "case table":
        s = _with_case_table(study_file(tmp_path, AXES_2x2, study=cache, name="t.toml"),
                             '"soil.density_kg_per_m3" = 1800')
    elif change == "study seed":
        s = study_file(tmp_path, AXES_2x2, study=cache, name="t.toml", seed=2)
    elif change == "layout":
        s = study_file(tmp_path, AXES_2x2, study=cache, name="t.toml", layout=LAYOUT.replace("7.5", "7.0"))
    elif change == "kind":
        s = study_file(tmp_path, AXES_2x2, study=cache, name="t.toml", kind="design")
    elif change == "evaluator":
        s = study_file(tmp_path, AXES_2x2, study=cache, name="t.toml")
        hooks = Hooks(evaluator="tests.optim.study_fakes:evaluate_point_v2", case_module=HOOKS.case_module)
    else:  # another package version (or numerics: pip_tunnel.store.fingerprint covers both)
        import pip_tunnel.store.cache as store_cache

        s = study_file(tmp_path, AXES_2x2, study=cache, name="t.toml")
        monkeypatch.setattr(store_cache, "package_version", lambda: "0.0.0-other")
    with open(os.devnull, "w") as log:
        r = run_study(load_study(s, hooks), tmp_path / "second", log=log, plots=False, netcdf=False)
    assert len(counts(counter)["eval"]) == 4 + again
    assert (r.extra["computed"], r.extra["from_cache"]) == (again, 4 - again)


def test_a_truncated_cache_file_is_detected_and_recomputed(tmp_path, counter):
    s = study_file(tmp_path, AXES_2x2, study=f'cache_dir = "{tmp_path / "cache"}"')
    run_quietly(s, tmp_path / "a")
    store = Store(tmp_path / "cache")
    results = sorted(store.path(k, n) for k, n in store.entries() if n == RESULT_ENTRY)
    greens = sorted(store.path(k, n) for k, n in store.entries() if n == "greens")
    assert len(results) == len(greens) == 4
    for entry in (results[0], greens[0]):  # a point's kept result and a Green's-function set
        entry.write_bytes(entry.read_bytes()[:100])
    with pytest.warns(CacheWarning, match="damaged"):
        run_quietly(s, tmp_path / "b")
    c = counts(counter)
    assert len(c["eval"]) == 5  # the point of the damaged result once more, three results loaded
    assert len(c["greens"]) in (4, 5)  # its Green's functions: computed again if they were the damaged set
    assert table_text(tmp_path / "a") == table_text(tmp_path / "b")
    assert len(store.entries()) in (7, 8)  # the damaged set is gone unless that point needed it


def test_the_cache_limit_evicts_least_recently_used_entries(tmp_path, counter):
    """Each fake Green's-function entry is ~35 kB and each kept point result ~2.5 kB; an 80 kB limit keeps at most
    two Green's-function sets."""
    s = study_file(tmp_path, AXES_2x2, study="cache_limit_GB = 8.0e-5")
    run_quietly(s, tmp_path / "out")
    store = Store(tmp_path / "out" / "cache")
    kept = {k for k, n in store.entries() if n == "greens"}
    assert 0 < store.size() <= 80e3 and len(kept) == 2
    last = [fingerprint("fake-greens", young, 2000.0, speed, 80.0, 256, 3.55) for young, speed in
            ((2.0e8, 15.0), (2.0e8, 25.0))]  # the fake's keys of points 2 and 3, the most recently used
    assert kept == set(last)
    assert [r["status"] for r in load_table(tmp_path / "out").rows] == ["ok"] * 4
    n = len(store.entries())
    assert n > 2 and store.trim(1.0) == n and store.size() == 0


def test_a_study_that_would_not_fit_on_the_disk_says_so_before_its_first_point(tmp_path, counter, monkeypatch):
    """The evaluator's ``cache_needs`` summed over the points to do, each cache folder once (the default
    evaluator's: tests/optim/test_workflow_saves.py): more than the disk's free space stops the study before any
    point is evaluated, naming the sizes; folders that points share are counted once; within the free space the
    study runs."""
    import shutil
    from collections import namedtuple

    from optim.outputs import OutputDirError
    from tests.optim import study_fakes

    usage = namedtuple("usage", "total used free")
    monkeypatch.setattr(shutil, "disk_usage", lambda p: usage(10**13, 10**13 - 10**12, 10**12))
    s = study_file(tmp_path, AXES_2x2)
    own = lambda case, kind, layout, *, cache_root, seed: {f"greens-{seed}": 4e11}  # noqa: E731
    monkeypatch.setattr(study_fakes.evaluate_point, "cache_needs", own, raising=False)
    with pytest.raises(OutputDirError, match=r"4 points to do add about 1600\.0 GB .*\(4 folders\).* 1000\.0 GB "
                                             r"free"):
        run_quietly(s, tmp_path / "out")
    assert not counts(counter)["eval"] and not list((tmp_path / "out" / "points").glob("*.json"))
    shared = lambda case, kind, layout, *, cache_root, seed: {"greens": 4e11}  # noqa: E731
    monkeypatch.setattr(study_fakes.evaluate_point, "cache_needs", shared)
    assert run_quietly(s, tmp_path / "out").extra["counts"] == {"ok": 4, "failed": 0, "missing": 0}


def test_two_concurrent_studies_on_one_cache(tmp_path, counter):
    """Two study processes fill one cache at once: both succeed with equal tables and every entry verifies."""
    s = study_file(tmp_path, '"soil.young_modulus_Pa" = [1.0e8, 2.0e8, 3.0e8]\n"run.speed_m_per_s" = [15.0, 25.0]')
    cache = tmp_path / "shared"
    code = ("import sys; from optim.studies import load_study, run_study; "
            "run_study(load_study(sys.argv[1]), sys.argv[2], cache_dir=sys.argv[3], plots=False, netcdf=False)")
    procs = [subprocess.Popen([sys.executable, "-c", code, str(s), str(tmp_path / n), str(cache)], cwd=ROOT,
                              env=fake_env(counter, STUDY_FAKE_SLEEP="0.05"), stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for n in "ab"]
    for p in procs:
        assert p.wait(60) == 0, p.communicate()
    assert table_text(tmp_path / "a") == table_text(tmp_path / "b")
    store = Store(cache)
    with warnings.catch_warnings():
        warnings.simplefilter("error", CacheWarning)
        assert all(store.load(k, n) is not None for k, n in store.entries())
    assert sorted(n for _, n in store.entries()) == ["greens"] * 6 + [RESULT_ENTRY] * 6
    c = counts(counter)
    # a race computes an entry twice at worst; a study that starts after the other finished a point takes its
    # result from the cache
    assert 6 <= len(c["eval"]) <= 12 and 6 <= len(c["greens"]) <= 12


# ---- what is shared, dry run -----------------------------------------------------------------------
def test_dry_run_lists_points_and_sharing_groups(tmp_path, counter):
    s = study_file(tmp_path, '"soil.young_modulus_Pa" = [1.0e8, 2.0e8]\n"layout.mass_kg" = [400.0, 800.0]\n'
                             '"unevenness.fra_class" = [3, 4]')
    st = load_study(s, HOOKS)
    # per-point seeds: every point has its own unevenness profile, so no two share forces
    assert len(st.points) == 8 and len(st.groups("greens")) == 2 and len(st.groups("forces")) == 8
    axes = ('"soil.young_modulus_Pa" = [1.0e8, 2.0e8]\n"layout.mass_kg" = [400.0, 800.0]\n'
            '"unevenness.fra_class" = [3, 4]')
    common = load_study(study_file(tmp_path, axes, study='seeds = "common"', name="c.toml"), HOOKS)
    assert len(common.groups("greens")) == 2 and len(common.groups("forces")) == 4  # the mass axis shares forces
    assert st.stage_of == {"soil.young_modulus_Pa": "greens", "layout.mass_kg": "objective",
                           "unevenness.fra_class": "forces"}
    text = dry_run_text(st, tmp_path / "out", workers=2)
    assert "8 points" in text and "G1" in text and "G2" in text and "G3" not in text
    assert "points 0, 1, 2, 3, 4, 5, 6, 7" not in text and "points 0, 1, 2, 3;" in text
    assert "change the Green's functions: soil.young_modulus_Pa" in text
    assert "only the forces (share Green's functions): unevenness.fra_class" in text
    assert "only the objective (share Green's functions and forces): layout.mass_kg" in text
    assert "estimated cost" in text and "on 2 worker(s)" in text and text.count(" to do\n") == 8
    assert counts(counter)["eval"] == [] and not list((tmp_path / "out").glob("points/*.json"))
    # a speed axis cannot share Green's functions
    sp = load_study(study_file(tmp_path, '"run.speed_m_per_s" = [15.0, 20.0, 25.0]', name="v.toml"), HOOKS)
    assert len(sp.groups("greens")) == 3
    run_quietly(s, tmp_path / "out")
    assert dry_run_text(st, tmp_path / "out").count(" ok") == 8


def test_seeds_are_spawned_from_the_study_seed(tmp_path):
    s = load_study(study_file(tmp_path, AXES_2x2, seed=7), HOOKS)
    kids = np.random.SeedSequence(7).spawn(4)
    assert [p.seed for p in s.points] == [int(k.generate_state(1, np.uint32)[0]) for k in kids]
    other = load_study(study_file(tmp_path, AXES_2x2, seed=8, name="t.toml"), HOOKS)
    assert [p.seed for p in s.points] != [p.seed for p in other.points]
    common = load_study(study_file(tmp_path, AXES_2x2, study='seeds = "common"', name="c.toml"), HOOKS)
    assert len({p.seed for p in common.points}) == 1


def test_a_design_study_runs_a_seeded_ga_per_point(tmp_path, counter):
    s = study_file(tmp_path, '"run.speed_m_per_s" = [15.0, 25.0]', kind="design")
    run_quietly(s, tmp_path / "out")
    t = load_table(tmp_path / "out")
    assert {"y_d_m", "f_d_Hz", "insertion_loss_dB"} <= set(t.results) and t.units["f_d_Hz"] == "Hz"
    assert t.rows[0]["f_d_Hz"] != t.rows[1]["f_d_Hz"]
    run_quietly(s, tmp_path / "again", fresh=True)
    assert table_text(tmp_path / "out") == table_text(tmp_path / "again")


# ---- results files and the report command ------------------------------------------------------------
def test_results_files_and_the_report(tmp_path, counter):
    s = study_file(tmp_path, AXES_2x2)
    out = tmp_path / "out"
    run_quietly(s, out, plots=True, netcdf=True)
    z = np.load(out / "results.npz", allow_pickle=False)
    assert list(z["axis_keys"]) == ["soil.young_modulus_Pa", "run.speed_m_per_s"]
    assert list(z["axis_units"]) == ["Pa", "m/s"]
    assert dict(zip(z["result_names"], z["result_units"]))["insertion_loss_dB"] == "dB"
    prov = json.loads(str(z["provenance"]))
    assert prov["study_seed"] == 1 and len(prov["input_hash"]) == 64 and prov["package_version"]
    header = (out / "results.csv").read_text().splitlines()[0]
    assert header.startswith("index,soil.young_modulus_Pa [Pa],run.speed_m_per_s [m/s],insertion_loss_dB [dB]")
    assert {p.name for p in (out / "plots").glob("*.png")} >= {"insertion_loss_dB.png"}
    csv_before = (out / "results.csv").read_text()
    (out / "results.csv").unlink()
    (out / "points" / "0002.json").unlink()
    with open(os.devnull, "w") as log:
        assert "3 ok, 0 failed, 1 missing" in write_report(out, log=log).summary
    rows = (out / "results.csv").read_text().splitlines()
    assert rows[3].endswith(",missing,") and rows[1] == csv_before.splitlines()[1]
    with pytest.raises(InputError, match="is not a study folder"):
        write_report(tmp_path / "nowhere")


def test_results_as_netcdf(tmp_path, counter):
    """results.nc (the optional extra tunnelvib[netcdf]): the table on its axes, units and provenance."""
    xr = pytest.importorskip("xarray", reason="xarray not installed: results.nc is optional (tunnelvib[netcdf])")
    pytest.importorskip("h5netcdf", reason="h5netcdf not installed: results.nc is optional (tunnelvib[netcdf])")
    pytest.importorskip("h5py", reason="h5py not installed: results.nc is optional (tunnelvib[netcdf])")
    s = study_file(tmp_path, '"soil.young_modulus_Pa" = [1.0e8, 2.0e8]\n"fake.fail" = [false, true]')
    r = run_quietly(s, tmp_path / "out", netcdf=True)
    with xr.open_dataset(tmp_path / "out" / "results.nc") as ds:
        assert ds["insertion_loss_dB"].dims == ("soil_young_modulus_Pa", "fake_fail")
        assert ds["insertion_loss_dB"].attrs["units"] == "dB" and ds["soil_young_modulus_Pa"].attrs["units"] == "Pa"
        assert ds["soil_young_modulus_Pa"].attrs["case_key"] == "soil.young_modulus_Pa"
        np.testing.assert_array_equal(ds["insertion_loss_dB"].values, r.arrays["insertion_loss_dB"])
        assert list(ds["status"].values[:, 1]) == ["failed", "failed"]
        assert ds.attrs["input_hash"] == load_study(s, HOOKS).input_hash


# ---- malformed study files -------------------------------------------------------------------------
@pytest.mark.parametrize("axes, extra, message", MALFORMED_STUDIES)
def test_malformed_study_files_give_one_clear_error(tmp_path, axes, extra, message):
    """A StudyError (exit status 2 on the command line: tests/cli/test_study_cli.py) naming the file and the key."""
    s = study_file(tmp_path, axes, **extra)
    with pytest.raises(StudyError, match="study file") as info:
        load_study(s, HOOKS)
    assert message in str(info.value) and str(s) in str(info.value) and info.value.exit_code == 2


def test_a_zipped_axis_may_repeat_values_when_the_points_differ(tmp_path):
    """Zipped axes describe cases one by one (e.g. the seed's four: hard, hard, soft, soft soil at 20, 25, 20,
    25 m/s): a value may repeat along one axis as long as no two points are the same."""
    s = study_file(tmp_path, '"soil.young_modulus_Pa" = [1.0e8, 1.0e8, 2.0e8]\n"run.speed_m_per_s" = [15.0, 20.0, 15.0]',
                   combine="zip")
    st = load_study(s, HOOKS)
    assert len(st.points) == 3 and len(st.groups("greens")) == 3


def test_a_base_file_is_read_relative_to_the_study_file(tmp_path):
    (tmp_path / "cases").mkdir()
    (tmp_path / "cases" / "soft.toml").write_text(
        "[soil]\nyoung_modulus_Pa = 1.5e7\ndensity_kg_per_m3 = 1600.0\npoisson_ratio = 0.49\n[run]\n"
        "speed_m_per_s = 20.0\nf_max_Hz = 80.0\ngrid_n = 512\n[train]\ncars = 2\n[unevenness]\nfra_class = 4\n"
        'excitation = "expected"\n[design]\npositions_m = [3.55]\nabsorber_mass_kg = 800.0\n[fake]\nfail = false\n')
    text = study_file(tmp_path, '"layout.mass_kg" = [400.0, 800.0]').read_text()
    s = tmp_path / "soft.toml"
    s.write_text(text.replace('base = "H20"\nquick = true\n', 'base_file = "cases/soft.toml"\n'))
    st = load_study(s, HOOKS)
    assert [p.case.soil_young for p in st.points] == [1.5e7, 1.5e7] and st.points[1].layout["m_d"] == 800.0
    # an absorber axis shares Green's functions and, with the expected unevenness, forces too
    assert len(st.groups("greens")) == 1 and len(st.groups("forces")) == 1 and len(st.points) == 2
    s.write_text(text.replace('base = "H20"\n', 'base_file = "cases/soft.toml"\n'))
    with pytest.raises(StudyError, match="quick = true applies to a base preset"):
        load_study(s, HOOKS)
    s.write_text(text.replace('base = "H20"\nquick = true\n', 'base_file = "cases/none.toml"\n'))
    with pytest.raises(StudyError, match="base_file 'cases/none.toml' not found"):
        load_study(s, HOOKS)


def test_fresh_recomputes_every_point_and_empties_the_cache(tmp_path, counter):
    s = study_file(tmp_path, AXES_2x2)
    run_quietly(s, tmp_path / "out")
    (tmp_path / "out" / "cache" / "evaluator-folder").mkdir()  # not the package's: never deleted (issue 18)
    r = run_quietly(s, tmp_path / "out", fresh=True)
    c = counts(counter)
    assert r.extra["computed"] == 4 and len(c["eval"]) == 8 and len(c["greens"]) == 8
    assert (tmp_path / "out" / "cache" / "evaluator-folder").is_dir()
    shared = study_file(tmp_path, AXES_2x2, study=f'cache_dir = "{tmp_path / "shared"}"', name="shared.toml")
    run_quietly(shared, tmp_path / "a")
    run_quietly(shared, tmp_path / "a", fresh=True)  # a shared cache: the Store's entries cleared, nothing else
    assert len(counts(counter)["greens"]) == 16


def test_case_table_changes_the_base_before_the_axes(tmp_path):
    text = study_file(tmp_path, AXES_2x2).read_text()
    s = tmp_path / "c.toml"
    s.write_text(text.replace("[study]", '[case]\n"design.positions_m" = [3, 3.55]\n"soil.density_kg_per_m3" = 1800\n'
                                         "[study]"))
    st = load_study(s, HOOKS)
    assert {p.case.positions for p in st.points} == {(3.0, 3.55)} and st.points[0].case.soil_density == 1800.0
    assert st.input_hash != load_study(study_file(tmp_path, AXES_2x2, name="plain.toml"), HOOKS).input_hash
    s.write_text(text.replace("[study]", '[case]\n"design.position_m" = [3.55]\n[study]'))
    with pytest.raises(StudyError, match="unknown case key 'design.position_m' in \\[case\\] \\(nearest valid: "
                                         "'design.positions_m'\\)"):
        load_study(s, HOOKS)
