# Start scene of the lugre round with the speed-faded bristle damping (session 7, "lugre_damped"): the lugre law's
# start scene (ritto_testrig_identified_lugre.yaml, every value from 0-20 s or the identified shaft and disc) with
# one key added, bristle_damping_velocity 1 rad/s (fixed): sigma1 exp(-(w / w_d)^2) keeps the start's critical
# contact damping at rest (0.23 s/rad) against the contact-mode rebounds after a catch (bags/README.md: 91 spells
# below 1 rpm on 0-20 s against the rig's 47) and fades it in sliding (~10 rpm: damped at the rebounds' 0.2-0.4
# rad/s, undamped at the cycles' 15-20 rad/s), where a constant sigma1 adds the sliding friction W r sigma1 dz/dt.
# It is the lugre_dwell round's second idea without the ageing.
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
  friction_law: lugre        # bristle law: the disc creeps off zero (pre-sliding) and a static equilibrium holds
                             #   a wound-up shaft up to WOB r mu_s
  mu_s: 0.0862               # start values of this round: mu_s, mu_k, stribeck_velocity the karnopp fit on 0-20 s
  mu_k: 0.0178               #   (ritto_testrig_calibrated.yaml; stribeck_velocity fixed: it correlates -0.997
  stribeck_velocity: 43.6 rad/s  # with mu_k there), the Stribeck curve g(w) of the law
  bristle_stiffness: 100 1/rad   # sigma0: the disc caught near its limit (1 - T / T_s ~ 0.1, the 0-20 s spells'
                             #   median largest torque / (WOB r) 0.095-0.099 against mu_s 0.086-0.099) creeps at
                             #   w = k Omega / (sigma0 WOB r (1 - T / T_s)) ~ 1 / (0.1 sigma0) rad/s with the shaft
                             #   wound at k Omega = 29 N m/s (top ~80 rpm): 1 rpm after ~10 ms, the rig's median spell
  bristle_damping: 0.23 s/rad    # sigma1: critical for the disc on the contact spring, 2 sqrt(sigma0 J / (WOB r)),
                             #   J = 0.0037 kg m^2, WOB r = 28.65 N m
  bristle_damping_velocity: 1.0 rad/s  # w_d: sigma1 exp(-(w / w_d)^2), fixed
  viscous_friction: 0 N*m*s/rad  # sigma2: none (fixed)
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
