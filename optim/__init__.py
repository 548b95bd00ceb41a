"""optim: the genetic algorithm, the optimisation problems of the seeds, batch jobs and the ``tunnelvib`` CLI.

The CLI (:mod:`optim.cli`) holds no numerics; jobs (:mod:`optim.jobs`) orchestrate library calls, caching and
progress. Problems: seed 002 bolter miner (:mod:`optim.bolter_miner`), seed 000 impact absorbers
(:mod:`optim.impact_absorber`).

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
