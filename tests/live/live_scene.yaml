# Small scene for the live-view tests: 2000 m vertical well, coarse segments (few states, cheap in real
# time), drilling at 120 kN WOB with the top drive in voltage mode. At 200 V (about 40 rpm) the
# velocity-weakening bit torque drives torsional stick-slip; at 700 V (about 150 rpm) it dies out.
name: live_view_test
well:
  profile: vertical
  total_md: 2000 m
hole:
  - {type: cased, top: 0 m, bottom: 1000 m, diameter: 8.681 in, friction: 0.2}
  - {type: open, top: 1000 m, bottom: 2000 m, diameter: 8.5 in, friction: 0.25}
string:
  - {type: bit, length: 0.3 m, od: 8.5 in, mass: 60 kg}
  - {type: collar, length: 180 m, od: 6.5 in, id: 2.8125 in}
  - {type: drill_pipe, length: fill, od: 5 in, id: 4.276 in, linear_weight: 19.5 lbf/ft, tool_joint_od: 6.625 in}
fluid:
  density: 1.2 sg
operation:
  rpm: 40 rpm
  wob: 120 kN
  block_weight: 300 kN
rig:
  top_drive_mode: voltage
bit_rock:
  mu_d: 0.06
  lobes: 3
  lobe_amplitude: 0 mm
model:
  torsional_damping: 0.08 N*m*s/rad/m
  segment_length: 100 m
  bha_segment_length: 45 m
  initial_state: on_bottom
  initial_rotation: true
setpoints:
  hook_velocity: 0.0 m/s
  motor_voltage: 200 V
