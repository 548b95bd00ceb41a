"""The results folder of a run, shared by the library (workflow, studies) and the command line.

:class:`JobResult` (what a job or a study returns), :func:`prepare_out_dir` (create and check the folder),
:class:`Progress` (timed progress lines), the atomic writers :func:`write_text`, :func:`save_npz` and
:func:`save_figure` (through :func:`pip_tunnel.store.atomic.atomic_file`: a killed run never leaves half a file),
and the input errors :class:`InputError`, :class:`OutputDirError` and :func:`check_nonnegative_int`.

Imports no numerics at module level (the command line uses it before any job runs): ``pip_tunnel.store.atomic``
is imported inside the writers, since importing it imports ``pip_tunnel`` and with it numpy.
"""
from __future__ import annotations

import contextlib
import os
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

__all__ = ["JobResult", "OutputDirError", "InputError", "prepare_out_dir", "free_bytes", "check_nonnegative_int",
           "Progress", "write_text", "save_npz", "save_figure", "read_input_file", "show_warning", "MAX_INPUT_BYTES"]

#: largest case or study file read [bytes]: the largest real one is a few kB; the limit keeps a mistaken path
#: (a log, a data file, /dev/zero) from being read whole into memory
MAX_INPUT_BYTES = 1_000_000


@dataclass
class JobResult:
    """What a job (``tunnelvib`` command) or a study returns.

    Attributes
    ----------
    out_dir : Path or None
        The results folder (None for jobs that write no files).
    files : list of Path
        Every file written (results ``.npz``, figures, ``summary.txt``).
    arrays : dict
        The arrays of the results file.
    summary : str
        The text summary (also written to ``out_dir/summary.txt``), printed by the CLI.
    chunks_computed, chunks_cached : int
        Cache statistics: entries computed by this run and entries loaded from the cache.
    extra : dict
        Anything else a caller may want (job specific).
    exit_code : int
        The command line's exit status once the summary is printed (0 unless the job says otherwise).
    """

    out_dir: Path | None
    files: list
    arrays: dict
    summary: str
    chunks_computed: int = 0
    chunks_cached: int = 0
    extra: dict = field(default_factory=dict)
    #: exit status of the command line after the summary is printed: 0, or nonzero for a job that finished
    #: but did not fully succeed (a study with failed points: 1; the summary names them)
    exit_code: int = 0

    @property
    def cache(self) -> dict:
        """``{"computed": n, "cached": m}``."""
        return {"computed": self.chunks_computed, "cached": self.chunks_cached}


class OutputDirError(ValueError):
    """The results folder cannot be created or written (the message names the path and the reason)."""


class InputError(ValueError):
    """A file named on the command line is malformed (a study file, ...): the CLI exits 2 with the message.

    The message names the file, the key and what is allowed. Invalid *values* of the physics stay plain
    ``ValueError`` (exit 1).
    """

    #: exit status of the command line (``optim.cli.main`` reads ``exit_code`` from any ValueError)
    exit_code = 2

    def __init__(self, message: str):
        from pip_tunnel.checks import clip

        super().__init__(clip(message, 1000))  # a file's huge value is not echoed in full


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


def free_bytes(path) -> int:
    """Free bytes on the disk of ``path``, or of its nearest existing parent when it does not exist yet (a cache
    folder created later) [B]."""
    import shutil

    probe = Path(path)
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    return shutil.disk_usage(probe).free


def read_input_file(path, what: str, error=None, *, max_bytes: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of a small input file (a case or study file), refused at once unless it is a regular file of at
    most ``max_bytes``.

    The file is opened non-blocking and checked with ``fstat`` before anything is read: a FIFO (which would block
    ``open`` until a writer came), a device such as ``/dev/zero`` (endless) or a folder is refused without waiting.

    Parameters
    ----------
    path : path-like
    what : str
        What the file is, for the message (``"case file"``, ``"study file"``).
    error : callable(message) -> Exception, optional
        The error to raise (default :class:`InputError`); e.g. ``optim.cases.CaseError``.
    max_bytes : int

    Raises
    ------
    FileNotFoundError
        No such file (the caller words its own message).
    error
        Not a regular file, too large, or unreadable; the message names the file and the reason.
    """
    import stat

    error = InputError if error is None else error
    p = Path(path)
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise
    except OSError as exc:
        raise error(f"cannot read {what} '{p}': {exc.strerror or exc}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            kind = ("a FIFO (named pipe)" if stat.S_ISFIFO(st.st_mode) else "a device" if stat.S_ISCHR(st.st_mode)
                    or stat.S_ISBLK(st.st_mode) else "a folder" if stat.S_ISDIR(st.st_mode) else "not a regular file")
            raise error(f"{what} '{p}' is {kind}; give a regular TOML file")
        if st.st_size > max_bytes:
            raise error(f"{what} '{p}' is {st.st_size} bytes, more than the {max_bytes} allowed for an input file")
        with os.fdopen(os.dup(fd), "rb") as fh:
            data = fh.read(max_bytes + 1)
    except OSError as exc:
        raise error(f"cannot read {what} '{p}': {exc.strerror or exc}") from None
    finally:
        os.close(fd)
    if len(data) > max_bytes:  # grew while read
        raise error(f"{what} '{p}' is more than the {max_bytes} bytes allowed for an input file")
    return data


def check_nonnegative_int(name: str, value) -> int:
    """An integer ≥ 0 (bool rejected); ``ValueError`` 'NAME must be a non-negative integer, got VALUE'
    (the package's one seed check, :func:`pip_tunnel.checks.seed`)."""
    from pip_tunnel.checks import seed

    return seed(name, value)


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


def show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning as the command line and the study workers print it (a ``warnings.showwarning``): one line
    ``warning: <message>`` on stderr, without the source file and line (they tell a user nothing; the message
    says what to do)."""
    print(f"warning: {message}", file=sys.stderr if file is None else file, flush=True)


def write_text(path, text: str) -> Path:
    """Write UTF-8 text atomically (a killed run never leaves half a file)."""
    from pip_tunnel.store.atomic import atomic_file

    with atomic_file(Path(path)) as fh:
        fh.write(text.encode("utf-8"))
    return Path(path)


def save_npz(path, arrays: dict) -> Path:
    """Write an ``.npz`` atomically (no pickle: object arrays are refused by ``numpy.load`` later anyway)."""
    import numpy as np

    from pip_tunnel.store.atomic import atomic_file

    for k, a in arrays.items():
        if np.asarray(a).dtype.hasobject:
            raise ValueError(f"results array {k!r} has dtype object; results files hold no pickled data")
    with atomic_file(Path(path)) as fh:
        np.savez(fh, **arrays)
    return Path(path)


def save_figure(fig, path, dpi: int = 120) -> Path:
    """Save a matplotlib figure atomically (format from the suffix of ``path``)."""
    from pip_tunnel.store.atomic import atomic_file

    path = Path(path)
    with atomic_file(path) as fh:
        fig.savefig(fh, dpi=dpi, format=path.suffix.lstrip(".") or "png")
    return path
