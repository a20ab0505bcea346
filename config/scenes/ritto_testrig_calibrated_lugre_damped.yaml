# Calibrated by drill-twin calibrate on run175.mcap, window 0:20 s, outputs bit_rpm, bit_torque_nm
# (2026-12-15; cost 0.1106 -> 0.1069, 18 evaluations)
# from scene config/scenes/ritto_testrig_identified_lugre_damped.yaml (see its comments for the physics); objective features, drive filter {'despike_s': 0.0, 'lowpass_hz': 10.0}
#   bit_rock.mu_s = 0.0865479 +- 0.0025 (start 0.0862)
#   bit_rock.mu_k = 0.01589 +- 0.0056 (start 0.0178)
#   bit_rock.bristle_stiffness = 75.3021 +- 58 1/rad (start 100)
#   bit_rock.bristle_damping = 0.027435 +- 0.032 s/rad (start 0.23)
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
  friction_law: lugre
  mu_s: 0.08654791940798043
  mu_k: 0.015889952366617124
  stribeck_velocity: 43.6 rad/s
  bristle_stiffness: 75.30210390319834 1/rad
  bristle_damping: 0.027435048802258007 s/rad
  bristle_damping_velocity: 1.0 rad/s
  viscous_friction: 0 N*m*s/rad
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
