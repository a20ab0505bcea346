# Second start scene of the rate_state round (session 7): ritto_testrig_identified_rate_state.yaml with the ageing
# taken from the 0-20 s holds instead of a small start: over the 0-20 s spells below 1 rpm (median 9 ms) the disc
# holds a median (T - J dw/dt) / (W r) of 0.100 and slides at 0.080 just after, at 1-2 rpm
# (bags/README.md, "Rate-and-state friction"); with theta_c = 1 ms the ageing gives that rise after the median
# dwell: b ln(1 + 9 ms / 1 ms) = 0.02, b = 0.0087. Everything else as the first start scene (below).
#
# Start scene of the rate_state round (session 7: regularised rate-and-state friction with a Stribeck base and
# Dieterich's ageing, mu = a asinh(w / (2 v_c) exp(Psi / a)), Psi = g(w) + b ln(1 + theta / theta_c);
# drill_twin/physics/friction_laws.py), the lugre start scene's shaft and disc with the law changed and its start
# values from 0-20 s only (bags/README.md, "Rate-and-state friction"):
# - rate_coefficient a = 0.0025 and Psi at 1 rpm = 0.079: `python bags/rate_state_creep.py` (every 0-20 s
#   creep-off, 29 spells, 1215 samples at 1-20 rpm, friction (T - J dw/dt) / (W r), speed/torque/WOB low-passed
#   at 50 Hz): pooled fit mu = Psi_1 + a ln(w / 1 rpm) gives a = 0.0025, Psi_1 = 0.079 (median per spell a 0.0021,
#   Psi_1 0.076; 0.0026 / 0.079 at 100 and 200 Hz). The single spell at 6.83-6.95 s suggests a ~ 0.01; all spells
#   together rise much less (0.080 at 1-2 rpm -> 0.083 at 14-20 rpm).
# - creep_velocity v_c = 0.105 rad/s (1 rpm), so Psi is the friction at 1 rpm: mu_s = 0.079 (the Stribeck decay
#   over stribeck_velocity 43.6 rad/s is negligible at 1 rpm);
# - mu_k 0.0281, stribeck_velocity 43.6 rad/s: the lugre fit on 0-20 s (ritto_testrig_calibrated_lugre.yaml);
# - ageing: dwell_gain b = 0.005 (small, fitted; the 0-20 s sticks, median 9 ms, hold a median 0.100 W r, above
#   the 0.08 at 1-2 rpm just after: b ln(1 + 9 ms / theta_c) would need 0.02-0.03 with theta_c 10 ms, larger
#   than a, so the start is small and the fit decides), dwell_time theta_c 10 ms, dwell_slip D_c 1 mrad (fixed).
# - viscous_friction sigma2 0 (fixed).
# Base: ritto_testrig.yaml (see its comments for the rig and the
# physics) with the shaft stiffness, disc inertia and shaft damping identified from the first 20 s of run
# 175 alone (drill_twin.bag.torsional_id: the measured bit torque, the brake's friction on the disc, is
# regressed per 2 s on the shaft twist (integral of top minus bit speed), its rate and the disc's
# acceleration, T = k twist + c dtwist/dt - J dw/dt, both speeds and the torque low-passed at 10 Hz;
# median over the ten 2 s windows, R^2 0.86-0.93): k = 3.45 N m/rad, c = 0.040 N m s/rad, J = 0.0037 kg m^2.
# Why: the earlier calibration fitted stiffness and inertia freely; the data fix only their ratio through
# the dynamics, and the pair drifted to k = 8.4, J = 0.013 (2.4x and 3.5x these), which changes how much the
# shaft winds up before the disc is caught and so the torque the disc holds in a stall. Here k and c stay at
# the identified values; the disc inertia starts from it and is fitted with the friction law.
# k = G pi d^4 / (32 L) with d = 4.76 mm, L = 1.0 m: G = 6.84e10 Pa; J of the 134 mm x 20 mm disc: density
# 5850 kg/m^3; structural damping c / k = 0.0116 s.
name: ritto_testrig
well:
  profile: vertical
  total_md: 1.02 m
hole:
  - {type: open, top: 0 m, bottom: 1.02 m, diameter: 0.2 m, friction: 0.0}   # no wall contact
string:                      # from the bit up
  - {type: bit, length: 0.02 m, od: 0.134 m, shear_modulus: 7.93e6 Pa, density: 5850 kg/m^3}   # J = 0.0037 kg m^2
  - {type: drill_pipe, length: fill, od: 4.76 mm, id: 0 mm, shear_modulus: 6.84e10 Pa}   # k = 3.45 N m/rad
fluid:
  density: 1.2 kg/m^3        # air
operation:
  rpm: 80 rpm                # replay starts the string at the measured top speed instead
  wob: 573 N
  block_weight: 0 N
rig:
  hoist_mode: kinematic      # the shaft's top is held axially
  top_drive_mode: kinematic  # measured top speed imposed
  tracking_time: 0.005 s
  quill_inertia: 0.0 kg*m^2  # top inertia does not enter with the top speed imposed
  rotor_inertia: 0.0 kg*m^2
  gear_ratio: 1.0
bit_rock:
  bit_radius: 0.05 m
  friction_law: rate_state   # rate-and-state: friction rising as a ln(slip rate) (direct effect), ageing at rest
  mu_s: 0.079                # Psi at 1 rpm from the 0-20 s creep-offs (bags/rate_state_creep.py)
  mu_k: 0.0281               # the lugre fit on 0-20 s
  stribeck_velocity: 43.6 rad/s  # fixed (karnopp fit on 0-20 s, as the lugre rounds)
  rate_coefficient: 0.0025   # a: pooled 0-20 s creep-offs, 1-20 rpm (bags/rate_state_creep.py)
  creep_velocity: 0.105 rad/s  # v_c: 1 rpm (fixed)
  viscous_friction: 0 N*m*s/rad  # sigma2: none (fixed)
  dwell_gain: 0.0087         # b: from the 0-20 s holds (above), fitted
  dwell_time: 0.001 s        # theta_c (fixed)
  dwell_slip: 1.0e-3 rad     # D_c: 1 mrad (fixed)
  stick_velocity: 1.0e-3 rad/s  # w_r: below 1e-3 rad/s (0.01 rpm) the friction is viscous (the law's regularisation, fixed)
  # the karnopp round's start (ritto_testrig_identified.yaml): mu_s 0.099, mu_k 0.02, stribeck_velocity 27.5 rad/s
  mu_d: 0.029                # eq. 19 (friction_law: eq19)
  a1: 0.48
  a2: 0.0079
  velocity_scale: 0.2 rad/s
  lobes: 0
  lobe_amplitude: 0 m
  rop_law: none              # a brake, not a cutter: the disc does not advance
model:
  segment_length: 0.25 m
  bha_segment_length: 0.02 m
  torsional_damping: 0.0 N*m*s/rad/m
  axial_damping: 5.0 N*s/m/m
  structural_damping: 0.0116 s   # c = 0.040 N m s/rad
  initial_state: on_bottom
  initial_rotation: true
solver:
  frame: 0.002 s             # 500 Hz; the data are 1 kHz, stick-slip 2.7 Hz
  setpoint_ramp: 0.002 s     # the measured top speed is followed as a piecewise-linear input
  rtol: 1.0e-4
  atol: 1.0e-6
