# S-shaped (build, hold, drop) well: kick-off 600 m, build 2.5 deg/30m to 35 deg, hold 800 m,
# drop 2 deg/30m to 5 deg, then down to 3200 m MD. Azimuth 45 deg (north-east).
name: s_shaped
well:
  profile: s_shaped
  kickoff_md: 600 m
  build_rate: 2.5 deg/30m
  max_inclination: 35 deg
  hold_length: 800 m
  drop_rate: 2 deg/30m
  final_inclination: 5 deg
  azimuth: 45 deg
  total_md: 3200 m
  station_interval: 30 m
hole:
  - {type: cased, top: 0 m, bottom: 1800 m, diameter: 8.681 in, friction: 0.22}   # 9 5/8 in 47 lb/ft
  - {type: open, top: 1800 m, bottom: 3200 m, diameter: 8.5 in, friction: 0.30}
string:                      # from the bit up
  - {type: bit, length: 0.3 m, od: 8.5 in, mass: 60 kg}
  - {type: motor, length: 9 m, od: 6.75 in, id: 2 in}
  - {type: mwd, length: 10 m, od: 6.75 in, id: 2.8125 in}
  - {type: collar, length: 90 m, od: 6.5 in, id: 2.8125 in}
  - {type: jar, length: 10 m, od: 6.5 in, id: 2.75 in}
  - {type: hwdp, length: 140 m, od: 5 in, id: 3 in, linear_weight: 49.3 lbf/ft, tool_joint_od: 6.5 in}
  - {type: drill_pipe, length: fill, od: 5 in, id: 4.276 in, linear_weight: 19.5 lbf/ft,
     tool_joint_od: 6.625 in}
fluid:
  density: 10.5 ppg
operation:
  hook_speed: 0.3 m/s
  rpm: 60
  wob: 20 klbf
  bit_torque: 3000 ft-lbf
  block_weight: 300 kN
