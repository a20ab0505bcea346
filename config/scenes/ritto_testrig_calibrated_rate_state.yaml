# Calibrated by drill-twin calibrate on run175.mcap, window 0:20 s, outputs bit_rpm, bit_torque_nm
# (2026-12-15; cost 0.2336 -> 0.2057, 20 evaluations, NOT converged: The maximum number of function evaluations is exceeded.)
# from scene config/scenes/ritto_testrig_identified_rate_state.yaml (see its comments for the physics); objective trajectory, drive filter {'despike_s': 0.0, 'lowpass_hz': 10.0}
#   bit_rock.mu_s = 0.0793283 +- 0.0063 (start 0.079)
#   bit_rock.mu_k = 0.0249985 +- 0.0099 (start 0.0281)
#   bit_rock.rate_coefficient = 0.00104251 +- 0.0012 (start 0.0025)
#   bit_rock.dwell_gain = 0.00338011 +- 0.0052 (start 0.005)
# rate_state round (session 7; rate-and-state friction): the objective `trajectory` is the one this law's
#   0-14 / 14-20 s selection chose (bags/ritto_run175_rate_state_selection.json, S 9.34 against lugre's 1.158:
#   NOT selected by the 0-20 s rule; bags/README.md); stribeck_velocity, creep_velocity, dwell_time, dwell_slip,
#   stick_velocity and viscous_friction fixed; nothing chosen from 20-30 s. Shaft and disc as the start scene.
name: ritto_testrig
well:
  profile: vertical
  total_md: 1.02 m
hole:
- type: open
  top: 0 m
  bottom: 1.02 m
  diameter: 0.2 m
  friction: 0.0
string:
- type: bit
  length: 0.02 m
  od: 0.134 m
  shear_modulus: 7.93e6 Pa
  density: 5850 kg/m^3
- type: drill_pipe
  length: fill
  od: 4.76 mm
  id: 0 mm
  shear_modulus: 6.84e10 Pa
fluid:
  density: 1.2 kg/m^3
operation:
  rpm: 80 rpm
  wob: 573 N
  block_weight: 0 N
rig:
  hoist_mode: kinematic
  top_drive_mode: kinematic
  tracking_time: 0.005 s
  quill_inertia: 0.0 kg*m^2
  rotor_inertia: 0.0 kg*m^2
  gear_ratio: 1.0
bit_rock:
  bit_radius: 0.05 m
  friction_law: rate_state
  mu_s: 0.07932834330003265
  mu_k: 0.024998514629437155
  stribeck_velocity: 43.6 rad/s
  rate_coefficient: 0.0010425055626307066
  creep_velocity: 0.105 rad/s
  viscous_friction: 0 N*m*s/rad
  dwell_gain: 0.0033801091260241695
  dwell_time: 0.01 s
  dwell_slip: 1.0e-3 rad
  stick_velocity: 1.0e-3 rad/s
  mu_d: 0.029
  a1: 0.48
  a2: 0.0079
  velocity_scale: 0.2 rad/s
  lobes: 0
  lobe_amplitude: 0 m
  rop_law: none
model:
  segment_length: 0.25 m
  bha_segment_length: 0.02 m
  torsional_damping: 0.0 N*m*s/rad/m
  axial_damping: 5.0 N*s/m/m
  structural_damping: 0.0116 s
  initial_state: on_bottom
  initial_rotation: true
solver:
  frame: 0.002 s
  setpoint_ramp: 0.002 s
  rtol: 0.0001
  atol: 1.0e-06
