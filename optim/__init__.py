"""optim: the genetic algorithm, the optimisation problems of the seeds, batch jobs and the ``tunnelvib`` CLI.

The CLI (:mod:`optim.cli`) holds no numerics; jobs (:mod:`optim.jobs`) orchestrate library calls, caching and
progress. Problems: seed 002 bolter miner (:mod:`optim.bolter_miner`), seed 000 impact absorbers
(:mod:`optim.impact_absorber`).
"""
from .ga import GAResult, minimize

__all__ = ["GAResult", "minimize"]
