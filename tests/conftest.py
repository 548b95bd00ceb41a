"""Shared fixtures. No network, no global RNG: every random draw takes an explicit seed."""
from __future__ import annotations

import os
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]


def _anchors_dir() -> Path:
    """The shared anchor tables: ../shared/anchors beside the checkout (TUNNELVIB_ANCHORS overrides)."""
    env = os.environ.get("TUNNELVIB_ANCHORS")
    if env:
        return Path(env)
    return ROOT.parent / "shared" / "anchors"


@pytest.fixture(scope="session")
def anchors_dir() -> Path:
    d = _anchors_dir()
    if not d.is_dir():
        pytest.fail(f"anchor tables not found at {d}; set TUNNELVIB_ANCHORS")
    return d
