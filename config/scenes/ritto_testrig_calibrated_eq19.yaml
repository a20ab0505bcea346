# Calibrated by drill-twin calibrate on run175.mcap, window 0:20 s, outputs bit_rpm, bit_torque_nm
# (2026-12-13; cost 0.1058 -> 0.02654, 42 evaluations)
# objective chosen on 0-20 s only: calibrated on 0-14 s with each, validated on 14-20 s (bags/README.md,
#   bags/ritto_run175_selection.json)
# from scene config/scenes/ritto_testrig.yaml (see its comments for the physics); objective features, drive filter {'despike_s': 0.0, 'lowpass_hz': 10.0}
#   bit_rock.mu_d = 0.0124505 +- 0.0025 (start 0.029)
#   bit_rock.a1 = 1.35948 +- 0.28 (start 0.48)
#   bit_rock.a2 = 0.00728546 +- 0.00089 (start 0.0079)
#   model.structural_damping = 0.0341363 +- 0.0032 s (start 0.02)
#   string[1].shear_modulus = 8.42643e+10 +- 7.1e+09 Pa (start 7.93e+10)
#   string[0].density = 6422.93 +- 9.3e+02 kg/m^3 (start 7850)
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
  density: 6422.93367328071 kg/m^3
- type: drill_pipe
  length: fill
  od: 4.76 mm
  id: 0 mm
  shear_modulus: 84264263070.73099 Pa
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
  mu_d: 0.012450511440373256
  a1: 1.359482163412252
  a2: 0.007285464894628421
  velocity_scale: 0.2 rad/s
  lobes: 0
  lobe_amplitude: 0 m
  rop_law: none
model:
  segment_length: 0.25 m
  bha_segment_length: 0.02 m
  torsional_damping: 0.0 N*m*s/rad/m
  axial_damping: 5.0 N*s/m/m
  structural_damping: 0.034136254418002235 s
  initial_state: on_bottom
  initial_rotation: true
solver:
  frame: 0.002 s
  setpoint_ramp: 0.002 s
  rtol: 0.0001
  atol: 1.0e-06
