# Calibrated by drill-twin calibrate on run175.mcap, window 0:20 s, outputs bit_rpm, bit_torque_nm
# (2026-12-15; cost 0.6009 -> 0.5634, 14 evaluations)
# from scene config/scenes/ritto_testrig_identified_lugre_dwell_slip.yaml (see its comments for the physics); objective trajectory, drive filter {'despike_s': 0.0, 'lowpass_hz': 10.0}
#   bit_rock.mu_s = 0.0862655 +- 0.003 (start 0.0861)
#   bit_rock.mu_k = 0.0281618 +- 0.0016 (start 0.0281)
#   bit_rock.bristle_stiffness = 37.6161 +- 2.6 1/rad (start 37.6)
#   bit_rock.bristle_damping = 0.139046 +- 0.0094 s/rad (start 0.139)
#   bit_rock.dwell_gain = 0.0360575 +- 0.0015 (start 0.036)
#   bit_rock.dwell_time = 0.0220438 +- 0.0023 s (start 0.022)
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
  friction_law: lugre_dwell
  mu_s: 0.08626551296870943
  mu_k: 0.028161832380141104
  stribeck_velocity: 43.6 rad/s
  bristle_stiffness: 37.616083348114664 1/rad
  bristle_damping: 0.139045720039728 s/rad
  bristle_damping_velocity: 1.0 rad/s
  viscous_friction: 0 N*m*s/rad
  dwell_gain: 0.03605754451112127
  dwell_time: 0.02204378254461603 s
  dwell_slip: 1.0e-2 rad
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
