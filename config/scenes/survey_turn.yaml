# A well given by survey stations (MD, inclination, azimuth) instead of a generator: it builds and turns
# through north (azimuth 340 deg -> 20 deg). Stations may be mappings or [md, inc, azi] lists; bare
# numbers are m and degrees.
name: survey_turn
well:
  survey:
    - {md: 0 m, inc: 0 deg, azi: 0 deg}
    - {md: 400 m, inc: 0 deg, azi: 0 deg}
    - {md: 700 m, inc: 15 deg, azi: 340 deg}
    - [1000, 30, 350]
    - [1300, 40, 5]
    - [1600, 42, 20]
    - [2500, 42, 20]
hole:
  - {type: cased, top: 0 m, bottom: 1000 m, diameter: 8.681 in, friction: 0.25}
  - {type: open, top: 1000 m, bottom: 2500 m, diameter: 8.5 in, friction: 0.3}
string:
  - {type: bit, length: 0.3 m, od: 8.5 in, mass: 60 kg}
  - {type: collar, length: 150 m, od: 6.5 in, id: 2.8125 in}
  - {type: drill_pipe, length: fill, od: 5 in, id: 4.276 in, linear_weight: 19.5 lbf/ft, tool_joint_od: 6.625 in}
fluid:
  density: 1.2 sg
operation:
  rpm: 60 rpm
  wob: 50 kN
  bit_torque: 3 kN*m
  block_weight: 300 kN
