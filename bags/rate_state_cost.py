"""Cost of rate_state against karnopp and lugre on the 5000 m goal case (bench twin's scene, 10 m segments, 30 s,
rtol 1e-4), CPU time (time.process_time), steps and Jacobians from the twin's counters (session 7; as
bags/lugre_dwell_cost.py).

    python bags/rate_state_cost.py

rate_state with the scene's mu_s 0.23, mu_k 0.06, stribeck_velocity 3 rad/s, creep_velocity 0.1 rad/s, a = 0.01
(Psi / a = 23 at rest: the asinh form's own width 2 v_c exp(-Psi / a) ~ 2e-11 rad/s) and the regularisation
w_r = stick_velocity 1e-3 rad/s; without and with ageing (b 0.005, theta_c 10 ms, D_c 1 mrad).
"""
from drill_twin.bench import twin as B

RS = {"rate_coefficient": 0.01, "creep_velocity": "0.1 rad/s", "stick_velocity": "1e-3 rad/s"}
CASES = (("karnopp", {}),
         ("lugre", {"bristle_stiffness": "100 1/rad", "bristle_damping": "0.073 s/rad"}),
         ("rate_state", dict(RS, dwell_gain=0.0)),
         ("rate_state", dict(RS, dwell_gain=0.005, dwell_time="10 ms", dwell_slip="1 mrad")))
for name, extra in CASES:
    cpu, stats, ind = B.cpu_cost(B.goal_scene(5000.0, law=name, bit_rock=extra))
    print(name, extra, f"cpu {cpu:.2f} s", stats, f"stick {ind.stick_fraction:.3f} period {ind.period_s:.2f}", flush=True)
