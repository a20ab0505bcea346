"""Cost of rate_state against karnopp and lugre on the 5000 m goal case (bench twin's scene, 10 m segments, 30 s,
rtol 1e-4), CPU time (time.process_time), steps and Jacobians from the twin's counters (session 7; as
bags/lugre_dwell_cost.py).

    python bags/rate_state_cost.py

rate_state with the scene's mu_s 0.23, mu_k 0.06, stribeck_velocity 3 rad/s, creep_velocity 0.1 rad/s, a = 0.01
(Psi / a = 23 at rest: the asinh form's own width 2 v_c exp(-Psi / a) ~ 2e-11 rad/s) and the regularisation
w_r = stick_velocity 1e-3 rad/s; without and with ageing (b 0.005, theta_c 10 ms, D_c 1 mrad).
"""
import time

import yaml

from drill_twin.bench import twin as B
from drill_twin.scene import scene_from_dict
from drill_twin.twin import Twin

RS = {"rate_coefficient": 0.01, "creep_velocity": "0.1 rad/s", "stick_velocity": "1e-3 rad/s"}
for name, extra in (("karnopp", {}),
                    ("lugre", {"bristle_stiffness": "100 1/rad", "bristle_damping": "0.073 s/rad"}),
                    ("rate_state", dict(RS, dwell_gain=0.0)),
                    ("rate_state", dict(RS, dwell_gain=0.005, dwell_time="10 ms", dwell_slip="1 mrad"))):
    raw = yaml.safe_load(B.SCENE.read_text())
    raw["bit_rock"]["friction_law"] = name
    raw["bit_rock"]["lobes"] = 3
    raw["bit_rock"]["lobe_amplitude"] = "0.0 mm"
    raw["well"]["total_md"] = "5000.0 m"
    raw["hole"][0]["bottom"] = "2000.0 m"
    raw["hole"][1]["top"] = raw["hole"][0]["bottom"]
    raw["hole"][1]["bottom"] = "5000.0 m"
    raw["bit_rock"].update(extra)
    sc = scene_from_dict(raw, source="cost")
    twin = Twin.from_scene(sc, segment_m=10.0, bha_segment_m=5.0, rtol=1e-4)
    twin.advance()
    c0 = time.process_time()
    twin.run(30.0)
    cpu = time.process_time() - c0
    ind = twin.indicators()
    print(name, extra, f"cpu {cpu:.2f} s", twin.stats, f"stick {ind.stick_fraction:.3f} period {ind.period_s:.2f}", flush=True)
