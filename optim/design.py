"""The absorber design problem of seed 003 §4 and §5.4: choose the rows that minimise the energy radiated upwards.

Variables (all discrete, as in the seed): per row, the floor position y_d (one of the candidate positions), the
spacing l_d (a grid of steps), the natural frequency f_d (one of the fixed-frame frequencies of the pass-by grid
in a band) and the damping c_d (a linear grid); the mass m_d and the count N_d are fixed, or, with a total-mass
budget B, the mass per absorber is a variable on a grid up to B/(rows · count). The GA of :mod:`optim.ga` works
on the integer indices into these grids (``integer_mask`` all True), so a design is a point of a finite lattice
and "one step" means one index.

The objective minimised is E′ [J] (:meth:`dva_coupling.EnergyObjective.energy`); layouts that put two absorbers
at one point (rows overlapping) are infeasible (+inf).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from dva_coupling import Absorber, AbsorberRow, as_layout
from pip_tunnel import checks as chk

__all__ = ["DesignProblem", "ObjectiveFunction"]


@dataclass(frozen=True)
class DesignProblem:
    """The discrete design space of absorber rows.

    Parameters
    ----------
    positions : tuple of float
        Candidate floor positions y_d [m] (seed: y_i = −4.95 + 0.5 i, i = 0..19).
    spacings : tuple of float
        Candidate spacings l_d [m] (seed: 1 … 8 m in 0.5 m steps).
    frequencies : tuple of float
        Candidate natural frequencies f_d [Hz] (seed: the grid's fixed-frame frequencies in a band).
    dampings : tuple of float
        Candidate viscous dampings c_d [N s/m] (seed: 316 values from 5 to 500 kN s/m).
    mass : float
        Mass per absorber m_d [kg] (seed: 800 kg) when ``mass_budget`` is None.
    count : int
        Absorbers per row N_d (seed: 15).
    rows : int
        Number of rows M ≥ 1 (seed: 1).
    mass_budget : float or None
        Total absorber mass B [kg]: the mass per absorber becomes a variable on ``n_masses`` values up to
        B/(rows · count).
    n_masses : int
        Grid of the mass variable (with a budget).
    """

    positions: tuple
    spacings: tuple
    frequencies: tuple
    dampings: tuple
    mass: float = 800.0
    count: int = 15
    rows: int = 1
    mass_budget: float | None = None
    n_masses: int = 20
    _masses: tuple = field(default=(), repr=False, compare=False)

    def __post_init__(self):
        for name in ("positions", "spacings", "frequencies", "dampings"):
            v = tuple(float(x) for x in chk.finite_array(f"DesignProblem.{name}", getattr(self, name)).ravel())
            if not v:
                raise ValueError(f"DesignProblem.{name} must hold at least one value")
            object.__setattr__(self, name, v)
        for name in ("spacings", "frequencies"):
            if min(getattr(self, name)) <= 0:
                raise ValueError(f"DesignProblem.{name} must be > 0")
        chk.set_fields(self, mass=chk.positive("DesignProblem.mass", self.mass, "kg"),
                       count=chk.integer("DesignProblem.count", self.count, 1, 10000),
                       rows=chk.integer("DesignProblem.rows", self.rows, 1, 10),
                       n_masses=chk.integer("DesignProblem.n_masses", self.n_masses, 2, 10000))
        if self.mass_budget is not None:
            b = chk.positive("DesignProblem.mass_budget", self.mass_budget, "kg")
            top = b / (self.rows * self.count)
            object.__setattr__(self, "mass_budget", b)
            object.__setattr__(self, "_masses", tuple(np.linspace(top / self.n_masses, top, self.n_masses)))

    # ---- the lattice of designs -------------------------------------------------------------------------
    @property
    def grids(self) -> tuple:
        """The value grid of each variable of one row: (positions, spacings, frequencies, dampings[, masses])."""
        g = (self.positions, self.spacings, self.frequencies, self.dampings)
        return g + ((self._masses,) if self.mass_budget is not None else ())

    @property
    def n_var(self) -> int:
        return self.rows * len(self.grids)

    @property
    def bounds(self) -> np.ndarray:
        """Index bounds [0, n − 1] per variable, shape (n_var, 2)."""
        per = [(0, len(g) - 1) for g in self.grids]
        return np.array(per * self.rows, float)

    @property
    def integer_mask(self) -> np.ndarray:
        return np.ones(self.n_var, bool)

    @property
    def size(self) -> float:
        """Number of designs on the lattice."""
        return float(np.prod([len(g) for g in self.grids])) ** self.rows

    def values(self, x) -> list:
        """Per row, the dict of values {y_d [m], l_d [m], f_d [Hz], c_d [N s/m], m_d [kg]} of index vector x."""
        i = np.rint(np.asarray(x, float)).astype(int).reshape(self.rows, -1)
        out = []
        for r in range(self.rows):
            g = self.grids
            v = {"y_d": g[0][i[r, 0]], "l_d": g[1][i[r, 1]], "f_d": g[2][i[r, 2]], "c_d": g[3][i[r, 3]],
                 "m_d": g[4][i[r, 4]] if self.mass_budget is not None else self.mass, "count": self.count}
            out.append(v)
        return out

    def layout(self, x):
        """The layout (tuple of AbsorberRow) of index vector x; ValueError if two absorbers coincide."""
        rows = [AbsorberRow(Absorber(v["m_d"], v["f_d"], v["c_d"]), v["y_d"], v["l_d"], self.count)
                for v in self.values(x)]
        return as_layout(rows)

    def index_of(self, **values) -> np.ndarray:
        """Index vector of the nearest grid values for a one-row design (y_d, l_d, f_d, c_d[, m_d])."""
        names = ("y_d", "l_d", "f_d", "c_d", "m_d")[: len(self.grids)]
        return np.array([int(np.argmin(np.abs(np.asarray(g) - values[n]))) for g, n in zip(self.grids, names)],
                        float)

    def neighbours(self, x):
        """The index vectors one step away from x on the design lattice (each variable ± 1, inside bounds)."""
        x = np.rint(np.asarray(x, float))
        b = self.bounds
        out = []
        for j in range(x.size):
            for s in (-1, 1):
                y = x.copy()
                y[j] += s
                if b[j, 0] <= y[j] <= b[j, 1]:
                    out.append(y)
        return np.array(out)


class ObjectiveFunction:
    """GA objective: E′ [J] of each design row of X (inf when infeasible), picklable for pool workers.

    Parameters
    ----------
    problem : DesignProblem
    objective : EnergyObjective, optional
        In-process objective; or
    path : str, optional
        Folder of a saved objective (:func:`dva_coupling.objective.save_objective`), memory-mapped by each
        worker on first use (workers never receive the arrays by pickling).
    """

    _loaded: dict = {}

    def __init__(self, problem: DesignProblem, objective=None, path=None):
        if (objective is None) == (path is None):
            raise ValueError("ObjectiveFunction needs exactly one of objective or path")
        self.problem, self._objective, self.path = problem, objective, None if path is None else str(path)

    def __getstate__(self):
        if self.path is None:
            raise ValueError("ObjectiveFunction with an in-process objective cannot go to a worker: save the "
                             "objective and give its path")
        return {"problem": self.problem, "path": self.path}

    def __setstate__(self, state):
        self.problem, self.path, self._objective = state["problem"], state["path"], None

    @property
    def objective(self):
        if self._objective is None:
            from dva_coupling.objective import load_objective

            obj = ObjectiveFunction._loaded.get(self.path)
            if obj is None:
                obj = ObjectiveFunction._loaded[self.path] = load_objective(self.path)
            self._objective = obj
        return self._objective

    def __call__(self, X) -> np.ndarray:
        X = np.atleast_2d(np.asarray(X, float))
        out = np.empty(X.shape[0])
        for i, x in enumerate(X):
            try:
                lay = self.problem.layout(x)
            except ValueError:
                out[i] = math.inf
                continue
            out[i] = self.objective.energy(lay)
        return out
