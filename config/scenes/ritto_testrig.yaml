# Laboratory drill-string test rig of Real, Lobo, Ritto & Pinto (J. Pet. Sci. Eng. 170, 2018, 755-762) and
# Lobo, Ritto, Castello & de Souza (Int. J. Mech. Sci. 177, 2020, 105578): a DC motor turns the top of a
# short slender steel shaft; at its lower end a steel disc (the "bit") is pressed by a friction brake pad
# (the normal force is the WOB). Stick-slip at about 2.6 Hz (../shared/data/ritto-testrig/README.md).
#
# Modelled with the axial-torsional model as a 1 m string of 4 segments plus a 20 mm disc, the measured
# top speed imposed kinematically (the motor yields under load, so its speed is an input, not a setpoint)
# and the pad held at a constant normal force (hoist kinematic at rest, contact preloaded to the mean WOB).
#
# Where the numbers come from (the papers' parameter tables were not at hand, so nothing here is quoted
# from them):
# - Shaft stiffness and disc inertia: identified from run 175 itself (first 20 s) by regressing the
#   measured bit torque on the shaft twist (integral of top minus bit speed, high-passed) and the bit
#   acceleration: k = 4.0 N m/rad, J = 0.0050 kg m^2 (first torsional mode 4.4 Hz, above the 2.7 Hz
#   stick-slip, which matches the bit/top speed amplitude ratio of about 1.5). A 1 m steel shaft
#   (G = 79.3 GPa) has that stiffness at 4.76 mm diameter (k = G pi d^4 / 32 L); a steel disc of 20 mm
#   with J = 0.0050 kg m^2 is 134 mm across. Length and diameters are thus equivalent values chosen to give
#   the identified k and J, not measured dimensions.
# - Brake: WOB 573 N is the mean measured WOB; the pad radius 50 mm is a plausible value (only the product
#   radius x mu_d matters). The velocity-weakening law (eq. 19) starts from a fit to the measured torque-speed
#   cloud (0-20 s), velocity_scale 0.2 rad/s sets how sharply the torque builds up at stick; mu_d, a1, a2
#   are then calibrated with `drill-twin calibrate` (README).
# - Damping: Kelvin-Voigt structural damping 0.02 s gives the first mode about 28 % damping, a start value
#   for calibration (the shaft couplings and brake dominate the rig's damping, not the steel).
# - The disc is rigid for the rig's dynamics: its 2 cm element gets a shear modulus 1e-4 of steel's, which
#   still puts its own torsional mode at about 500 Hz (100x the shaft's 4.4 Hz) and twists it 0.3 mrad
#   under 4 N m, instead of steel's 50 kHz mode that a stuck disc (karnopp law) would make the solver resolve.
# - Hookload: the twin reports the axial force at the shaft's top support, about -554 N: the shaft and disc
#   weigh about 20 N and the brake pushes the disc up with the WOB (573 N), so the support holds the shaft
#   down (compression, negative). That is the rig's physics, not an error; the rig logged no hookload.
# - Replay drives the brake with the measured WOB (imposed at the disc), as it drives the top speed.
# Replay it with `--lowpass 10` (zero-phase, mean-preserving): the top-speed sensor shows 10-15 ms dips to
# about -200 rpm and, while the rig is stalled (28.1-29.5 s), chatters at 25 Hz around zero; a median
# despike would bias that spell's mean speed upwards. The calibrated scene is ritto_testrig_calibrated.yaml.
name: ritto_testrig
well:
  profile: vertical
  total_md: 1.02 m
hole:
  - {type: open, top: 0 m, bottom: 1.02 m, diameter: 0.2 m, friction: 0.0}   # no wall contact
string:                      # from the bit up
  - {type: bit, length: 0.02 m, od: 0.134 m, shear_modulus: 7.93e6 Pa}   # the disc, steel (rigid: see above)
  - {type: drill_pipe, length: fill, od: 4.76 mm, id: 0 mm}   # the shaft, steel
fluid:
  density: 1.2 kg/m^3        # air
operation:
  rpm: 80 rpm                # replay starts the string at the measured top speed instead
  wob: 573 N
  block_weight: 0 N
rig:
  hoist_mode: kinematic      # the shaft's top is held axially
  top_drive_mode: kinematic  # measured top speed imposed
  tracking_time: 0.005 s
  quill_inertia: 0.0 kg*m^2  # top inertia does not enter with the top speed imposed
  rotor_inertia: 0.0 kg*m^2
  gear_ratio: 1.0
bit_rock:
  bit_radius: 0.05 m
  friction_law: karnopp      # static/kinetic: the disc really sticks (the data hold 3.9 N m at rest, 28-29.5 s)
  mu_s: 0.115                # start values from the torque / (WOB r) against bit speed cloud of 0-20 s:
  mu_k: 0.04                 #   0.09-0.11 below 50 rpm, 0.062 at 100-150 rpm, 0.051 above 150 rpm
  stribeck_velocity: 8 rad/s
  mu_d: 0.029                # eq. 19 (friction_law: eq19)
  a1: 0.48
  a2: 0.0079
  velocity_scale: 0.2 rad/s
  lobes: 0
  lobe_amplitude: 0 m
  rop_law: none              # a brake, not a cutter: the disc does not advance
model:
  segment_length: 0.25 m
  bha_segment_length: 0.02 m
  torsional_damping: 0.0 N*m*s/rad/m
  axial_damping: 5.0 N*s/m/m
  structural_damping: 0.02 s
  initial_state: on_bottom
  initial_rotation: true
solver:
  frame: 0.002 s             # 500 Hz; the data are 1 kHz, stick-slip 2.7 Hz
  setpoint_ramp: 0.002 s     # the measured top speed is followed as a piecewise-linear input
  rtol: 1.0e-4
  atol: 1.0e-6
