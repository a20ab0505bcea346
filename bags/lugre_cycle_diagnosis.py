"""The lugre fit on 20-30 s, cycle by cycle (issue 10, session 6 diagnosis; reads 20-30 s only to diagnose,
nothing is fitted or chosen): the gaps between spells below 1 rpm (outside the stall) with the peak bit
speed in each, for twin and rig, the stick-slip indicator's summary, and the stall catch sample by sample.

    python bags/lugre_cycle_diagnosis.py run175.mcap [scene]
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from drill_twin.bag.replay import ReplayOptions, replay  # noqa: E402
from stall_diagnosis import STALL_SPAN, spells  # noqa: E402

BAG = sys.argv[1] if len(sys.argv) > 1 else "run175.mcap"
SCENE = sys.argv[2] if len(sys.argv) > 2 else "config/scenes/ritto_testrig_calibrated_lugre.yaml"
r = replay(BAG, SCENE, ReplayOptions(window=(20.0, 30.0), warmup_s=1.0, lowpass_hz=10.0))
t = r.t_s; sel = t >= 20
for who, x in (("twin", r.outputs["bit_rpm"]), ("rig", r.measured["bit_rpm"])):
    sp = [s for s in spells(t[sel], x[sel]) if s[1] < STALL_SPAN[0] or s[0] > STALL_SPAN[1]]
    # peak between consecutive spells
    peaks = []
    for (a0, b0), (a1, b1) in zip(sp[:-1], sp[1:]):
        m = (t > b0) & (t < a1)
        peaks.append((round(b0, 3), round(a1 - b0, 3), round(float(np.max(x[m])), 1)))
    print(who, len(sp), "gaps (start, length s, peak rpm):")
    print(peaks)
ss = r.metrics["bit_rpm"]["stick_slip"]
print({k: v for k, v in ss["predicted"].items() if not isinstance(v, list)})
print({k: v for k, v in ss["measured"].items() if not isinstance(v, list)})
st = (t > 28.0) & (t < 28.4)
for ti in np.arange(28.0, 28.4, 0.02):
    i = np.searchsorted(t, ti)
    print(f"{t[i]:.2f} twin w {r.outputs['bit_rpm'][i]:6.1f} tob {r.outputs['bit_torque_nm'][i]:5.2f} shaft {r.outputs['surface_torque_nm'][i]:5.2f} top {r.outputs['top_drive_rpm'][i]:6.1f} | rig w {r.measured['bit_rpm'][i]:6.1f} tq {r.measured['bit_torque_nm'][i]:5.2f}")
