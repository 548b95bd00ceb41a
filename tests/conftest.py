"""Shared fixtures. No network, no global RNG: every random draw takes an explicit seed."""
from __future__ import annotations

from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]


DATA = ROOT / "tests" / "data"


@pytest.fixture(scope="session")
def anchors_dir() -> Path:
    """The reference tables computed by independent public codes, with their provenance in tests/data/README.md."""
    if not (DATA / "README.md").is_file():
        pytest.fail(f"reference tables not found at {DATA}")
    return DATA


@pytest.fixture(scope="session")
def quick_objective():
    """The quick H25 energy objective (expected excitation), shared by the absorber-stage tests (built once)."""
    import warnings

    from dva_coupling import EnergyObjective

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return EnergyObjective.seed_case("H25", quick=True, excitation="expected")


@pytest.fixture(scope="session")
def quick_realisation(quick_objective):
    """The same case with the seed's excitation (one profile per rail, seed 1), reusing the Green's functions."""
    return quick_objective.with_excitation("realisation", seed=1)
