"""Helpers shared by the jobs and the command line: output folders, atomic files, progress, compile notice.

Imports no numerics at module level (the CLI uses it before any job runs).
"""
from __future__ import annotations

import contextlib
import glob
import hashlib
import os
import sys
import tempfile
import time
from importlib.util import find_spec
from pathlib import Path
from typing import TextIO

__all__ = ["OutputDirError", "InputError", "prepare_out_dir", "nonnegative_int", "check_nonnegative_int", "Progress",
           "write_text", "save_npz", "save_figure", "kernels_cached", "compile_notice", "COMPILE_NOTICE"]

COMPILE_NOTICE = ("compiling the numerical kernels, once per installation (about a minute; later runs load "
                  "them from numba's on-disk cache)")


class OutputDirError(ValueError):
    """The results folder cannot be created or written (the message names the path and the reason)."""


class InputError(ValueError):
    """A file named on the command line is malformed (a study file, ...): the CLI exits 2 with the message.

    The message names the file, the key and what is allowed. Invalid *values* of the physics stay plain
    ``ValueError`` (exit 1).
    """

    #: exit status of the command line (optim.cli.main reads ``exit_code`` from any ValueError)
    exit_code = 2


def prepare_out_dir(path) -> Path:
    """Create the results folder if needed and check that files can be written into it.

    Parameters
    ----------
    path : str or path-like
        The folder; ``"."`` for the current one (an empty string is refused, not taken as the current folder).

    Returns
    -------
    Path

    Raises
    ------
    OutputDirError
        Empty path, an existing file, a folder that cannot be created or is not writable; one line naming
        the path and the reason.
    """
    if path is None or str(path).strip() == "":
        raise OutputDirError(f"output folder {str(path)!r} is empty: give a folder name ('.' for the current "
                             "folder)")
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise OutputDirError(f"output folder '{p}' is an existing file, not a folder")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputDirError(f"cannot create output folder '{p}': {exc.strerror or exc}") from None
    try:
        fd, probe = tempfile.mkstemp(prefix=".tunnelvib-write-test.", dir=p)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputDirError(f"cannot write into output folder '{p}': {exc.strerror or exc}") from None
    return p


def check_nonnegative_int(name: str, value) -> int:
    """An integer ≥ 0 (bool rejected); ``ValueError`` 'NAME must be a non-negative integer, got VALUE'
    (the package's one seed check, :func:`pip_tunnel.checks.seed`)."""
    from pip_tunnel.checks import seed

    return seed(name, value)


def nonnegative_int(text: str) -> int:
    """argparse ``type=`` for options like ``--seed``: 'must be a non-negative integer' on bad input."""
    import argparse

    try:
        v = int(text)
    except (TypeError, ValueError):
        v = -1
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer (0, 1, 2, ...), got {text!r}")
    return v


class Progress:
    """Progress lines ``[tunnelvib   12.3 s] message`` on a stream (stderr by default)."""

    def __init__(self, log: TextIO | None = None):
        self.log = sys.stderr if log is None else log
        self.t0 = time.perf_counter()

    def __call__(self, msg: str) -> None:
        print(f"[tunnelvib {time.perf_counter() - self.t0:7.1f} s] {msg}", file=self.log, flush=True)

    @contextlib.contextmanager
    def stage(self, name: str):
        """Announce a stage before it starts and report its time when it took over a second."""
        self(f"{name} ...")
        t = time.perf_counter()
        yield
        dt = time.perf_counter() - t
        if dt > 1.0:
            self(f"{name}: {dt:.1f} s")


@contextlib.contextmanager
def _atomic(path: Path):
    """A temporary file next to ``path``, renamed over it on success (deleted on any failure)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix="." + path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def write_text(path, text: str) -> Path:
    """Write UTF-8 text atomically (a killed run never leaves half a file)."""
    with _atomic(Path(path)) as fh:
        fh.write(text.encode("utf-8"))
    return Path(path)


def save_npz(path, arrays: dict) -> Path:
    """Write an ``.npz`` atomically (no pickle: object arrays are refused by ``numpy.load`` later anyway)."""
    import numpy as np

    for k, a in arrays.items():
        if np.asarray(a).dtype.hasobject:
            raise ValueError(f"results array {k!r} has dtype object; results files hold no pickled data")
    with _atomic(Path(path)) as fh:
        np.savez(fh, **arrays)
    return Path(path)


def save_figure(fig, path, dpi: int = 120) -> Path:
    """Save a matplotlib figure atomically (format from the suffix of ``path``)."""
    path = Path(path)
    with _atomic(path) as fh:
        fig.savefig(fh, dpi=dpi, format=path.suffix.lstrip(".") or "png")
    return path


# ---- numba's on-disk cache --------------------------------------------------------------------------
def _module_file(module: str) -> Path | None:
    top, _, rest = module.partition(".")
    spec = find_spec(top)  # a top-level name: located without importing it
    if spec is None or not spec.submodule_search_locations:
        return None
    base = Path(list(spec.submodule_search_locations)[0])
    return base.joinpath(*rest.split(".")).with_suffix(".py") if rest else base / "__init__.py"


def _cache_dirs(src: Path) -> list[Path]:
    """Where numba 0.68 keeps the cache of ``src``, in the order of its locators.

    ``NUMBA_CACHE_DIR`` when set (numba.core.caching.UserProvidedCacheLocator), else the ``__pycache__`` next to
    the source (InTreeCacheLocator) and the user-wide cache (UserWideCacheLocator, used when that is not
    writable); the last two are ``<dirname>_<sha1 of the folder>`` below their root.
    """
    folder = os.path.dirname(os.path.abspath(src))
    sub = os.path.basename(folder) + "_" + hashlib.sha1(folder.encode()).hexdigest()
    if os.environ.get("NUMBA_CACHE_DIR"):
        return [Path(os.environ["NUMBA_CACHE_DIR"]) / sub]
    user = os.path.join(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "numba")
    return [Path(folder) / "__pycache__", Path(user) / sub]


def kernels_cached(modules) -> bool:
    """True when every module of ``modules`` (dotted names) has numba index files (``*.nbi``) on disk.

    A heuristic (a module counts as cached when any of its kernels is): it tells a first run after
    installation, when numba compiles everything, from the later runs that load the compiled code.
    """
    for m in modules:
        src = _module_file(m)
        if src is None or not src.exists():
            continue
        if not any(glob.glob(os.path.join(glob.escape(str(d)), glob.escape(src.stem) + ".*.nbi"))
                   for d in _cache_dirs(src)):
            return False
    return True


def compile_notice(modules, log: TextIO | None = None) -> bool:
    """Print :data:`COMPILE_NOTICE` when the kernels of ``modules`` are not cached yet; returns whether it did."""
    if modules and not kernels_cached(modules):
        print(f"tunnelvib: {COMPILE_NOTICE} ...", file=sys.stderr if log is None else log, flush=True)
        return True
    return False
