# Horizontal well: kick-off 1500 m, build 6 deg/30m to 90 deg (end of build at 1950 m MD),
# 1550 m lateral to 3500 m MD. The lateral is where a pushed (sliding) string buckles.
name: horizontal
well:
  profile: horizontal
  kickoff_md: 1500 m
  build_rate: 6 deg/30m
  max_inclination: 90 deg
  azimuth: 120 deg
  total_md: 3500 m
  station_interval: 10 m
hole:
  - {type: cased, top: 0 m, bottom: 2000 m, diameter: 6.276 in, friction: 0.20}   # 7 in 26 lb/ft
  - {type: open, top: 2000 m, bottom: 3500 m, diameter: 6.125 in, friction: 0.30}
string:                      # from the bit up
  - {type: bit, length: 0.25 m, od: 6.125 in, mass: 30 kg}
  - {type: motor, length: 8 m, od: 4.75 in, id: 1.5 in}
  - {type: mwd, length: 10 m, od: 4.75 in, id: 2.25 in}
  - {type: drill_pipe, length: fill, od: 4 in, id: 3.34 in, linear_weight: 14 lbf/ft,
     tool_joint_od: 5.25 in}
fluid:
  density: 1.1 sg
operation:
  hook_speed: 18 m/min
  rpm: 60 rpm
  wob: 60 kN
  bit_torque: 2.5 kN*m
  block_weight: 250 kN
