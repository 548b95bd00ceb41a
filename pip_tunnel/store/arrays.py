"""Folders of arrays: the one on-disk format of the package's large results (no pickle, memory-mappable).

Used by :meth:`MovingFrameGreens.save <pip_tunnel.moving_frame.greens.MovingFrameGreens.save>`,
:func:`~pip_tunnel.moving_frame.lattice.save_lattice`, :meth:`EnergyObjective.save
<dva_coupling.objective.EnergyObjective.save>` and the studies' caches. A process-pool worker or a cluster node
memory-maps the folder instead of receiving gigabytes by pickling.

Layout of ``path/``::

    header.json   {"written_by": "tunnelvib", "format": "tunnelvib.arrays", "format_version": 2,
                   "package": <version>, "kind": <what the folder holds, e.g. "LatticeGreens v1">,
                   "arrays": {<name>: {"file": "<name>.npy", "dtype": "<c16", "shape": [...],
                                       "fortran_order": false, "sha256": <of the .npy file>}},
                   "content": <the caller's header: JSON, floats exact>,
                   "header_sha256": <sha256 of the canonical JSON of everything above>}
    <name>.npy    one plain ``.npy`` file per array (``numpy.load(..., mmap_mode="r")`` maps it)

Integrity (every check on every load: cheap next to recomputing what a folder holds; sha256 runs at about
1 GB/s, a verified load of the quick H25 lattice, 217 MB, takes ~0.3 s against 10-18 s to compute it,
docs/design.md §1 ``store/``):

- the header hash (an edited header, e.g. reversed floor positions or two arrays' entries swapped, is damage);
- every array's file is ``<name>.npy`` inside the folder (a header naming ``../x`` or an absolute path is
  refused before any file is opened), a regular file (no link), of the dtype, shape and memory order of the
  header (read from its ``.npy`` header) and of the size these give;
- the sha256 of every file (:mod:`pip_tunnel.store.integrity`: the one hash rule of the package).

Any failure raises :class:`~pip_tunnel.store.integrity.DamagedEntry` naming the file and the reason; a cache
turns it into one :class:`~pip_tunnel.store.integrity.CacheWarning` and a recomputation (:func:`load_cached`).

Containment: a folder is replaced (``overwrite``), removed (:func:`remove_folder`, :func:`load_cached`) or
evicted (:func:`trim_folders`) only when it is one the package wrote: its ``header.json`` carries the marker and
it holds no other files than the header and the arrays it lists (:func:`is_package_folder`). Writes are atomic
(:func:`pip_tunnel.store.atomic.atomic_folder`); each save first removes the temporaries that killed saves left
in the same parent (:func:`pip_tunnel.store.atomic.remove_stale_temporaries`).
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import re
import shutil
import warnings
from pathlib import Path
from typing import Callable

import numpy as np

from pip_tunnel.store.atomic import atomic_folder, remove_stale_temporaries
from pip_tunnel.store.cache import package_version
from pip_tunnel.store.integrity import CacheWarning, DamagedEntry, file_sha256, write_npy

__all__ = ["save_arrays", "load_arrays", "load_cached", "remove_folder", "is_package_folder", "folder_bytes",
           "trim_folders", "header_sha256", "folder_header_sha256", "to_json", "from_json", "ForeignFolderError",
           "HEADER", "FORMAT", "FORMAT_VERSION", "WRITTEN_BY"]

FORMAT = "tunnelvib.arrays"
#: layout of header.json; bump when it changes meaning (older folders are then refused as damaged)
FORMAT_VERSION = 2
#: the marker of folders the package wrote (only those are ever replaced or deleted)
WRITTEN_BY = "tunnelvib"
HEADER = "header.json"
#: array names: identifiers (they become the file names ``<name>.npy``)
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]{0,99}\Z")



class ForeignFolderError(FileExistsError):
    """A path holds files the package did not write: it is never replaced or deleted (the message names it)."""


# ---- JSON with exact floats ---------------------------------------------------------------------------
def to_json(obj, where: str = "header"):
    """``obj`` as JSON values: numpy scalars as Python numbers, tuples as lists, non-finite floats as
    ``{"float": "inf"}`` (JSON has none); floats are then written by ``repr``, which round-trips every double.

    Raises
    ------
    TypeError
        A value that is not a number, string, bool, None, or a list/tuple/dict of these (``where`` names it).
    """
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, bool):
        return obj
    if isinstance(obj, int):
        return int(obj)
    if isinstance(obj, float):
        return float(obj) if math.isfinite(obj) else {"float": repr(float(obj))}
    if isinstance(obj, dict):
        return {str(k): to_json(v, where) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_json(x, where) for x in obj]
    raise TypeError(f"{where}: values must be numbers, strings, bools, None or lists/dicts of them, got "
                    f"{type(obj).__name__}")


def from_json(obj):
    """Inverse of :func:`to_json` (lists stay lists)."""
    if isinstance(obj, dict):
        if set(obj) == {"float"} and isinstance(obj["float"], str):
            return float(obj["float"])
        return {k: from_json(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [from_json(x) for x in obj]
    return obj


def header_sha256(info: dict) -> str:
    """sha256 of the canonical JSON (sorted keys, no spaces) of a header without its ``header_sha256`` field."""
    rest = {k: v for k, v in info.items() if k != "header_sha256"}
    text = json.dumps(rest, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


# ---- saving ---------------------------------------------------------------------------------------------
def folder_header_sha256(path, kind: str | None = None) -> str:
    """The ``header_sha256`` of the package folder ``path`` (its header verified; DamagedEntry otherwise): what
    a folder written against it records, so that a later load finds the very same folder
    (``load_arrays(header_sha256_of=...)``). Its arrays' files are not read."""
    return _read_header(Path(path), kind)["header_sha256"]


def save_arrays(path, arrays: dict, header: dict, *, kind: str = "arrays", overwrite: bool = False) -> Path:
    """Write ``arrays`` and the JSON-able ``header`` to the folder ``path`` atomically (module docstring).

    Parameters
    ----------
    path : path-like
        The folder (its parent is created).
    arrays : dict
        name → ndarray (no object dtype); names are identifiers. Each is written as it is in memory (C or
        Fortran order), so a loaded array has the memory order of the saved one.
    header : dict
        The caller's description (numbers, strings, bools, None, lists and dicts of them): the ``content`` of
        ``header.json``, returned by :func:`load_arrays`.
    kind : str
        What the folder holds and the layout of its content (e.g. ``"LatticeGreens v1"``; change it when the
        content changes meaning); :func:`load_arrays` can require it.
    overwrite : bool
        Replace an existing folder at ``path``; only one the package wrote (:func:`is_package_folder`).

    Returns
    -------
    Path

    Raises
    ------
    FileExistsError
        ``path`` exists and ``overwrite`` is False.
    ForeignFolderError
        ``path`` exists and is not a folder the package wrote (nothing is touched).
    ValueError
        An array name that is not an identifier, or an object array.
    """
    path = Path(path)
    arrays = {name: np.asarray(a) for name, a in arrays.items()}
    for name, a in arrays.items():
        if not isinstance(name, str) or not _NAME.match(name):
            raise ValueError(f"save_arrays: array names must be identifiers (they become file names), got {name!r}")
        if a.dtype.hasobject:
            raise ValueError(f"save_arrays: array {name!r} has dtype object (would need pickle)")
    content = to_json(header, f"save_arrays {path}")
    if path.exists() or path.is_symlink():
        if not overwrite:
            raise FileExistsError(f"{path} exists; pass overwrite=True to replace it")
        _refuse_foreign(path, "replace")
    remove_stale_temporaries(path.parent)
    with atomic_folder(path, overwrite=True) as tmp:
        entries = {}
        for name, a in arrays.items():
            with open(tmp / f"{name}.npy", "wb") as fh:
                sha = write_npy(fh, a)  # hashed while written: the bytes are read once
                fh.flush()
                os.fsync(fh.fileno())
            fortran = bool(a.flags.f_contiguous and not a.flags.c_contiguous)
            entries[name] = {"file": f"{name}.npy", "dtype": a.dtype.str, "shape": list(a.shape),
                             "fortran_order": fortran, "sha256": sha}
        info = {"written_by": WRITTEN_BY, "format": FORMAT, "format_version": FORMAT_VERSION,
                "package": package_version(), "kind": str(kind), "arrays": entries, "content": content}
        info["header_sha256"] = header_sha256(info)
        with open(tmp / HEADER, "w", encoding="ascii") as fh:  # last: a folder with a header is complete
            fh.write(json.dumps(info, indent=1, allow_nan=False))
            fh.flush()
            os.fsync(fh.fileno())
    return path


# ---- loading --------------------------------------------------------------------------------------------
def _read_header(path: Path, kind: str | None) -> dict:
    """The verified header of folder ``path`` (marker, format, file names, header hash, kind)."""
    hp = path / HEADER
    if not hp.is_file():
        raise DamagedEntry(path, f"no {HEADER}: an incomplete or interrupted save, or not a tunnelvib folder")
    try:
        info = json.loads(hp.read_text(encoding="ascii"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise DamagedEntry(hp, f"unreadable header ({type(exc).__name__}: {exc})") from None
    if not isinstance(info, dict):
        raise DamagedEntry(hp, "unreadable header (not a JSON object)")
    if info.get("written_by") != WRITTEN_BY or info.get("format") != FORMAT:
        raise DamagedEntry(hp, f"not a folder written by tunnelvib (written_by {info.get('written_by')!r}, "
                               f"format {info.get('format')!r})")
    if info.get("format_version") != FORMAT_VERSION:
        raise DamagedEntry(hp, f"format version {info.get('format_version')!r}; this tunnelvib reads version "
                               f"{FORMAT_VERSION}")
    entries = info.get("arrays")
    if not isinstance(entries, dict) or "content" not in info:
        raise DamagedEntry(hp, "header lacks its arrays or content")
    for name, e in entries.items():
        # containment before anything else touches a file: the name must be <name>.npy inside the folder
        if not isinstance(e, dict) or not _NAME.match(name) or e.get("file") != f"{name}.npy":
            file = e.get("file") if isinstance(e, dict) else e
            raise DamagedEntry(hp, f"array {name!r}: file {file!r} is not the plain name '<array>.npy' inside the "
                                   "folder (refused)")
    if info.get("header_sha256") != header_sha256(info):
        raise DamagedEntry(hp, "header content does not match its header_sha256 (edited or damaged)")
    if kind is not None and info.get("kind") != kind:
        raise DamagedEntry(hp, f"holds {info.get('kind')!r}, not {kind!r}")
    return info


def _npy_layout(path: Path):
    """(dtype, shape, fortran_order, data offset) from a ``.npy`` header, without reading the data."""
    with open(path, "rb") as fh:
        version = np.lib.format.read_magic(fh)
        if version == (1, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_1_0(fh)
        elif version == (2, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_2_0(fh)
        else:
            raise ValueError(f".npy version {version} (the package writes 1.0 or 2.0)")
        return dtype, tuple(shape), bool(fortran), fh.tell()


def _check_file(fp: Path, e: dict) -> None:
    """One array file against its header entry: present, a regular file, layout, size, sha256."""
    if fp.is_symlink() or (fp.exists() and not fp.is_file()):
        raise DamagedEntry(fp, "not a regular file (links are refused)")
    if not fp.is_file():
        raise DamagedEntry(fp, "missing (an incomplete folder)")
    try:
        dtype, shape, fortran, offset = _npy_layout(fp)
    except Exception as exc:  # noqa: BLE001  a damaged .npy header can raise nearly anything (ValueError,
        # SyntaxError or tokenize.TokenError from numpy's parser of the header dict, EOFError, OSError)
        raise DamagedEntry(fp, f"unreadable .npy header ({type(exc).__name__}: {exc})") from None
    if (dtype.hasobject or dtype.str != e.get("dtype") or list(shape) != e.get("shape")
            or fortran != e.get("fortran_order")):
        order = lambda f: " (Fortran order)" if f else ""  # noqa: E731
        raise DamagedEntry(fp, f"holds {dtype.str} {list(shape)}{order(fortran)}, the header says {e.get('dtype')} "
                               f"{e.get('shape')}{order(e.get('fortran_order'))}")
    size = offset + dtype.itemsize * math.prod(shape)
    actual = fp.stat().st_size
    if actual != size:
        raise DamagedEntry(fp, f"{actual} bytes, expected {size} ({'truncated' if actual < size else 'trailing data'})")
    if file_sha256(fp) != e.get("sha256"):
        raise DamagedEntry(fp, "content does not match its sha256 in the header (bit flip or partial overwrite)")


def load_arrays(path, *, kind: str | None = None, mmap: bool = True, names=None,
                header_sha256_of: str | None = None) -> tuple[dict, dict]:
    """``(arrays, header)`` of a folder written by :func:`save_arrays`, verified (module docstring).

    Parameters
    ----------
    path : path-like
    kind : str, optional
        Require this ``kind`` (as given to :func:`save_arrays`).
    mmap : bool
        Memory-map the arrays read-only (``numpy.load(mmap_mode="r")``): pages are read when used, and
        processes loading the same folder share them; False reads them into memory.
    names : iterable of str, optional
        Load (and verify) only these arrays; each must be in the folder (else DamagedEntry). Default: all.
    header_sha256_of : str, optional
        Require the folder's ``header_sha256`` to be this one (:func:`folder_header_sha256`): the folder is the
        very one another folder was written against, not a recomputation with other bits.

    Returns
    -------
    arrays : dict
        name → ndarray (``np.memmap`` with ``mmap``).
    header : dict
        The ``header`` given to :func:`save_arrays` (tuples come back as lists).

    Raises
    ------
    FileNotFoundError
        No folder ``path``.
    DamagedEntry
        The folder cannot be trusted; the message names the file and the reason.
    """
    path = Path(path)
    if not path.is_dir():
        raise FileNotFoundError(f"no folder {path}")
    info = _read_header(path, kind)
    if header_sha256_of is not None and info["header_sha256"] != header_sha256_of:
        raise DamagedEntry(path / HEADER, "is not the folder this entry was written against (its header_sha256 "
                                          "changed: recomputed or replaced since)")
    entries = info["arrays"]
    if names is not None:
        names = list(names)
        missing = [n for n in names if n not in entries]
        if missing:
            raise DamagedEntry(path / HEADER, f"lacks the arrays {missing}")
        entries = {n: entries[n] for n in names}
    arrays = {}
    for name, e in entries.items():
        fp = path / e["file"]
        _check_file(fp, e)
        try:
            arrays[name] = np.load(fp, mmap_mode="r" if mmap else None, allow_pickle=False)
        except (OSError, ValueError, EOFError) as exc:
            raise DamagedEntry(fp, f"unreadable ({type(exc).__name__}: {exc})") from None
    try:
        os.utime(path / HEADER)  # last use, for least-recently-used eviction (trim_folders)
    except OSError:
        pass
    return arrays, from_json(info["content"])


def load_cached(path, load: Callable, *, what: str = "cached folder"):
    """``load(path)``, or None when ``path`` is absent or damaged: then one :class:`CacheWarning` naming the
    folder and the reason, and the folder is removed (if the package wrote it) so that the caller recomputes.

    Parameters
    ----------
    path : path-like or None
        A cache folder (None: no cache).
    load : callable(path)
        The reader, e.g. :func:`~pip_tunnel.moving_frame.lattice.load_lattice`; it raises
        :class:`DamagedEntry` for a folder that cannot be trusted.
    what : str
        What the folder holds, for the warning.
    """
    if path is None or not Path(path).exists():
        return None
    try:
        return load(path)
    except DamagedEntry as exc:
        try:
            remove_folder(path)
            done = "removed"
        except ForeignFolderError:
            done = "left in place (not a folder tunnelvib wrote)"
        warnings.warn(f"{what} {path} is damaged ({exc}); {done}, recomputing", CacheWarning, stacklevel=2)
        return None


# ---- ownership, size, eviction --------------------------------------------------------------------------
def is_package_folder(path) -> bool:
    """True when ``path`` is a folder the package wrote: a ``header.json`` with the marker, and no other files
    than it and the ``<name>.npy`` of the arrays it lists (the header may otherwise be damaged or edited: such a
    folder is still ours to replace or delete)."""
    path = Path(path)
    if path.is_symlink() or not path.is_dir():
        return False
    try:
        info = json.loads((path / HEADER).read_text(encoding="ascii"))
        files = {HEADER} | {f"{name}.npy" for name in info["arrays"]}  # the names save_arrays gives the files
        marked = info["written_by"] == WRITTEN_BY
        present = {p.name for p in path.iterdir()}
    except (OSError, UnicodeDecodeError, ValueError, TypeError, KeyError, AttributeError):
        return False
    return marked and present <= files


def _refuse_foreign(path: Path, action: str) -> None:
    if not is_package_folder(path):
        raise ForeignFolderError(
            f"{path} is not a folder tunnelvib wrote (no {HEADER} with \"written_by\": \"{WRITTEN_BY}\", or files "
            f"that header does not list); refusing to {action} it: choose another path or remove it yourself")


def remove_folder(path) -> None:
    """Delete a folder the package wrote (nothing if ``path`` is absent).

    Raises
    ------
    ForeignFolderError
        ``path`` is not a folder the package wrote (nothing is deleted).
    """
    path = Path(path)
    if not (path.exists() or path.is_symlink()):
        return
    _refuse_foreign(path, "delete")
    shutil.rmtree(path, ignore_errors=True)


def folder_bytes(path) -> int:
    """Bytes of the files in a saved folder."""
    return sum(f.stat().st_size for f in Path(path).iterdir() if f.is_file())


def trim_folders(roots, max_bytes: float) -> int:
    """Delete least-recently-used folders the package wrote (children of each root) until their total size is
    at most ``max_bytes`` [bytes]; returns the number deleted. Use is the header's mtime (touched on every load);
    other children of the roots are neither counted nor touched."""
    folders = []
    for root in roots:
        root = Path(root)
        if root.is_dir():
            folders += [d for d in root.iterdir() if is_package_folder(d)]
    entries = sorted(((d / HEADER).stat().st_mtime, folder_bytes(d), d) for d in folders)
    total = sum(e[1] for e in entries)
    n = 0
    for _, size, d in entries:
        if total <= max_bytes:
            break
        shutil.rmtree(d, ignore_errors=True)
        total -= size
        n += 1
    return n
