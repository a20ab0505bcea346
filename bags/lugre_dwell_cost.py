"""Cost of karnopp, lugre, lugre_dwell on the 5000 m goal case (bench twin's scene, 10 m segments, 30 s, rtol 1e-4),
CPU time (time.process_time), steps and Jacobians from the twin's counters (session 6).

    python bags/lugre_dwell_cost.py
"""
import time

import yaml

from drill_twin.bench import twin as B
from drill_twin.scene import scene_from_dict
from drill_twin.twin import Twin

for name, extra in (("karnopp", {}),
                    ("lugre", {"bristle_stiffness": "100 1/rad", "bristle_damping": "0.073 s/rad"}),
                    ("lugre_dwell", {"bristle_stiffness": "100 1/rad", "bristle_damping": "0.073 s/rad", "dwell_gain": 0.0}),
                    ("lugre_dwell", {"bristle_stiffness": "100 1/rad", "bristle_damping": "0.073 s/rad", "dwell_gain": 0.03,
                                     "dwell_time": "50 ms"})):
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
