# Vertical well, 3000 m: the simplest check of the soft-string model (hookload = buoyed string weight
# plus block weight; no friction drag, no torque off bottom). Also the case-3 set-up of the paper
# (Cheng et al. 2013, section 3: dynamic buckling in a vertical well under 80-150 kN WOB).
name: vertical
well:
  profile: vertical
  total_md: 3000 m
  station_interval: 30 m
hole:
  - {type: cased, top: 0 m, bottom: 2000 m, diameter: 12.347 in, friction: 0.20}   # 13 3/8 in casing
  - {type: open, top: 2000 m, bottom: 3000 m, diameter: 12.25 in, friction: 0.30}
string:                      # from the bit up
  - {type: bit, length: 0.4 m, od: 12.25 in, mass: 150 kg}
  - {type: stabilizer, length: 2 m, od: 8 in, id: 2.8125 in, tool_joint_od: 12.125 in}
  - {type: collar, length: 180 m, od: 8 in, id: 2.8125 in, linear_weight: 147 lbf/ft}
  - {type: hwdp, length: 110 m, od: 5 in, id: 3 in, linear_weight: 49.3 lbf/ft, tool_joint_od: 6.5 in}
  - {type: drill_pipe, length: fill, od: 5 in, id: 4.276 in, linear_weight: 19.5 lbf/ft,
     tool_joint_od: 6.625 in}
fluid:
  density: 1.15 sg
operation:
  hook_speed: 18 m/min
  rpm: 80 rpm
  wob: 150 kN
  bit_torque: 6 kN*m
  block_weight: 400 kN
