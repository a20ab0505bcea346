"""Scene sections of the dynamic models and the twin: rig (hoist, top drive), bit_rock, model, solver.

Registered in `drill_twin.scene.model.EXTRA_SECTIONS`; each is a declarative field table (SI inside).
Motor values are illustrative of a ~1000 hp DC top drive (orders as in Yigit & Christoforou 2006).
"""
from __future__ import annotations

from drill_twin.scene.schema import Field

TOP_DRIVE_MODES = ("rpm", "voltage", "kinematic")
HOIST_MODES = ("line", "kinematic")
FIDELITIES = ("soft_string", "axial_torsional", "ancf", "hybrid", "auto")
ROP_LAWS = ("none", "depth_of_cut")
INITIAL_STATES = ("off_bottom", "on_bottom")
CONTACT_NORMALS = ("live", "frozen")
METHODS = ("cvode", "ida")
MASS_FORMS = ("consistent", "lumped")  # model.mass (ancf rung; drill_twin.models.ancf_explicit)
JACOBIANS = ("numba_fd", "sundials_dq")
LINEAR_SOLVERS = ("auto", "sparse", "band", "lapack_band")  # solver.linear_solver (residual-form rungs on IDA)

RIG_FIELDS = [
    Field("hoist_mode", kind=str, default="line", check=("choice", HOIST_MODES),
          doc="line: hook velocity through drill-line stiffness; kinematic: top velocity imposed"),
    Field("drill_line_stiffness", "N/m", default=2.0e7, check="positive", attr="drill_line_stiffness_n_m",
          doc="drill line and derrick in series, at the hook"),
    Field("drill_line_damping", "N*s/m", default=1.0e5, check="nonneg", attr="drill_line_damping_n_s_m"),
    Field("top_drive_mode", kind=str, default="rpm", check=("choice", TOP_DRIVE_MODES),
          doc="rpm: PI speed controller; voltage: motor voltage input; kinematic: surface RPM imposed"),
    Field("motor_resistance", "ohm", default=0.01, check="positive", attr="motor_resistance_ohm"),
    Field("motor_inductance", "H", default=0.005, check="positive", attr="motor_inductance_h"),
    Field("motor_constant", "N*m/A", default=6.0, check="positive", attr="motor_constant_nm_a",
          doc="torque per current = back-EMF per motor speed (V s/rad)"),
    Field("gear_ratio", "dimensionless", default=7.2, check="positive", attr="gear_ratio"),
    Field("rotor_inertia", "kg*m^2", default=23.0, check="nonneg", attr="rotor_inertia_kg_m2",
          doc="motor rotor J_m (enters as n^2 J_m at the quill)"),
    Field("quill_inertia", "kg*m^2", default=500.0, check="nonneg", attr="quill_inertia_kg_m2",
          doc="gearbox output, quill and saver sub, J_r1"),
    Field("rotor_damping", "N*m*s/rad", default=50.0, check="nonneg", attr="rotor_damping_nm_s_rad"),
    Field("speed_kp", "V*s/rad", default=30.0, check="nonneg", attr="speed_kp_v_s_rad",
          doc="PI speed controller, voltage per quill speed error"),
    Field("speed_ki", "V/rad", default=60.0, check="nonneg", attr="speed_ki_v_rad"),
    Field("torque_limit", "N*m", default=60.0e3, check="nonneg", attr="torque_limit_nm",
          doc="drive current limit as torque at the quill, n K_m I_max (a ~1000 hp top drive gives 50-70 "
              "kN m; drillers often set it lower); the motor stalls there. 0: no limit"),
    Field("current_limit_time", "s", default=0.02, check="positive", attr="current_limit_time_s",
          doc="time constant with which the converter's current-limit loop holds the current at its limit"),
    Field("tracking_time", "s", default=0.01, check="positive", attr="tracking_time_s",
          doc="time constant with which kinematic boundaries follow their setpoint"),
]

BIT_ROCK_FIELDS = [
    Field("contact_stiffness", "N/m", default=5.0e8, check="positive", attr="contact_stiffness_n_m",
          doc="k_c of eq. 18"),
    Field("contact_damping", "N*s/m", default=0.0, check="nonneg", attr="contact_damping_n_s_m"),
    Field("contact_smoothing", "m", default=2.0e-5, check="positive", attr="contact_smoothing_m",
          doc="width of the smooth contact onset (softplus)"),
    Field("lobes", kind=int, default=3, check=("range", 0, 100), doc="bottom-hole lobes per revolution (3: roller cone)"),
    Field("lobe_amplitude", "m", default=0.0, check="nonneg", attr="lobe_amplitude_m", doc="s0 of eq. 18"),
    Field("bit_radius", "m", default=None, check="positive", attr="bit_radius_m", doc="default: bit OD / 2"),
    Field("mu_d", "dimensionless", default=0.05, check="nonneg", attr="mu_d", doc="eq. 19"),
    Field("a1", "dimensionless", default=9.5, check="nonneg", attr="a1"),
    Field("a2", "dimensionless", default=2.2, check="nonneg", attr="a2"),
    Field("velocity_scale", "rad/s", default=1.0, check="positive", attr="velocity_scale_rad_s",
          doc="unit of w in eq. 19 (the paper: 1 rad/s)"),
    Field("friction_law", kind=str, default="eq19",
          doc="bit friction law by name (drill_twin/physics/friction_laws.py): eq19 = the paper's eq. 19 "
              "(mu_d, a1, a2, velocity_scale; no torque at rest, a stuck bit creeps); karnopp = static mu_s "
              "and kinetic mu_k with a Stribeck decay over stribeck_velocity, holds a stopped bit while the "
              "applied torque is below WOB r_b mu_s; karnopp_dwell = karnopp whose static limit grows with "
              "the time at rest, mu_s + dwell_gain ln(1 + t / dwell_time) (Dieterich's ageing); karnopp_rising = "
              "karnopp whose static limit (and the top of its Stribeck curve) rises with the time at rest and "
              "saturates, mu_s + dwell_gain t / (t + dwell_time) (Armstrong-Helouvry 1994); lugre = LuGre bristle law "
              "(Canudas de Wit 1995): bristle_stiffness, bristle_damping, viscous_friction and karnopp's Stribeck "
              "curve (mu_s, mu_k, stribeck_velocity); holds a stopped bit up to WOB r_b mu_s, creeps off zero; "
              "lugre_dwell = lugre whose static level rises with the time at rest and saturates, mu_s + dwell_gain "
              "(1 - exp(-t / dwell_time)); rate_state = rate-and-state friction (Rice, Lapusta & Ranjith 2001): "
              "rate_coefficient asinh(w / (2 creep_velocity) exp(Psi / rate_coefficient)), Psi karnopp's Stribeck "
              "curve plus dwell_gain ln(1 + theta / dwell_time), theta the contact age (Dieterich's ageing, "
              "dwell_slip D_c): friction rising as ln(slip rate): a loaded bit creeps, faster the harder it is pushed, instead of "
              "breaking away at a fixed limit"),
    Field("mu_s", "dimensionless", default=0.2, check="nonneg", attr="mu_s",
          doc="static bit friction coefficient (karnopp): holding torque WOB r_b mu_s"),
    Field("mu_k", "dimensionless", default=0.1, check="nonneg", attr="mu_k",
          doc="kinetic bit friction coefficient (karnopp), reached well above stribeck_velocity"),
    Field("stribeck_velocity", "rad/s", default=1.0, check="positive", attr="stribeck_velocity_rad_s",
          doc="bit speed over which the friction decays from mu_s to mu_k (karnopp)"),
    Field("stick_velocity", "rad/s", default=0.05, check="positive", attr="stick_velocity_rad_s",
          doc="width of the stick band (karnopp): below it the bit is held, above it slides; rate_state: w_r, the "
              "speed below which its friction is viscous (its regularisation at rest; e.g. 1e-3 rad/s)"),
    Field("stick_time", "s", default=1.0e-3, check="positive", attr="stick_time_s",
          doc="time constant with which a stuck bit is brought to rest and held (karnopp)"),
    Field("dwell_gain", "dimensionless", default=0.0, check="nonneg", attr="dwell_gain",
          doc="karnopp_dwell: growth of the static coefficient per e-fold of the time at rest (Dieterich's A); "
              "karnopp_rising, lugre_dwell: its whole rise, mu_s at infinite dwell minus mu_s; rate_state: b, the ageing "
              "b ln(1 + theta / dwell_time)"),
    Field("dwell_time", "s", default=0.01, check="positive", attr="dwell_time_s",
          doc="karnopp_dwell: time at rest after which the static coefficient starts to grow (t0); "
              "karnopp_rising: time at rest at which half the rise is reached (gamma); lugre_dwell: time constant "
              "of the rise (tau: 63 % of it after tau at rest); rate_state: theta_c, the age at which the ageing starts"),
    Field("dwell_slip", "rad", default=1.0e-3, check="positive", attr="dwell_slip_rad",
          doc="karnopp_dwell, karnopp_rising, lugre_dwell, rate_state: slip angle over which a sliding bit forgets "
              "its time at rest (D_c)"),
    Field("bristle_stiffness", "1/rad", default=100.0, check="positive", attr="bristle_stiffness_1_rad",
          doc="lugre: sigma0, friction coefficient per radian of bristle deflection (contact stiffness "
              "WOB r_b sigma0; pre-sliding deflection ~ mu_s / sigma0)"),
    Field("bristle_damping", "s/rad", default=0.0, check="nonneg", attr="bristle_damping_s_rad",
          doc="lugre, lugre_dwell: sigma1, bristle damping (torque WOB r_b sigma1 dz/dt)"),
    Field("bristle_damping_velocity", "rad/s", default=0.0, check="nonneg", attr="bristle_damping_velocity_rad_s",
          doc="lugre, lugre_dwell: speed over which the bristle damping fades, sigma1 exp(-(w / w_d)^2) (damped "
              "at rest, undamped sliding); 0: constant sigma1"),
    Field("viscous_friction", "N*m*s/rad", default=0.0, check="nonneg", attr="viscous_friction_nm_s_rad",
          doc="lugre, lugre_dwell, rate_state: sigma2, viscous bit friction (torque sigma2 w)"),
    Field("rate_coefficient", "dimensionless", default=0.01, check="positive", attr="rate_coefficient",
          doc="rate_state: a, the direct effect, friction gained per e-fold of slip rate (mu ~ Psi + a ln(|w| / "
              "creep_velocity))"),
    Field("creep_velocity", "rad/s", default=0.1, check="positive", attr="creep_velocity_rad_s",
          doc="rate_state: v_c, slip rate at which the friction equals Psi (its Stribeck level plus ageing); a bit "
              "at rest under torque T creeps at 2 v_c exp(-Psi / a) sinh(T / (WOB r_b a))"),
    Field("rop_law", kind=str, default="depth_of_cut", check=("choice", ROP_LAWS)),
    Field("rop_coefficient", "m/N", default=5.0e-8, check="nonneg", attr="rop_coefficient_m_n",
          doc="depth of cut per revolution per newton of WOB above the threshold"),
    Field("wob_threshold", "N", default=0.0, check="nonneg", attr="wob_threshold_n"),
]

MODEL_FIELDS = [
    Field("fidelity", kind=str, default="axial_torsional", check=("choice", FIDELITIES),
          doc="the rung; auto: the cheapest rung that shows what the scene asks for (outputs section; "
              "drill_twin/models/fidelity_choice.py), printed with its reason"),
    Field("ancf_length", kind=str, default="300 m",
          doc="hybrid rung: length of the ANCF part above the bit, a length (300 m) or 'BHA + N m' (the BHA "
              "components' length plus N); the interface snaps to the nearest segment node"),
    Field("segment_length", "m", default=10.0, check="positive", attr="segment_length_m",
          doc="pipe segments (a component's segment_length overrides)"),
    Field("bha_segment_length", "m", default=5.0, check="positive", attr="bha_segment_length_m"),
    Field("torsional_damping", "N*m*s/rad/m", default=0.03, check="nonneg", attr="torsional_damping_nm_s_rad_m",
          doc="viscous torque of the mud per metre of string"),
    Field("axial_damping", "N*s/m/m", default=5.0, check="nonneg", attr="axial_damping_n_s_m_m"),
    Field("structural_damping", "s", default=2.0e-3, check="nonneg", attr="structural_damping_s",
          doc="Kelvin-Voigt (stiffness-proportional) damping: element damper = this x element stiffness; "
              "mode k gets zeta = this x w_k / 2, so high modes are damped and the first ones barely"),
    Field("friction_regularisation", "m/s", default=2.0e-3, check="positive", attr="friction_regularisation_m_s"),
    Field("stribeck_velocity", "m/s", default=0.05, check="positive", attr="stribeck_velocity_m_s"),
    Field("wall_friction_law", kind=str, default="stribeck",
          doc="wall friction law of the axial-torsional rung by name (drill_twin/physics/wall_friction_laws.py): "
              "stribeck = regularised Coulomb-Stribeck from the hole's friction (mu_k) and static_friction "
              "(mu_s), no force at zero slip; karnopp = holds a node at rest while the applied force is "
              "below mu_s N, slides at mu_k N"),
    Field("wall_stick_velocity", "m/s", default=0.01, check="positive", attr="wall_stick_velocity_m_s",
          doc="width of the wall stick band (karnopp wall law)"),
    Field("wall_stick_time", "s", default=1.0e-3, check="positive", attr="wall_stick_time_s",
          doc="time constant with which a stuck node is held at rest (karnopp wall law)"),
    Field("contact_normal", kind=str, default="live", check=("choice", CONTACT_NORMALS),
          doc="live: wall normal force from the path curvature, weight and the live axial force (Johancsik); "
              "frozen: held at the soft-string solution of the initial state"),
    Field("initial_state", kind=str, default="off_bottom", check=("choice", INITIAL_STATES),
          doc="on_bottom: static equilibrium with operation.wob at the bit"),
    Field("off_bottom_clearance", "m", default=0.5, check="nonneg", attr="off_bottom_clearance_m"),
    Field("initial_rotation", kind=bool, default=False,
          doc="start in steady rotation at operation.rpm (else at rest)"),
    Field("mass", kind=str, default=None, check=("choice", MASS_FORMS),
          doc="the ancf rung's mass matrix: consistent (default; residual form on IDA, the paper's DAE/BDF) or "
              "lumped (HRZ, block-diagonal per node: the explicit form y' = f(y) on solver.method cvode, or "
              "IDA on y' - f with ida); other rungs take no model.mass"),
]

SOLVER_FIELDS = [
    Field("method", kind=str, default="cvode", check=("choice", METHODS)),
    Field("rtol", "dimensionless", default=1e-4, check=("range", 1e-12, 1e-1), attr="rtol"),
    Field("atol", "dimensionless", default=1e-6, check="positive", attr="atol",
          doc="absolute tolerance in SI units of each unknown (gap: x 1e-2)"),
    Field("frame", "s", default=0.01, check=("range", 1e-5, 1.0), attr="frame_s",
          doc="output frame of advance() (one real-time step: 10 us to 1 s)"),
    Field("max_step", "s", default=0.0, check="nonneg", attr="max_step_s", doc="0: unbounded"),
    Field("max_order", kind=int, default=None, check=("range", 1, 5),
          doc="highest BDF order (orders 3-5 are not A-stable: lightly damped modes near the imaginary axis "
              "can force small steps; 2 is the A-stable cap); default: the rung's, chosen by `bench bdf-order` "
              "and `bench ancf-twin` (axial_torsional 5, ancf 2)"),
    Field("jacobian", kind=str, default="numba_fd", check=("choice", JACOBIANS),
          doc="numba_fd: coloured forward differences (through a dense array while it is <= 64 MiB, "
              "beyond that SUNDIALS' band quotients, O(N x bandwidth)); sundials_dq: always SUNDIALS'"),
    Field("linear_solver", kind=str, default="auto", check=("choice", LINEAR_SOLVERS),
          doc="the residual-form (IDA) rungs' Newton solve with the rung's band Jacobian: auto (default: band "
              "while its (N, N) array fits 128 MiB, N <= 4096, else sparse; the twin reports the choice and why "
              "in solver.jacobian_storage), sparse (SuperLU_MT on the band's sparsity pattern, O(N x bandwidth) "
              "memory), band (SUNDIALS' band LU) or lapack_band (LAPACK's dgbtrf); band and lapack_band hand the "
              "band over through an (N, N) array (8 N^2 bytes: 53 MB at N = 2586, 425 MB at 7286); the same scene "
              "on an rhs-form rung (CVODE: axial_torsional, model.mass lumped) leaves it aside and uses "
              "solver.jacobian"),
    Field("exact_frames", kind=bool, default=False, doc="stop exactly at every frame (tstop)"),
    Field("setpoint_ramp", "s", default=0.0, check="nonneg", attr="setpoint_ramp_s",
          doc="0: setpoint changes are steps (re-initialise); >0: linear ramps, no re-initialisation"),
]

SETPOINT_FIELDS = [
    Field("hook_velocity", "m/s", default=0.0, attr="hook_velocity_m_s", doc="+ down; e.g. the expected ROP"),
    Field("rpm", "rad/s", default=None, plain_unit="rpm", check="nonneg", attr="rpm_rad_s",
          doc="speed setpoint (rpm mode) and surface RPM (kinematic mode); default operation.rpm"),
    Field("motor_voltage", "V", default=None, attr="motor_voltage_v",
          doc="voltage mode; default the steady voltage of the initial state"),
]

CONTACT_FIELDS = [
    Field("stiffness", "N/m", default=1.0e7, check="positive", attr="stiffness_n_m",
          doc="k of eq. 13 per check point (N/m^e1 when stiffness_exponent is not 1)"),
    Field("stiffness_exponent", "dimensionless", default=1.0, check=("range", 1.0, 3.0), attr="stiffness_exponent",
          doc="e1 of eq. 13 (1: linear spring; 1.5: Hertz)"),
    Field("damping", "N*s/m", default=1.0e3, check="nonneg", attr="damping",
          doc="c of eq. 13 (units N s^e2 / m^(e2 + e3) for other exponents)"),
    Field("damping_velocity_exponent", "dimensionless", default=1.0, check=("range", 0.1, 2.0),
          attr="damping_velocity_exponent", doc="e2 of eq. 13"),
    Field("damping_indentation_exponent", "dimensionless", default=1.0, check=("range", 0.0, 3.0),
          attr="damping_indentation_exponent", doc="e3 of eq. 13 (0: plain damper switched on with the contact)"),
    Field("onset", "m", default=1.0e-5, check="positive", attr="onset_m",
          doc="width of the smooth contact onset (softplus of the penetration)"),
    Field("damping_velocity_scale", "m/s", default=1.0e-3, check="positive", attr="damping_velocity_scale_m_s",
          doc="regularisation of sign(v)|v|^e2 at v = 0"),
    Field("pipe_body_points", kind=int, default=2, check="nonneg",
          doc="check points per element on the pipe body (Gauss points, pipe OD); tool joints and the "
              "element ends always check with the tool-joint (or collar, stabiliser, bit) OD"),
    Field("wellhead_lateral_stiffness", "N/m", default=1.0e8, check="nonneg", attr="wellhead_lateral_stiffness_n_m",
          doc="lateral spring holding the top node on the hole axis"),
    Field("imperfection", "m", default=0.0, check="nonneg", attr="imperfection_m",
          doc="static start (ANCF rung): where the static state found is unstable (a compressed straight string "
              "past its buckling load, e.g. on the axis of a vertical hole, which nothing else takes off the "
              "axis), the lowest buckling mode with this largest lateral displacement is added and the energy "
              "descended to the buckled state; 0 (a perfect hole) keeps the unstable straight state "
              "(drill_twin.models.ancf_static.static_at_rest)"),
]
"""Wellbore contact of the ANCF rung (drill_twin.physics.contact, eqs. 13-15); friction coefficients come
from the hole sections, the friction regularisation and Stribeck velocity from the model section."""

TWIN_SECTIONS = {"setpoints": SETPOINT_FIELDS, "rig": RIG_FIELDS, "bit_rock": BIT_ROCK_FIELDS, "model": MODEL_FIELDS, "solver": SOLVER_FIELDS,
                 "contact": CONTACT_FIELDS}
