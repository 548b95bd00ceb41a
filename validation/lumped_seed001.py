"""Seed 001 (Infante et al. 2016, drive-train TVA with piezoelectric harvesting): paper vs package.

Run ``python validation/lumped_seed001.py [--spread]``. ``report()`` returns rows (quantity, paper, ours,
note).

What the paper leaves open. Its Table 2 (inertias, stiffnesses, dampings) is empty in the text, no damping
value is given anywhere, and it contradicts itself on the optimal (Den Hartog, μ = 0.2, ζ = 0.25) TVA: §3.2
gives a reduction of 7.80 dB at the third resonance, the conclusions 5.20 dB for the same optimal damping.
The package therefore runs on inputs it had to choose (``DriveTrain.seed001``: inertias, the fourth natural
frequency of 150 Hz, rubber couplings of relative damping ψ = 0.8). Only 14 Hz and 89.55 Hz, the Table 3
circuit and μ = 0.2 come from the paper.

So the reductions and the harvested power are rows that depend on the assumed inputs, not disagreements with
the paper. How much they depend on them is measured by :func:`spread`: a seeded sample of inertia sets that
all keep the paper's 14 Hz and 89.55 Hz (sampling stated in :func:`inertia_sets`). The reduction is
computed in the frequency domain and the default report samples it; the harvested power needs one
time-domain steady state per set (minutes in all), so it is sampled only under ``--spread`` and otherwise
the report quotes the spread an independent re-derivation found, with that provenance. Nothing here was
adjusted toward a paper number. Power is for a torque amplitude of 1 N m at the engine; it scales with the
square of the torque, hence the unit µW per (N m)² (the paper's "W/Nm" is read as power at unit torque
amplitude).
"""
from __future__ import annotations

import argparse
import math

import numpy as np
from scipy.linalg import eigh
from scipy.optimize import least_squares

from dva_coupling.lumped.drivetrain import RUBBER_RELATIVE_DAMPING, DriveTrain, placement_study
from dva_coupling.lumped.harvester import PiezoHarvester, linear_response, steady_state

F2 = 14.0
F3 = 89.55
ZETAS = (0.02, 0.05, 0.1, 0.15, 0.2, 0.25)
#: seed 001 Table 1 labels: body of largest kinetic energy in the elastic modes 2, 3, 4
TABLE1_BODIES = ("brake", "gearbox", "flywheel")
#: spread over inertia sets keeping 14 and 89.55 Hz, 5th-95th percentile, as found by an independent
#: re-derivation (reported in the project's issue 8, not computed here): TVA reduction [dB] and harvested
#: power [W per (N m)²]. ``spread()`` computes the package's own values.
REDERIVED_SPREAD = {"reduction_db": (8.0, 16.0), "power": (0.4e-6, 92e-6)}
#: inertia sets of the reduction spread of the default report (frequency domain only: a few seconds)
REDUCTION_SETS = 200


def _db(a, b):
    return float(20 * np.log10(abs(a) / abs(b)))


# ---- inertia sets that keep the paper's frequencies ------------------------------------------------------
def _chain_frequencies(inertias, stiffnesses) -> np.ndarray:
    """Elastic natural frequencies [Hz] of the free-free chain (the rigid-body zero dropped)."""
    n = len(inertias)
    K = np.zeros((n, n))
    for i, k in enumerate(stiffnesses):
        K[i:i + 2, i:i + 2] += k * np.array([[1.0, -1.0], [-1.0, 1.0]])
    w2 = eigh(K, np.diag(inertias), eigvals_only=True)
    return np.sqrt(np.abs(w2[1:])) / (2 * math.pi)


def stiffnesses_for(inertias, frequencies, guess) -> tuple[np.ndarray, float]:
    """Coupling stiffnesses [N m/rad] that give the free-free chain the elastic ``frequencies`` [Hz].

    Least squares on log k from ``guess``; returns (stiffnesses, largest relative frequency error). The
    inverse problem need not have a solution for every inertia set: callers reject large errors.
    """
    target = np.asarray(frequencies, float)
    J = np.asarray(inertias, float)

    def res(q):
        return _chain_frequencies(J, np.exp(q)) / target - 1.0

    r = least_squares(res, np.log(np.asarray(guess, float)), xtol=1e-15, ftol=1e-15, gtol=1e-15)
    return np.exp(r.x), float(np.max(np.abs(r.fun)))


def inertia_sets(n_sets: int, seed: int = 1, decades: float = 0.5, f4_range=(110.0, 300.0)):
    """A seeded sample of drive trains that keep the paper's 14 Hz and 89.55 Hz (and its Table 1 labels).

    Sampling: each inertia J_j = J_j^ours × 10^u_j with u_j ~ U(−``decades``, +``decades``) independently
    (J^ours = 0.8, 0.3, 0.02, 0.12 kg m² of ``DriveTrain.seed001``, so by default a factor up to √10 either
    way); the fourth natural frequency f4 ~ U(``f4_range``) Hz (the paper does not quote it); the three
    coupling stiffnesses solved for (14, 89.55, f4) Hz. A draw is kept only if the solve converges (relative
    frequency error < 1e-9) and the bodies of largest kinetic energy in modes 2-4 are brake, gearbox,
    flywheel (seed Table 1). Draws continue until ``n_sets`` are kept.

    Yields
    ------
    (inertias, stiffnesses, f4) : tuple of ndarray(4,), ndarray(3,), float
    """
    ours = DriveTrain.seed001()
    j0 = np.array(ours.inertias)
    k0 = np.array(ours.stiffnesses)
    rng = np.random.default_rng(seed)
    kept = 0
    while kept < n_sets:
        u = rng.uniform(-decades, decades, 4)
        f4 = float(rng.uniform(*f4_range))
        J = j0 * 10.0 ** u
        # start from ours scaled by the geometric mean of the neighbouring inertias
        guess = k0 * np.sqrt(J[:-1] * J[1:] / (j0[:-1] * j0[1:]))
        k, err = stiffnesses_for(J, (F2, F3, f4), guess)
        if err > 1e-9:
            continue
        tr = DriveTrain(tuple(J), tuple(k), (0.0, 0.0, 0.0))
        if tuple(tr.dominant_bodies()[1:]) != TABLE1_BODIES:
            continue
        kept += 1
        yield J, k, f4


def _with_damping(J, k, reading: str, psi: float = RUBBER_RELATIVE_DAMPING) -> DriveTrain:
    """The drive train (J, k) with coupling damping by one of two readings of the package's assumption.

    ``"loss_factor"``: every coupling keeps the rubber loss factor η = ψ/2π, c_j = η k_j / ω₃ (the rule of
    ``DriveTrain.seed001``). ``"absolute"``: the couplings keep the dampings of ``DriveTrain.seed001`` in
    N m s/rad, whatever their stiffness.
    """
    if reading == "loss_factor":
        w3 = 2 * math.pi * F3
        c = tuple(psi / (2 * math.pi) * kj / w3 for kj in k)
    elif reading == "absolute":
        c = DriveTrain.seed001(psi).dampings
    else:
        raise ValueError(f"reading must be 'loss_factor' or 'absolute', got {reading!r}")
    return DriveTrain(tuple(J), tuple(k), c)


def spread(n_sets: int = 60, seed: int = 1, power: bool = True, percentiles=(5.0, 50.0, 95.0)) -> dict:
    """Spread of the TVA reduction and the harvested power over inertia sets keeping 14 and 89.55 Hz.

    For each set of :func:`inertia_sets` and each damping reading of :func:`_with_damping`, the paper's TVA
    (Den Hartog on the equivalent SDOF of the third mode, μ = 0.2, ζ = 0.25, on the gearbox) is evaluated at
    89.55 Hz: the mechanical reduction of the gearbox response (frequency domain), and, if ``power``, the
    time-domain steady state of the Table 3 harvester (:func:`~dva_coupling.lumped.harvester.steady_state`):
    harvested power [W per (N m)²] and the reduction with energy harvesting.

    Returns
    -------
    dict
        reading → dict(quantity → ndarray of the requested percentiles), plus ``"n_sets"``, ``"seed"``,
        ``"percentiles"``. Quantities: ``reduction_db``, and with ``power`` also ``reduction_eh_db`` and
        ``power``.
    """
    hv = PiezoHarvester.seed001()
    w3 = [2 * math.pi * F3]
    out = {"n_sets": n_sets, "seed": seed, "percentiles": tuple(percentiles)}
    samples = {r: {"reduction_db": [], "reduction_eh_db": [], "power": []} for r in ("loss_factor", "absolute")}
    for J, k, _ in inertia_sets(n_sets, seed):
        for reading, s in samples.items():
            tr = _with_damping(J, k, reading)
            tva = tr.tva()
            h0 = tr.receptance(w3, respond="gearbox")[0, 0]
            h1 = tr.receptance(w3, [tva], respond="gearbox")[0, 0]
            s["reduction_db"].append(_db(h0, h1))
            if power:
                r = steady_state(tr, tva, hv, frequency=F3)
                s["reduction_eh_db"].append(r.reduction_db)
                s["power"].append(r.power)
    for reading, s in samples.items():
        out[reading] = {q: np.percentile(v, percentiles) for q, v in s.items() if v}
    return out


def _spread_rows(sp: dict) -> list:
    """Rows of a :func:`spread` result; the power rows, if it has none, quote :data:`REDERIVED_SPREAD`."""
    p = sp["percentiles"]
    how = (f"{sp['n_sets']} inertia sets (inertia_sets, seed {sp['seed']}), percentiles "
           f"{p[0]:g}/{p[1]:g}/{p[2]:g}; Den Hartog TVA (zeta = 0.25) at 89.55 Hz")
    rows = []
    for reading, label in (("loss_factor", "rubber loss factor kept (c ~ k)"),
                           ("absolute", "seed001 dampings [N m s/rad] kept")):
        d = sp[reading]
        for q, name, scale, fmt in (("reduction_db", "TVA reduction without EH [dB]", 1.0, ".2f"),
                                    ("reduction_eh_db", "TVA reduction with EH [dB]", 1.0, ".2f"),
                                    ("power", "harvested power [uW per (N m)^2]", 1e6, ".3g")):
            if q in d:
                v = d[q] * scale
                rows.append((f"spread, {label}: {name}", "-", "/".join(f"{x:{fmt}}" for x in v), how))
    if "power" not in sp["loss_factor"]:
        lo, hi = REDERIVED_SPREAD["reduction_db"]
        plo, phi = REDERIVED_SPREAD["power"]
        note = ("not computed in this run (one harvester steady state per set; run with --spread): the "
                "5th-95th percentile found by an independent re-derivation (project issue 8) over inertia "
                f"sets keeping 14 and 89.55 Hz, which also gave a reduction of {lo:g}-{hi:g} dB")
        rows.append(("spread of the harvested power [uW per (N m)^2]", "-", f"{plo * 1e6:g}-{phi * 1e6:g}", note))
    return rows


def max_reduction_frequency(train, absorber, harvester, omega, open_circuit: bool = True) -> float:
    """Frequency [Hz] of the largest reduction of the gearbox response over ``omega`` [rad/s].

    ``open_circuit``: the piezo element is in the coupling with its electrodes open, which adds α²/C_p =
    k² k_a to the absorber stiffness (the open-circuit stiffening, a factor sqrt(1 + k²) on its frequency);
    False: the purely mechanical TVA (α = 0).
    """
    th, _, _ = linear_response(train, absorber, harvester, omega, resistance=math.inf, coupled=open_circuit)
    red = 20 * np.log10(np.abs(train.receptance(omega, respond="gearbox")[:, 0]) / np.abs(th[:, absorber.dof]))
    return float(omega[np.argmax(red)] / (2 * math.pi))


def report(spread_sets: int | None = None, seed: int = 1) -> list[tuple[str, object, object, str]]:
    """Rows (quantity, paper value, our value, note).

    Parameters
    ----------
    spread_sets : int or None
        None: the reduction spread over ``REDUCTION_SETS`` inertia sets (seconds) and, for the power, the
        re-derived spread with its provenance; an int: the full :func:`spread` (reduction and power) over
        that many sets (about 8 s per set).
    seed : int
        seed of the inertia-set sample.
    """
    tr = DriveTrain.seed001()
    f = tr.natural_frequencies()
    tva = tr.tva()
    hv = PiezoHarvester.seed001()
    assumed = "depends on the assumed inputs (Table 2 empty, no damping given): see the spread rows"
    rows = [
        ("f2 [Hz] (brake mode)", F2, round(float(f[1]), 4), "input: stiffnesses solved for it"),
        ("f3 [Hz] (gearbox mode)", F3, round(float(f[2]), 4), "input: stiffnesses solved for it"),
        ("f4 [Hz] (flywheel mode)", "not given", round(float(f[3]), 4), "our choice"),
        ("TVA damping ratio (Den Hartog, mu=0.2)", 0.25, round(tva.damping_ratio, 6), "Eq. 11"),
        ("TVA frequency [Hz]", "f3/(1+mu)", round(tva.natural_frequency / (2 * math.pi), 4), "Eq. 11"),
    ]
    w = 2 * math.pi * np.linspace(1.0, 250.0, 20000)
    band = (2 * math.pi * 60, 2 * math.pi * 120)
    st = placement_study(tr, w, band=band)
    ok = [b for b, v in st.items() if v["worst_amplification_db"] < 0.1]
    best = max(ok, key=lambda b: st[b]["ke_reduction_db"]) if ok else "none"
    rows.append(("attachment body", "gearbox", best,
                 "; ".join(f"{b}: worst amplification {v['worst_amplification_db']:.2f} dB, KE red. "
                           f"{v['ke_reduction_db']:.2f} dB" for b, v in st.items())))
    w3 = [2 * math.pi * F3]
    h0 = tr.receptance(w3, respond="gearbox")[0, 0]
    h1 = tr.receptance(w3, [tva], respond="gearbox")[0, 0]
    rows.append(("TVA reduction at 89.55 Hz [dB] (gearbox)", "7.80 or 5.20", round(_db(h0, h1), 2),
                 "the paper gives both for the same optimal TVA (§3.2: 7.80 dB; conclusions: 5.20 dB); "
                 + assumed + " (ours: third-mode modal damping 0.064)"))
    sel = (w >= band[0]) & (w <= band[1])
    b0 = np.abs(tr.receptance(w, respond="gearbox")[:, 0])
    b1 = np.abs(tr.receptance(w, [tva], respond="gearbox")[:, 0])
    rows.append(("TVA reduction of the gearbox peak, 60-120 Hz [dB]", "(7.80?)",
                 round(_db(b0[sel].max(), b1[sel].max()), 2),
                 "the seed's '7.80 dB at the resonance' may mean this peak-to-peak reduction; " + assumed))
    rows.append(("max kinetic-energy reduction, 60-120 Hz [dB]", "almost 7", round(st["gearbox"]["ke_reduction_db"], 2),
                 "bodies only, time-averaged KE: the bare maximum (89.4 Hz) is 61 % gearbox, the rest engine and "
                 "flywheel; with the TVA the band maximum moves to the lower split peak at <= 60 Hz; " + assumed))
    # frequencies of maximum relative speed and maximum reduction (lightly damped TVA, open-circuit piezo)
    wf = 2 * math.pi * np.linspace(50.0, 110.0, 6001)
    light = tva.with_damping_ratio(0.02)
    rel_f = []
    for coupled in (True, False):
        th, _, _ = linear_response(tr, light, hv, wf, resistance=math.inf, coupled=coupled)
        rel = np.abs(wf * (th[:, -1] - th[:, tva.dof]))
        rel_f.append(float(wf[np.argmax(rel)] / (2 * math.pi)))
    rows.append(("frequency of max relative speed [Hz] (zeta=0.02)", 68.7, round(rel_f[0], 2),
                 f"open-circuit piezo in the coupling ({rel_f[1]:.2f} Hz without it); our TVA modes differ from "
                 "the seed's unknown Table 2 system"))
    f_oc = max_reduction_frequency(tr, light, hv, wf, open_circuit=True)
    f_mech = max_reduction_frequency(tr, light, hv, wf, open_circuit=False)
    rows.append(("frequency of max reduction [Hz] (zeta=0.02)", 77.0, round(f_oc, 2),
                 f"antiresonance of the TVA stiffened by the open-circuit piezo, f3/(1+mu) sqrt(1+k^2) = "
                 f"{tva.natural_frequency / (2 * math.pi) * math.sqrt(1 + hv.coupling_k2):.2f} Hz; without the "
                 f"stiffening (alpha = 0) {f_mech:.2f} Hz"))
    # harvesting sweep at the third resonance
    res = [steady_state(tr, tva.with_damping_ratio(z), hv, frequency=F3) for z in ZETAS]
    red_eh = np.array([r.reduction_db for r in res])
    red_no = np.array([r.reduction_no_eh_db for r in res])
    power = np.array([r.power for r in res])
    i = int(np.argmax(red_eh))
    rows.append(("max reduction with EH at 89.55 Hz [dB]", 5.70, round(float(red_eh[i]), 2),
                 f"at zeta={ZETAS[i]}; sweep zeta={ZETAS}: with EH {np.round(red_eh, 2).tolist()}, "
                 f"without {np.round(red_no, 2).tolist()}; " + assumed))
    # compromise: crossing of the reduction and power curves, each scaled to its range over the sweep
    rn = (red_eh - red_eh.min()) / np.ptp(red_eh)
    pn = (power - power.min()) / np.ptp(power)
    d = rn - pn
    k = int(np.flatnonzero(np.sign(d[:-1]) != np.sign(d[1:]))[0]) if np.any(np.sign(d[:-1]) != np.sign(d[1:])) else 0
    t = d[k] / (d[k] - d[k + 1]) if k + 1 < d.size and d[k] != d[k + 1] else 0.0
    z_c = ZETAS[k] + t * (ZETAS[k + 1] - ZETAS[k])
    r_c = red_eh[k] + t * (red_eh[k + 1] - red_eh[k])
    p_c = power[k] + t * (power[k + 1] - power[k])
    rows.append(("compromise reduction with EH [dB]", 4.90, round(float(r_c), 2),
                 f"crossing of range-normalised curves at zeta={z_c:.3f} (our definition; the seed's "
                 "crossing of dB and W curves depends on its axis scales); " + assumed))
    rows.append(("compromise power [uW per (N m)^2]", 30.0, round(float(p_c * 1e6), 3),
                 f"sweep powers [uW] {np.round(power * 1e6, 3).tolist()}; ripple "
                 f"{res[0].ripple:.4f} %, E_C {res[0].stored_energy:.3g} J at zeta={ZETAS[0]}; k^2 read as "
                 "alpha^2/(k_a C_p); " + assumed))
    # the reduction alone is cheap (frequency domain); the power needs a time-domain steady state per set
    sp = spread(REDUCTION_SETS, seed, power=False) if spread_sets is None else spread(spread_sets, seed)
    rows += _spread_rows(sp)
    return rows


def _main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spread", nargs="?", type=int, const=60, default=None, metavar="N_SETS",
                    help="compute the spread over N_SETS inertia sets (default 60, about 8 s each)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the inertia-set sample (default 1)")
    args = ap.parse_args(argv)
    for name, paper, ours, note in report(args.spread, args.seed):
        print(f"{name:52s} paper {str(paper):>12s}   ours {str(ours):>12s}   {note}")


if __name__ == "__main__":
    _main()
