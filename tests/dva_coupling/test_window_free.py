"""The pass-by of one train: energies that do not depend on the moving-frame window (issue 17, item 3)."""
from __future__ import annotations

import math
import warnings
from dataclasses import replace

import pytest

from dva_coupling import Absorber, AbsorberRow, EnergyObjective
from dva_coupling.objective import QUICK, seed_options
from pip_tunnel.moving_frame import MovingFrameGrid
from pip_tunnel.presets import seed_case, seed_case_speed
from train.forces import WindowWarning

ROW = AbsorberRow(Absorber(800.0, 31.0, 20e3), y=-2.95, spacing=4.5, count=15)


def _objective(n, window_free, lattice=None):
    v = seed_case_speed("H25")
    opt = replace(seed_options(quick=True), window_free=window_free)
    return EnergyObjective(seed_case("H25"), v, grid=MovingFrameGrid(n, QUICK["dt"], v), excitation="expected",
                           options=opt, lattice=lattice)


def _db(a, b):
    return 10 * math.log10(b / a)


def test_energies_do_not_depend_on_the_window(quick_objective):
    """Doubling N at fixed Δt (quick H25 grid, L = 160 → 320 m): with the images of the guided wave removed
    (window_free, the default) E, E′ and IL change by < 0.1 dB (measured: −0.014, −0.003, −0.011 dB; at
    N = 2048 a further −0.030, −0.031, +0.001 dB: validation/window.py). The periodic pass-by of the same grids,
    the train repeated every L, moves E by more than 0.1 dB (measured +0.16 dB): the check can fail. Reference:
    the limit of a window that grows (the energies of one train), issue 17's criterion."""
    a = quick_objective
    with warnings.catch_warnings():
        warnings.simplefilter("error", WindowWarning)          # one train: nothing the user could act on
        b = _objective(2 * QUICK["n"], True)
    assert a.case.pole_terms is not None and b.case.pole_terms is not None
    e = [(o.energy(), o.energy(ROW)) for o in (a, b)]
    il = [10 * math.log10(x / y) for x, y in e]
    assert abs(_db(e[0][0], e[1][0])) < 0.1
    assert abs(_db(e[0][1], e[1][1])) < 0.1
    assert abs(il[1] - il[0]) < 0.1
    with pytest.warns(WindowWarning, match="poles"):             # periodic: the rails' images, and what to do
        pa = _objective(a.case.grid.n, False, lattice=a.case.lattice)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", WindowWarning)
        pb = _objective(b.case.grid.n, False, lattice=b.case.lattice)
    assert pa.case.pole_terms is None
    assert abs(_db(pa.energy(), pb.energy())) > 0.1
    # the images are what separates the two: at N = 512 the periodic E is 20 % below that of one train
    assert pa.energy() < 0.9 * a.energy()
