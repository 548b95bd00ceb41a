"""The fixed-frame absorber coupling on the beam host against an independent time-domain simulation.

Reference: tests/fe_beam.py (Hermite beam elements on a Kelvin foundation, absorbers as lumped oscillators,
Newmark average acceleration; verified there against closed forms, second-order in Δt). Case: the seed rail
and fastener, a 30 Hz load P(t) = 1e4 cos(2π·30t) e^{−t²} N moving at 20 m/s, five 50 kg absorbers tuned to 30 Hz
(ζ = 0.05) placed OFF-centre (x_d = 0.7 + 3 j m, j = −2..2): a sign error in the phase e^{−ik x_d} of seed
Eq. 26 would leave a centred receiver untouched but not these (docs/theory.md §10 item 11).
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from dva_coupling import Absorber, AbsorberRow, beam_kernel, beam_passby
from pip_tunnel.moving_frame import MovingFrameGrid
from pip_tunnel.presets import SEED_FASTENER, SEED_RAIL
from train.moving_load import moving_load_on_kelvin_beam

from . import fe_beam


def _ours():
    grid = MovingFrameGrid(4096, 1 / 512, 20.0)
    load = 1e4 * np.cos(2 * math.pi * 30 * grid.t) * np.exp(-grid.t**2)
    row = AbsorberRow(Absorber.from_ratio(50.0, 30.0, 0.05), y=0.0, spacing=3.0, count=5, x0=0.7)
    return grid, beam_passby(SEED_RAIL, SEED_FASTENER, row, grid, load, receivers=(0.0, 3.3))


def _rel(ours, ref_t, ref, t):
    r = CubicSpline(ref_t, ref, axis=-1)(t)
    return float(np.linalg.norm(ours - r) / np.linalg.norm(r))


def test_beam_kernel_is_the_stationary_moving_load_closed_form():
    """h(x, ω) by residues equals moving_load_on_kelvin_beam at v = 0 (tests/data/README.md §2 anchor)."""
    xs = np.array([0.0, 1.1, -2.2, 7.0])
    f = np.array([5.0, 30.0, -30.0, 120.0])
    a = beam_kernel(SEED_RAIL, SEED_FASTENER, xs, 2 * math.pi * f)
    b = moving_load_on_kelvin_beam(SEED_RAIL, SEED_FASTENER, 0.0, f, xs)
    assert np.max(np.abs(a - b)) / np.max(np.abs(b)) < 1e-13


@pytest.mark.validation
def test_beam_passby_matches_time_domain_fe():
    """Histories at x = 0, 3.3 m and at the five absorbers (host and mass) agree with the coarse FE run within
    1e-2 relative L2 (measured 7e-4, 9e-4, 3e-3: the FE's own error, 4.9e-4 on the rail and 2.4e-3 on the
    masses at this refinement, tests/fe_beam.py), and the absorbers change the receivers by ~25 %, so the
    agreement tests the coupling, not just the bare beam."""
    grid, bp = _ours()
    fe = fe_beam.simulate(**fe_beam.reference_case())
    for key, mine in (("receivers", bp.displacement), ("host", bp.host), ("mass", bp.mass)):
        assert _rel(mine, fe["t"], fe[key], grid.t) < 1e-2, key
    effect = np.linalg.norm(bp.displacement - bp.displacement_without) / np.linalg.norm(bp.displacement_without)
    assert effect > 0.1


@pytest.mark.slow
def test_beam_passby_difference_shrinks_under_refinement():
    """Against the coarse, fine and Richardson-extrapolated FE runs the difference shrinks: the FE error is
    O(Δt²) and ours is not limited by it."""
    grid, bp = _ours()
    pair = fe_beam.run_reference_pair()
    errs = []
    for run in (pair["coarse"], pair["fine"], {**pair["richardson"], "t": pair["fine"]["t"]}):
        errs.append(max(_rel(bp.displacement, run["t"], run["receivers"], grid.t),
                        _rel(bp.mass, run["t"], run["mass"], grid.t)))
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 2e-4
