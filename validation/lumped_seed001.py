"""Seed 001 (Infante et al. 2016, drive-train TVA with piezoelectric harvesting): paper vs package.

Run ``python validation/lumped_seed001.py``. ``report()`` returns rows (quantity, paper, ours, note).

Inputs we had to choose (the seed's Tables 1-2 are empty in the text): inertias, the fourth natural
frequency (150 Hz) and the coupling damping (rubber relative damping ψ = 0.8), see
``DriveTrain.seed001``. All reductions depend on that damping, which the seed does not give; nothing below
was adjusted toward a paper number. Power is for a torque amplitude of 1 N m at the engine (the seed's
"W/Nm" is read as power at unit torque amplitude).
"""
from __future__ import annotations

import math

import numpy as np

from dva_coupling.lumped.drivetrain import DriveTrain, placement_study
from dva_coupling.lumped.harvester import PiezoHarvester, linear_response, steady_state

F3 = 89.55
ZETAS = (0.02, 0.05, 0.1, 0.15, 0.2, 0.25)


def _db(a, b):
    return float(20 * np.log10(abs(a) / abs(b)))


def report() -> list[tuple[str, object, object, str]]:
    tr = DriveTrain.seed001()
    f = tr.natural_frequencies()
    tva = tr.tva()
    hv = PiezoHarvester.seed001()
    rows = [
        ("f2 [Hz] (brake mode)", 14.0, round(float(f[1]), 4), "input: stiffnesses solved for it"),
        ("f3 [Hz] (gearbox mode)", 89.55, round(float(f[2]), 4), "input: stiffnesses solved for it"),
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
    rows.append(("TVA reduction at 89.55 Hz [dB] (gearbox)", 7.80, round(_db(h0, h1), 2),
                 "depends on the assumed coupling damping (third-mode modal damping 0.064)"))
    sel = (w >= band[0]) & (w <= band[1])
    b0 = np.abs(tr.receptance(w, respond="gearbox")[:, 0])
    b1 = np.abs(tr.receptance(w, [tva], respond="gearbox")[:, 0])
    rows.append(("TVA reduction of the gearbox peak, 60-120 Hz [dB]", "(7.80?)", round(_db(b0[sel].max(), b1[sel].max()), 2),
                 "the seed's '7.80 dB at the resonance' may mean this peak-to-peak reduction"))
    rows.append(("max kinetic-energy reduction, 60-120 Hz [dB]", "almost 7", round(st["gearbox"]["ke_reduction_db"], 2),
                 "bodies only, time-averaged KE: the bare maximum (89.4 Hz) is 61 % gearbox, the rest engine and "
                 "flywheel; with the TVA the band maximum moves to the lower split peak at <= 60 Hz"))
    # frequencies of maximum relative speed and maximum reduction (undamped-ish TVA, no EH)
    wf = 2 * math.pi * np.linspace(50.0, 110.0, 6001)
    light = tva.with_damping_ratio(0.02)
    th, _, _ = linear_response(tr, light, hv, wf, resistance=math.inf, coupled=False)
    rel = np.abs(wf * (th[:, -1] - th[:, tva.dof]))
    red = 20 * np.log10(np.abs(tr.receptance(wf, respond="gearbox")[:, 0]) / np.abs(th[:, tva.dof]))
    rows.append(("frequency of max relative speed [Hz] (zeta=0.02)", 68.7, round(float(wf[np.argmax(rel)] / (2 * math.pi)), 2),
                 "our TVA modes differ from the seed's unknown Table 2 system"))
    rows.append(("frequency of max reduction [Hz] (zeta=0.02)", 77.0, round(float(wf[np.argmax(red)] / (2 * math.pi)), 2),
                 "antiresonance at the TVA frequency f3/(1+mu)"))
    # harvesting sweep at the third resonance
    res = [steady_state(tr, tva.with_damping_ratio(z), hv, frequency=F3) for z in ZETAS]
    red_eh = np.array([r.reduction_db for r in res])
    red_no = np.array([r.reduction_no_eh_db for r in res])
    power = np.array([r.power for r in res])
    i = int(np.argmax(red_eh))
    rows.append(("max reduction with EH at 89.55 Hz [dB]", 5.70, round(float(red_eh[i]), 2),
                 f"at zeta={ZETAS[i]}; sweep zeta={ZETAS}: with EH {np.round(red_eh, 2).tolist()}, "
                 f"without {np.round(red_no, 2).tolist()}"))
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
                 "crossing of dB and W curves depends on its axis scales)"))
    rows.append(("compromise power [uW per 1 N m]", 30.0, round(float(p_c * 1e6), 3),
                 f"sweep powers [uW] {np.round(power * 1e6, 3).tolist()}; ripple "
                 f"{res[0].ripple:.4f} %, E_C {res[0].stored_energy:.3g} J at zeta={ZETAS[0]}; k^2 read as "
                 "alpha^2/(k_a C_p)"))
    return rows


if __name__ == "__main__":
    for name, paper, ours, note in report():
        print(f"{name:52s} paper {str(paper):>10s}   ours {str(ours):>10s}   {note}")
