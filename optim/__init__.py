"""optim: the genetic algorithm, the optimisation problems of the seeds, the CLI's jobs and the ``tunnelvib`` CLI.

The CLI (:mod:`optim.cli`) holds no numerics; jobs (:mod:`optim.jobs` for ``tunnelvib run``,
:mod:`optim.passby_job` for ``tunnelvib passby``) orchestrate library calls, caching and progress. The GA
(:mod:`optim.ga`) evaluates each population through an injected ``runner(objective, X)`` callable, so a caller
can supply parallel evaluation (:mod:`optim.runners`: serial, a local process pool, a dask cluster). Batch
studies over parameter grids: :mod:`optim.study` (``tunnelvib study``, file format in :mod:`optim.study_spec`,
tables and plots in :mod:`optim.study_report`). Problems: seed 002 bolter miner (:mod:`optim.bolter_miner`),
seed 000 impact absorbers (:mod:`optim.impact_absorber`).

Exports are resolved lazily so that ``import optim.cli`` (``tunnelvib --help``) imports no numerics.
"""
from importlib import import_module

_EXPORTS = {
    "minimize": "optim.ga",
    "GAResult": "optim.ga",
    "PointLoadConfig": "optim.jobs",
    "pip_point_load": "optim.jobs",
    "JOBS": "optim.jobs",
    "JobResult": "optim.jobs",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        return getattr(import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'optim' has no attribute {name!r}")
