"""A real-coded genetic algorithm with seeded, resumable runs.

The structure follows pymoo's: one public ``minimize`` validates its inputs and owns the single
``np.random.default_rng(seed)``; the operators (tournament selection, bounded SBX crossover, bounded
polynomial mutation, elitism) are private functions of that generator and plain arrays; evaluation of a
whole population goes through an injected ``runner(objective, X) -> f`` callable (default: the objective
called on the whole population). A caller may pass any callable with that signature, for instance one that
spreads the rows over its own worker processes; the GA does not know, and the package ships no runner of its
own (batch studies are planned, docs/design.md §1).

Every random draw has a fixed shape that depends only on the settings (never on fitness values or on
which branch an operator takes), so one seed gives one sequence of draws and a run restarted from a
checkpoint draws exactly what the uninterrupted run would have drawn.

The operators act on whole populations with vectorised NumPy; they cost microseconds against the
objective, so they are not numba kernels.

References
----------
K. Deb, R. B. Agrawal, "Simulated binary crossover for continuous search space", Complex Systems 9 (1995)
115-148 (SBX with the bounded spread factor as in Deb's NSGA-II code); K. Deb, M. Goyal, "A combined genetic
adaptive search (GeneAS)", Comput. Sci. Inform. 26 (1996) 30-45 (polynomial mutation).
"""
from __future__ import annotations

import json
import os
import sys
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from pip_tunnel import checks as chk
from pip_tunnel.store import CacheWarning, DamagedEntry, read_entry, write_entry

__all__ = ["GAResult", "minimize", "CheckpointError"]

#: checkpoint layout version; a file written by another layout is refused on resume (as damaged)
_CHECKPOINT_VERSION = 2
#: entry name embedded in every checkpoint file (pip_tunnel.store record)
_CHECKPOINT_NAME = "ga_checkpoint"


@dataclass(frozen=True)
class GAResult:
    """Outcome of :func:`minimize`.

    Attributes
    ----------
    x : ndarray(float, shape (n_var,))
        Best point found over the whole run (integer variables hold integral values).
    f : float
        Objective at ``x``.
    history : ndarray(float, shape (generations+1, 2))
        Row g: best and mean objective of the population of generation g (row 0 is the initial random
        population). The mean is taken over finite values only (``inf`` marks infeasible points).
    n_evaluations : int
        Number of objective values computed (elites are carried over, not re-evaluated).
    population : ndarray(float, shape (population, n_var))
        Final population, sorted by fitness (best first).
    fitness : ndarray(float, shape (population,))
        Objective of ``population``.
    """

    x: np.ndarray
    f: float
    history: np.ndarray
    n_evaluations: int
    population: np.ndarray
    fitness: np.ndarray


# --------------------------------------------------------------------------------------------------
# operators (pure functions of arrays and the generator)
# --------------------------------------------------------------------------------------------------
def _tournament(rng: np.random.Generator, fitness: np.ndarray, n_select: int, size: int) -> np.ndarray:
    """Indices of ``n_select`` winners of tournaments of ``size`` drawn with replacement."""
    cand = rng.integers(0, fitness.size, size=(n_select, size))
    # argmin takes the first of equal fitnesses, so ties are resolved by the draw order: deterministic
    return cand[np.arange(n_select), np.argmin(fitness[cand], axis=1)]


def _sbx(
    rng: np.random.Generator, p1: np.ndarray, p2: np.ndarray, lo: np.ndarray, hi: np.ndarray, rate: float, eta: float
) -> tuple[np.ndarray, np.ndarray]:
    """Bounded simulated binary crossover of parent pairs ``p1[i], p2[i]`` (each ``(n_pair, n_var)``).

    A pair crosses with probability ``rate``; inside a crossing pair each variable crosses with
    probability 1/2 and the two children swap with probability 1/2 (Deb's NSGA-II code).
    """
    n_pair, n_var = p1.shape
    u_pair = rng.random(n_pair)
    u_var = rng.random((n_pair, n_var))
    u_beta = rng.random((n_pair, n_var))
    u_swap = rng.random((n_pair, n_var))

    y1 = np.minimum(p1, p2)
    y2 = np.maximum(p1, p2)
    dy = y2 - y1
    active = (u_pair[:, None] < rate) & (u_var < 0.5) & (dy > 1e-14 * (hi - lo))
    dys = np.where(active, dy, 1.0)  # placeholder where inactive, avoids 0/0

    def betaq(beta):
        alpha = 2.0 - beta ** (-(eta + 1.0))
        ua = u_beta * alpha
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(
                u_beta <= 1.0 / alpha,
                ua ** (1.0 / (eta + 1.0)),
                (1.0 / (2.0 - ua)) ** (1.0 / (eta + 1.0)),
            )

    c1 = 0.5 * (y1 + y2 - betaq(1.0 + 2.0 * (y1 - lo) / dys) * dys)
    c2 = 0.5 * (y1 + y2 + betaq(1.0 + 2.0 * (hi - y2) / dys) * dys)
    c1 = np.clip(c1, lo, hi)
    c2 = np.clip(c2, lo, hi)
    swap = u_swap < 0.5
    ch1 = np.where(active, np.where(swap, c2, c1), p1)
    ch2 = np.where(active, np.where(swap, c1, c2), p2)
    return ch1, ch2


def _polynomial_mutation(
    rng: np.random.Generator, X: np.ndarray, lo: np.ndarray, hi: np.ndarray, rate: float, eta: float
) -> np.ndarray:
    """Bounded polynomial mutation: each entry mutates with probability ``rate``."""
    u_mut = rng.random(X.shape)
    u = rng.random(X.shape)
    span = hi - lo
    d1 = (X - lo) / span
    d2 = (hi - X) / span
    p = 1.0 / (eta + 1.0)
    left = (2.0 * u + (1.0 - 2.0 * u) * (1.0 - d1) ** (eta + 1.0)) ** p - 1.0
    right = 1.0 - (2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - d2) ** (eta + 1.0)) ** p
    dq = np.where(u < 0.5, left, right)
    return np.where(u_mut < rate, np.clip(X + dq * span, lo, hi), X)


def _round_integers(X: np.ndarray, mask: np.ndarray, ilo: np.ndarray, ihi: np.ndarray) -> np.ndarray:
    if mask.any():
        X = X.copy()
        X[:, mask] = np.clip(np.rint(X[:, mask]), ilo[mask], ihi[mask])
    return X


def _finite_mean(f: np.ndarray) -> float:
    ok = np.isfinite(f)
    return float(f[ok].mean()) if ok.any() else float("inf")


# --------------------------------------------------------------------------------------------------
# checkpoints (verified store files: pip_tunnel.store.write_entry / read_entry)
# --------------------------------------------------------------------------------------------------
class CheckpointError(ValueError):
    """A checkpoint that cannot be used: damaged (the message names the file and the reason) or incompatible."""


def _save_checkpoint(path: Path, fingerprint: str, state: dict) -> None:
    """Write ``state`` as a verified .npz atomically (temporary file in the same folder, fsync, os.replace)."""
    write_entry(path, fingerprint, _CHECKPOINT_NAME, state)


def _load_checkpoint(path: Path, fingerprint: str) -> dict:
    """The state of a checkpoint; DamagedEntry if it cannot be trusted, CheckpointError if other settings."""
    key, name, st = read_entry(path)
    if name != _CHECKPOINT_NAME or int(st.get("version", -1)) != _CHECKPOINT_VERSION:
        raise DamagedEntry(path, f"not a GA checkpoint of layout {_CHECKPOINT_VERSION} (entry {name!r}, layout "
                                 f"{st.get('version')})")
    if key != fingerprint:
        raise CheckpointError(
            f"checkpoint {path} was written with other settings (bounds, seed, population, operators or "
            f"integer_mask); resume needs the same settings.\n  file: {key}\n  now:  {fingerprint}"
        )
    return st


# --------------------------------------------------------------------------------------------------
# public driver
# --------------------------------------------------------------------------------------------------
def _evaluate(objective, runner, X: np.ndarray) -> np.ndarray:
    f = runner(objective, X.copy()) if runner is not None else objective(X.copy())
    try:
        f = np.asarray(f, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"objective must return an array of floats, got {type(f).__name__}") from None
    if f.shape != (X.shape[0],):
        raise ValueError(f"objective must return shape ({X.shape[0]},) for X of shape {X.shape}, got {f.shape}")
    if np.isnan(f).any():
        bad = int(np.flatnonzero(np.isnan(f))[0])
        raise ValueError(
            f"objective returned NaN (first at row {bad}, x = {X[bad].tolist()}); return +inf for infeasible points"
        )
    return f


@dataclass(frozen=True)
class _Settings:
    """Validated settings of one run (what the checkpoint fingerprint covers, plus the run's plumbing)."""

    lo: np.ndarray
    hi: np.ndarray
    mask: np.ndarray
    ilo: np.ndarray
    ihi: np.ndarray
    seed: int
    population: int
    generations: int
    crossover_rate: float
    mutation_rate: float
    elitism: int
    tournament: int
    eta_crossover: float
    eta_mutation: float
    fingerprint: str


@dataclass
class _State:
    """The evolving state: the generation reached, its population and fitness, the generator and the record."""

    gen: int
    X: np.ndarray
    f: np.ndarray
    rng: np.random.Generator
    history: np.ndarray
    n_eval: int
    best_x: np.ndarray
    best_f: float


def minimize(
    objective: Callable[[np.ndarray], np.ndarray],
    bounds,
    *,
    seed: int,
    population: int = 50,
    generations: int = 150,
    crossover_rate: float = 0.9,
    mutation_rate: float | None = None,
    elitism: int = 2,
    tournament: int = 2,
    runner: Callable | None = None,
    progress=None,
    checkpoint=None,
    resume: bool = False,
    integer_mask=None,
    eta_crossover: float = 15.0,
    eta_mutation: float = 20.0,
    on_damaged: str = "stop",
) -> GAResult:
    """Minimise a vectorised objective over a box with a real-coded GA.

    Parameters
    ----------
    objective : callable
        ``objective(X) -> f`` with ``X`` of shape ``(n, n_var)`` inside the bounds and ``f`` of shape
        ``(n,)`` (minimised). ``+inf`` marks an infeasible point; NaN raises ``ValueError``.
    bounds : array_like(float, shape (n_var, 2))
        ``[low, high]`` per variable, finite, ``low < high``.
    seed : int
        Seed of the one ``np.random.default_rng(seed)`` used for every draw. Required.
    population : int
        Population size (>= 2).
    generations : int
        Generations after the initial population (>= 0); total evaluations
        ``population + generations * (population - elitism)``.
    crossover_rate : float
        Probability that a parent pair crosses, in [0, 1].
    mutation_rate : float or None
        Probability that one variable of a child mutates, in [0, 1]; None gives ``1 / n_var``.
    elitism : int
        Best individuals copied unchanged into the next generation, in [0, population - 1].
    tournament : int
        Tournament size for parent selection (>= 1; 1 is random selection).
    runner : callable or None
        ``runner(objective, X) -> f`` evaluates a batch (any callable the caller supplies, e.g. one that uses
        its own worker pool; none is shipped); None calls ``objective(X)`` directly.
    progress : None, True or callable
        True prints one line per generation to stderr (generation, best, mean, evaluations, elapsed);
        a callable is called as ``progress(generation, best_x, best_f)`` after each generation (also 0).
    checkpoint : str or path-like or None
        ``.npz`` file written atomically after every generation (population, fitness, generator state as
        JSON, history, best point, counters and a fingerprint of the settings).
    resume : bool
        Continue from ``checkpoint`` if that file exists (it must have been written with the same
        bounds, seed, population and operator settings; ``generations`` may be larger, to extend a run).
        If the file does not exist the run starts from scratch, so the same command can be re-issued
        after a crash. The resumed run gives the same result as an uninterrupted one. ``resume=False``
        starts afresh and overwrites the checkpoint (the CLI's ``--fresh``).
    on_damaged : {"stop", "restart"}
        What to do when ``resume`` finds a damaged checkpoint (unreadable, truncated, or its content not
        matching its sha256, :func:`pip_tunnel.store.read_entry`): ``"stop"`` raises
        :class:`CheckpointError` naming the file and the reason; ``"restart"`` warns and starts afresh.
    integer_mask : array_like(bool, shape (n_var,)) or None
        Variables rounded to integers (e.g. an index on a grid of positions); their bounds must contain
        at least one integer.
    eta_crossover, eta_mutation : float
        Distribution indices of SBX and of polynomial mutation (> 0; larger keeps children closer to
        their parents).

    Returns
    -------
    GAResult

    Raises
    ------
    ValueError
        On invalid arguments (the message names the argument) or an objective returning NaN or a wrong
        shape; :class:`CheckpointError` (a ValueError) for a damaged checkpoint with ``on_damaged="stop"``.
    """
    s = _validate(objective, bounds, seed, population, generations, crossover_rate, mutation_rate, elitism,
                  tournament, eta_crossover, eta_mutation, integer_mask)
    ckpt = _checkpoint_path(checkpoint, resume)
    chk.one_of("on_damaged", on_damaged, ("stop", "restart"))
    if runner is not None and not callable(runner):
        raise ValueError(f"runner must be None or callable, got {type(runner).__name__}")
    if not (progress is None or progress is True or progress is False or callable(progress)):
        raise ValueError(f"progress must be None, True or a callable, got {progress!r}")
    t0 = time.perf_counter()
    st = _resumed_state(s, ckpt, on_damaged) if resume else None
    if st is None:
        st = _initial_state(s, objective, runner)
        _after_generation(ckpt, progress, s, st, t0)
    while st.gen < s.generations:
        _one_generation(s, st, objective, runner)
        _after_generation(ckpt, progress, s, st, t0)
    order = np.argsort(st.f, kind="stable")
    return GAResult(x=st.best_x, f=st.best_f, history=st.history, n_evaluations=st.n_eval,
                    population=st.X[order], fitness=st.f[order])


def _validate(objective, bounds, seed, population, generations, crossover_rate, mutation_rate, elitism,
              tournament, eta_crossover, eta_mutation, integer_mask) -> _Settings:
    """Check every setting (messages name the argument) and fix the checkpoint fingerprint."""
    if not callable(objective):
        raise ValueError(f"objective must be callable, got {type(objective).__name__}")
    b = chk.finite_array("bounds", bounds)
    if b.ndim != 2 or b.shape[1] != 2 or b.shape[0] < 1:
        raise ValueError(f"bounds must have shape (n_var, 2) with n_var >= 1, got shape {b.shape}")
    lo, hi = b[:, 0].copy(), b[:, 1].copy()
    if not np.all(lo < hi):
        i = int(np.flatnonzero(~(lo < hi))[0])
        raise ValueError(f"bounds must have low < high in every row; row {i} is [{lo[i]}, {hi[i]}]")
    n_var = lo.size
    seed = chk.seed("seed", seed)
    population = chk.integer("population", population, 2, None)
    generations = chk.integer("generations", generations, 0, None)
    crossover_rate = chk.in_range("crossover_rate", crossover_rate, 0.0, 1.0)
    mutation_rate = 1.0 / n_var if mutation_rate is None else chk.in_range("mutation_rate", mutation_rate, 0.0, 1.0)
    elitism = chk.integer("elitism", elitism, 0, population - 1)
    tournament = chk.integer("tournament", tournament, 1, None)
    eta_crossover = chk.positive("eta_crossover", eta_crossover)
    eta_mutation = chk.positive("eta_mutation", eta_mutation)
    if integer_mask is None:
        mask = np.zeros(n_var, dtype=bool)
    else:
        mask = np.asarray(integer_mask)
        if mask.dtype != bool or mask.shape != (n_var,):
            raise ValueError(f"integer_mask must be a bool array of shape ({n_var},), got {mask.dtype} {mask.shape}")
    ilo, ihi = np.ceil(lo), np.floor(hi)
    if np.any(mask & (ilo > ihi)):
        i = int(np.flatnonzero(mask & (ilo > ihi))[0])
        raise ValueError(f"integer_mask[{i}] is set but bounds row {i} [{lo[i]}, {hi[i]}] holds no integer")
    fingerprint = json.dumps(
        dict(
            bounds=b.tolist(), seed=seed, population=population, crossover_rate=crossover_rate,
            mutation_rate=mutation_rate, elitism=elitism, tournament=tournament, integer_mask=mask.tolist(),
            eta_crossover=eta_crossover, eta_mutation=eta_mutation,
        ),
        sort_keys=True,
    )
    return _Settings(lo, hi, mask, ilo, ihi, seed, population, generations, crossover_rate, mutation_rate, elitism,
                     tournament, eta_crossover, eta_mutation, fingerprint)


def _checkpoint_path(checkpoint, resume: bool) -> Path | None:
    if checkpoint is None:
        if resume:
            raise ValueError("resume=True needs a checkpoint path")
        return None
    if not isinstance(checkpoint, (str, os.PathLike)) or str(checkpoint).strip() == "":
        raise ValueError(f"checkpoint must be a file path (e.g. 'ga.npz') or None, got {checkpoint!r}")
    ckpt = Path(checkpoint)
    if ckpt.is_dir():
        raise ValueError(f"checkpoint must be a file path, but {str(ckpt)!r} is a folder")
    return ckpt


def _initial_state(s: _Settings, objective, runner) -> _State:
    """Generation 0: the seeded generator and a uniform random population, evaluated."""
    rng = np.random.default_rng(s.seed)
    n_var = s.lo.size
    X = _round_integers(s.lo + rng.random((s.population, n_var)) * (s.hi - s.lo), s.mask, s.ilo, s.ihi)
    f = _evaluate(objective, runner, X)
    history = np.full((s.generations + 1, 2), np.nan)
    history[0] = f.min(), _finite_mean(f)
    i = int(np.argmin(f))
    return _State(0, X, f, rng, history, s.population, X[i].copy(), float(f[i]))


def _resumed_state(s: _Settings, ckpt: Path, on_damaged: str) -> _State | None:
    """The state stored in ``ckpt`` (None if there is none yet, or it is damaged and ``on_damaged='restart'``)."""
    if not ckpt.exists():
        return None
    try:
        st = _load_checkpoint(ckpt, s.fingerprint)
    except DamagedEntry as exc:
        if on_damaged == "stop":
            raise CheckpointError(
                f"checkpoint {ckpt} is damaged ({exc.reason}); start afresh with resume=False (tunnelvib: --fresh) "
                "or on_damaged='restart', or restore the file"
            ) from None
        warnings.warn(f"checkpoint {ckpt} is damaged ({exc.reason}); starting afresh", CacheWarning, stacklevel=3)
        return None
    gen = int(st["generation"])
    if gen > s.generations:
        raise ValueError(f"checkpoint {ckpt} is at generation {gen}, beyond generations={s.generations}")
    rng = np.random.default_rng()
    rng.bit_generator.state = json.loads(str(st["rng_state"]))
    history = np.full((s.generations + 1, 2), np.nan)
    history[: gen + 1] = st["history"][: gen + 1]
    return _State(gen, st["population"].copy(), st["fitness"].copy(), rng, history, int(st["n_evaluations"]),
                  st["best_x"].copy(), float(st["best_f"]))


def _one_generation(s: _Settings, st: _State, objective, runner) -> None:
    """Advance ``st`` by one generation: elites, tournament, SBX, mutation, rounding, evaluation (in place)."""
    n_off = s.population - s.elitism
    n_pair = (n_off + 1) // 2
    order = np.argsort(st.f, kind="stable")
    elite_X, elite_f = st.X[order[: s.elitism]], st.f[order[: s.elitism]]
    parents = _tournament(st.rng, st.f, 2 * n_pair, s.tournament)
    c1, c2 = _sbx(st.rng, st.X[parents[:n_pair]], st.X[parents[n_pair:]], s.lo, s.hi, s.crossover_rate,
                  s.eta_crossover)
    children = np.concatenate([c1, c2])[:n_off]
    children = _polynomial_mutation(st.rng, children, s.lo, s.hi, s.mutation_rate, s.eta_mutation)
    children = _round_integers(children, s.mask, s.ilo, s.ihi)
    fc = _evaluate(objective, runner, children)
    st.n_eval += n_off
    st.X = np.concatenate([elite_X, children])
    st.f = np.concatenate([elite_f, fc])
    st.gen += 1
    st.history[st.gen] = st.f.min(), _finite_mean(st.f)
    i = int(np.argmin(st.f))
    if st.f[i] < st.best_f:
        st.best_x, st.best_f = st.X[i].copy(), float(st.f[i])


def _after_generation(ckpt, progress, s: _Settings, st: _State, t0: float) -> None:
    """Checkpoint (when a path is given) and report the generation just completed."""
    if ckpt is not None:
        _save_checkpoint(
            ckpt,
            s.fingerprint,
            dict(
                version=np.array(_CHECKPOINT_VERSION),
                fingerprint=np.array(s.fingerprint),
                generation=np.array(st.gen),
                population=st.X,
                fitness=st.f,
                rng_state=np.array(json.dumps(st.rng.bit_generator.state)),
                history=st.history[: st.gen + 1],
                n_evaluations=np.array(st.n_eval),
                best_x=st.best_x,
                best_f=np.array(st.best_f),
            ),
        )
    if progress is True:
        print(
            f"gen {st.gen:4d}  best {st.history[st.gen, 0]:.6g}  mean {st.history[st.gen, 1]:.6g}  "
            f"evals {st.n_eval}  elapsed {time.perf_counter() - t0:.1f} s",
            file=sys.stderr,
        )
    elif callable(progress):
        progress(st.gen, st.best_x.copy(), st.best_f)
