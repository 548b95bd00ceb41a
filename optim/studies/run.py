"""Running a batch study on a parameter grid (issue 12; ``tunnelvib study STUDY.toml``, :mod:`optim.cli.study`).

A study evaluates one point evaluator on every point of a grid of cases (:mod:`optim.studies.spec`: the file
format, the points, and **which axes share what** — a train-speed or soil axis cannot share Green's functions;
an unevenness-seed axis shares them; an absorber axis shares Green's functions and forces).

**The evaluator** (:class:`optim.studies.spec.Hooks`, default ``"optim.workflow:evaluate_point"``, imported by
name in the process that runs the point)::

    evaluate_point(case, kind, layout, out_dir, *, cache_root, seed, log) -> dict

- ``case``: the point's case (``optim.cases.case_from_dict``); ``kind``: ``"layout"`` or ``"design"``;
  ``layout``: the fixed :class:`~optim.studies.spec.Layout` (None for a design study); ``out_dir``: the point's own
  folder ``STUDY_OUT/points/NNNN/`` (for its files, may stay empty); ``cache_root``: the shared
  :class:`pip_tunnel.store.Store` root of the study (every large intermediate goes there, keyed by the
  evaluator's own fingerprints, so points and studies reuse each other's Green's functions); ``seed``: the
  point's seed (``SeedSequence(study seed).spawn(n)[index]``): the unevenness profile's seed and the GA's;
  ``log``: a text stream for progress lines (``STUDY_OUT/points/NNNN/log.txt``; echoed to the job's log when the
  study runs serially).
- returns a flat dict of **scalars** (float, int, bool, str): for ``"layout"`` at least
  ``insertion_loss_dB``, ``energy_without_J``, ``energy_with_J``; for ``"design"`` also the optimal parameters.
  Units come from an optional ``evaluate_point.units`` dict, else from the name's suffix (``_dB``, ``_J``,
  ``_m``, ``_Hz``, ``_Ns_per_m``, ...). An exception marks the point failed (its type and message recorded) and
  the study goes on; a ``KeyboardInterrupt`` stops the study (exit 130, finished points kept).
- optional ``evaluate_point.cache_needs(case, kind, layout, *, cache_root, seed) -> {folder: bytes}``: what a point
  would add to the cache root; summed over the points to do (each folder once), it is checked against the free
  disk before the first point (:func:`_check_disk`).

**Runs.** Every point is written the moment it finishes (``points/NNNN.json``, atomic). Running the same command
again, after a crash or even ``kill -9``, computes only the points without a file whose key (a fingerprint of the
evaluator, kind, case dict, layout, seed and package version) matches: results are identical to an uninterrupted
run. Every finished point's results are also kept in the cache root (a verified
:class:`pip_tunnel.store.Store` entry under :func:`result_key`: the evaluator, kind, resolved case, layout, seed,
package version and numerics), so that a study in a new folder on the same cache takes them instead of
evaluating the points again (a warm rerun of a design study is seconds, not its GAs).
Failed points are kept unless ``--retry-failed``; ``--fresh`` recomputes every point and clears the cache
of what the package wrote there (Store entries, saved folders, point records, GA checkpoints; never other files).
``[study] cache_limit_GB`` is enforced after every point with :meth:`pip_tunnel.store.Store.trim` (least
recently used first) and :func:`pip_tunnel.store.trim_folders`; it sees only what the package wrote (the Store's
entries ``ROOT/<key>/<name>.npz`` and the saved folders of optim.workflow), never other files.
One point of every Green's-function group that has no finished point runs first, then the rest, so that
parallel workers find the group's Green's functions in the cache instead of computing them twice.
"""
from __future__ import annotations

import json
import os
import platform
import socket
import time
import traceback
import warnings
from pathlib import Path

from optim.outputs import JobResult, Progress, show_warning, write_text
from optim.studies.report import point_path, read_point, write_point, write_report
from optim.studies.spec import POINT_SECONDS, Study, resolve_ref

__all__ = ["run_study", "dry_run_text", "estimate", "result_key", "RESULT_ENTRY"]

_RESERVED = ("index", "seed", "status", "error", "runtime_s")


# ---- the task that runs one point (in this process or in a worker) --------------------------------------
class _Tee:
    """A text stream writing to the point's log file and, when running serially, the job's log."""

    def __init__(self, fh, echo, prefix):
        self.fh, self.echo, self.prefix = fh, echo, prefix

    def write(self, s):
        self.fh.write(s)
        if self.echo is not None and s.strip():
            for line in s.rstrip("\n").splitlines():
                self.echo.write(f"{self.prefix}{line}\n")
        return len(s)

    def flush(self):
        self.fh.flush()
        if self.echo is not None:
            self.echo.flush()


def _scalars(res) -> dict:
    if not isinstance(res, dict):
        raise TypeError(f"the evaluator must return a dict of scalar results, got {type(res).__name__}")
    out = {}
    for k, v in res.items():
        if not isinstance(k, str) or k in _RESERVED:
            raise TypeError(f"result name {k!r} must be a string other than {', '.join(_RESERVED)}")
        if hasattr(v, "item") and getattr(v, "shape", None) == ():
            v = v.item()  # numpy scalars
        if not isinstance(v, (bool, int, float, str)):
            raise TypeError(f"result {k!r} is a {type(v).__name__}; results must be scalars (float, int, bool, str)")
        out[k] = v
    return out


#: the Store entry name of a point's result in the cache root (:func:`result_key`)
RESULT_ENTRY = "study_point"


def result_key(evaluator: str, kind: str, point_key: str, case) -> str:
    """The fingerprint of a point's result in the study's cache: everything the result depends on — the
    evaluator's name, the kind, the point's key (its case dict, layout, seed: :class:`~optim.studies.spec.Point`)
    and the resolved case (so that a change of a preset's defaults is a new result), with the package version
    and the numerics that :func:`pip_tunnel.store.fingerprint` always covers."""
    from pip_tunnel.store import fingerprint

    return fingerprint("study-point-result", evaluator, kind, point_key, case)


class _PointTask:
    """Evaluate one point and write its record (picklable: names and paths only).

    A finished point's results are also kept in the cache root (:class:`pip_tunnel.store.Store`, entry
    :data:`RESULT_ENTRY` under :func:`result_key`), so that a study in another folder on the same cache (or a
    study with points in common) takes them (:meth:`from_cache`) instead of evaluating them again."""

    def __init__(self, evaluator: str, kind: str, out_dir: Path, cache_root: Path, cache_limit: float | None,
                 echo=None):
        self.evaluator, self.kind, self.out_dir = evaluator, kind, Path(out_dir)
        self.cache_root, self.cache_limit, self.echo = Path(cache_root), cache_limit, echo
        self.home_pid = os.getpid()  # the study's process (its warnings are shown as its caller set up)

    def __getstate__(self):
        return {**self.__dict__, "echo": None}  # the job's log stream stays in the parent

    def __call__(self, item) -> dict:
        index, key, case, seed, layout, values = item
        pdir = self.out_dir / "points" / f"{index:04d}"
        pdir.mkdir(parents=True, exist_ok=True)
        rec = {"format": 1, "index": index, "key": key, "values": values, "seed": seed, "results": {},
               "error": None, "host": socket.gethostname(), "pid": os.getpid()}
        t0 = time.perf_counter()
        if self.echo is not None:
            print(f"  [point {index}] {', '.join(f'{k} = {v}' for k, v in values.items())} ...", file=self.echo,
                  flush=True)
        with open(pdir / "log.txt", "a", encoding="utf-8") as fh:
            log = _Tee(fh, self.echo, f"  [point {index}] ")
            try:
                fn = resolve_ref(self.evaluator)
                with warnings.catch_warnings():
                    if os.getpid() != self.home_pid:  # a pool worker: one line each, as the CLI's process prints
                        warnings.showwarning = show_warning
                    res = fn(case, self.kind, layout, pdir, cache_root=self.cache_root, seed=seed, log=log)
                rec.update(status="ok", results=_scalars(res))
            except Exception as exc:  # noqa: BLE001  a failed point is recorded; the study goes on
                rec.update(status="failed", error={"type": type(exc).__name__, "message": str(exc)})
                fh.write(traceback.format_exc())
        rec["runtime_s"] = time.perf_counter() - t0
        rec["finished"] = time.strftime("%Y-%m-%dT%H:%M:%S%z")
        write_point(self.out_dir, rec)
        if rec["status"] == "ok":  # failed points are not kept: another run tries them again
            import numpy as np

            from pip_tunnel.store import Store

            kept = {"results": rec["results"], "runtime_s": rec["runtime_s"]}
            Store(self.cache_root).save(result_key(self.evaluator, self.kind, key, case), RESULT_ENTRY,
                                        {"record": np.array(json.dumps(kept))})
        if self.cache_limit is not None:
            _trim_caches(self.cache_root, self.cache_limit)
        return rec

    def from_cache(self, item) -> dict | None:
        """The record of a point whose result the cache root keeps (written to the study folder as if it had
        been evaluated, ``from_cache`` true), or None: the point must be evaluated."""
        from pip_tunnel.store import Store

        index, key, case, seed, layout, values = item
        kept = Store(self.cache_root).load(result_key(self.evaluator, self.kind, key, case), RESULT_ENTRY)
        if kept is None:  # absent, or damaged (verified by the Store: warned about, deleted)
            return None
        old = json.loads(str(kept["record"]))
        rec = {"format": 1, "index": index, "key": key, "values": values, "seed": seed, "results": old["results"],
               "error": None, "host": socket.gethostname(), "pid": os.getpid(), "status": "ok",
               "runtime_s": old["runtime_s"], "from_cache": True, "finished": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
        write_point(self.out_dir, rec)
        return rec


#: the folders of saved arrays that optim.workflow keeps under a cache root (beside the Store's key folders)
_FOLDER_LEVELS = ("lattice", "objective")


def _package_folders(cache_root) -> list:
    """The saved folders the package wrote under the cache levels of ``cache_root`` (others are not ours)."""
    from pip_tunnel.store.arrays import is_package_folder

    root = Path(cache_root)
    return [d for level in _FOLDER_LEVELS if (root / level).is_dir() for d in sorted((root / level).iterdir())
            if is_package_folder(d)]


def _trim_caches(cache_root, limit: float) -> None:
    """Enforce the study's cache limit over both kinds of entries: the Store's verified files and the saved
    folders of Green's functions and objectives (optim.workflow), least recently used first. Only what the
    package wrote is counted or deleted (:func:`pip_tunnel.store.is_store_file`,
    :func:`pip_tunnel.store.is_package_folder`): a cache root holding the user's own files keeps them."""
    from pip_tunnel.store.arrays import folder_bytes, trim_folders
    from pip_tunnel.store import Store

    root = Path(cache_root)
    used = sum(folder_bytes(d) for d in _package_folders(root))
    Store(root).trim(max(limit - used, 1.0))
    trim_folders([root / level for level in _FOLDER_LEVELS], max(limit - Store(root).size(), 0.0))


def _check_cache_root(cache_root: Path) -> None:
    """The cache root is a folder that can be created and written (:class:`optim.outputs.InputError` naming it
    otherwise), checked before any point computes its Green's functions."""
    from optim.outputs import InputError, OutputDirError, prepare_out_dir

    if cache_root.exists() and not cache_root.is_dir():
        raise InputError(f"cache folder '{cache_root}' (--cache or the study file's cache_dir) is an existing file, "
                         "not a folder: name a folder")
    try:
        prepare_out_dir(cache_root)
    except OutputDirError as exc:
        raise InputError(f"cache folder (--cache or the study file's cache_dir): {exc}") from None


def _clear_caches(cache_root) -> int:
    """``--fresh``: delete what the package wrote under ``cache_root`` (the Store's entries and the saved
    folders of optim.workflow); returns how many. Anything else there (the user's files, an evaluator's own
    layout) is left untouched, so an evaluator that keeps files of its own must recompute them itself."""
    from pip_tunnel.store import Store, remove_folder

    folders = _package_folders(cache_root)
    for d in folders:
        remove_folder(d)
    return Store(cache_root).clear() + len(folders)


def _clear_points(study: Study, out: Path) -> None:
    """``--fresh``: delete each point's record and the files the package wrote in its folder (its log, verified
    store files such as a GA checkpoint), so that no point resumes from an earlier run; other files stay."""
    from pip_tunnel.store import is_store_file

    for p in study.points:
        if _is_point_record(point_path(out, p.index)):
            point_path(out, p.index).unlink(missing_ok=True)
        pdir = out / "points" / f"{p.index:04d}"
        if pdir.is_dir():
            for f in pdir.iterdir():
                if f.suffix == ".npz" and is_store_file(f):
                    f.unlink(missing_ok=True)
            (pdir / "log.txt").unlink(missing_ok=True)  # the runner's own log (appended to otherwise)


def _is_point_record(path: Path) -> bool:
    """A point file this runner wrote, of any format version (a JSON object with its ``key`` and ``index``)."""
    try:
        rec = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return isinstance(rec, dict) and "key" in rec and "index" in rec


# ---- planning ------------------------------------------------------------------------------------------
def estimate(study: Study) -> dict:
    """The cost model of ``--dry-run``: one Green's-function set per group plus a cost per point.

    Returns
    -------
    dict
        ``greens_s`` (group fingerprint -> seconds of its set, from the ``estimate_seconds(case)`` hook on the
        group's first point), ``point_s`` (:data:`optim.studies.spec.POINT_SECONDS` of the kind), ``total_s``
        (serial wall time: sum of the sets plus points × point_s).
    """
    hook = resolve_ref(study.hooks.estimate)
    greens = {}
    for g, members in study.groups("greens").items():
        greens[g] = float(hook(study.points[members[0]].case))
    per_point = POINT_SECONDS[study.kind]
    return {"greens_s": greens, "point_s": per_point, "total_s": sum(greens.values()) + per_point * len(study.points)}


def _fmt_s(s: float) -> str:
    if s < 120:
        return f"{s:.0f} s"
    return f"{s / 60:.1f} min" if s < 7200 else f"{s / 3600:.1f} h"


def _done(study: Study, out: Path, retry_failed: bool) -> dict:
    done = {}
    for p in study.points:
        rec = read_point(out, p.index)
        if rec is not None and rec.get("key") == p.key and (rec["status"] == "ok" or not retry_failed):
            done[p.index] = rec
    return done


def dry_run_text(study: Study, out_dir=None, workers: int = 1) -> str:
    """The points, which of them share Green's functions and forces, and the estimated cost."""
    done = _done(study, Path(out_dir), False) if out_dir is not None else {}
    g_ids = {g: f"G{i + 1}" for i, g in enumerate(study.groups("greens"))}
    f_ids = {f: f"F{i + 1}" for i, f in enumerate(study.groups("forces"))}
    heads = [f"{a.key} [{a.unit}]" if a.unit else a.key for a in study.axes]
    lines = [f"study {study.path}: kind {study.kind}, {len(study.points)} points "
             f"({' × '.join(str(len(a.values)) for a in study.axes) if study.combine == 'product' else 'zip'} of "
             f"{', '.join(heads)}), base {study.base}{' (quick)' if study.quick else ''}, seed {study.seed} "
             f"({study.seeds})", f"evaluator {study.hooks.evaluator}; input hash {study.input_hash[:16]}", "",
             "points:", "  " + "  ".join(["#".rjust(4)] + [h.rjust(max(12, len(h))) for h in heads]
                                         + ["greens", "forces", "seed".rjust(10), "status"])]
    for p in study.points:
        st = done[p.index]["status"] if p.index in done else "to do"
        cells = [(f"{v:.6g}" if isinstance(v, float) else str(v)).rjust(max(12, len(h)))
                 for v, h in zip(p.values, heads)]
        lines.append("  " + "  ".join([str(p.index).rjust(4)] + cells + [
            g_ids[p.greens].rjust(6), f_ids[p.forces].rjust(6), str(p.seed).rjust(10), st]))
    by_stage = {s: [k for k, v in study.stage_of.items() if v == s] for s in ("greens", "forces", "objective")}
    lines += ["", "sharing (optim.studies.spec.STAGE_RULES):",
              f"  axes that change the Green's functions: {', '.join(by_stage['greens']) or 'none'}",
              "  axes that change only the forces (share Green's functions): "
              f"{', '.join(by_stage['forces']) or 'none'}",
              f"  axes that change only the objective (share Green's functions and forces): "
              f"{', '.join(by_stage['objective']) or 'none'}"]
    est = estimate(study)
    for g, members in study.groups("greens").items():
        lines.append(f"  {g_ids[g]} ({g[:12]}): points {', '.join(map(str, members))}; Green's functions "
                     f"≈ {_fmt_s(est['greens_s'][g])}")
    nf = len(study.groups("forces"))
    lines.append(f"  {len(g_ids)} Green's-function sets, {nf} force sets for {len(study.points)} points")
    todo = [p for p in study.points if p.index not in done]
    cold = {p.greens for p in todo} - {study.points[i].greens for i in done}
    rest = sum(est["greens_s"][g] for g in cold) + est["point_s"] * len(todo)
    longest = max([est["greens_s"][g] for g in cold] + [0.0]) + (est["point_s"] if todo else 0.0)
    lines += ["", f"estimated cost (cost model: estimate_seconds(case) per Green's-function set "
                  f"[{study.hooks.estimate}] + {est['point_s']:g} s per {study.kind} point):",
              f"  whole study {_fmt_s(est['total_s'])} serial; still to do: {len(todo)} points, "
              f"{_fmt_s(rest)} serial, ≈ {_fmt_s(max(rest / max(workers, 1), longest))} on {workers} worker(s)"]
    return "\n".join(lines) + "\n"


# ---- the run -------------------------------------------------------------------------------------------
def _meta(study: Study, cache_root: Path) -> dict:
    from pip_tunnel.store import package_version

    units = None
    try:
        units = getattr(resolve_ref(study.hooks.evaluator), "units", None)
    except Exception:  # noqa: BLE001  the evaluator fails per point (recorded there), not here
        units = None
    return {
        "format": 1, "study_file": str(study.path), "base": study.base, "quick": study.quick, "kind": study.kind,
        "combine": study.combine, "axes": [{"key": a.key, "values": list(a.values), "unit": a.unit}
                                           for a in study.axes],
        "layout": None if study.layout is None else study.layout.as_dict(),
        "result_units": dict(units) if isinstance(units, dict) else None, "cache_root": str(cache_root),
        "points": [{"index": p.index, "key": p.key, "values": dict(zip(study.axis_keys, p.values)), "seed": p.seed,
                    "greens": p.greens, "forces": p.forces} for p in study.points],
        "provenance": {"package_version": package_version(), "study_seed": study.seed, "seeds": study.seeds,
                       "input_hash": study.input_hash, "evaluator": study.hooks.evaluator, "kind": study.kind,
                       "combine": study.combine, "python": platform.python_version()},
    }


def run_study(study: Study, out_dir, *, runner=None, fresh: bool = False, retry_failed: bool = False,
              cache_dir=None, log=None, plots: bool = True, netcdf: bool = True) -> JobResult:
    """Evaluate every point of ``study`` not finished yet, then write the table and the plots.

    Parameters
    ----------
    study : Study
        From :func:`optim.studies.spec.load_study`.
    out_dir : path-like
        The study folder (created if needed).
    runner : callable, optional
        ``runner(fn, items, *, on_result)`` (:mod:`optim.runners`); default :class:`~optim.runners.SerialRunner`.
        A runner passed in is not closed.
    fresh : bool
        Recompute every point and clear the cache.
    retry_failed : bool
        Evaluate again the points recorded as failed.
    cache_dir : path-like, optional
        Cache root (default: ``study.cache_dir``, else ``OUT/cache``).
    log : text stream, optional
        Progress (default stderr).
    plots, netcdf : bool
        Draw the plots / write ``results.nc`` at the end (:func:`optim.studies.report.write_report`).

    Returns
    -------
    JobResult
        ``extra``: ``computed`` (points evaluated by this run), ``reused`` (points from earlier runs: of this
        folder, or of the result cache), ``from_cache`` (of those, taken from the result cache),
        ``counts`` (ok / failed / missing), ``table`` (:class:`optim.studies.report.Table`).
    """
    from optim.runners import SerialRunner

    try:  # here, once: a missing evaluator must not be recorded as every point failing
        resolve_ref(study.hooks.evaluator)
    except (ImportError, AttributeError, ValueError) as exc:
        raise ValueError(f"the point evaluator {study.hooks.evaluator!r} cannot be imported ({type(exc).__name__}: "
                         f"{exc}); set Hooks.evaluator / TUNNELVIB_STUDY_EVALUATOR") from None
    prog = Progress(log)
    out = Path(out_dir)
    (out / "points").mkdir(parents=True, exist_ok=True)
    cache_root = Path(cache_dir) if cache_dir is not None else (study.cache_dir or out / "cache")
    _check_cache_root(cache_root)  # before any point: a file named as the cache used to fail after every point
    limit = None if study.cache_limit_GB is None else study.cache_limit_GB * 1e9
    if fresh:
        _clear_points(study, out)
        prog(f"--fresh: point files removed, {_clear_caches(cache_root)} cache entries of {cache_root} removed "
             "(only files tunnelvib wrote)")
    old = out / "study.json"
    if old.exists():
        try:
            prev = json.loads(old.read_text(encoding="utf-8"))["provenance"]["input_hash"]
        except (OSError, ValueError, KeyError, TypeError):
            prev = None
        if prev not in (None, study.input_hash):
            prog(f"{out} held another study (input hash {str(prev)[:16]}); its points are recomputed where they "
                 "differ")
    write_text(out / "study.toml", study.text)
    write_text(out / "study.json", json.dumps(_meta(study, cache_root), indent=1) + "\n")
    done = _done(study, out, retry_failed)
    task = _PointTask(study.hooks.evaluator, study.kind, out, cache_root, limit)
    kept = {} if fresh else {p.index: rec for p in study.points if p.index not in done
                             for rec in [task.from_cache(_item(study, p))] if rec is not None}
    done.update(kept)
    todo = [p for p in study.points if p.index not in done]
    warm = {study.points[i].greens for i in done}
    leaders, seen = [], set(warm)
    for p in todo:
        if p.greens not in seen:
            seen.add(p.greens)
            leaders.append(p)
    rest = [p for p in todo if p not in leaders]
    est = estimate(study)
    cost = {p.index: est["point_s"] + (est["greens_s"][p.greens] if p in leaders else 0.0) for p in todo}
    prog(f"study {study.path.name}: {len(study.points)} points, {len(done) - len(kept)} finished earlier, "
         f"{len(kept)} from the result cache, {len(todo)} to do ({len(leaders)} new Green's-function sets); "
         f"cache {cache_root}")
    _check_disk(study, todo, cache_root, limit, prog)
    own = runner is None
    runner = SerialRunner() if own else runner
    serial = isinstance(runner, SerialRunner)
    task.echo = prog.log if serial else None
    state = {"n": 0, "est_done": 0.0, "t0": time.perf_counter()}
    n_total = len(study.points)
    results = {}

    def on_result(j, rec, wave):
        p = wave[j]
        results[p.index] = rec
        state["n"] += 1
        state["est_done"] += cost[p.index]
        elapsed = time.perf_counter() - state["t0"]
        left = sum(cost[q.index] for q in todo if q.index not in results)
        eta = left * elapsed / state["est_done"] if state["est_done"] > 0 else float("nan")
        what = (", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}"
                          for k, v in list(rec["results"].items())[:2]) if rec["status"] == "ok" else
                f"FAILED ({rec['error']['type']}: {rec['error']['message']})")
        prog(f"point {p.index} ({_values_text(study, p)}) done in {rec['runtime_s']:.1f} s: {what} — "
             f"{len(done) + state['n']}/{n_total} finished, ETA {_fmt_s(eta) if left > 0 else '0 s'}")

    try:
        for wave in (leaders, rest):
            if not wave:
                continue
            items = [_item(study, p) for p in wave]
            runner(task, items, on_result=lambda j, rec, w=wave: on_result(j, rec, w))
    finally:
        if own:
            runner.close()
    if limit is not None:
        _trim_caches(cache_root, limit)
    res = write_report(out, log=prog.log, plots=plots, netcdf=netcdf)
    res.chunks_computed, res.chunks_cached = len(results), len(done)
    res.extra.update(computed=len(results), reused=len(done), from_cache=len(kept))
    res.summary = (f"{len(results)} points computed now, {len(done) - len(kept)} from earlier runs in this folder, "
                   f"{len(kept)} from the result cache; "
                   f"{sum(r['runtime_s'] for r in results.values()):.1f} s of evaluation\n" + res.summary)
    return res


def _check_disk(study: Study, todo: list, cache_root: Path, limit: float | None, prog) -> None:
    """Before the first point: the disk under ``cache_root`` must hold what the points to do add to the cache,
    else :class:`~optim.outputs.OutputDirError`. The evaluator says what a point adds through an optional
    ``cache_needs(case, kind, layout, *, cache_root, seed) -> {folder: bytes}`` attribute (the default
    evaluator's: its Green's functions and objective, each folder once however many points share it); an
    evaluator without one is not checked, and a point whose needs cannot be computed is left to fail on its own.
    With ``cache_limit_GB`` the study keeps at most the limit plus the largest folder. Each point checks again
    for itself (workers on one cache root see only their own point: this check is the study's)."""
    from optim.outputs import OutputDirError, free_bytes

    needs_fn = getattr(resolve_ref(study.hooks.evaluator), "cache_needs", None)
    if needs_fn is None or not todo:
        return
    need, t0 = {}, time.perf_counter()
    prog(f"cache: adding up what the {len(todo)} points to do write to {cache_root} (about a second per new set of "
         "Green's functions) ...")
    for p in todo:
        _, _, case, seed, layout, _ = _item(study, p)
        try:
            need.update(needs_fn(case, study.kind, layout, cache_root=cache_root, seed=seed))
        except Exception:  # noqa: BLE001  the point's own evaluation reports it
            continue
    total = sum(need.values())
    if limit is not None and need:
        total = min(total, limit + max(need.values()))
    free = free_bytes(cache_root)
    if total > free:
        raise OutputDirError(f"the study's {len(todo)} points to do add about {total / 1e9:.1f} GB to the cache "
                             f"{cache_root} ({len(need)} folders), and its disk has {free / 1e9:.1f} GB free: free "
                             "some space, set [study] cache_limit_GB, or choose another cache folder (--cache)")
    prog(f"cache: the points to do add about {total / 1e9:.1f} GB ({free / 1e9:.1f} GB free; "
         f"{time.perf_counter() - t0:.1f} s)")


def _item(study: Study, p) -> tuple:
    """What the point task gets of point ``p`` (picklable)."""
    return p.index, p.key, p.case, p.seed, p.layout, dict(zip(study.axis_keys, p.values))


def _values_text(study: Study, p) -> str:
    return ", ".join(f"{a.key} = {v:.4g}" if isinstance(v, float) else f"{a.key} = {v}"
                     for a, v in zip(study.axes, p.values))
