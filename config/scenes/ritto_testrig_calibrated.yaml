# Calibrated by drill-twin calibrate on run175.mcap, window 0:20 s, outputs bit_rpm, bit_torque_nm
# (2026-12-15; cost 0.1376 -> 0.0236, 29 evaluations)
# from scene config/scenes/ritto_testrig.yaml (see its comments for the physics); objective features, drive filter {'despike_s': 0.0, 'lowpass_hz': 10.0}
# objective features: the one the earlier round chose on 0-20 s alone (fit 0-14 s, validate 14-20 s;
#   bags/README.md); not re-selected for this law (no CPU time left); nothing chosen from 20-30 s
#   bit_rock.mu_s = 0.103037 +- 0.0022 (start 0.115)
#   bit_rock.mu_k = 0.0161898 +- 0.026 (start 0.04)
#   bit_rock.stribeck_velocity = 16.4064 +- 8.1 rad/s (start 8)
#   model.structural_damping = 0.0357558 +- 0.01 s (start 0.02)
#   string[1].shear_modulus = 1.67549e+11 +- 3.1e+10 Pa (start 7.93e+10)
#   string[0].density = 20538.7 +- 3.7e+03 kg/m^3 (start 7850)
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
  density: 20538.66922139514 kg/m^3
- type: drill_pipe
  length: fill
  od: 4.76 mm
  id: 0 mm
  shear_modulus: 167548774349.1468 Pa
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
  friction_law: karnopp
  mu_s: 0.10303659460317263
  mu_k: 0.016189809845608246
  stribeck_velocity: 16.40644872686213 rad/s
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
  structural_damping: 0.03575578281700382 s
  initial_state: on_bottom
  initial_rotation: true
solver:
  frame: 0.002 s
  setpoint_ramp: 0.002 s
  rtol: 0.0001
  atol: 1.0e-06
