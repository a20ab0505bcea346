"""Cost of karnopp, lugre, lugre_dwell on the 5000 m goal case (bench twin's scene, 10 m segments, 30 s, rtol 1e-4),
CPU time (time.process_time), steps and Jacobians from the twin's counters (session 6).

    python bags/lugre_dwell_cost.py
"""
from drill_twin.bench import twin as B

CASES = (("karnopp", {}),
         ("lugre", {"bristle_stiffness": "100 1/rad", "bristle_damping": "0.073 s/rad"}),
         ("lugre_dwell", {"bristle_stiffness": "100 1/rad", "bristle_damping": "0.073 s/rad", "dwell_gain": 0.0}),
         ("lugre_dwell", {"bristle_stiffness": "100 1/rad", "bristle_damping": "0.073 s/rad", "dwell_gain": 0.03,
                          "dwell_time": "50 ms"}))
for name, extra in CASES:
    cpu, stats, ind = B.cpu_cost(B.goal_scene(5000.0, law=name, bit_rock=extra))
    print(name, extra, f"cpu {cpu:.2f} s", stats, f"stick {ind.stick_fraction:.3f} period {ind.period_s:.2f}", flush=True)
