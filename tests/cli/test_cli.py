"""The tunnelvib command line, the PiP point-load job (optim.cli.pip.pip_point_load) and its built-in checks."""
from __future__ import annotations

import errno
import os
import subprocess
import sys

import numpy as np
import pytest

from optim.cli import main
from optim.cli.pip import PointLoadConfig, pip_point_load

PNGS = ("pip_map_k_f.png", "pip_mobility_x0.png", "pip_power.png")


def _figure_texts(fig) -> list:
    """Every title, axis label and legend entry of a matplotlib figure."""
    out = [fig._suptitle.get_text()] if fig._suptitle is not None else []
    for ax in fig.axes:
        out += [ax.get_title(), ax.get_xlabel(), ax.get_ylabel()]
        if ax.get_legend() is not None:
            out += [t.get_text() for t in ax.get_legend().get_texts()]
    return [t for t in out if t]


def _recording_save_figure(module, store: dict):
    """Wrap ``module.save_figure`` so that the figures a job writes are kept in ``store`` (name -> figure)."""
    original = module.save_figure

    def save(fig, path, *a, **k):
        store[path.name] = fig
        return original(fig, path, *a, **k)

    return save


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    """One ``tunnelvib pip --quick`` in-process (the PiP point-load job), then a rerun (cache) and a ``--fresh``
    rerun; the figures of the first run are kept (name -> Figure)."""
    import optim.cli.pip

    out = tmp_path_factory.mktemp("tv") / "out"
    texts, figures = [], {}
    for n, extra in enumerate(([], [], ["--fresh"])):
        cap = _Capture()
        with cap, pytest.MonkeyPatch.context() as mp:
            if n == 0:
                mp.setattr(optim.cli.pip, "save_figure", _recording_save_figure(optim.cli.pip, figures))
            code = main(["pip", "--quick", "--out", str(out), *extra])
        assert code == 0
        texts.append(cap)
    texts[0].figures = figures
    return out, texts


class _Capture:
    """Capture stdout/stderr of an in-process CLI call (module-scoped fixtures cannot use capsys)."""

    def __enter__(self):
        import io

        self._old = sys.stdout, sys.stderr
        self.out_io, self.err_io = io.StringIO(), io.StringIO()
        sys.stdout, sys.stderr = self.out_io, self.err_io
        return self

    def __exit__(self, *exc):
        sys.stdout, sys.stderr = self._old
        self.out, self.err = self.out_io.getvalue(), self.err_io.getvalue()


def test_run_quick_writes_figures_npz_and_summary(quick_run):
    out, (first, _, _) = quick_run
    for name in PNGS:
        p = out / name
        assert p.is_file() and p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "energy check" in first.out and "dB re 1 m N^-1 s^-1" in first.out
    assert str(out / "pip_point_load.npz") in first.out
    assert "chunk 1/2" in first.err and " s]" in first.err  # progress with elapsed time on stderr
    with np.load(out / "pip_point_load.npz", allow_pickle=False) as z:
        names = list(z["_names"])
        units = dict(zip(names, z["_units"]))
        assert set(names) <= set(z.files)
        assert len(z["_units"]) == len(names) == len(z["_descriptions"])
        assert units["frequency_hz"] == "Hz" and units["k_map"] == "rad/m"
        assert units["mobility_shell_db"] == "dB re 1 m N^-1 s^-1"
        assert units["power_radiated"] == "W"
        f, k = z["frequency_hz"], z["k_map"]
        assert z["mobility_map_db"].shape == (f.size, k.size)
        assert z["u_receivers"].shape == (f.size, 3, 2)
        assert np.iscomplexobj(z["u_shell"]) and np.all(np.isfinite(z["mobility_receivers_db"]))
        assert "exp(i(omega t - k x))" in str(z["_conventions"])


def test_rerun_resumes_from_cache_and_fresh_recomputes(quick_run):
    _, (first, second, third) = quick_run
    assert "resumed from cache: no" in first.out and "2 chunks computed, 0 loaded" in first.out
    assert "resumed from cache: yes" in second.out and "0 chunks computed, 2 loaded" in second.out
    assert "loaded from cache" in second.err
    assert "resumed from cache: no" in third.out and "2 chunks computed, 0 loaded" in third.out


def test_summary_is_written_to_summary_txt(quick_run):
    """The text summary goes to OUT/summary.txt as well as to stdout (and is listed among the files)."""
    out, (first, _, third) = quick_run
    text = (out / "summary.txt").read_text(encoding="utf-8")
    assert text == third.out  # the last run wrote it; stdout is the summary plus a newline
    assert "energy check" in text and str(out / "summary.txt") in text


def test_figures_read_like_prose_and_the_map_starts_at_0_hz(quick_run):
    """Titles and legends show labels as people read them ('soil, r = 12 m, θ = 90°', pip_tunnel.greens.
    label_text), never the canonical 'soil:r=12,theta=1.5707963...'; the quick (k, f) map (4 frequencies from
    1 Hz, cells 26 Hz tall) does not run to negative frequencies."""
    _, (first, _, _) = quick_run
    figs = first.figures
    assert set(figs) == set(PNGS)
    texts = [t for f in figs.values() for t in _figure_texts(f)]
    assert any("soil, r = 12 m, θ = 90°" in t for t in texts) and any("θ = 45°" in t for t in texts)
    assert not any("theta=" in t or "soil:" in t or "1.5707" in t for t in texts), texts
    lo, hi = figs["pip_map_k_f.png"].axes[0].get_ylim()
    assert lo >= 0.0 and hi >= 80.0
    assert "figures ..." in first.err  # every stage is announced on stderr


def test_interrupted_run_resumes_missing_chunks(tmp_path):
    """Delete one cached chunk (as after a crash): only that chunk is recomputed, results are unchanged."""
    cfg = PointLoadConfig.quick(n_freq=2, chunk_size=1, n_k_map=5)
    r1 = pip_point_load(cfg, tmp_path, log=_Sink())
    chunks = sorted((tmp_path / "cache").glob("pip_point_load/*/chunk_*.npz"))
    assert len(chunks) == 2
    chunks[1].unlink()
    r2 = pip_point_load(cfg, tmp_path, log=_Sink())
    assert (r2.chunks_computed, r2.chunks_cached) == (1, 1)
    np.testing.assert_array_equal(r1.arrays["u_shell"], r2.arrays["u_shell"])
    np.testing.assert_array_equal(r1.arrays["power_radiated"], r2.arrays["power_radiated"])


class _Sink:
    def write(self, s):
        pass

    def flush(self):
        pass


@pytest.mark.validation
def test_energy_check_in_quick_run(quick_run):
    """Energy balance (docs/theory.md §7.1; docs/design.md §4 'coupled model'): the lining is undamped, so the input
    power equals the flux through r = a, and the flux through r = 12 m is smaller by the power dissipated in
    the damped soil annulus: 0 < P_rad / P_in ≤ 1 (passivity), up to the quadrature error estimate.
    The deficit is large for the seed soil (ξ = 0.03): measured 0.421, 0.760, 0.622, 0.525 at 1, 27.3, 53.7,
    80 Hz (default run: 0.42-0.79 over 1-80 Hz), whereas a shear wave travelling radially alone would keep
    exp(-2 ξ ω (r - a)/c_s) = 0.99-0.57 (at low frequency the dissipation of the near field dominates); that
    the deficit is damping, and not a leak, is checked by test_energy_balance_undamped_limit."""
    out, (first, _, _) = quick_run
    with np.load(out / "pip_point_load.npz", allow_pickle=False) as z:
        p_in, p_rad, ratio = z["power_input"], z["power_radiated"], z["power_ratio"]
        err = z["err_power_input"] / p_in + z["err_power_radiated"] / p_rad
    assert np.all(p_in > 0) and np.all(p_rad > 0)
    assert np.all(ratio <= 1.0 + err + 1e-12)
    assert np.all(ratio > 0.3)  # not a bound from physics: guards against a lost factor (2, 2π, r)
    assert "OK" in first.out.split("energy check")[1].split("\n")[0]


@pytest.mark.validation
def test_energy_balance_undamped_limit(tmp_path):
    """Undamped limit of the energy balance (docs/theory.md §7.3, docs/design.md §4 'energy flow'): with a lightly
    damped soil the deficit 1 - P_rad/P_in is proportional to ξ (dissipation in the annulus a < r < 12 m),
    so its Richardson extrapolation 2 d(ξ) - d(2ξ) to ξ = 0 must vanish. Measured at 5 and 40 Hz:
    d(1e-4) = 1.566e-3, 1.263e-3; extrapolated deficit 5e-6, 2e-6. Bound: 5e-5 (quadrature ~1e-6)."""
    d = []
    for xi in (1e-4, 2e-4):
        cfg = PointLoadConfig.quick(soil_damping=(xi, xi), f_min=5.0, f_max=40.0, n_freq=2, n_k_map=3,
                                    quad_rtol=1e-7)
        res = pip_point_load(cfg, tmp_path / f"xi{xi:g}", log=_Sink())
        d.append(1.0 - res.arrays["power_ratio"])
    d1, d2 = d
    assert np.all(d1 > 0) and np.all(d2 > 0)
    np.testing.assert_allclose(d2 / d1, 2.0, rtol=0.01)
    assert np.all(np.abs(2 * d1 - d2) < 5e-5)


def test_info_prints_parameters_with_units(capsys):
    assert main(["info"]) == 0
    out = capsys.readouterr().out
    for s in ("Pa", "kg/m^3", "m/s", "a = 5.85 m", "exp(i(omega t - k x))", "sgn(omega)", "Re >= 0",
              "positive downward", "dB re 1 m N^-1 s^-1"):
        assert s in out


def test_info_states_the_stored_traction_and_the_energy_sign(capsys):
    """`tunnelvib info` must describe the tractions the package stores (t = σ·e_r, the convention written into
    every GreensResult) and the outward-power sign that goes with it (docs/theory.md §7.1); the seed's
    τ = −σ·e_r is named as the seed's, not as ours."""
    from pip_tunnel.greens import CONVENTIONS

    assert main(["info"]) == 0
    out = capsys.readouterr().out
    assert "t = sigma . e_r" in CONVENTIONS
    assert "stored as t = sigma . e_r" in out
    assert "-1/2 Re" in out and "positive = leaving the tunnel" in out
    assert "Eq. 31 uses tau = -sigma . e_r" in out
    assert "docs/theory.md §7.1" in out


@pytest.mark.parametrize("argv", [["pip", "--soil", "mud"], ["frobnicate"], [], ["run", "--bogus"],
                                  ["info", "extra"]])
def test_bad_arguments_exit_2_with_message(argv, capsys):
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "usage: tunnelvib" in err and "error:" in err


def test_version(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0
    assert capsys.readouterr().out.startswith("tunnelvib ")


@pytest.mark.parametrize("build", [False, True], ids=["import", "build_parser"])
def test_cli_import_is_light(build):
    """``import optim.cli`` and building its parser (which imports every job module) must not pull numpy, scipy,
    numba or matplotlib (``tunnelvib --help`` instant)."""
    code = ("import sys, optim.cli; " + ("optim.cli.build_parser(); " if build else "")
            + "heavy = [m for m in ('numpy', 'scipy', 'numba', 'matplotlib') if m in sys.modules]; "
            "print(','.join(heavy))")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert res.stdout.strip() == ""


def test_the_library_does_not_import_the_cli():
    """The command line is the app layer: no module of optim outside optim/cli imports optim.cli."""
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[2] / "optim"
    pattern = re.compile(r"^\s*(from\s+optim\.cli\b|import\s+optim\.cli\b|from\s+optim\s+import\s+.*\bcli\b)",
                         re.MULTILINE)
    offenders = [str(f.relative_to(root)) for f in root.rglob("*.py")
                 if "cli" not in f.relative_to(root).parts and pattern.search(f.read_text(encoding="utf-8"))]
    assert offenders == []


def test_config_validation():
    with pytest.raises(ValueError, match="PointLoadConfig.soil"):
        PointLoadConfig(soil="mud")
    with pytest.raises(ValueError, match="PointLoadConfig.receiver_radius"):
        PointLoadConfig(receiver_radius=6.0)
    with pytest.raises(ValueError, match="PointLoadConfig.f_max"):
        PointLoadConfig(f_min=10.0, f_max=5.0)
    with pytest.raises(ValueError, match="PointLoadConfig.n_freq"):
        PointLoadConfig(n_freq=1)
    with pytest.raises(ValueError, match="PointLoadConfig.soil_damping"):
        PointLoadConfig(soil_damping=(0.01, 0.7))
    with pytest.raises(ValueError, match="cfg must be a PointLoadConfig"):
        pip_point_load({"soil": "hard"}, "x")
    assert PointLoadConfig().key() != PointLoadConfig(soil="soft").key()


@pytest.mark.filterwarnings("ignore:rail receptance at half the moving-frame window")
def test_passby_quick(tmp_path, capsys, monkeypatch):
    """``tunnelvib passby --quick`` writes the seed's Figs. 8, 9, 10, 16, 17, summary.txt and an npz (no pickle)
    whose every array has its axes in the file (frequency in Hz for the spectra, ω̃ for the force and
    unevenness spectra, t for the histories) and a unit; figure titles read like prose; a bad case name exits 2."""
    import optim.cli.passby

    figures = {}
    monkeypatch.setattr(optim.cli.passby, "save_figure", _recording_save_figure(optim.cli.passby, figures))
    assert main(["passby", "--quick", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "RMS velocity during the passage" in out and "soil, r = 12 m, θ = 90°" in out
    assert (tmp_path / "summary.txt").read_text(encoding="utf-8") == out
    for name in ("fig08_rail_velocity", "fig09_soil_velocity", "fig10_soil_spectrum", "fig16_contact_forces",
                 "fig17_rail_third_octaves"):
        assert (tmp_path / f"{name}_H25.png").stat().st_size > 1000
    texts = [t for f in figures.values() for t in _figure_texts(f)]
    assert len(figures) == 5 and any("soil, r = 12 m, θ = 90°" in t for t in texts)
    assert not any("theta=" in t or "soil:" in t for t in texts), texts
    with np.load(tmp_path / "passby_H25.npz", allow_pickle=False) as z:
        n = 1024
        names = list(z["_names"])
        assert set(names) <= set(z.files) and len(z["_units"]) == len(names)
        units = dict(zip(names, z["_units"]))
        assert units["frequency_hz"] == "Hz" and units["omega_tilde"] == "rad/s" and units["t"] == "s"
        assert z["structural_velocity"].shape[-1] == n and z["t"].shape == (n,)
        np.testing.assert_array_equal(z["frequency_hz"], z["omega"] / (2 * np.pi))
        assert z["frequency_hz"].shape == (n,) == z["structural_velocity_spectrum"].shape[-1:]
        assert z["forces_spectrum"].shape == (2, 8, n) and z["omega_tilde"].shape == (n,)
        assert z["unevenness_spectrum"].shape == (2, n) and z["axle_positions"].shape == (8,)
        assert z["contact_forces"].shape == (2, 8, n)
    with pytest.raises(SystemExit) as e:
        main(["passby", "--case", "X99"])
    assert e.value.code == 2


@pytest.mark.parametrize("code, message", [(errno.ENOSPC, True), (errno.EACCES, False)])
def test_a_full_disk_is_one_line_not_a_traceback(code, message, monkeypatch, capsys):
    """A job that runs out of disk (ENOSPC) ends with exit 1 and one line saying so and what to do; any other
    OSError is a bug's or the system's and keeps its traceback."""
    import types

    import optim.cli.registry as registry

    def run(config, out, *, fresh=False, log=None):
        raise OSError(code, os.strerror(code))

    job = types.SimpleNamespace(writes_files=False, config_from_args=lambda args: None, kernels=(), run=run)
    monkeypatch.setattr(registry, "get_job", lambda name: job)
    if message:
        assert main(["info"]) == 1
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "tunnelvib info: error: the disk is full" in err and "free some space" in err
    else:
        with pytest.raises(PermissionError):
            main(["info"])
