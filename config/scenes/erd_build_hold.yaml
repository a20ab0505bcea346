# Extended-reach build-and-hold well of the paper's case 1 (Cheng et al. 2013, section 3):
# kick-off at 500 m, build 3 deg/30 m to 78.3 deg, hold to 4000 m MD. The paper gives no string
# dimensions; these are a common 8.5 in hole set-up.
name: erd_build_hold
well:
  profile: build_and_hold
  kickoff_md: 500 m
  build_rate: 3 deg/30m
  max_inclination: 78.3 deg
  azimuth: 0 deg
  total_md: 4000 m
  station_interval: 10 m
hole:
  - {type: cased, top: 0 m, bottom: 1500 m, diameter: 8.681 in, friction: 0.25}
  - {type: open, top: 1500 m, bottom: 4000 m, diameter: 8.5 in, friction: 0.25}
string:                      # from the bit up
  - {type: bit, length: 0.3 m, od: 8.5 in, mass: 60 kg}
  - {type: collar, length: 120 m, od: 6.5 in, id: 2.8125 in}
  - {type: hwdp, length: 140 m, od: 5 in, id: 3 in, linear_weight: 49.3 lbf/ft, tool_joint_od: 6.5 in}
  - {type: drill_pipe, length: fill, od: 5 in, id: 4.276 in, linear_weight: 19.5 lbf/ft,
     tool_joint_od: 6.625 in}
fluid:
  density: 1.2 sg
operation:
  hook_speed: 18 m/min
  rpm: 50 rpm
  wob: 80 kN
  bit_torque: 4 kN*m
  block_weight: 350 kN
