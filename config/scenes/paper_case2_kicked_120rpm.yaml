# Variant of paper_case2_kicked.yaml at 120 rpm (top drive) instead of the paper's 60 rpm: the same kick sets the collars
# in backward whirl that lasts (docs/PAPER_CASES.md). Variant of paper_case2_directional.yaml (same well, string, bit
# and solver; see that file): the collars get a
# lateral kick instead of the mass imbalance, to see whether backward whirl is an attractor that needs a trigger.
# The paper's case 2 (Cheng et al. 2013, section 3): a directional well, kick-off at 300 m, build at
# 6 deg/30 m to 60 deg (reached at 600 m MD), hold to 1000 m MD; the string drills on bottom with the
# ANCF rung (model.fidelity: ancf) so WOB fluctuation, top-drive and bit RPM and the lateral motion at
# MD 900, 919 and 930 m come from the string in its hole.
# The paper gives no string dimensions; these are a common 8.5 in hole set-up (stated here):
#   bit 8.5 in, 0.3 m, 60 kg; drill collars 6.5 in OD x 2.8125 in ID, 90 m (MD 910-1000 m: the orbits at
#   919 and 930 m are on the collars, the one at 900 m on the HWDP); HWDP 5 in x 3 in, 49.3 lbf/ft, tool
#   joints 6.5 in, 90 m; drill pipe 5 in x 4.276 in, 19.5 lbf/ft, tool joints 6.625 in, to surface.
#   Mud 1.2 sg; 8.681 in casing to 500 m, 8.5 in open hole below.
name: paper_case2_kicked_120rpm
well:
  profile: build_and_hold
  kickoff_md: 300 m
  build_rate: 6 deg/30m
  max_inclination: 60 deg
  azimuth: 0 deg
  total_md: 1000 m
  station_interval: 10 m
hole:
  - {type: cased, top: 0 m, bottom: 500 m, diameter: 8.681 in, friction: 0.25}
  - {type: open, top: 500 m, bottom: 1000 m, diameter: 8.5 in, friction: 0.3}
string:                      # from the bit up
  - {type: bit, length: 0.3 m, od: 8.5 in, mass: 60 kg}
  - {type: collar, length: 90 m, od: 6.5 in, id: 2.8125 in}
  - {type: hwdp, length: 90 m, od: 5 in, id: 3 in, linear_weight: 49.3 lbf/ft, tool_joint_od: 6.5 in}
  - {type: drill_pipe, length: fill, od: 5 in, id: 4.276 in, linear_weight: 19.5 lbf/ft,
     tool_joint_od: 6.625 in}
fluid:
  density: 1.2 sg
operation:
  rpm: 120 rpm
  wob: 60 kN
  block_weight: 350 kN
rig:
  top_drive_mode: rpm
bit_rock:
  friction_law: eq19
  mu_d: 0.06
  lobes: 3
  lobe_amplitude: 0.02 mm      # roller-cone lobes: WOB fluctuation at 3 x the bit speed (k_c s0 = 10 kN)
  rop_law: depth_of_cut
  rop_coefficient: 4.0e-8 m/N
contact:
  stiffness: 1.0e7 N/m
  damping: 1.0e3 N*s/m
model:
  fidelity: ancf
  segment_length: 10 m
  bha_segment_length: 5 m
  initial_state: on_bottom
  initial_rotation: true
setpoints:
  hook_velocity: 0.0044 m/s     # about the ROP of 60 kN at 120 rpm with this rop_coefficient
solver:
  method: ida
  max_order: 2
  rtol: 1.0e-4
  atol: 1.0e-6
  setpoint_ramp: 0.01 s         # setpoint changes as one-frame ramps: no IDA restart (a restart costs ~100 ms of CPU)
  linear_solver: band           # SUNDIALS' band LU: a Jacobian refresh ~3.5 ms of CPU beyond its fill, SuperLU_MT ~16 ms (bench ancf-frames)
outputs:
  orbit_md: [900 m, 919 m, 930 m]   # the paper's fig. 5(c) orbits (simulate --plot: FILE_orbits.png)
# Lateral excitation (physics/lateral_excitation.py, law lateral_kick): one raised-cosine force pulse at each
# collar node (MD 915-995 m, 5 m elements), tangential to the collar's offset from the hole axis and against the
# spin (backward), starting at t = 2 s while the bit spins, 0.1 s long: 20 kN peak, impulse 1 kN s per node
# (17 kN s over the 90 m of collars, about 1.1 m/s of lateral speed if the 15 t of collars and added mass took it all; measured: the
# collars whirl backward at once, rolling; at 60 rpm for about 1 s, then they fall back to the low side; at 120 rpm
# (paper_case2_kicked_120rpm.yaml) the whirl lasts, docs/PAPER_CASES.md).
excitation:
  law: lateral_kick
  md: [915 m, 920 m, 925 m, 930 m, 935 m, 940 m, 945 m, 950 m, 955 m, 960 m, 965 m, 970 m, 975 m, 980 m, 985 m, 990 m, 995 m]
  force: 20 kN
  start: 2 s
  duration: 0.1 s
  direction: backward
