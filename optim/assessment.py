"""The assessment a consultant attaches to a report: metrics at the ground receivers against the case's limits.

:func:`assessment_table` turns the pass-by velocity histories at the receivers of an
:class:`optim.cases.AssessmentSpec` (the case's [assessment]), without and with a design, into an
:class:`AssessmentTable`: one :class:`AssessmentRow` per receiver and metric with the value, the limit, the margin
(limit − value, in the metric's unit or dB) and the verdict. The metrics are those of :mod:`train.assessment`:

* DIN 4150-2:1999, by day and at night: KB_Fmax (limit A_u, A_o in the note) and KB_FTr (limit A_r); the verdict of
  both rows is the §6.2 verdict of the period: KB_Fmax ≤ A_u, or KB_Fmax ≤ A_o and KB_FTr ≤ A_r;
* BS 6472-1:2008, VDV (W_b) of the period's pass-bys by day and at night; the note gives the Table 1 category;
* the ground-borne noise estimate L_pA ≈ L_vA − 27 dB (ISO 14837-1:2005 Annex, Kurzweil 1979) over the
  one-third-octave bands from 16 Hz up to 250 Hz or the highest band the record resolves (its note says which);
* the one-third-octave velocity level: with one limit for every band, L_v,max (the highest band) against it; with a
  limit per band, the worst exceedance max_b (L_v,b − limit_b) [dB] against 0 (bands without a limit not judged).

:func:`write_assessment` writes ``assessment.csv``, ``assessment.txt`` (an aligned table to paste) and
``fig_assessment_levels.png`` (the L_v spectra without and with, against the limit). The velocities are free-field
ground velocities: no coupling loss into a building, no floor amplification, no room correction beyond −27 dB.
"""
from __future__ import annotations

import csv
import io
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from pip_tunnel import checks as chk
from train.assessment import bs6472_category, din4150_assessment, ground_borne_noise, vdv, vdv_period
from train.assessment.noise import NOISE_RANGE
from train.assessment.weightings import W_B
from train.bands import third_octave_bands

from optim.cases.assessment import AssessmentSpec, lv_limits_at
from optim.outputs import prepare_out_dir, save_figure, write_text

__all__ = ["AssessmentRow", "AssessmentTable", "assessment_table", "write_assessment", "receiver_rows",
           "CSV_COLUMNS"]

#: columns of assessment.csv; a row's values, limit and margins are in the row's unit
CSV_COLUMNS = ("receiver", "y [m]", "z [m]", "metric", "standard", "unit", "value_without [unit]",
               "value_with [unit]", "limit [unit]", "margin_without = limit - value [unit]",
               "margin_with = limit - value [unit]", "verdict_without", "verdict_with", "note")
#: relative tolerance when a receiver's (y, z) is looked up among the pass-by labels
_POSITION_RTOL = 1e-9
_FREE_FIELD = "free-field ground velocity (no building coupling loss or floor amplification)"


@dataclass(frozen=True)
class AssessmentRow:
    """One metric at one receiver, without and with the design.

    Attributes
    ----------
    receiver : str
        Receiver name (:meth:`AssessmentSpec.receivers`).
    y, z : float
        Its position [m]: y across the track, z the depth below the surface.
    metric, standard, unit : str
        What is judged, the standard and clause, the unit of value, limit and margin ("-" for KB values).
    value_without : float
        The value without the design.
    value_with : float or None
        With the design (None: no design).
    limit : float
        The limit, in ``unit``.
    margin_without, margin_with : float, float or None
        limit − value (positive: below the limit), in ``unit`` (dB for levels).
    pass_without, pass_with : bool, bool or None
        The verdict (for DIN 4150-2, the §6.2 verdict of the period; else value ≤ limit).
    note : str
        What the value assumes, the limit's source, the worst band.
    """

    receiver: str
    y: float
    z: float
    metric: str
    standard: str
    unit: str
    value_without: float
    value_with: float | None
    limit: float
    margin_without: float
    margin_with: float | None
    pass_without: bool
    pass_with: bool | None
    note: str = ""


@dataclass(frozen=True)
class AssessmentTable:
    """The rows of an assessment (receiver-major, metrics in the order of :data:`optim.cases.assessment.METRICS`).

    Attributes
    ----------
    rows : tuple of AssessmentRow
    receivers : tuple of (str, float, float)
        (name, y [m], z [m]) of the spec's receivers.
    has_design : bool
        Whether values with a design were given.
    lv_limit : float, tuple or None
        The spec's L_v limit (:attr:`AssessmentSpec.lv_limit`), for the figure.
    notes : tuple of str
        Notes on the whole table (record, time step, what the velocities are).
    metric_notes : tuple of (str, str)
        (metric, what it assumes and where its limit comes from), in table order.
    """

    rows: tuple
    receivers: tuple
    has_design: bool
    lv_limit: object = None
    notes: tuple = ()
    metric_notes: tuple = ()

    def to_dicts(self) -> list[dict]:
        """The rows as dicts (field names of :class:`AssessmentRow`)."""
        return [asdict(r) for r in self.rows]

    def metrics(self) -> tuple:
        """The metric names, in table order."""
        return tuple(dict.fromkeys(r.metric for r in self.rows))

    def row(self, receiver: str, metric: str) -> AssessmentRow:
        """The row of ``receiver`` and ``metric`` (KeyError naming the ones there are)."""
        for r in self.rows:
            if r.receiver == receiver and r.metric == metric:
                return r
        raise KeyError(f"no row for receiver {receiver!r} and metric {metric!r}; receivers "
                       f"{[n for n, _, _ in self.receivers]}, metrics {list(self.metrics())}")


# ---- inputs ---------------------------------------------------------------------------------------------
def receiver_rows(spec: AssessmentSpec, labels) -> list[int]:
    """Index into ``labels`` (the pass-by's receiver labels) of each receiver of ``spec``, in spec order.

    A receiver (name, y, z) matches the label ``("ground", y, z)`` (to a relative 1e-9); ValueError if one is
    missing, naming it and :attr:`AssessmentSpec.ground_labels`.
    """
    if not isinstance(spec, AssessmentSpec):
        raise ValueError(f"spec must be an AssessmentSpec, got {type(spec).__name__}")
    return _match(spec.receivers(), labels)


def _match(receivers, labels) -> list[int]:
    if isinstance(labels, (str, bytes)) or not hasattr(labels, "__len__"):
        raise ValueError(f"labels must be a sequence of pass-by receiver labels ('ground', y, z), got {labels!r}")
    pos = []
    for lab in labels:  # anything but ("ground", y, z) is another kind of receiver (a rail, a floor point)
        ok = isinstance(lab, (tuple, list)) and len(lab) == 3 and isinstance(lab[0], str) and lab[0] == "ground"
        try:
            pos.append((chk.finite("label y", lab[1]), chk.finite("label z", lab[2])) if ok else None)
        except ValueError:
            raise ValueError(f"labels: a ground label must be ('ground', y [m], z [m]) with finite y, z, got "
                             f"{chk.clip(repr(lab))}") from None
    out = []
    for name, y, z in receivers:
        tol = _POSITION_RTOL * max(1.0, abs(y), abs(z))
        hit = [i for i, p in enumerate(pos) if p is not None and abs(p[0] - y) <= tol and abs(p[1] - z) <= tol]
        if not hit:
            raise ValueError(f"labels: no pass-by receiver ('ground', {y:g}, {z:g}) for the assessment receiver "
                             f"{name!r}; compute the pass-by at AssessmentSpec.ground_labels")
        out.append(hit[0])
    return out


def _histories(name: str, v, n_rec: int):
    a = chk.finite_array(name, v)
    if a.ndim != 2 or a.shape[0] != n_rec or a.shape[1] < 2:
        raise ValueError(f"{name} must have shape (n_receivers, N) = ({n_rec}, N >= 2), one velocity history [m/s] "
                         f"per label, got {a.shape}")
    return a


def _levels(name: str, lv, n_rec: int, n_bands: int):
    try:
        a = None if isinstance(lv, (str, bytes)) else np.asarray(lv, dtype=float)
    except (TypeError, ValueError):
        a = None
    if a is None or a.shape != (n_rec, n_bands):
        raise ValueError(f"{name} must have shape (n_receivers, n_bands) = ({n_rec}, {n_bands}) [dB re 1e-9 m/s], "
                         f"got {getattr(a, 'shape', type(lv).__name__)}")
    if np.any(np.isnan(a)) or np.any(a == np.inf):
        raise ValueError(f"{name} must not hold NaN or +inf levels (-inf, a band without energy, is allowed)")
    return a


def _bands(bands_hz):
    f = chk.finite_array("bands_hz", bands_hz)
    if f.ndim != 1 or f.size == 0 or np.any(f <= 0) or np.any(np.diff(f) <= 0):
        raise ValueError(f"bands_hz must be a 1-D increasing array of one-third-octave band centres > 0 Hz, got "
                         f"shape {f.shape}")
    return f


# ---- the table --------------------------------------------------------------------------------------------
def _margin(limit, value):
    return None if value is None else float(limit - value)


def _row(rec, metric, standard, unit, limit, v0, v1, ok0=None, ok1=None, note=""):
    name, y, z = rec
    ok0 = bool(v0 <= limit) if ok0 is None else ok0
    ok1 = (None if v1 is None else bool(v1 <= limit)) if ok1 is None else ok1
    return AssessmentRow(name, y, z, metric, standard, unit, float(v0), None if v1 is None else float(v1),
                         float(limit), _margin(limit, v0), _margin(limit, v1), ok0, ok1, note)


def _metric(what: str, func, *args, **kwargs):
    """A metric of train.assessment, its ValueError prefixed with what it was computing."""
    try:
        return func(*args, **kwargs)
    except ValueError as exc:
        raise ValueError(f"{what}: {exc}") from None


def _din_rows(spec, recs, names, vs, dt, notes: dict) -> dict:
    out: dict = {}
    for period in ("day", "night"):
        lim, n = spec.din.limits(period), spec.din.passbys(period)
        res = [None if v is None else _metric(f"DIN 4150-2 ({period})", din4150_assessment, v, dt, lim, n_passbys=n,
                                              receivers=names, periodic=True) for v in vs]
        base = (f"{lim.label}; A_u = {lim.a_u:g}, A_o = {lim.a_o:g}, A_r = {lim.a_r:g}; {n} pass-bys; verdict (both "
                "rows) §6.2: KB_Fmax <= A_u, or KB_Fmax <= A_o and KB_FTr <= A_r")
        notes[f"KB_Fmax ({period})"] = base
        notes[f"KB_FTr ({period})"] = f"{base}; {res[0].results[1].note}"
        for i, rec in enumerate(recs):
            fmax = [None if a is None else a.results[0].values[i] for a in res]
            ftr = [None if a is None else a.results[1].values[i] for a in res]
            ok = [None if a is None else a.verdicts[i].outcome == "pass" for a in res]
            crit = "; ".join(f"{w}: {a.verdicts[i].criterion}" for w, a in zip(("without", "with"), res) if a)
            out.setdefault(i, []).extend([
                _row(rec, f"KB_Fmax ({period})", "DIN 4150-2:1999 §3.5.2, §6.2", "-", lim.a_u, fmax[0], fmax[1],
                     ok[0], ok[1], f"{base} ({crit})"),
                _row(rec, f"KB_FTr ({period})", "DIN 4150-2:1999 §6.4, §6.2", "-", lim.a_r, ftr[0], ftr[1], ok[0],
                     ok[1], f"{notes[f'KB_FTr ({period})']} ({crit})"),
            ])
    return out


def _vdv_rows(spec, recs, names, vs, dt, notes: dict) -> dict:
    out: dict = {}
    ones = [None if v is None else _metric("BS 6472-1 VDV", vdv, v, dt, W_B, periodic=True, receivers=names)
            for v in vs]
    for period in ("day", "night"):
        n, lim = spec.vdv.passbys(period), spec.vdv.limit(period)
        per = [None if o is None else vdv_period(o, n, period) for o in ones]
        metric = f"VDV_{period} (W_b)"
        notes[metric] = f"{per[0].note}; W_b, vertical; value <= limit passes"
        for i, rec in enumerate(recs):
            val = [None if p is None else float(p.values[i]) for p in per]
            cat = "; ".join(f"{w}: {bs6472_category(x, period)}" for w, x in zip(("without", "with"), val)
                            if x is not None)
            out.setdefault(i, []).append(_row(
                rec, metric, "BS 6472-1:2008 §3.3 Eqs. 1-2, Table 1", "m/s^1.75", lim, val[0], val[1],
                note=f"{notes[metric]}; BS 6472-1 Table 1 (residential): {cat}"))
    return out


def _noise_fmax(dt: float) -> float:
    """The highest one-third-octave centre in 16-250 Hz whose band the record resolves (upper edge ≤ Nyquist)."""
    bands = third_octave_bands(*NOISE_RANGE)
    ok = bands.upper <= 0.5 / dt
    if not np.any(ok):
        raise ValueError(f"ground-borne noise: dt = {dt!r} s gives a Nyquist frequency of {0.5 / dt:.4g} Hz, below the "
                         f"upper edge {bands.upper[0]:.4g} Hz of the 16 Hz band: the noise range 16-250 Hz is not "
                         "resolved (use a finer time step or drop 'noise' from assessment.metrics)")
    return float(bands.centres[ok][-1])


def _noise_rows(spec, recs, names, vs, dt, notes: dict) -> dict:
    fmax = _noise_fmax(dt)
    res = [None if v is None else _metric("ground-borne noise", ground_borne_noise, v, dt, fmax=fmax,
                                          receivers=names) for v in vs]
    metric = "L_pA (ground-borne noise)"
    notes[metric] = f"{res[0].note}; {_FREE_FIELD}, a scoping estimate (+-5 dB for real rooms)"
    return {i: [_row(rec, metric, res[0].standard, "dB(A) re 20 uPa", spec.noise_limit, res[0].values[i],
                     None if res[1] is None else res[1].values[i], note=notes[metric])]
            for i, rec in enumerate(recs)}


def _lv_rows(spec, recs, bands, lvs, notes: dict) -> dict:
    limits = spec.lv_limits_at(bands)
    has = ~np.isnan(limits)
    if not np.any(has):
        raise ValueError(f"AssessmentSpec.lv_limit: none of its band centres {[f for f, _ in spec.lv_limit]} Hz lies "
                         f"within a sixth of an octave of bands_hz ({bands[0]:.4g}-{bands[-1]:.4g} Hz)")
    uniform = not isinstance(spec.lv_limit, tuple)
    if uniform:
        metric, unit, limit = "L_v,max (1/3 octave)", "dB re 1e-9 m/s", float(spec.lv_limit)
        notes[metric] = f"the highest of the {bands[0]:.3g}-{bands[-1]:.3g} Hz bands; {_FREE_FIELD}"
    else:
        metric, unit, limit = "L_v - limit (worst 1/3 octave band)", "dB", 0.0
        judged = ", ".join(f"{f:.3g}" for f in bands[has])
        notes[metric] = (f"max over the bands of L_v - limit (0: at the limit); bands judged {judged} Hz (the others "
                         f"have no limit); {_FREE_FIELD}")
    out: dict = {}
    for i, rec in enumerate(recs):
        vals, where = [], []
        for lv in lvs:
            if lv is None:
                vals.append(None)
                continue
            x = lv[i] if uniform else np.where(has, lv[i] - np.where(has, limits, 0.0), -np.inf)
            b = int(np.argmax(x))
            vals.append(float(x[b]))
            where.append(f"{bands[b]:.3g} Hz")
        at = f"{where[0]} without" + (f", {where[1]} with" if len(where) == 2 else "")
        out[i] = [_row(rec, metric, "ISO 1683 (re 1e-9 m/s); IEC 61260-1 bands", unit, limit, vals[0], vals[1],
                       note=f"{notes[metric]}; worst band: {at}")]
    return out


def assessment_table(spec: AssessmentSpec, labels, v_without, v_with, dt, *, bands_hz, lv_without,
                     lv_with) -> AssessmentTable:
    """Every metric of ``spec`` at its receivers, without and with a design, against its limits.

    Parameters
    ----------
    spec : AssessmentSpec
        Receivers, metrics and limits (a case's ``assessment``).
    labels : sequence of ("ground", y, z)
        The pass-by receiver labels of the rows of ``v_*`` and ``lv_*``; every receiver of ``spec`` must be among
        them (:attr:`AssessmentSpec.ground_labels`; others are ignored).
    v_without : array_like(float), shape (n_labels, N)
        Velocity histories [m/s] without the design: the component judged (vertical for DIN 4150-2 and the W_b
        VDV), one period of a periodic record (a :class:`train.response.PassbyResult`'s: the metrics are
        computed with ``periodic=True``), finite.
    v_with : array_like(float), shape (n_labels, N), or None
        The same with the design; None: no design (the "with" columns are None).
    dt : float
        Time step [s], > 0; the KB and W_b weightings need 1/(2 dt) ≥ 80 Hz, the noise range at least 17.8 Hz.
    bands_hz : array_like(float), shape (n_bands,)
        One-third-octave band centres [Hz], increasing (exact or nominal).
    lv_without : array_like(float), shape (n_labels, n_bands)
        One-third-octave velocity levels L_v [dB re 1e-9 m/s] without the design (−inf: a band without energy).
    lv_with : array_like(float), shape (n_labels, n_bands), or None
        With the design; None exactly when ``v_with`` is None.

    Returns
    -------
    AssessmentTable

    Raises
    ------
    ValueError
        A receiver missing from ``labels``, shapes that do not match, non-finite values, or a time step too
        coarse for a metric (the message names the argument and the metric).
    """
    idx = receiver_rows(spec, labels)
    n_rec = len(labels)
    v0 = _histories("v_without", v_without, n_rec)
    v1 = None if v_with is None else _histories("v_with", v_with, n_rec)
    if v1 is not None and v1.shape != v0.shape:
        raise ValueError(f"v_with must have the shape of v_without {v0.shape}, got {v1.shape}")
    if (lv_with is None) != (v_with is None):
        raise ValueError("lv_with and v_with must both be given (a design) or both be None (no design), got "
                         f"v_with {'None' if v_with is None else 'given'} and lv_with "
                         f"{'None' if lv_with is None else 'given'}")
    h = chk.positive("dt", dt, "s")
    bands = _bands(bands_hz)
    l0 = _levels("lv_without", lv_without, n_rec, bands.size)
    l1 = None if lv_with is None else _levels("lv_with", lv_with, n_rec, bands.size)
    recs = spec.receivers()
    names = tuple(r[0] for r in recs)
    vs = (v0[idx], None if v1 is None else v1[idx])
    parts, mnotes = [], {}
    if spec.din is not None:
        parts.append(_din_rows(spec, recs, names, vs, h, mnotes))
    if spec.vdv is not None:
        parts.append(_vdv_rows(spec, recs, names, vs, h, mnotes))
    if spec.noise_limit is not None:
        parts.append(_noise_rows(spec, recs, names, vs, h, mnotes))
    if spec.lv_limit is not None:
        parts.append(_lv_rows(spec, recs, bands, (l0[idx], None if l1 is None else l1[idx]), mnotes))
    rows = tuple(r for i in range(len(recs)) for p in parts for r in p[i])
    notes = (f"record: {v0.shape[1]} samples, dt = {h:.6g} s (T = {v0.shape[1] * h:.4g} s), one period of a periodic "
             "pass-by history", f"velocities: {_FREE_FIELD}",
             "margin = limit - value (positive: below the limit), in the metric's unit (dB for levels)")
    return AssessmentTable(rows, recs, v1 is not None, spec.lv_limit, notes, tuple(mnotes.items()))


# ---- the files --------------------------------------------------------------------------------------------
def _fmt(x) -> str:
    if x is None:
        return ""
    if isinstance(x, bool):
        return "pass" if x else "fail"
    return f"{x:.6g}" if isinstance(x, float) else str(x)


def _csv(table: AssessmentTable) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for r in table.rows:
        w.writerow([r.receiver, _fmt(r.y), _fmt(r.z), r.metric, r.standard, r.unit, _fmt(r.value_without),
                    _fmt(r.value_with), _fmt(r.limit), _fmt(r.margin_without), _fmt(r.margin_with),
                    _fmt(r.pass_without), _fmt(r.pass_with), r.note])
    return buf.getvalue()


def _num(x, unit: str) -> str:
    if x is None:
        return "-"
    if not math.isfinite(x):
        return f"{x:g}"
    return f"{x:.1f}" if unit.startswith("dB") else f"{x:.3g}"


def _text(table: AssessmentTable, source) -> str:
    head = ["tunnelvib assessment: ground-borne vibration at the assessment receivers, without"
            + (" and with the design" if table.has_design else " a design (no design given)")]
    if source is not None:
        head.append(f"case file: {source}")
    head += [f"  {n}" for n in table.notes] + [""]
    cols = ["receiver", "y [m]", "z [m]", "metric", "unit", "without", "with", "limit", "margin without",
            "margin with", "verdict"]
    body = []
    for r in table.rows:
        verdict = _fmt(r.pass_without) + ("" if r.pass_with is None else f" -> {_fmt(r.pass_with)}")
        body.append([r.receiver, f"{r.y:g}", f"{r.z:g}", r.metric, r.unit, _num(r.value_without, r.unit),
                     _num(r.value_with, r.unit), _num(r.limit, r.unit), _num(r.margin_without, r.unit),
                     _num(r.margin_with, r.unit), verdict])
    width = [max(len(c), *(len(b[j]) for b in body)) if body else len(c) for j, c in enumerate(cols)]
    right = {1, 2, 5, 6, 7, 8, 9}

    def line(cells):
        cells = [c.rjust(w) if j in right else c.ljust(w) for j, (c, w) in enumerate(zip(cells, width))]
        return "  ".join(cells).rstrip()

    lines = head + [line(cols), line(["-" * w for w in width])] + [line(b) for b in body]
    lines += ["", "worst receiver per metric (smallest margin" + (" with the design)" if table.has_design else ")")]
    for m in table.metrics():
        rows = [r for r in table.rows if r.metric == m]
        key = (lambda r: r.margin_with) if table.has_design else (lambda r: r.margin_without)
        worst = min(rows, key=key)
        fails = sum(1 for r in rows if not (r.pass_with if table.has_design else r.pass_without))
        unit = "" if worst.unit == "-" else f" {worst.unit}"
        lines.append(f"  {m}: {worst.receiver} (margin {_num(key(worst), worst.unit)}{unit}); "
                     f"{fails} of {len(rows)} receivers fail")
    lines += ["", "metrics, standards and limits"]
    for m in table.metrics():
        r = next(r for r in table.rows if r.metric == m)
        lines.append(f"  {m} [{r.unit}]: {r.standard}; limit {_num(r.limit, r.unit)}; "
                     f"{dict(table.metric_notes).get(m, '')}")
    return "\n".join(lines) + "\n"


def _figure(table: AssessmentTable, bands, l0, l1, lv_limit):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 4.8), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    finite = np.where(np.isfinite(l0), l0, np.nan)
    spec_limit = None if lv_limit is None else lv_limits_at(lv_limit, bands)
    score = finite - (0.0 if spec_limit is None else np.where(np.isnan(spec_limit), -np.inf, spec_limit))
    worst = int(np.nanargmax(np.nanmax(np.where(np.isfinite(score), score, np.nan), axis=1))) \
        if np.any(np.isfinite(score)) else 0
    names = [n for n, _, _ in table.receivers]
    first = 1 if worst == 0 else 0  # the first thin line carries the legend entry
    for i in range(l0.shape[0]):
        if i == worst:
            continue
        ax.semilogx(bands, finite[i], color="0.7", lw=0.7, label="other receivers, without" if i == first else None)
        if l1 is not None:
            ax.semilogx(bands, np.where(np.isfinite(l1[i]), l1[i], np.nan), color="tab:blue", alpha=0.35, lw=0.7,
                        ls="--", label="other receivers, with design" if i == first else None)
    ax.semilogx(bands, finite[worst], color="k", lw=2.0, label=f"{names[worst]}, without")
    if l1 is not None:
        ax.semilogx(bands, np.where(np.isfinite(l1[worst]), l1[worst], np.nan), color="tab:blue", lw=2.0, ls="--",
                    label=f"{names[worst]}, with design")
    if spec_limit is not None:
        ax.semilogx(bands, spec_limit, color="tab:red", lw=1.5, ls="-", marker="_", ms=10, label="L_v limit")
    ax.set_xlabel("one-third-octave band centre frequency [Hz]")
    ax.set_ylabel("L_v [dB re 1e-9 m/s]")
    ax.set_title(f"one-third-octave velocity levels at the {len(names)} assessment receivers (worst: {names[worst]})")
    top = float(np.nanmax(finite)) if np.any(np.isfinite(finite)) else 0.0
    ax.set_ylim(bottom=max(float(np.nanmin(finite)) if np.any(np.isfinite(finite)) else top - 80.0, top - 80.0) - 5.0)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def write_assessment(folder, table: AssessmentTable, *, bands_hz, lv_without, lv_with, labels, lv_limit=None,
                     source=None) -> list[Path]:
    """Write the assessment files of ``table`` into ``folder`` (created if needed; each file written atomically).

    Parameters
    ----------
    folder : str or path-like
    table : AssessmentTable
        From :func:`assessment_table`.
    bands_hz : array_like(float), shape (n_bands,)
        One-third-octave band centres [Hz], increasing.
    lv_without, lv_with : array_like(float), shape (n_labels, n_bands); lv_with may be None
        L_v [dB re 1e-9 m/s] without and with the design, rows in the order of ``labels``.
    labels : sequence of ("ground", y, z)
        The pass-by labels of the rows of ``lv_*``; every receiver of the table must be among them.
    lv_limit : float or tuple of (float, float), optional
        The L_v limit drawn (as :attr:`AssessmentSpec.lv_limit`); default the table's (None: no limit drawn).
    source : str, optional
        The case file that produced the table, named in ``assessment.txt``.

    Returns
    -------
    list of Path
        ``assessment.csv`` (one row per receiver and metric, the header names the units), ``assessment.txt`` (an
        aligned table with units, limits and margins) and ``fig_assessment_levels.png`` (the L_v spectra without
        and with, the worst receiver highlighted, against the L_v limit if any).
    """
    if not isinstance(table, AssessmentTable):
        raise ValueError(f"table must be an AssessmentTable (assessment_table()), got {type(table).__name__}")
    idx = _match(table.receivers, labels)
    bands = _bands(bands_hz)
    l0 = _levels("lv_without", lv_without, len(labels), bands.size)[idx]
    l1 = None if lv_with is None else _levels("lv_with", lv_with, len(labels), bands.size)[idx]
    out = prepare_out_dir(folder)
    files = [write_text(out / "assessment.csv", _csv(table)),
             write_text(out / "assessment.txt", _text(table, None if source is None else str(source)))]
    fig = _figure(table, bands, l0, l1, table.lv_limit if lv_limit is None else lv_limit)
    files.append(save_figure(fig, out / "fig_assessment_levels.png"))
    return files
