# Small fast scene for the node's DDS tests: 1000 m vertical well, short BHA, coarse segments (few states),
# on bottom with 60 kN WOB and rotating at 80 rpm from the start, top drive in speed-controller mode.
name: node_test_short
well:
  profile: vertical
  total_md: 1000 m
hole:
  - {type: cased, top: 0 m, bottom: 500 m, diameter: 8.681 in, friction: 0.2}
  - {type: open, top: 500 m, bottom: 1000 m, diameter: 8.5 in, friction: 0.25}
string:
  - {type: bit, length: 0.3 m, od: 8.5 in, mass: 60 kg}
  - {type: collar, length: 90 m, od: 6.5 in, id: 2.8125 in}
  - {type: drill_pipe, length: fill, od: 5 in, id: 4.276 in, linear_weight: 19.5 lbf/ft, tool_joint_od: 6.625 in}
fluid:
  density: 1.2 sg
operation:
  rpm: 80 rpm
  wob: 60 kN
  block_weight: 300 kN
rig:
  top_drive_mode: rpm
model:
  segment_length: 50 m
  bha_segment_length: 30 m
  initial_state: on_bottom
  initial_rotation: true
setpoints:
  hook_velocity: 0.0 m/s
