"""The consultant's assessment table and files (optim.assessment; issue 20 item 2), against numbers derived by hand
from the definitions of the standards: pure tones of known amplitude on a periodic record (T = 10 s, dt = 1/280 s,
every tone on an FFT bin), so each metric has a closed form."""
from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from optim.assessment import CSV_COLUMNS, AssessmentTable, assessment_table, receiver_rows, write_assessment
from optim.cases import AssessmentSpec, DinCriterion, VdvCriterion
from train.assessment import third_octave_levels
from train.assessment.weightings import W_B

DT = 1.0 / 280.0
N = 2800  # T = 10 s: 5.6, 8 and 40 Hz are bins 56, 80 and 400
T = N * DT
t = np.arange(N) * DT
SPEC = AssessmentSpec(points=(("a", 10.0, 0.0), ("b", 20.0, 0.0)))
LABELS = (("ground", 20.0, 0.0), ("ground", 99.0, 0.0), ("ground", 10.0, 0.0))  # b, an extra receiver, a


def _tone(amplitudes, f):
    """Histories in LABELS order: amplitudes (a, b) [m/s] of a sine at f [Hz]; the extra receiver at rest."""
    a, b = amplitudes
    return np.array([b, 0.0, a])[:, None] * np.sin(2.0 * math.pi * f * t)[None]


def _levels(v):
    bands, lv = third_octave_levels(v, DT, fmin=1.0, fmax=80.0)
    return bands.centres, lv


def _table(spec, v0, v1):
    bands, l0 = _levels(v0)
    l1 = None if v1 is None else _levels(v1)[1]
    return assessment_table(spec, LABELS, v0, v1, DT, bands_hz=bands, lv_without=l0, lv_with=l1)


def _a_weighting_db(f):
    """IEC 61672-1:2013 Annex E, Eqs. E.1-E.6 (pole frequencies f1..f4), normalised at 1 kHz, written out here."""
    f1, f2, f3, f4 = 20.598997, 107.65265, 737.86223, 12194.217

    def raw(x):
        return f4**2 * x**4 / ((x**2 + f1**2) * math.sqrt((x**2 + f2**2) * (x**2 + f3**2)) * (x**2 + f4**2))

    return 20.0 * math.log10(raw(f) / raw(1000.0))


def _kb_fmax(amplitude, f):
    """KB_Fmax of a steady sine v = V sin(2πft) from the definitions of DIN 4150-2:1999 §3.4-3.5.

    KB = 1e3 V |H| sin(...) (mm/s), |H(f)| = 1/√(1 + (f0/f)²), f0 = 5.6 Hz; the "F" running mean square with
    τ = 0.125 s of A² sin²(ωt) = A²/2 (1 − cos 2ωt) is, in steady state, A²/2 (1 − cos(2ωt − ψ)/√(1 + (2ωτ)²)),
    so KB_Fmax = A √((1 + 1/√(1 + (2ωτ)²)) / 2)."""
    a = 1e3 * amplitude / math.sqrt(1.0 + (5.6 / f) ** 2)
    return a * math.sqrt((1.0 + 1.0 / math.sqrt(1.0 + (2.0 * 2.0 * math.pi * f * 0.125) ** 2)) / 2.0)


def test_din4150_tone_at_the_kb_corner():
    """A 5.6 Hz tone (the KB corner f0, where |H_KB| = 1/√2, DIN 4150-2:1999 §3.4): KB_Fmax from the definition
    (:func:`_kb_fmax`; the sampled running RMS agrees to 3e-4); KB_FTr = KB_Fmax √(30 s · N / T_r) for a record
    shorter than one 30 s cycle (§6.4, T_r = 16 h by day, 8 h at night); the §6.2 verdict; margins = limit − value.
    Receiver a: 0.3 mm/s (A_u < KB_Fmax ≤ A_o, so KB_FTr decides), b: 3 mm/s (> A_o at night); the design halves v."""
    spec = AssessmentSpec(points=SPEC.points, din=DinCriterion(n_day=200, n_night=20), noise_limit=None)
    v0 = _tone((3e-4, 3e-3), 5.6)
    tab = _table(spec, v0, 0.5 * v0)
    for name, amp in (("a", 3e-4), ("b", 3e-3)):
        for period, n, tr, (a_u, a_o, a_r) in (("day", 200, 16 * 3600.0, (0.15, 3.0, 0.07)),
                                               ("night", 20, 8 * 3600.0, (0.1, 0.3, 0.05))):
            row = tab.row(name, f"KB_Fmax ({period})")
            want = _kb_fmax(amp, 5.6)
            assert row.value_without == pytest.approx(want, rel=1e-3)
            assert row.value_with == pytest.approx(0.5 * row.value_without, rel=1e-12)  # KB is linear in v
            assert row.limit == a_u and row.unit == "-"
            assert row.margin_without == row.limit - row.value_without
            assert row.margin_with == row.limit - row.value_with
            ftr = tab.row(name, f"KB_FTr ({period})")
            assert ftr.limit == a_r
            assert ftr.value_without == pytest.approx(row.value_without * math.sqrt(30.0 * n / tr), rel=1e-12)
            for value, verdict, kbftr in ((row.value_without, row.pass_without, ftr.value_without),
                                          (row.value_with, row.pass_with, ftr.value_with)):
                expected = value <= a_u or (value <= a_o and kbftr <= a_r)
                assert verdict is expected and ftr.pass_without is row.pass_without
    # the hand numbers: a is 0.158 by day (A_u 0.15 < 0.158 <= A_o 3, KB_FTr 0.051 <= 0.07: pass); b at night 1.58 >
    # A_o = 0.3: fail, and with the design 0.79, still > 0.3: fail
    assert tab.row("a", "KB_Fmax (day)").pass_without is True
    assert tab.row("b", "KB_Fmax (night)").pass_without is False and tab.row("b", "KB_Fmax (night)").pass_with is False
    assert tab.row("b", "KB_Fmax (day)").pass_without is False  # 1.58 <= 3 but KB_FTr 0.51 > 0.07


def test_vdv_tone():
    """An 8 Hz tone: a_w = V 2πf |W_b(f)| cos(...) (|W_b| from its ISO 8041:2005 Table 3 parameters, W_B.magnitude),
    VDV₁ = a_w (3T/8)^{1/4} for whole periods (∫ cos⁴ = 3T/8), and VDV of N pass-bys (N VDV₁⁴)^{1/4} (BS 6472-1:2008
    §3.3 Eqs. 1-2); margin = limit − value; pass iff value ≤ limit."""
    spec = AssessmentSpec(points=SPEC.points, din=None, noise_limit=None,
                          vdv=VdvCriterion(limit_day=0.1, limit_night=0.05, n_day=256, n_night=16))
    v0 = _tone((2e-3, 1e-4), 8.0)
    tab = _table(spec, v0, None)
    for name, amp in (("a", 2e-3), ("b", 1e-4)):
        one = amp * 2.0 * math.pi * 8.0 * float(W_B.magnitude(8.0)) * (3.0 * T / 8.0) ** 0.25
        for period, n, limit in (("day", 256, 0.1), ("night", 16, 0.05)):
            row = tab.row(name, f"VDV_{period} (W_b)")
            assert row.value_without == pytest.approx(n**0.25 * one, rel=1e-9)
            assert row.unit == "m/s^1.75" and row.limit == limit
            assert row.margin_without == limit - row.value_without
            assert row.pass_without is (row.value_without <= limit)
            assert row.value_with is None and row.margin_with is None and row.pass_with is None
    assert tab.row("a", "VDV_day (W_b)").pass_without is False and tab.row("b", "VDV_day (W_b)").pass_without is True


def test_ground_borne_noise_tone():
    """A 40 Hz tone of amplitude V: all its energy in the 40 Hz band, L_v = 10 log10((V²/2)/(1e-9 m/s)²) (ISO 1683);
    L_vA = L_v + A(f_m) at the exact centre f_m = 1000·10^(−14/10) = 39.81 Hz (IEC 61672-1 Annex E); L_pA = L_vA − 27
    dB (Kurzweil 1979, ISO 14837-1 Annex). Bands to 100 Hz: the 125 Hz band's upper edge (141 Hz) is above the
    Nyquist frequency 140 Hz."""
    v0 = _tone((1e-4, 1e-5), 40.0)
    tab = _table(SPEC, v0, 0.5 * v0)
    fm = 1000.0 * 10.0 ** (-14 / 10)
    for name, amp in (("a", 1e-4), ("b", 1e-5)):
        row = tab.row(name, "L_pA (ground-borne noise)")
        want = 10.0 * math.log10(amp**2 / 2.0 / 1e-18) + _a_weighting_db(fm) - 27.0
        assert row.value_without == pytest.approx(want, abs=1e-6)
        assert row.value_with == pytest.approx(want - 20.0 * math.log10(2.0), abs=1e-6)
        assert row.limit == 35.0 and row.margin_without == 35.0 - row.value_without
        assert row.unit == "dB(A) re 20 uPa" and "16-100 Hz" in row.note
    assert tab.row("a", "L_pA (ground-borne noise)").pass_without is False  # 44.9 dB(A) > 35
    assert tab.row("b", "L_pA (ground-borne noise)").pass_without is True  # 24.9 dB(A)


def test_velocity_levels_half_velocity_is_6_dB_lower():
    """A design that halves v lowers every L_v by 20 log10 2 = 6.02 dB (ISO 1683: a level of v²), so L_v,max with and
    the margin with differ from those without by exactly that; with a per-band limit the worst exceedance
    L_v,b − limit_b is judged against 0 dB in the bands that have a limit only."""
    v0 = _tone((1e-4, 1e-5), 40.0) + _tone((3e-5, 3e-5), 8.0)
    lv_40 = 10.0 * math.log10(1e-8 / 2.0 / 1e-18)  # a at 40 Hz: 96.99 dB
    spec = AssessmentSpec(points=SPEC.points, din=None, noise_limit=None, lv_limit=90.0)
    tab = _table(spec, v0, 0.5 * v0)
    six = 20.0 * math.log10(2.0)
    for name in ("a", "b"):
        row = tab.row(name, "L_v,max (1/3 octave)")
        assert row.value_with == pytest.approx(row.value_without - six, abs=1e-9)
        assert row.margin_with == pytest.approx(row.margin_without + six, abs=1e-9)
        assert row.margin_without == 90.0 - row.value_without and row.unit == "dB re 1e-9 m/s"
    assert tab.row("a", "L_v,max (1/3 octave)").value_without == pytest.approx(lv_40, abs=1e-6)
    # per band: a limit at 40 Hz only (80 dB); the 8 Hz band (89.5 dB at a) has none and is not judged
    per = AssessmentSpec(points=SPEC.points, din=None, noise_limit=None, lv_limit=((40.0, 80.0),))
    row = _table(per, v0, 0.5 * v0).row("a", "L_v - limit (worst 1/3 octave band)")
    assert row.value_without == pytest.approx(lv_40 - 80.0, abs=1e-6) and row.limit == 0.0
    assert row.value_with == pytest.approx(lv_40 - 80.0 - six, abs=1e-6) and row.unit == "dB"
    assert row.margin_without == -row.value_without and row.pass_without is False


def test_labels_pick_the_receivers():
    """The rows of v are found by label ("ground", y, z), in any order, extra receivers ignored; a missing one is
    named."""
    assert receiver_rows(SPEC, LABELS) == [2, 0]
    v = _tone((1e-4, 2e-4), 40.0)
    tab = _table(SPEC, v, None)
    direct = assessment_table(SPEC, SPEC.ground_labels, v[[2, 0]], None, DT, bands_hz=_levels(v)[0],
                              lv_without=_levels(v)[1][[2, 0]], lv_with=None)
    assert [r.value_without for r in tab.rows] == [r.value_without for r in direct.rows]
    assert [(r.receiver, r.y, r.z) for r in tab.rows if r.metric == "L_pA (ground-borne noise)"] == \
        [("a", 10.0, 0.0), ("b", 20.0, 0.0)]
    assert [r.metric for r in tab.rows[:5]] == ["KB_Fmax (day)", "KB_FTr (day)", "KB_Fmax (night)", "KB_FTr (night)",
                                               "L_pA (ground-borne noise)"]
    with pytest.raises(ValueError, match=r"no pass-by receiver \('ground', 10, 0\) for the assessment receiver 'a'"):
        receiver_rows(SPEC, LABELS[:2])


def test_inputs_are_checked():
    """Shapes, the design pair, non-finite values and a record too coarse for a metric give errors naming them."""
    v = _tone((1e-4, 2e-4), 40.0)
    bands, lv = _levels(v)
    kw = dict(bands_hz=bands, lv_without=lv, lv_with=None)
    with pytest.raises(ValueError, match=r"v_without must have shape \(n_receivers, N\) = \(3, N >= 2\)"):
        assessment_table(SPEC, LABELS, v[:2], None, DT, **kw)
    with pytest.raises(ValueError, match=r"v_with must have the shape of v_without"):
        assessment_table(SPEC, LABELS, v, v[:, :-1], DT, **dict(kw, lv_with=lv))
    with pytest.raises(ValueError, match=r"lv_with and v_with must both be given"):
        assessment_table(SPEC, LABELS, v, v, DT, **kw)
    with pytest.raises(ValueError, match=r"lv_without must have shape \(n_receivers, n_bands\) = \(3, 20\)"):
        assessment_table(SPEC, LABELS, v, None, DT, **dict(kw, lv_without=lv[:, :-1]))
    bad = v.copy()
    bad[0, 3] = np.nan
    with pytest.raises(ValueError, match=r"v_without must be finite"):
        assessment_table(SPEC, LABELS, bad, None, DT, **kw)
    with pytest.raises(ValueError, match=r"dt must be > 0"):
        assessment_table(SPEC, LABELS, v, None, 0.0, **kw)
    with pytest.raises(ValueError, match=r"DIN 4150-2 \(day\): dt = 0.01 s gives a Nyquist frequency of 50 Hz"):
        assessment_table(SPEC, LABELS, v, None, 0.01, **kw)
    with pytest.raises(ValueError, match=r"none of its band centres \[1000.0\] Hz"):
        assessment_table(AssessmentSpec(points=SPEC.points, lv_limit=((1000.0, 60.0),)), LABELS, v, None, DT, **kw)


def test_files_written_with_units(tmp_path):
    """assessment.csv (a header naming the units, one row per receiver × metric), assessment.txt (units, limits,
    margins, the case file) and the L_v figure (a PNG); without a design the "with" columns are empty."""
    spec = AssessmentSpec(points=SPEC.points, vdv=VdvCriterion(), lv_limit=((31.5, 85.0), (40.0, 90.0)))
    v0 = _tone((1e-4, 1e-5), 40.0) + _tone((3e-4, 3e-4), 5.6)
    bands, l0 = _levels(v0)
    l1 = _levels(0.5 * v0)[1]
    tab = assessment_table(spec, LABELS, v0, 0.5 * v0, DT, bands_hz=bands, lv_without=l0, lv_with=l1)
    assert isinstance(tab, AssessmentTable) and tab.has_design
    files = write_assessment(tmp_path / "out", tab, bands_hz=bands, lv_without=l0, lv_with=l1, labels=LABELS,
                             source="cases/site.toml")
    assert [f.name for f in files] == ["assessment.csv", "assessment.txt", "fig_assessment_levels.png"]
    with open(files[0], newline="") as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == CSV_COLUMNS and "y [m]" in rows[0] and "limit [unit]" in rows[0]
    n_metrics = 4 + 2 + 1 + 1  # KB_Fmax, KB_FTr by day and night; VDV day, night; L_pA; L_v
    assert len(rows) == 1 + 2 * n_metrics == 1 + len(tab.rows)
    units = {r[3]: r[5] for r in rows[1:]}
    assert units["KB_Fmax (night)"] == "-" and units["VDV_day (W_b)"] == "m/s^1.75"
    assert units["L_pA (ground-borne noise)"] == "dB(A) re 20 uPa"
    assert units["L_v - limit (worst 1/3 octave band)"] == "dB"
    r = next(r for r in rows[1:] if r[0] == "a" and r[3] == "L_pA (ground-borne noise)")
    assert float(r[8]) == 35.0 and float(r[9]) == pytest.approx(35.0 - float(r[6]), abs=1e-4)
    assert r[11] in ("pass", "fail") and r[12] in ("pass", "fail")
    text = files[1].read_text()
    assert "case file: cases/site.toml" in text and "margin without" in text and "dB(A) re 20 uPa" in text
    assert "m/s^1.75" in text and "limit 35.0" in text and "worst receiver per metric" in text
    assert files[2].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # no design
    tab0 = assessment_table(spec, LABELS, v0, None, DT, bands_hz=bands, lv_without=l0, lv_with=None)
    files0 = write_assessment(tmp_path / "nodesign", tab0, bands_hz=bands, lv_without=l0, lv_with=None, labels=LABELS)
    with open(files0[0], newline="") as fh:
        rows0 = list(csv.reader(fh))
    assert all(r[7] == "" and r[10] == "" and r[12] == "" for r in rows0[1:])
    assert "no design given" in files0[1].read_text() and "case file" not in files0[1].read_text()
    with pytest.raises(ValueError, match=r"table must be an AssessmentTable"):
        write_assessment(tmp_path, tab.to_dicts(), bands_hz=bands, lv_without=l0, lv_with=None, labels=LABELS)
