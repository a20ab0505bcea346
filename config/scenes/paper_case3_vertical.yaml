# The paper's case 3 (Cheng et al. 2013, section 3.3): dynamic buckling of a rotating string in a
# vertical well while the WOB is raised from 80 to 150 kN, on the ANCF rung (model.fidelity: ancf).
# The paper gives no string dimensions; these are a common 8.5 in hole set-up (stated here), kept at
# 1500 m so the ANCF run fits this project's CPU budget:
#   bit 8.5 in, 0.3 m, 60 kg; drill collars 6.5 in OD x 2.8125 in ID, 90 m (buoyed weight about 100 kN,
#   so any WOB above it puts the HWDP into compression too); HWDP 5 in x 3 in, 49.3 lbf/ft, tool joints
#   6.5 in, 140 m; drill pipe 5 in x 4.276 in, 19.5 lbf/ft, tool joints 6.625 in, to surface.
#   Mud 1.2 sg; 8.681 in casing to 800 m (friction 0.25), 8.5 in open hole below (friction 0.3).
#   Rotating at 60 rpm, no ROP (rop_law: none), so lowering the hook raises the WOB.
# A perfectly vertical hole leaves the compressed straight string on its axis (an unstable equilibrium past
# Wu & Juvkam-Wold's 2.55 (E I w^2)^(1/3)): contact.imperfection below (1 mm) takes the static start off it
# along the lowest buckling mode, so the run starts buckled at operation.wob and raises the WOB by lowering
# the hook: config/scenes/paper_case3_vertical_wob_ramp.csv (lowered 26 s, to 150 kN) with
# `simulate --setpoints` (see docs/PAPER_CASES.md).
name: paper_case3_vertical
well:
  profile: vertical
  total_md: 1500 m
  station_interval: 10 m
hole:
  - {type: cased, top: 0 m, bottom: 800 m, diameter: 8.681 in, friction: 0.25}
  - {type: open, top: 800 m, bottom: 1500 m, diameter: 8.5 in, friction: 0.3}
string:                      # from the bit up
  - {type: bit, length: 0.3 m, od: 8.5 in, mass: 60 kg}
  - {type: collar, length: 90 m, od: 6.5 in, id: 2.8125 in}
  - {type: hwdp, length: 140 m, od: 5 in, id: 3 in, linear_weight: 49.3 lbf/ft, tool_joint_od: 6.5 in}
  - {type: drill_pipe, length: fill, od: 5 in, id: 4.276 in, linear_weight: 19.5 lbf/ft,
     tool_joint_od: 6.625 in}
fluid:
  density: 1.2 sg
operation:
  rpm: 60 rpm
  wob: 80 kN
  block_weight: 350 kN
rig:
  top_drive_mode: rpm
bit_rock:
  friction_law: eq19
  mu_d: 0.06
  rop_law: none
contact:
  stiffness: 1.0e7 N/m
  damping: 1.0e3 N*s/m
  imperfection: 1 mm          # hole-axis symmetry breaker of the static start (default 0: a perfect hole)
model:
  fidelity: ancf
  segment_length: 10 m
  bha_segment_length: 5 m
  initial_state: on_bottom
  initial_rotation: true
setpoints:
  hook_velocity: 0 m/s
solver:
  method: ida
  max_order: 2
  linear_solver: band           # SUNDIALS' band LU: the first second 1.55x faster than sparse (SuperLU_MT), as case 2
  rtol: 1.0e-4
  atol: 1.0e-6
