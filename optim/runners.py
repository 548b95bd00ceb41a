"""Runners: one interface for evaluating a function over many items, serially, on local processes or on dask.

Every runner is a callable ``runner(fn, items, *, on_result=None)``:

- ``items`` a **sequence** (list, tuple): returns ``[fn(item) for item in items]``, in the order of ``items``
  whatever order the workers finish in. This is how a batch study (:mod:`optim.studies`) runs its points.
- ``items`` a 2-D **array** of rows (the GA's population ``X``, :func:`optim.ga.minimize` ``runner=``):
  ``fn`` is a row-wise vectorised objective (``fn(X)[i]`` depends on ``X[i]`` only); the rows are cut into
  contiguous chunks, ``fn`` is called on each chunk and the results are concatenated into one array of shape
  ``(len(X),)``, identical to ``fn(X)``.
- ``on_result(i, result)``, if given, is called in the calling process as each item (or chunk, with ``i`` its
  first row) finishes, in completion order: progress, ETA, bookkeeping.

The runners:

- :class:`SerialRunner` calls ``fn`` in this process.
- Every runner evaluates each item (or chunk of rows) with one BLAS and one numba thread (:func:`one_thread`), so
  that the same items give the same bits whichever runner evaluates them.
- :class:`ProcessRunner` (``workers=2``) spreads the items over a local pool of **spawned** processes, each
  limited to one numba thread and one BLAS/OpenMP thread (:data:`WORKER_ENV` is in the environment of each
  worker from its first instruction, before numpy or numba are imported there). Threads of several workers
  fighting over the same 2 cores slowed scipy's AAA 20× in a measurement on this project's machine; one thread
  per worker and one worker per core avoids that.
- :class:`DaskRunner` submits the items to a ``dask.distributed`` cluster: ``address="local"`` (or None)
  starts a ``LocalCluster(n_workers=2, threads_per_worker=1)`` on the loopback interface with
  :data:`WORKER_ENV`; any other address (``"tcp://host:8786"``) connects to a running scheduler, whose workers
  must see the same file system (a study passes folders, not data) and should be started with
  ``--nthreads 1`` and the variables of :data:`WORKER_ENV`. Needs the optional extra ``tunnelvib[cluster]``.

**What travels to a worker.** ``fn`` and each item are pickled to reach a process or a dask worker (that is the
only pickling: results files and caches never are). They must be small: large precomputed data are passed as
file paths that the worker loads itself, never as pickled arrays: a folder written by
:func:`pip_tunnel.store.arrays.save_arrays` and opened with ``load_arrays(path, mmap=True)`` (memory-mapped ``.npy``
files: the workers share the pages), or a :class:`pip_tunnel.store.Store` root and key. The pool runners
refuse a function or an item that pickles to more than ``max_task_bytes`` (default 1 MiB) with a message saying
so. ``fn`` must be importable by the workers (a module-level function or an instance of a module-level class).

All runners are context managers (``with ProcessRunner(2) as run: ...``) and have ``close()``; a runner that is
not closed is closed when the interpreter exits.
"""
from __future__ import annotations

import contextlib
import os
import pickle
import socket
import struct
import sys
import threading
import time
from typing import Callable, Sequence

__all__ = ["WORKER_ENV", "SerialRunner", "ProcessRunner", "DaskRunner", "SchedulerError", "probe_scheduler",
           "make_runner", "worker_threads", "one_thread", "CONNECT_TIMEOUT_S"]

#: environment of every pool and local-cluster worker: one numba thread, one BLAS/OpenMP thread
WORKER_ENV = {
    "NUMBA_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
}
#: largest pickled function or item a pool runner sends [bytes]
MAX_TASK_BYTES = 1 << 20
#: longest wait for a scheduler at an address to connect and greet [s]: the probe of DaskRunner
CONNECT_TIMEOUT_S = 10.0
#: largest first message accepted from a scheduler during the probe [bytes]: dask's greeting is ~60 bytes; a
#: length beyond this is another protocol's bytes read as a length (an HTTP reply read so asked for 3 EiB)
_MAX_GREETING = 1 << 16
_ENV_LOCK = threading.Lock()


def worker_threads(_item=None) -> dict:
    """The thread settings seen by the calling process (``_item`` is ignored: ``runner(worker_threads, [0, 1])``).

    Returns
    -------
    dict
        The :data:`WORKER_ENV` variables as set in ``os.environ`` (None when unset), ``"numba"``: numba's
        ``NUMBA_NUM_THREADS``, ``"numba_threads_now"`` and ``"blas_threads_now"``: the threads numba and BLAS use
        at the call (inside a runner: 1, :func:`one_thread`), and ``"pid"``.
    """
    out = {k: os.environ.get(k) for k in WORKER_ENV}
    import numba
    import numpy as np  # noqa: F401  (loads the BLAS library that threadpoolctl reports)
    from threadpoolctl import threadpool_info

    out["numba"] = int(numba.config.NUMBA_NUM_THREADS)
    out["numba_threads_now"] = int(numba.get_num_threads())
    out["blas_threads_now"] = max((int(i["num_threads"]) for i in threadpool_info() if i["user_api"] == "blas"),
                                  default=None)
    out["pid"] = os.getpid()
    return out


@contextlib.contextmanager
def one_thread():
    """One BLAS/OpenMP thread (:func:`threadpoolctl.threadpool_limits`) and one numba thread while the block
    runs; the previous settings after it.

    Every runner evaluates each item inside it, this process's serial runner too: the last bits of a BLAS
    product or solve depend on how many threads split it, and a study gave insertion losses 5e-9 apart serially
    (two BLAS threads) and on single-threaded workers. :data:`WORKER_ENV` alone covers only the processes this
    module starts, not the serial runner nor the workers of a cluster started elsewhere.
    """
    import numba

    n = numba.get_num_threads()
    with _controller().limit(limits=1):
        numba.set_num_threads(1)
        try:
            yield
        finally:
            numba.set_num_threads(n)


_CONTROLLER = (None, -1)


def _controller():
    """A :class:`threadpoolctl.ThreadpoolController` of this process's thread pools, made again only when modules
    were imported since (a new extension module may bring its own BLAS or OpenMP library): making one scans the
    loaded libraries, 3.5 ms, which a GA paid on every chunk it evaluated (2.3 s of an H25 GA, measured)."""
    global _CONTROLLER
    ctl, n = _CONTROLLER
    if ctl is None or n != len(sys.modules):
        from threadpoolctl import ThreadpoolController

        ctl = ThreadpoolController()
        _CONTROLLER = (ctl, len(sys.modules))
    return ctl


class _OneThread:
    """``fn`` evaluated inside :func:`one_thread` (picklable when ``fn`` is: the form sent to workers)."""

    def __init__(self, fn):
        self.fn = fn

    def __call__(self, item):
        with one_thread():
            return self.fn(item)


@contextlib.contextmanager
def _worker_environment():
    """:data:`WORKER_ENV` in ``os.environ`` while processes are spawned (they inherit it), restored after."""
    with _ENV_LOCK:
        saved = {k: os.environ.get(k) for k in WORKER_ENV}
        os.environ.update(WORKER_ENV)
        try:
            yield
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v


def _set_worker_environment() -> None:
    """Pool initializer: the variables again (a no-op when the spawn inherited them, as it does)."""
    os.environ.update(WORKER_ENV)


def _check_size(what: str, obj, limit: int) -> None:
    try:
        n = len(pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))
    except Exception as exc:  # noqa: BLE001  unpicklable: say what and why, in one line
        raise ValueError(f"{what} cannot be sent to a worker process ({type(exc).__name__}: {exc}); use a "
                         "module-level function or an instance of a module-level class") from None
    if n > limit:
        raise ValueError(f"{what} pickles to {n} bytes, more than max_task_bytes = {limit}: pass large data as "
                         "file paths that the workers load (memory-mapped) themselves, not as arrays")


def _is_rows(items) -> bool:
    return hasattr(items, "ndim") and hasattr(items, "shape") and getattr(items, "ndim", 0) == 2


def _chunks(n: int, parts: int) -> list[tuple[int, int]]:
    parts = max(1, min(n, parts))
    edges = [round(i * n / parts) for i in range(parts + 1)]
    return [(edges[i], edges[i + 1]) for i in range(parts) if edges[i + 1] > edges[i]]


class _Base:
    """Shared plumbing: the array/sequence dispatch, the context manager."""

    workers = 1

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self) -> None:
        """Release the workers (a no-op for the serial runner)."""

    def __call__(self, fn: Callable, items, *, on_result: Callable | None = None):
        if not callable(fn):
            raise ValueError(f"runner: fn must be callable, got {type(fn).__name__}")
        fn = fn if isinstance(fn, _OneThread) else _OneThread(fn)  # one answer whichever runner (one_thread)
        if _is_rows(items):
            import numpy as np

            X = np.asarray(items)
            spans = _chunks(X.shape[0], 4 * self.workers)
            parts = self._map(fn, [X[a:b] for a, b in spans],
                              None if on_result is None else (lambda j, r: on_result(spans[j][0], r)))
            if not parts:
                return np.zeros(0)
            return np.concatenate([np.asarray(p, dtype=float).reshape(-1) for p in parts])
        if not isinstance(items, Sequence) or isinstance(items, (str, bytes)):
            raise ValueError(f"runner: items must be a sequence (list, tuple) or a 2-D array of rows, got "
                             f"{type(items).__name__}")
        return self._map(fn, list(items), on_result)

    def _map(self, fn, items: list, on_result) -> list:
        raise NotImplementedError


class SerialRunner(_Base):
    """Evaluate in this process, item after item (the reference every other runner must reproduce)."""

    def __repr__(self) -> str:
        return "SerialRunner()"

    def _map(self, fn, items, on_result):
        out = []
        for i, item in enumerate(items):
            out.append(fn(item))
            if on_result is not None:
                on_result(i, out[-1])
        return out


class ProcessRunner(_Base):
    """A local pool of spawned worker processes, one numba and one BLAS thread each.

    Parameters
    ----------
    workers : int
        Worker processes (>= 1); one per core is the intended use (2 on this project's machines).
    max_task_bytes : int
        Largest pickled ``fn`` or item sent to a worker [bytes] (default 1 MiB).

    Notes
    -----
    The pool is started on the first call and kept until :meth:`close`. Workers are started with the ``spawn``
    method (never ``fork``: numba's and BLAS's threads do not survive a fork) and with :data:`WORKER_ENV` in
    their environment. A worker that dies (killed, out of memory) makes the call raise
    ``concurrent.futures.process.BrokenProcessPool``; the runner then starts a new pool on its next call.
    """

    def __init__(self, workers: int = 2, *, max_task_bytes: int = MAX_TASK_BYTES):
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ValueError(f"ProcessRunner.workers must be an integer >= 1, got {workers!r}")
        if isinstance(max_task_bytes, bool) or not isinstance(max_task_bytes, int) or max_task_bytes < 1:
            raise ValueError(f"ProcessRunner.max_task_bytes must be an integer >= 1 [bytes], got {max_task_bytes!r}")
        self.workers = workers
        self.max_task_bytes = max_task_bytes
        self._pool = None

    def __repr__(self) -> str:
        return f"ProcessRunner(workers={self.workers})"

    def _executor(self):
        if self._pool is None:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            self._pool = ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("spawn"),
                                             initializer=_set_worker_environment)
        return self._pool

    def _map(self, fn, items, on_result):
        from concurrent.futures import as_completed
        from concurrent.futures.process import BrokenProcessPool

        _check_size("the runner's function", fn, self.max_task_bytes)
        for i, item in enumerate(items):
            _check_size(f"item {i}", item, self.max_task_bytes)
        pool = self._executor()
        futures: dict = {}
        try:
            with _worker_environment():  # processes are spawned inside submit(): they inherit WORKER_ENV
                for i, item in enumerate(items):
                    futures[pool.submit(fn, item)] = i
            results = [None] * len(items)
            for fut in as_completed(futures):
                i = futures[fut]
                results[i] = fut.result()
                if on_result is not None:
                    on_result(i, results[i])
            return results
        except BrokenProcessPool:
            self.close()
            raise
        except BaseException:
            for fut in futures:
                fut.cancel()
            raise

    def close(self) -> None:
        """Shut the pool down (running items finish first; queued ones are cancelled)."""
        if self._pool is not None:
            pool, self._pool = self._pool, None
            pool.shutdown(wait=True, cancel_futures=True)


class SchedulerError(ValueError):
    """No usable Dask scheduler at an address (the message names it and what failed: nothing listening, no
    answer in time, or a service that is not a Dask scheduler)."""


def _recv_exactly(sock, n: int, deadline: float) -> bytes | None:
    """``n`` bytes from ``sock`` before ``deadline`` (monotonic), or None on time-out or a closed connection."""
    buf = b""
    while len(buf) < n:
        left = deadline - time.monotonic()
        if left <= 0:
            return None
        sock.settimeout(left)
        try:
            part = sock.recv(n - len(buf))
        except (socket.timeout, OSError):
            return None
        if not part:
            return None
        buf += part
    return buf


def probe_scheduler(address: str, timeout: float = CONNECT_TIMEOUT_S) -> None:
    """Check within ``timeout`` seconds that a Dask scheduler answers at ``address`` (``tcp://host:port`` or
    ``host:port``), before ``distributed.Client`` is let near it.

    ``distributed.Client(address, timeout=...)`` bounds only the TCP connect: a service that accepts and never
    answers kept it waiting forever, and one that answers in another protocol (HTTP) had its first bytes read as
    a message length (an allocation of 3 EiB). The probe reads the scheduler's greeting itself (dask's TCP comm
    writes its handshake first: an 8-byte little-endian length, then msgpack frames naming the pickle protocol)
    with a deadline and a size limit. Other schemes (``tls://``, ``ucx://``) are not probed.

    Raises
    ------
    SchedulerError
        Naming the address and the failure.
    """
    scheme, sep, rest = address.partition("://")
    if not sep:
        scheme, rest = "tcp", address
    if scheme != "tcp":
        return
    host, _, port = rest.rpartition(":")
    host = host.strip("[]")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise SchedulerError(f"scheduler address {address!r} must be tcp://HOST:PORT (e.g. tcp://127.0.0.1:8786)")
    where = f"the Dask scheduler address {address}"
    deadline = time.monotonic() + timeout
    try:
        sock = socket.create_connection((host, int(port)), timeout=timeout)
    except ConnectionRefusedError:
        raise SchedulerError(f"{where}: nothing is listening there (connection refused); start the scheduler "
                             "(dask scheduler) or check the host and port") from None
    except socket.timeout:
        raise SchedulerError(f"{where}: no answer to a connection within {timeout:g} s (host down or a "
                             "firewall dropping packets)") from None
    except OSError as exc:
        raise SchedulerError(f"{where}: cannot connect ({exc.strerror or exc})") from None
    with sock:
        head = _recv_exactly(sock, 8, deadline)
        if head is None:
            raise SchedulerError(f"{where}: accepts connections but sent no Dask handshake within {timeout:g} s "
                                 "(not a Dask scheduler, or a hung one)")
        n = struct.unpack("<Q", head)[0]
        body = _recv_exactly(sock, n, deadline) if 0 < n <= _MAX_GREETING else None
        if body is None or b"pickle-protocol" not in body:
            raise SchedulerError(f"{where}: answers, but not as a Dask scheduler (it sent {head[:8]!r}...); "
                                 "check the port (the scheduler's, 8786 by default, not the dashboard's)")


class DaskRunner(_Base):
    """Items submitted to a ``dask.distributed`` cluster (the optional extra ``tunnelvib[cluster]``).

    Parameters
    ----------
    address : None, "local" or str
        None or ``"local"``: start a ``LocalCluster(n_workers=workers, threads_per_worker=1, processes=True)``
        on 127.0.0.1 (no dashboard) with :data:`WORKER_ENV` in the workers' environment, closed by
        :meth:`close`. Otherwise the address of a running scheduler (``"tcp://127.0.0.1:8786"``); its workers
        must see this machine's files at the same paths.
    workers : int
        Workers of a local cluster (>= 1; ignored for an address).
    client : distributed.Client, optional
        An existing client to use instead (``address`` is then ignored; the client is not closed).
    max_task_bytes : int
        Largest pickled ``fn`` or item sent [bytes] (default 1 MiB).
    timeout : float
        Seconds to wait for the local cluster to come up; for an address, the connection and the scheduler's
        greeting are bounded by ``min(timeout, CONNECT_TIMEOUT_S)`` (:func:`probe_scheduler`).

    Raises
    ------
    SchedulerError
        No Dask scheduler answers at ``address`` in time (the message names the address and the failure).
    """

    def __init__(self, address: str | None = None, *, workers: int = 2, client=None,
                 max_task_bytes: int = MAX_TASK_BYTES, timeout: float = 60.0):
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ValueError(f"DaskRunner.workers must be an integer >= 1, got {workers!r}")
        if address is not None and (not isinstance(address, str) or not address.strip()):
            raise ValueError(f"DaskRunner.address must be None, 'local' or a scheduler address like "
                             f"'tcp://127.0.0.1:8786', got {address!r}")
        try:
            import distributed
        except ImportError:
            raise ValueError("DaskRunner needs dask.distributed: pip install 'tunnelvib[cluster]'") from None
        self.max_task_bytes = max_task_bytes
        self._cluster = None
        self._own_client = client is None
        if client is not None:
            self._client = client
            self.address = client.scheduler.address
        elif address in (None, "local"):
            self._cluster = distributed.LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                dashboard_address=None, env=dict(WORKER_ENV), silence_logs=40)
            self._client = distributed.Client(self._cluster, timeout=timeout)
            self.address = "local"
        else:
            import dask

            wait = min(float(timeout), CONNECT_TIMEOUT_S)
            probe_scheduler(address, wait)
            try:
                with dask.config.set({"distributed.comm.timeouts.connect": f"{wait}s"}):
                    self._client = distributed.Client(address, timeout=wait)
            except (OSError, TimeoutError) as exc:
                raise SchedulerError(f"the Dask scheduler address {address}: {exc}") from None
            self.address = address
        self.workers = max(1, len(self._client.scheduler_info().get("workers", {})) or workers)

    def __repr__(self) -> str:
        return f"DaskRunner(address={self.address!r}, workers={self.workers})"

    @property
    def client(self):
        """The ``distributed.Client``."""
        return self._client

    def _map(self, fn, items, on_result):
        from distributed import as_completed

        _check_size("the runner's function", fn, self.max_task_bytes)
        for i, item in enumerate(items):
            _check_size(f"item {i}", item, self.max_task_bytes)
        # pure=False: every item is evaluated (dask would otherwise merge equal tasks by their token)
        futures = [self._client.submit(fn, item, pure=False) for item in items]
        index = {f.key: i for i, f in enumerate(futures)}
        results = [None] * len(items)
        try:
            for fut in as_completed(futures):
                i = index[fut.key]
                results[i] = fut.result()
                if on_result is not None:
                    on_result(i, results[i])
        except BaseException:
            self._client.cancel(futures)
            raise
        return results

    def close(self) -> None:
        """Close the client (if this runner made it) and the local cluster (if it started one)."""
        if self._own_client and self._client is not None:
            with contextlib.suppress(Exception):
                self._client.close()
        self._client = None
        if self._cluster is not None:
            with contextlib.suppress(Exception):
                self._cluster.close()
            self._cluster = None


def make_runner(workers: int = 1, scheduler: str | None = None, cluster: str | None = None):
    """The runner of the command-line options ``--workers N``, ``--scheduler ADDRESS``, ``--cluster local``.

    Parameters
    ----------
    workers : int
        1: :class:`SerialRunner`; more: :class:`ProcessRunner` of that many workers (or the workers of a local
        dask cluster with ``cluster="local"``).
    scheduler : str, optional
        Address of a running dask scheduler: :class:`DaskRunner` on it.
    cluster : {"local"}, optional
        :class:`DaskRunner` on a local cluster of ``max(workers, 2)`` workers.
    """
    if scheduler is not None and cluster is not None:
        raise ValueError("give either a scheduler address or cluster='local', not both")
    if cluster is not None:
        if cluster != "local":
            raise ValueError(f"cluster must be 'local', got {cluster!r}")
        return DaskRunner("local", workers=max(2, workers))
    if scheduler is not None:
        return DaskRunner(scheduler)
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    return SerialRunner() if workers == 1 else ProcessRunner(workers)
