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
