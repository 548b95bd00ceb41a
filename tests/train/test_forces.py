"""train.forces: moving-frame rail receptances between axles and wheel/rail forces (seed 003 Eqs. 1-7)."""
import math
import warnings

import numpy as np
import pytest

from tests.twins.naive_passby import naive_axle_rail_receptance, naive_forces
from pip_tunnel.presets import SEED_FASTENER, SEED_RAIL, SEED_TRACK
from train.forces import axle_rail_receptance, axle_unevenness, train_forces, wheel_rail_forces
from pip_tunnel.moving_frame import MovingFrameGrid
from train.moving_load import kelvin_beam_receptance, kelvin_track_receptance, moving_load_on_kelvin_beam
from train.vehicle import Train

SEED_AXLES = np.array([0.0, -2.2, -15.0, -17.2, -22.0, -24.2, -37.0, -39.2])
EI, M = SEED_RAIL.bending_stiffness, SEED_RAIL.mass_per_length
WHEEL_MASS = 950.0


def _columns(grid, n=41):
    """About n grid columns with ω̃/2π in (−35, 120) Hz."""
    c = np.flatnonzero((grid.omega > -2 * np.pi * 35) & (grid.omega < 2 * np.pi * 120))
    return c[:: max(1, c.size // n)]


@pytest.mark.validation
def test_axle_receptance_matches_closed_form():
    """Eq. 5 by the k-sum on the seed grid (25 m/s) vs the residue closed form H_nm = W(x̃_n − x̃_m; ω̃)
    (docs/theory.md §4.3, rigid floor), both rail blocks, ω̃/2π from −35 to 120 Hz.

    The error is the k-truncation of the rail's 1/(EIk⁴) tail beyond k_max = π/(vΔt), ≈ 1/(3π EI k_max³):
    predicted 3.3e-5 of |H(0)|, measured 3.2e-5 (tol 5e-5); with Δt/4 (same window) it must drop by
    ≥ 40 (Δt³ → 64; measured 5e-7)."""
    errs = []
    for n, dt in ((2048, 1 / 240), (8192, 1 / 960)):
        grid = MovingFrameGrid(n, dt, 25.0)
        cols = np.flatnonzero((grid.omega > -2 * np.pi * 35) & (grid.omega < 2 * np.pi * 120))[::40]
        h = grid.evaluate(kelvin_track_receptance(SEED_RAIL, SEED_FASTENER), omega_index=cols)
        hr = axle_rail_receptance(h, grid.k, SEED_AXLES)
        w = grid.omega[cols]
        ref = moving_load_on_kelvin_beam(
            SEED_RAIL, SEED_FASTENER, 25.0, w / (2 * np.pi), SEED_AXLES[:, None] - SEED_AXLES[None, :]
        )
        scale = np.max(np.abs(ref))
        errs.append(max(np.max(np.abs(hr[:, :8, :8] - ref)), np.max(np.abs(hr[:, 8:, 8:] - ref))) / scale)
        assert np.max(np.abs(hr[:, :8, 8:])) == 0.0
        if n == 2048:
            predicted = 1 / (3 * np.pi * EI * grid.k.max() ** 3) / scale
            assert errs[0] < 5e-5 and errs[0] == pytest.approx(predicted, rel=0.2)
    assert errs[1] < errs[0] / 40


def test_axle_receptance_naive_twin():
    """BLAS separation sum vs the pair-by-pair twin (tests/twins/naive_passby.py) for coupled rails and random
    (non-grid) axle positions; tol 1e-12 relative."""
    rng = np.random.default_rng(7)
    grid = MovingFrameGrid(256, 1 / 60, 20.0)
    x = np.sort(rng.uniform(-30, 0, 5))[::-1]
    base = grid.evaluate(lambda k, w: kelvin_beam_receptance(SEED_RAIL, SEED_FASTENER, k, w))
    h = np.stack([np.stack([base, 0.3 * base * np.exp(0.2j * grid.k)[:, None]]), np.stack([0.3 * base, base])])
    hr = axle_rail_receptance(h, grid.k, x, wrap_tol=np.inf)
    ref = naive_axle_rail_receptance(h, grid.k, x)
    assert np.max(np.abs(hr - ref)) < 1e-12 * np.max(np.abs(ref))


@pytest.mark.validation
@pytest.mark.parametrize("kh", [math.inf, 1e9])
def test_single_wheel_closed_form(kh):
    """Single wheel (mass m_w) on a Kelvin beam at 25 m/s: F = E/(H_v + W(0; ω̃) + 1/k_H), H_v = −1/(m_w ω̃²),
    W from the residue closed form (docs/theory.md §4.3, §5). Grid N = 8192, Δt = 1/960 s (the seed window,
    k_max = 120 rad/m, H_r error ~5e-7), amplified by |H_r|/|H_v + H_r + 1/k_H| ≤ ~15 near the wheel/rail
    resonance; relative tol 2e-5."""
    grid = MovingFrameGrid(8192, 1 / 960, 25.0)
    cols = _columns(grid)
    w = grid.omega[cols]
    w = w[w != 0]
    cols = cols[np.isin(grid.omega[cols], w)]
    h = grid.evaluate(kelvin_track_receptance(SEED_RAIL, SEED_FASTENER), omega_index=cols)[:1, :1]
    hr = axle_rail_receptance(h, grid.k, [0.0])
    hv = (-1.0 / (WHEEL_MASS * w**2))[:, None, None]
    e = np.exp(0.3j * w)[None, :] * 1e-4
    f = wheel_rail_forces(hr, e, w, [0.0], 25.0, contact_stiffness=kh, vehicle_receptance=hv)
    w0 = moving_load_on_kelvin_beam(SEED_RAIL, SEED_FASTENER, 25.0, w / (2 * np.pi), 0.0)
    ref = e[0] / (hv[:, 0, 0] + w0 + (0.0 if kh == math.inf else 1 / kh))
    assert np.max(np.abs(f[0, 0] - ref) / np.abs(ref)) < 2e-5


def _stationary_point_receptance(w):
    """Rail on Kelvin foundation, stationary point receptance (tests/data/README.md §2 formula, independent)."""
    kp = ((M * w**2 - SEED_FASTENER.stiffness - 1j * w * SEED_FASTENER.damping) / EI + 0j) ** 0.25
    return (1 - 1j) / (4j * EI * kp**3)


@pytest.mark.validation
def test_single_axle_slow_limit_is_stationary_coupled_solution():
    """v → 0: one wheel on the moving-frame k-sum rail equals the stationary coupled solution
    F = E/(H_v + H_stat + 1/k_H) (docs/theory.md §5); the difference is O(v²) (symmetry kills O(v)).
    Measured at 96.5 Hz: 8.2e-7 (v = 0.2), 2.1e-7 (0.1), 5.4e-8 (0.05 m/s); tol 1e-6 and ratio < 0.35."""
    w = 2 * np.pi * np.array([10.0, 30.0, 96.5, 150.0])
    n, length = 2**15, 200.0
    dk = 2 * np.pi / length
    k = dk * np.arange(-n // 2, n // 2)
    hv = (-1.0 / (WHEEL_MASS * w**2))[:, None, None]
    kh = 1e9
    ref = 1.0 / (hv[:, 0, 0] + _stationary_point_receptance(w) + 1 / kh)
    errs = []
    for v in (0.2, 0.1, 0.05):
        kg, wg = np.meshgrid(k, w, indexing="ij")
        hr = axle_rail_receptance(kelvin_beam_receptance(SEED_RAIL, SEED_FASTENER, kg, wg + v * kg), k, [0.0])
        f = wheel_rail_forces(hr, np.ones((1, 4)), w, [0.0], v, contact_stiffness=kh, vehicle_receptance=hv)
        errs.append(np.abs(f[0, 0] - ref) / np.abs(ref))
    assert np.max(errs[-1]) < 1e-6
    assert errs[1][2] < 0.35 * errs[0][2] and errs[2][2] < 0.35 * errs[1][2]


def test_forces_linear_in_unevenness():
    """F(aE1 + bE2) = aF(E1) + bF(E2) (Eq. 7 is linear); tol 1e-12."""
    rng = np.random.default_rng(3)
    n_w, n_a = 6, 3
    w = np.linspace(5, 400, n_w)
    hr = rng.standard_normal((n_w, 2 * n_a, 2 * n_a)) * 1e-9 + 1j * 1e-10
    hv = rng.standard_normal((n_w, n_a, n_a)) * 1e-9
    e1 = rng.standard_normal((2, n_w)) + 1j * rng.standard_normal((2, n_w))
    e2 = rng.standard_normal((2, n_w)) + 1j * rng.standard_normal((2, n_w))
    x = [0.0, -2.2, -15.0]
    f = lambda e: wheel_rail_forces(hr, e, w, x, 20.0, contact_stiffness=1e9, vehicle_receptance=hv)
    a, b = 0.7 - 0.2j, -1.3
    lhs, rhs = f(a * e1 + b * e2), a * f(e1) + b * f(e2)
    assert np.max(np.abs(lhs - rhs)) < 1e-12 * np.max(np.abs(lhs))


def test_forces_naive_twin_and_axle_phase():
    """Batched solve vs a loop of dense solves (tests/twins/naive_passby.py), with the unevenness phase
    e^{iω̃x̃_n/v} of docs/theory.md §5; tol 1e-12."""
    rng = np.random.default_rng(11)
    n_w, n_a = 5, 4
    w = np.array([-50.0, 0.0, 3.0, 80.0, 600.0])
    hr = (rng.standard_normal((n_w, 2 * n_a, 2 * n_a)) + 1j * rng.standard_normal((n_w, 2 * n_a, 2 * n_a))) * 1e-9
    hv = rng.standard_normal((n_w, n_a, n_a)) * 1e-9
    e = rng.standard_normal((2, n_w)) + 0j
    x = np.array([0.0, -2.2, -15.0, -17.2])
    f = wheel_rail_forces(hr, e, w, x, 25.0, contact_stiffness=2e9, vehicle_receptance=hv)
    ref = naive_forces(hr, hv, 2e9, e, w, x, 25.0)
    assert np.max(np.abs(f - ref)) < 1e-12 * np.max(np.abs(ref))
    assert np.all(f[:, :, 1] == 0.0)
    ea = axle_unevenness(e, w, x, 25.0)
    assert ea[3, 2] == pytest.approx(e[0, 3] * np.exp(1j * 80.0 * -15.0 / 25.0), rel=1e-14)
    assert ea[3, n_a + 1] == pytest.approx(e[1, 3] * np.exp(1j * 80.0 * -2.2 / 25.0), rel=1e-14)


def test_train_forces_impedance_equals_receptance():
    """train_forces (Train.wheel_impedance form) equals Eq. 7 with Train.receptance at ω̃ ≠ 0 and is 0 at
    ω̃ = 0 (the free vehicle cannot push on a zero-frequency profile); seed train on Kelvin rails, 25 m/s."""
    train = Train.preset("seed003")
    grid = MovingFrameGrid(1024, 1 / 120, 25.0)
    h = grid.evaluate(kelvin_track_receptance(SEED_RAIL, SEED_FASTENER))
    rng = np.random.default_rng(5)
    e = (rng.standard_normal((2, grid.n)) + 1j * rng.standard_normal((2, grid.n))) * 1e-4
    f = train_forces(grid, h, train, e, critical_speed=SEED_TRACK.critical_speed, soil_s_speed=325.22)
    nz = grid.omega != 0
    x = train.axle_positions
    hr = axle_rail_receptance(h[:, :, :, nz], grid.k, x)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        hv = train.receptance(grid.omega[nz])
    kh = train.cars[0].contact_stiffness
    f2 = wheel_rail_forces(hr, e[:, nz], grid.omega[nz], x, 25.0, contact_stiffness=kh, vehicle_receptance=hv)
    assert np.max(np.abs(f[:, :, nz] - f2)) < 1e-8 * np.max(np.abs(f2))
    assert np.max(np.abs(f[:, :, ~nz])) < 1e-12 * np.max(np.abs(f2))


def test_wrap_warning_on_short_window():
    """A moving-frame window barely longer than the train, for a slowly decaying (lightly damped) rail,
    triggers the wrap-around warning."""
    from pip_tunnel.track import Fastener

    grid = MovingFrameGrid(128, 1 / 240, 25.0)  # L = 13.3 m
    h = grid.evaluate(lambda k, w: kelvin_beam_receptance(SEED_RAIL, Fastener(20e6, 10.0), k, w))
    with pytest.warns(UserWarning, match="half the moving-frame window"):
        axle_rail_receptance(h, grid.k, [0.0, -2.2])
    # the figure behind the warning, for a caller that reports it instead (the main job's summary): |H_r(L/2)|
    # over |H_r(0)| from an independent sum of the same grid at d = 0 and d = L/2 (seed Eq. 5)
    from train.forces import WindowWarning

    info = {}
    with pytest.warns(WindowWarning):
        axle_rail_receptance(h, grid.k, [0.0, -2.2], info=info)
    L = 2 * np.pi / grid.dk
    at = lambda d: np.abs(h.T @ np.exp(-1j * grid.k * d)) * grid.dk / (2 * np.pi)   # noqa: E731
    assert info["half_window_m"] == pytest.approx(L / 2, rel=1e-12)
    assert info["wrap"] == pytest.approx(np.max(at(L / 2)) / np.max(at(0.0)), rel=1e-9) and info["wrap"] > 1e-3


BAD = [
    (dict(speed=0.0), "speed"),
    (dict(speed=-25.0), "speed"),
    (dict(speed=700.0, critical_speed=602.2), "critical speed"),
    (dict(speed=400.0, soil_s_speed=325.22), "shear-wave speed"),
    (dict(contact_stiffness=0.0), "contact_stiffness"),
    (dict(contact_stiffness=math.nan), "contact_stiffness"),
    (dict(vehicle_receptance=None), "exactly one"),
    (dict(vehicle_impedance=np.zeros((4, 2, 2))), "exactly one"),
    (dict(vehicle_receptance=np.zeros((4, 3, 3))), "vehicle_receptance must have shape"),
    (dict(unevenness=np.zeros((2, 5))), "unevenness must have shape"),
    (dict(rail_receptance=np.zeros((4, 3, 3))), "rail_receptance must have shape"),
    (dict(rail_receptance=np.full((4, 4, 4), np.nan)), "rail_receptance must be finite"),
]


@pytest.mark.parametrize("change,match", BAD)
def test_forces_bad_input(change, match):
    """Bad input raises ValueError naming the argument or the limit."""
    args = dict(rail_receptance=np.eye(4)[None].repeat(4, 0) * 1e-9, unevenness=np.ones((2, 4)),
                omega=np.array([1.0, 2.0, 3.0, 4.0]), axle_positions=[0.0, -2.2], speed=25.0,
                contact_stiffness=1e9, vehicle_receptance=np.ones((4, 2, 2)) * 1e-9)
    args.update(change)
    with pytest.raises(ValueError, match=match):
        wheel_rail_forces(**args)


def test_receptance_bad_input():
    grid = MovingFrameGrid(64, 1 / 240, 25.0)  # L = 6.7 m
    h = np.ones((1, 1, 64, 3))
    with pytest.raises(ValueError, match="train span"):
        axle_rail_receptance(h, grid.k, [0.0, -10.0])
    with pytest.raises(ValueError, match="uniformly spaced"):
        axle_rail_receptance(h, grid.k**3, [0.0])
    with pytest.raises(ValueError, match="h_tilde must have shape"):
        axle_rail_receptance(np.ones((3, 3, 64, 3)), grid.k, [0.0])


def test_train_forces_checks_window_and_speed():
    """train_forces refuses a grid whose window N·Δt·v does not hold the train plus the decay length, and a
    speed at/above the soil shear-wave speed."""
    train = Train.preset("seed003")
    grid = MovingFrameGrid(256, 1 / 240, 25.0)  # L = 26.7 m < 39.2 m
    h = np.zeros((2, 2, 256, 256), dtype=complex)
    with pytest.raises(ValueError, match="train span"):
        train_forces(grid, h, train, np.zeros((2, 256)))
    grid = MovingFrameGrid(512, 1 / 60, 400.0)
    with pytest.raises(ValueError, match="shear-wave speed"):
        train_forces(grid, np.zeros((2, 2, 512, 512), dtype=complex), train, np.zeros((2, 512)), soil_s_speed=325.22)
