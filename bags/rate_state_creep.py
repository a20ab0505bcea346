"""Start values of the rate_state law from the 0-20 s creep-offs of run 175 (issue 10, session 7).

    python bags/rate_state_creep.py [--csv ../shared/data/ritto-testrig/run175_first30s.csv]

Over EVERY spell of 0-20 s in which the disc is below 1 rpm, it takes the creep-off that follows (from the
spell's end until the disc passes 20 rpm) and the friction coefficient there,
    mu = (T_bit - J dw/dt) / (W r),   J = 0.0037 kg m^2 (identified on 0-20 s), r = 0.05 m,
speed, torque and WOB low-passed at 50 Hz (zero-phase; 10 Hz would smear a 10 ms creep), dw/dt by central
differences. It fits the direct effect mu = Psi_1 + a ln(w / w_1) (w_1 = 1 rpm = 0.105 rad/s) to the pooled
points (1-20 rpm) and per spell, and prints a (pooled, median over spells), Psi at 1 rpm and the table of mu in
speed bins. Reads 0-20 s only.
"""
from __future__ import annotations

import argparse
import json

import numpy as np
from scipy.signal import butter, sosfiltfilt

J_DISC, R_BIT, RPM = 0.0037, 0.05, np.pi / 30.0


def creep_offs(t, w_rpm, lo=1.0, hi=20.0, t_end=20.0):
    """Per spell below lo rpm (t < t_end): indices of the creep-off from the spell's end to the first sample above hi."""
    out = []
    below = np.abs(w_rpm) < lo
    i, n = 0, len(t)
    while i < n and t[i] < t_end:
        if below[i]:
            j = i
            while j < n and below[j]:
                j += 1
            k = j
            while k < n and lo <= w_rpm[k] <= hi:
                k += 1
            if k < n and w_rpm[k] > hi and k - j >= 3 and t[k] < t_end:
                out.append(np.arange(j, k))
            i = k if k > i else i + 1
        else:
            i += 1
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--csv", default="../shared/data/ritto-testrig/run175_first30s.csv")
    ap.add_argument("--cutoff", type=float, default=50.0, help="zero-phase low-pass, Hz")
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    d = np.genfromtxt(a.csv, delimiter=",", names=True)
    t = d["time_s"]
    fs = 1.0 / np.median(np.diff(t))
    sos = butter(2, a.cutoff, fs=fs, output="sos")
    w = sosfiltfilt(sos, d["bit_speed_rpm"])
    tq = sosfiltfilt(sos, d["bit_torque_nm"])
    wob = sosfiltfilt(sos, d["wob_n"])
    dw = np.gradient(w * RPM, t)
    mu = (tq - J_DISC * dw) / (wob * R_BIT)
    spells = creep_offs(t, w)
    x_all, y_all, slopes, psis = [], [], [], []
    for idx in spells:
        x = np.log(w[idx] / 1.0)
        y = mu[idx]
        x_all.append(x)
        y_all.append(y)
        if np.ptp(x) > 1.0:
            s, c = np.polyfit(x, y, 1)
            slopes.append(s)
            psis.append(c)
    x, y = np.concatenate(x_all), np.concatenate(y_all)
    a_pool, psi_pool = np.polyfit(x, y, 1)
    bins = [1, 2, 4, 8, 14, 20]
    table = []
    for lo, hi in zip(bins[:-1], bins[1:]):
        m = (np.exp(x) >= lo) & (np.exp(x) < hi)
        table.append((lo, hi, int(m.sum()), float(np.median(y[m]))))
    res = {"spells": len(spells), "points": int(len(x)), "a_pooled": float(a_pool), "psi_1rpm_pooled": float(psi_pool),
           "a_median_per_spell": float(np.median(slopes)), "psi_1rpm_median_per_spell": float(np.median(psis)),
           "spells_fitted": len(slopes), "mu_by_rpm_bin": table}
    print(json.dumps(res, indent=1))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
