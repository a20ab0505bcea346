# Vertical 5000 m well drilled with a PDC-like bit at low RPM and high WOB: the velocity-weakening bit
# torque against a stiff top-drive speed controller drives a torsional stick-slip limit cycle near the
# first torsional period of the string with its BHA (7.4 s here; the cycle 7.7 s). The bit friction law
# is `karnopp` (static mu_s 0.23, kinetic mu_k 0.06, Stribeck decay over 3 rad/s: about eq. 19's peak
# and its value at 60 rpm with mu_d 0.06), so the bit really stops and holds for about a third of each
# cycle; `friction_law: eq19` gives the paper's regularised law, whose bit only slows to about 1.4 rpm.
# Bench scene of `drill-twin bench twin`. Dimensions: a common 8.5 in hole set-up (the paper gives none).
name: stick_slip_vertical_5000m
well:
  profile: vertical
  total_md: 5000 m
hole:
  - {type: cased, top: 0 m, bottom: 2000 m, diameter: 8.681 in, friction: 0.2}
  - {type: open, top: 2000 m, bottom: 5000 m, diameter: 8.5 in, friction: 0.25}
string:                      # from the bit up
  - {type: bit, length: 0.3 m, od: 8.5 in, mass: 60 kg}
  - {type: collar, length: 180 m, od: 6.5 in, id: 2.8125 in}
  - {type: hwdp, length: 120 m, od: 5 in, id: 3 in, linear_weight: 49.3 lbf/ft, tool_joint_od: 6.5 in}
  - {type: drill_pipe, length: fill, od: 5 in, id: 4.276 in, linear_weight: 19.5 lbf/ft,
     tool_joint_od: 6.625 in}
fluid:
  density: 1.2 sg
operation:
  rpm: 60 rpm
  wob: 120 kN
  block_weight: 350 kN
rig:
  top_drive_mode: rpm
  torque_limit: 60 kN*m        # drive current limit at the quill, ~1000 hp top drive (never reached here)
bit_rock:
  friction_law: karnopp
  mu_s: 0.23
  mu_k: 0.06
  stribeck_velocity: 3 rad/s
  mu_d: 0.06                   # eq. 19 (friction_law: eq19)
  lobes: 3
  lobe_amplitude: 0 mm
  rop_law: depth_of_cut
  rop_coefficient: 4.0e-8 m/N
model:
  segment_length: 10 m
  bha_segment_length: 5 m
  initial_state: on_bottom
  initial_rotation: false
setpoints:
  hook_velocity: 0.0048 m/s     # about the ROP of 120 kN at 60 rpm with this rop_coefficient
solver:
  rtol: 1.0e-4
  atol: 1.0e-6
