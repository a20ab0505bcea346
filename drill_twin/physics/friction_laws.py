"""Bit friction laws, chosen by name in the scene (`bit_rock.friction_law`), and the smooth clip they use.

A law is one numba function `law(wob_n, w_rad_s, t_app_nm, j_kg_m2, p, z) -> (torque on bit (N m,
opposing rotation), dz/dt)`: wob_n the weight on bit, w_rad_s the bit speed, t_app_nm the torque everything
else applies to the bit node (string above, mud, wall), j_kg_m2 the bit node's inertia, p the kernel's
parameter vector (physics.axial_torsional P_*), z the law's own state (a law without one gets 0 and returns
dz/dt = 0). A row of BIT_FRICTION_LAWS names it: BitLaw(function, state), `state` the name of its state in
the rung's layout ("" for none; the axial-torsional rung then adds that unknown and writes its index into
p[P_BIT_STATE]); a law with two states names the second in BitLaw.state2 (index in p[P_BIT_STATE2]; its
function takes z, z2 and returns (torque, dz/dt, dz2/dt); the row's flags `stribeck` and `bristle` name the scene
checks it needs: mu_s >= mu_k, mu_k > 0). To add a law: write its function here, add its row to
BIT_FRICTION_LAWS and its line to `bit_friction_states` (a test checks every row is dispatched); the scene, the model and the docs read the
table, nothing else changes. A law that needs a new parameter adds its slot and SCENE_PARAMS row here and
its Field in the bit_rock table of scene/twin_sections.py (then `drill-twin scene --format >
docs/SCENE_FORMAT.md`).

Laws:
- `eq19` (the paper's eq. 19, default): WOB r_b mu_d (tanh(w) + a1 w / (1 + a2 w^2)). Zero torque at zero
  speed: it cannot hold a wound-up string (the bit creeps at T / slope of the law at 0).
- `karnopp`: static and kinetic friction (Karnopp 1985, as in Navarro-Lopez & Cortes 2007), made smooth.
  Sliding torque g(w) = WOB r_b (mu_k + (mu_s - mu_k) exp(-|w| / w_s)) (Stribeck); static limit
  T_s = WOB r_b mu_s. Inside the stick band |w| ~< w_st the friction is the holding torque
  T_h = T_app + J w / tau clipped at +-T_s: the bit's equation becomes dw/dt = -w / tau, so a bit at rest
  stays exactly at rest while |T_app| < T_s and breaks away when T_app exceeds T_s; outside the band it
  slides on g(w). The two are blended by s = exp(-(w / w_st)^2):
      TOB = s clip(T_h, T_s) + (1 - s) g(w) w / sqrt(w^2 + (0.01 w_st)^2).
  Why BDF can integrate it: every piece is C-infinity (Gaussian blend, smoothed sign, softplus clip with a
  corner 0.2 % of T_s wide, exact to 1e-13 more than 30 corner widths away), so the right-hand side and its
  finite-difference Jacobian are smooth and the Newton iteration converges; the stick dynamics are one
  real, stable eigenvalue -1/tau (tau = bit_rock.stick_time, default 1 ms), stiff but harmless to an
  implicit method. What it costs: while stuck the solution is smooth and the solver takes large steps;
  each capture (slip -> stick) and breakaway resolves the blend over a few tau and a few w_st / |dw/dt|,
  and the torsional waves the sudden stop sends up the string need short steps for a while. Measured on
  the 5000 m goal case (`drill-twin bench twin`, 30 s, rtol 1e-4): 4802 steps against eq. 19's 3512
  (1.37x, about 330 more per 7.8 s cycle). No event location and no solver restart is needed. Stick band
  w_st (bit_rock.stick_velocity, default 0.05 rad/s) well below the indicators' 1 rpm (0.105 rad/s): a
  narrower band costs more steps (0.01 rad/s: 1.8x), a wider one holds no better.
- `karnopp_dwell`: karnopp whose static limit grows with the time the bit has been at rest (static friction
  that ages: Rabinowicz 1958, Dieterich 1972, mu_s(t) = mu_s0 + A ln(1 + t / t0)). The dwell time is the
  contact age theta of the Dieterich-Ruina aging law (Ruina 1983; Marone 1998, eq. 7), one state:
      dtheta/dt = 1 - |w|_e theta / D_c,     |w|_e = w^2 / sqrt(w^2 + (0.01 w_st)^2),
  so at rest theta grows as the dwell time (theta(t_d) = theta_0 + t_d exactly), and sliding at w it
  relaxes to D_c / |w| within a slip angle of a few D_c (bit_rock.dwell_slip, rad): a slip forgets the
  previous dwell. The static limit is T_s(theta) = WOB r_b (mu_s + A ln(1 + theta / t0)) (A =
  bit_rock.dwell_gain, t0 = bit_rock.dwell_time); holding, break-away and sliding are karnopp's with this
  T_s (the sliding curve g(w) is karnopp's, so A = 0 is karnopp). A bit held for t_d from theta_0 breaks
  away at WOB r_b (mu_s + A ln(1 + (theta_0 + t_d) / t0)). Why BDF can integrate it: theta enters only
  through the smooth ln and the softplus clip, and |w|_e is C-infinity, so f stays smooth; the state's own
  eigenvalue -|w| / D_c (about -2e4 /s sliding at 20 rad/s with D_c = 1 mrad) is real and stable: stiff,
  harmless to an implicit method, and while stuck it is 0 (theta grows linearly, which BDF integrates
  exactly). What it costs: one unknown, and the axial-torsional rung's band grows from 4 to 5 (the state
  sits after the bit's unknowns, 5 from the bit speed: 11 coloured evaluations per Jacobian instead of 9, a
  wider factorisation). Measured on the 5000 m goal case (bench twin's scene, 10 m segments, 30 s, rtol
  1e-4, CPU time on the loaded 2-core machine): karnopp 4801 steps, 117 Jacobians, 1.0 s; karnopp_dwell
  with A = 0 (the same physics) 4568 steps, 139 Jacobians, 1.6 s; with A = 0.02 (t0 = 10 ms, D_c = 1 mrad)
  5942 steps (1.24x karnopp: the stuck spells hold longer and the captures need a few more), 165
  Jacobians, 1.4 s.
- `karnopp_rising`: karnopp whose static friction rises with the time at rest and saturates, the "rising
  static friction" of Armstrong-Helouvry, Dupont & Canudas de Wit (Automatica 30, 1994, the seven-parameter
  model: F_s(gamma, t_2) = F_s,a + (F_s,inf - F_s,a) t_2 / (t_2 + gamma), t_2 the dwell time; after Kato et
  al. 1972): mu_static(theta) = mu_s + dmu theta / (theta + gamma) (dmu = bit_rock.dwell_gain, the whole rise
  mu_s,inf - mu_s; gamma = bit_rock.dwell_time, the dwell at which half of it is reached), theta the contact
  age of karnopp_dwell (same state, same dtheta/dt = 1 - |w|_e theta / D_c: the dwell time at rest, reset by a
  slip of a few D_c). As in Armstrong's model the aged level is also the top of the Stribeck curve,
  g(w, theta) = WOB r_b (mu_k + (mu_static(theta) - mu_k) exp(-|w| / w_s)), so the sliding friction leaves
  the static limit continuously at every age (karnopp_dwell's sliding curve starts at the un-aged mu_s
  below its aged limit). Where karnopp_dwell's limit grows without bound (ln), this one saturates at
  mu_s + dmu: fast growth over dwells ~gamma, little beyond. A bit held for t_d from theta_0 breaks away at
  WOB r_b mu_static(theta_0 + t_d); dmu = 0 is karnopp. Smooth enough for BDF for karnopp_dwell's reasons
  (theta / (theta + gamma) is C-infinity for theta >= 0; the state's eigenvalue -|w| / D_c is real and
  stable, 0 at rest); cost: karnopp_dwell's (one unknown, band 5 instead of 4).
- `lugre`: the LuGre bristle law (Canudas de Wit, Olsson, Astrom & Lischinsky, IEEE TAC 40(3), 1995),
  normalised by the normal load: the contact is an average bristle of deflection z (rad; the state
  "bit_bristle_deflection"),
      dz/dt = w - sigma0 |w|_e z / g(w),      g(w) = mu_k + (mu_s - mu_k) exp(-|w|_e / w_s),
      TOB   = WOB r_b (sigma0 z + sigma1 dz/dt) + sigma2 w
  (the paper's state equation and friction force; its Stribeck term is exp(-(v / v_s)^2), here karnopp's
  exp(-|w| / w_s) so the two laws share mu_s, mu_k, stribeck_velocity),
  sigma0 = bit_rock.bristle_stiffness (1/rad: friction coefficient per radian of bristle deflection, the
  contact stiffness is WOB r_b sigma0), sigma1 = bit_rock.bristle_damping (s/rad), sigma2 =
  bit_rock.viscous_friction (N m s/rad), g the karnopp law's Stribeck curve (mu_s, mu_k, stribeck_velocity),
  |w|_e = w^2 / sqrt(w^2 + (0.01 w_st)^2) (karnopp_dwell's smooth |w|, w_st = bit_rock.stick_velocity).
  At steady sliding z = sign(w) g(w) / sigma0 and TOB = WOB r_b g(w) sign(w) + sigma2 w. At rest
  (w = 0) dz/dt = 0 for any z: a static equilibrium z = T / (sigma0 WOB r_b) holds a wound-up string with
  no creep, up to the largest deflection the bristle reaches, mu_s / sigma0 (|z| <= max g / sigma0 from
  any start inside): the static limit is WOB r_b mu_s. Below it the bit is not rigidly held: the bristle
  yields elastically (pre-sliding, a displacement of order mu_s / sigma0) and, as the applied torque nears
  the limit, dz/dt -> 0 while w does not: the bit creeps off zero and breaks away smoothly, with a
  friction that rises with the speed just above zero (the bristle still loading) where karnopp holds it
  rigidly until its limit. Unlike karnopp it needs no holding time constant (t_app and J are not used);
  the stick band enters only through the smoothing of |w|, 100 times narrower. Why BDF can integrate it: the right-hand side is C-infinity (|w|_e smooth, g > 0 for mu_k
  > 0, which the scene checks), no switch and no clip; its stiffness is in two real or well-damped modes:
  the bristle's relaxation while sliding, eigenvalue -sigma0 |w| / g (e.g. -1e5 /s at 20 rad/s with
  sigma0 = 100 /rad, g = 0.02), and at rest the bit on the contact spring WOB r_b sigma0 with damping
  WOB r_b sigma1 (critical at sigma1 = 2 sqrt(sigma0 J / (WOB r_b))), both stable and harmless to an
  implicit method; the Newton iteration sees no corner. What it costs: one unknown (band 5 instead of 4,
  as karnopp_dwell) and, while stuck, the contact mode's short steps if it is under-damped; no event
  location, no restart. Measured on the 5000 m goal case (bench twin's scene, 10 m segments, 30 s, rtol
  1e-4, CPU time on the loaded 2-core machine; sigma0 = 100 /rad, mu_s, mu_k, w_s the scene's): karnopp 4802
  steps, 117 Jacobians, 0.64 s; lugre with sigma1 = 0 4195 steps, 95 Jacobians, 0.59 s; with sigma1
  critical (0.073 s/rad for the 0.175 kg m^2 bit node) 4135 steps, 99 Jacobians, 0.58 s: no dearer than
  karnopp (stick fraction 0.276 against 0.279, period 7.85 s for both). A stiffer bristle costs more
  (its sliding eigenvalue and the contact mode grow with sigma0): sigma0 = 1e3 /rad 5505 steps, 0.81 s;
  1e4 /rad 6267 steps, 0.88 s (sigma1 critical for each).
  Speed-faded bristle damping (lugre and lugre_dwell, bit_rock.bristle_damping_velocity w_d, rad/s; 0, the
  default, keeps sigma1 constant): sigma1(w) = sigma1 exp(-(w / w_d)^2), the form Canudas de Wit et al. (1995)
  give for a damping that acts in pre-sliding and not in sliding (Olsson et al. 1998 on its passivity): a
  contact critically damped at rest, so a caught bit does not ring off zero again, with no extra sliding
  friction W r sigma1 dz/dt. C-infinity in w (a Gaussian), so BDF sees no corner.
- `lugre_dwell`: lugre whose static level rises with the time at rest and saturates: the rising static
  friction of Armstrong-Helouvry, Dupont & Canudas de Wit (1994) (karnopp_rising's idea) put on the bristle
  law, with an exponential rise:
      mu_static(theta) = mu_s + dmu (1 - exp(-theta / tau)),
      g(w, theta) = mu_k + (mu_static(theta) - mu_k) exp(-|w|_e / w_s),
  dmu = bit_rock.dwell_gain (the whole rise), tau = bit_rock.dwell_time (63 % of it after tau at rest), theta
  the contact age of karnopp_dwell (dtheta/dt = 1 - |w|_e theta / D_c, D_c = bit_rock.dwell_slip: the dwell
  time at rest, forgotten after a slip of a few D_c), the second state "bit_contact_age" after the bristle
  deflection "bit_bristle_deflection" (BitLaw.state2; the rung writes its index into p[P_BIT_STATE2]). The
  bristle equation and torque are lugre's with this g: at rest dz/dt = 0 and dtheta/dt = 1, so a wound-up
  string is held by the static equilibrium z = T / (sigma0 W r) while the largest deflection the bristle
  reaches, mu_static(theta) / sigma0, grows with the dwell: a bit held for t_d from theta_0 breaks away near
  W r mu_static(theta_0 + t_d) (at the fold of the creep curve, as lugre; the pendulum test's closed form).
  dmu = 0 is lugre exactly (the same floating-point operations). Why: a stall holds more than a short stick
  (bags/README.md, session 6 diagnosis: the rig holds 0.121 W r 0.1 s after the catch where its 10 ms sticks
  hold 0.099), and unlike karnopp_rising it keeps LuGre's creep off zero. Why BDF can integrate it: g > 0 and
  C-infinity in w and theta (theta >= 0 in the solution: dtheta/dt = 1 at theta = 0; the max(theta, 0) guard
  is never active), no switch and no clip; the age's eigenvalue -|w|_e / D_c is real and stable (0 at rest,
  where theta grows linearly, which BDF integrates exactly); the bristle's modes are lugre's. What it costs:
  two unknowns (the band grows from 4 to 6: 13 coloured evaluations per Jacobian instead of 11 for lugre)
  and, where the ageing holds the bit longer, the longer sticks' steps. Measured on the 5000 m goal case
  (`python bags/lugre_dwell_cost.py`: bench twin's scene, 10 m segments, 30 s, rtol 1e-4, sigma0 100 /rad,
  sigma1 0.073 s/rad, CPU time, load ~1): karnopp 4802 steps, 117 Jacobians, 0.71 s; lugre 4207 steps, 93
  Jacobians, 0.59 s; lugre_dwell with dmu = 0 4126 steps, 101 Jacobians, 0.57 s; with dmu = 0.03, tau = 50 ms
  4301 steps, 103 Jacobians, 0.62 s (stick fraction 0.283 against lugre's 0.275, period 7.83 s against 7.85):
  no dearer than lugre or karnopp.
- `rate_state`: regularised rate-and-state friction (Dieterich 1979, Ruina 1983; Marone 1998 review) in the
  form of Rice, Lapusta & Ranjith (J. Mech. Phys. Solids 49, 2001, eq. 4; Lapusta et al. 2000), with karnopp's
  Stribeck curve as its base and Dieterich's ageing law; state theta = the contact age "bit_contact_age":
      mu(w, theta) = a asinh( w / (2 v_c) exp(Psi / a) ),
      Psi(w, theta) = g(w) + b ln(1 + theta / theta_c),   g = mu_k + (mu_s - mu_k) exp(-|w|_e / w_s),
      dtheta/dt = 1 - |w|_e theta / D_c,                   TOB = WOB r_b mu + sigma2 w,
  a = bit_rock.rate_coefficient (the direct effect, dimensionless), v_c = bit_rock.creep_velocity (rad/s),
  b = dwell_gain, theta_c = dwell_time, D_c = dwell_slip, sigma2 = viscous_friction, |w|_e karnopp_dwell's
  smooth |w|. For |w| >> v_c exp(-Psi / a): mu = sign(w) (Psi + a ln(|w| / v_c)): the friction rises as a ln of
  the slip rate (a disc pushed harder creeps faster instead of breaking away at a fixed limit), v_c is the slip
  rate at which it equals Psi, and the Stribeck decay of g takes over at higher speed (velocity weakening where
  (mu_s - mu_k) |w| / w_s exp(-|w| / w_s) > a). A disc at rest under a torque T creeps at
  w = 2 v_c exp(-Psi / a) sinh(T / (W r a)) (exponentially slow below W r Psi: effectively held), and the
  age raises Psi by b ln(1 + t_rest / theta_c) (b = 0: theta does not enter the torque). Sliding steadily at w,
  theta = D_c / |w|. Regularisation at rest: the law is exactly the asinh form above for |w| >> w_r =
  bit_rock.stick_velocity and is evaluated as (w / v_e) a asinh(v_e / (2 v_c) exp(Psi / a)), v_e = sqrt(w^2 +
  w_r^2) (w_r = 0: the asinh form exactly): below w_r it is a viscous friction of slope ~W r (Psi + a ln(w_r /
  v_c)) / w_r. Why: the asinh form's own width at rest, 2 v_c exp(-Psi / a), is 4e-15 rad/s for the test rig's
  a = 0.0025, Psi = 0.079 (exp(Psi / a) = 5e13), a sign function to CVODE: its BDF failed its error test at
  4.4 s of the 0-20 s replay (measured); with w_r = 1e-3 rad/s (0.01 rpm; the rig's scene) the same replay runs
  in 12 s. log-domain evaluation: exp(Psi / a) never overflows (Psi / a can exceed 700). Why BDF can integrate it:
  C-infinity in w and theta for w_r > 0 (v_e > 0, asinh and ln smooth, theta >= 0 in the solution since
  dtheta/dt = 1 at theta = 0); at rest the law acts as a very stiff viscous damper (slope W r a / (2 v_c)
  exp(Psi / a) for w_r = 0, capped near W r Psi / w_r by the regularisation): one real, stable eigenvalue
  -slope / J (about -5e5 /s for the rig's disc), stiff but harmless to an implicit method; the age's
  eigenvalue -|w|_e / D_c is real and stable (0 at rest, where theta grows linearly). Newton sees no corner.
  Tolerance: the creep speed is exponentially sensitive to the torque (d ln w / dT = 1 / (W r a)); on the
  torsional pendulum test (a = 0.02, w_r = 1e-6 rad/s) CVODE failed its error test in the creep at rtol 1e-7 /
  atol 1e-9 and runs at rtol 1e-6 (695 steps) or atol 1e-12; the twin's rtol 1e-4 is far from that. What it
  costs: one unknown (band 5, as karnopp_dwell). Measured on the 5000 m goal case (`python
  bags/rate_state_cost.py`: bench twin's scene, 10 m segments, 30 s, rtol 1e-4, CPU time, load ~0.4-1; a = 0.01,
  v_c = 0.1 rad/s, w_r = 1e-3 rad/s, the scene's mu_s 0.23, mu_k 0.06, w_s 3 rad/s): karnopp 4802 steps, 117
  Jacobians, 0.71 s; lugre 4207 steps, 93 Jacobians, 0.63 s; rate_state with b = 0 3833 steps, 118 Jacobians,
  5211 right-hand sides (1.36 per step against karnopp's 1.22: Newton does not struggle), 0.65 s; with b = 0.005,
  theta_c 10 ms, D_c 1 mrad 3848 steps, 122 Jacobians, 0.58 s (stick fraction 0.223 and 0.234 against karnopp's
  0.279: the disc creeps instead of being held; period 8.07 and 7.97 s against 7.86): no dearer than karnopp.
"""
from __future__ import annotations

from typing import Callable, NamedTuple

import numpy as np
from numba import njit

from drill_twin.physics.kernel_cache import drop_stale_cache
from drill_twin.physics.smooth import softplus

drop_stale_cache(__file__, ("smooth.py",))

# parameter slots of the kernels' prm vector this module reads (physics.axial_torsional re-exports them)
P_R_BIT = 19
P_MU_D = 20
P_W_REF = 21
P_A1 = 22
P_A2 = 23
P_BIT_LAW = 36  # index of the law in BIT_FRICTION_LAWS
P_MU_S = 37  # static friction coefficient of the bit
P_MU_K = 38  # kinetic friction coefficient of the bit
P_W_STRIBECK = 39  # static -> kinetic decay speed, rad/s
P_W_STICK = 40  # width of the stick band, rad/s
P_TAU_STICK = 41  # time constant with which a stuck bit is held at rest, s
P_DWELL_GAIN = 42  # A: growth of mu_s per e-fold of contact age (karnopp_dwell)
P_DWELL_TIME = 43  # t0: contact age at which the growth starts, s
P_DWELL_SLIP = 44  # D_c: slip angle over which a sliding contact forgets its age, rad
P_BIT_STATE = 45  # index of the law's state in the rung's y (0: the law has none; set by the rung)
P_BRISTLE_K = 46  # sigma0: bristle stiffness, friction coefficient per rad of deflection, 1/rad (lugre)
P_BRISTLE_C = 47  # sigma1: bristle damping, s/rad (lugre)
P_VISCOUS = 48  # sigma2: viscous friction, N m s/rad (lugre)
P_BIT_STATE2 = 49  # index of the law's second state in the rung's y (0: none; set by the rung)
P_DAMPING_SPEED = 50  # w_d: speed over which the bristle damping fades, sigma1 exp(-(w / w_d)^2), rad/s (0: constant)
P_RATE_A = 51  # a: direct-effect coefficient of rate_state, friction per e-fold of slip rate (dimensionless)
P_CREEP_V = 52  # v_c: slip rate at which rate_state's friction equals Psi, rad/s
N_SLOTS = 53
# slot <- attribute of the scene's bit_rock section (scene/twin_sections.py), filled by the model for every
# law (eq. 19's mu_d, a1, a2, velocity_scale are filled with the rest of bit_rock)
SCENE_PARAMS = {
    P_MU_S: "mu_s",
    P_MU_K: "mu_k",
    P_W_STRIBECK: "stribeck_velocity_rad_s",
    P_W_STICK: "stick_velocity_rad_s",
    P_TAU_STICK: "stick_time_s",
    P_DWELL_GAIN: "dwell_gain",
    P_DWELL_TIME: "dwell_time_s",
    P_DWELL_SLIP: "dwell_slip_rad",
    P_BRISTLE_K: "bristle_stiffness_1_rad",
    P_BRISTLE_C: "bristle_damping_s_rad",
    P_VISCOUS: "viscous_friction_nm_s_rad",
    P_DAMPING_SPEED: "bristle_damping_velocity_rad_s",
    P_RATE_A: "rate_coefficient",
    P_CREEP_V: "creep_velocity_rad_s",
}


@njit(cache=True, inline="always")
def clip_smooth(x, limit, corner):
    """x clipped to [-limit, limit] with softplus corners of width `corner` (exact far from the corners)."""
    return x - softplus(x - limit, corner) + softplus(-x - limit, corner)


@njit(cache=True, inline="always")
def eq19(wob_n, w, t_app, j, p, z):
    """Eq. 19: TOB = WOB r_b mu_d (tanh(w / w_ref) + a1 (w / w_ref) / (1 + a2 (w / w_ref)^2)). No state."""
    x = w / p[P_W_REF]
    return wob_n * p[P_R_BIT] * p[P_MU_D] * (np.tanh(x) + p[P_A1] * x / (1.0 + p[P_A2] * x * x)), 0.0


@njit(cache=True, inline="always")
def _karnopp_with_limit(wob_n, w, t_app, j, p, mu_static, mu_top):
    """Karnopp's hold / slide blend with the static limit WOB r_b mu_static and the Stribeck curve from mu_top
    at rest to mu_k (module docstring)."""
    t_s = wob_n * p[P_R_BIT] * mu_static
    w_st = p[P_W_STICK]
    hold = clip_smooth(t_app + j * w / p[P_TAU_STICK], t_s, 0.002 * t_s + 1e-12)
    g = wob_n * p[P_R_BIT] * (p[P_MU_K] + (mu_top - p[P_MU_K]) * np.exp(-abs(w) / p[P_W_STRIBECK]))
    x = w / w_st
    s = np.exp(-x * x) if x * x < 700.0 else 0.0
    return s * hold + (1.0 - s) * g * w / np.sqrt(w * w + (0.01 * w_st) ** 2)


@njit(cache=True, inline="always")
def karnopp(wob_n, w, t_app, j, p, z):
    """Smooth Karnopp stick/slip law with a Stribeck sliding curve (module docstring). No state."""
    return _karnopp_with_limit(wob_n, w, t_app, j, p, p[P_MU_S], p[P_MU_S]), 0.0


@njit(cache=True, inline="always")
def karnopp_dwell(wob_n, w, t_app, j, p, z):
    """Karnopp with a static limit that ages with the time at rest (module docstring): z = theta, the contact
    age (s), dtheta/dt = 1 - |w|_e theta / D_c; mu_static = mu_s + A ln(1 + theta / t0)."""
    theta = max(z, 0.0)
    mu_static = p[P_MU_S] + p[P_DWELL_GAIN] * np.log1p(theta / p[P_DWELL_TIME])
    eps = 0.01 * p[P_W_STICK]
    speed = w * w / np.sqrt(w * w + eps * eps)
    return _karnopp_with_limit(wob_n, w, t_app, j, p, mu_static, p[P_MU_S]), 1.0 - speed * z / p[P_DWELL_SLIP]


@njit(cache=True, inline="always")
def karnopp_rising(wob_n, w, t_app, j, p, z):
    """Karnopp with Armstrong-Helouvry's rising static friction (module docstring): z = theta, the contact age
    (s) of karnopp_dwell; mu_static = mu_s + dmu theta / (theta + gamma), also the top of the Stribeck curve."""
    theta = max(z, 0.0)
    mu_static = p[P_MU_S] + p[P_DWELL_GAIN] * theta / (theta + p[P_DWELL_TIME])
    eps = 0.01 * p[P_W_STICK]
    speed = w * w / np.sqrt(w * w + eps * eps)
    return _karnopp_with_limit(wob_n, w, t_app, j, p, mu_static, mu_static), 1.0 - speed * z / p[P_DWELL_SLIP]


@njit(cache=True, inline="always")
def lugre_stribeck_from(w, p, mu_top):
    """g(w) of the lugre laws from the static level mu_top: mu_k + (mu_top - mu_k) exp(-|w|_e / w_s), with
    karnopp_dwell's smooth |w|_e; returns (g, |w|_e)."""
    eps = 0.01 * p[P_W_STICK]
    speed = w * w / np.sqrt(w * w + eps * eps)
    return p[P_MU_K] + (mu_top - p[P_MU_K]) * np.exp(-speed / p[P_W_STRIBECK]), speed


@njit(cache=True, inline="always")
def lugre_stribeck(w, p):
    """g(w) of the lugre law: mu_k + (mu_s - mu_k) exp(-|w|_e / w_s), with karnopp_dwell's smooth |w|_e."""
    return lugre_stribeck_from(w, p, p[P_MU_S])


@njit(cache=True, inline="always")
def _bristle_torque(wob_n, w, p, z, g, speed):
    """LuGre's state equation and friction torque for the Stribeck level g: (TOB, dz/dt); the bristle damping
    sigma1 fades with the speed as sigma1 exp(-(w / w_d)^2) when w_d = p[P_DAMPING_SPEED] > 0 (module
    docstring), constant when w_d = 0."""
    dz = w - p[P_BRISTLE_K] * speed * z / g
    sigma1 = p[P_BRISTLE_C]
    if p[P_DAMPING_SPEED] > 0.0:
        x = w / p[P_DAMPING_SPEED]
        sigma1 = sigma1 * np.exp(-x * x) if x * x < 700.0 else 0.0
    return wob_n * p[P_R_BIT] * (p[P_BRISTLE_K] * z + sigma1 * dz) + p[P_VISCOUS] * w, dz


@njit(cache=True, inline="always")
def lugre(wob_n, w, t_app, j, p, z):
    """LuGre bristle law (Canudas de Wit et al. 1995; module docstring): z = the bristle deflection
    (rad), dz/dt = w - sigma0 |w|_e z / g(w); TOB = WOB r_b (sigma0 z + sigma1 dz/dt) + sigma2 w."""
    g, speed = lugre_stribeck(w, p)
    return _bristle_torque(wob_n, w, p, z, g, speed)


@njit(cache=True, inline="always")
def lugre_dwell_level(theta, p):
    """Static level of lugre_dwell after a contact age theta (s): mu_s + dmu (1 - exp(-theta / tau))."""
    return p[P_MU_S] + p[P_DWELL_GAIN] * -np.expm1(-max(theta, 0.0) / p[P_DWELL_TIME])


@njit(cache=True, inline="always")
def lugre_dwell(wob_n, w, t_app, j, p, z, theta):
    """LuGre with a static level that rises with the time at rest and saturates (module docstring): z the
    bristle deflection (rad), theta the contact age (s, dtheta/dt = 1 - |w|_e theta / D_c);
    g(w, theta) = mu_k + (mu_s + dmu (1 - exp(-theta / tau)) - mu_k) exp(-|w|_e / w_s). Returns
    (TOB, dz/dt, dtheta/dt)."""
    g, speed = lugre_stribeck_from(w, p, lugre_dwell_level(theta, p))
    tq, dz = _bristle_torque(wob_n, w, p, z, g, speed)
    return tq, dz, 1.0 - speed * theta / p[P_DWELL_SLIP]


@njit(cache=True, inline="always")
def rate_state_level(w, theta, p):
    """Psi(w, theta) of rate_state: karnopp's Stribeck curve g(w) (smooth |w|_e) plus the ageing b ln(1 + theta /
    theta_c); returns (Psi, |w|_e)."""
    g, speed = lugre_stribeck_from(w, p, p[P_MU_S])
    return g + p[P_DWELL_GAIN] * np.log1p(max(theta, 0.0) / p[P_DWELL_TIME]), speed


@njit(cache=True, inline="always")
def rate_state_mu(w, psi, p):
    """mu = (w / v_e) a asinh(v_e / (2 v_c) exp(Psi / a)), v_e = sqrt(w^2 + w_r^2), w_r = p[P_W_STICK] (module
    docstring): Rice, Lapusta & Ranjith's (2001) regularised law a asinh(w / (2 v_c) exp(Psi / a)) exactly when
    w_r = 0, and for |w| >> w_r; below w_r a viscous friction. Computed in the log domain, ln x = ln(v_e / (2 v_c))
    + Psi / a, with asinh x = ln x + ln 2 for ln x > 18 (exact to 1e-16 relative: the next term is exp(-2 ln x) / 4),
    so exp never overflows, even at Psi / a > 700."""
    v_e = np.sqrt(w * w + p[P_W_STICK] * p[P_W_STICK])
    if v_e == 0.0:
        return 0.0
    a = p[P_RATE_A]
    lx = np.log(v_e / (2.0 * p[P_CREEP_V])) + psi / a
    mag = lx + np.log(2.0) if lx > 18.0 else np.arcsinh(np.exp(lx))
    return a * mag * w / v_e


@njit(cache=True, inline="always")
def rate_state(wob_n, w, t_app, j, p, z):
    """Regularised rate-and-state friction with a Stribeck base and Dieterich's ageing (module docstring):
    z = theta, the contact age (s), dtheta/dt = 1 - |w|_e theta / D_c; mu = a asinh(w / (2 v_c) exp(Psi / a)),
    Psi = g(w) + b ln(1 + theta / theta_c); TOB = WOB r_b mu + sigma2 w."""
    psi, speed = rate_state_level(w, z, p)
    mu = rate_state_mu(w, psi, p)
    return wob_n * p[P_R_BIT] * mu + p[P_VISCOUS] * w, 1.0 - speed * z / p[P_DWELL_SLIP]


class BitLaw(NamedTuple):
    law: Callable  # numba function (wob_n, w, t_app, j, p, z) -> (torque, dz/dt); with a second state
    #               (wob_n, w, t_app, j, p, z, z2) -> (torque, dz/dt, dz2/dt)
    state: str = ""  # name of the law's unknown in the rung's layout; "" when it has none
    state2: str = ""  # name of its second unknown (after the first); "" when it has none
    stribeck: bool = False  # slides on karnopp's Stribeck curve from mu_s to mu_k: the scene must have mu_s >= mu_k
    bristle: bool = False  # a bristle relaxing as |w| / g(w), g -> mu_k: the scene must have mu_k > 0


# name -> law; the code the kernel sees is the row's position
BIT_FRICTION_LAWS = {
    "eq19": BitLaw(eq19),
    "karnopp": BitLaw(karnopp, stribeck=True),
    "karnopp_dwell": BitLaw(karnopp_dwell, state="bit_contact_age", stribeck=True),
    "karnopp_rising": BitLaw(karnopp_rising, state="bit_contact_age", stribeck=True),
    "lugre": BitLaw(lugre, state="bit_bristle_deflection", stribeck=True, bristle=True),
    "lugre_dwell": BitLaw(lugre_dwell, state="bit_bristle_deflection", state2="bit_contact_age", stribeck=True,
                          bristle=True),
    "rate_state": BitLaw(rate_state, state="bit_contact_age", stribeck=True),
}
BIT_LAW_CODES = {name: float(i) for i, name in enumerate(BIT_FRICTION_LAWS)}


@njit(cache=True, inline="always")
def _one_state(tq_dz):
    return tq_dz[0], tq_dz[1], 0.0


@njit(cache=True, inline="always")
def bit_friction_states(wob, w, t_app, j, p, z, z2):
    """The scene's bit friction law (p[P_BIT_LAW], a row of BIT_FRICTION_LAWS) with its two state slots:
    (torque, dz/dt, dz2/dt); a law with one state or none gets z2 and returns dz2/dt = 0."""
    code = p[P_BIT_LAW]
    if code == 1.0:
        return _one_state(karnopp(wob, w, t_app, j, p, z))
    if code == 2.0:
        return _one_state(karnopp_dwell(wob, w, t_app, j, p, z))
    if code == 3.0:
        return _one_state(karnopp_rising(wob, w, t_app, j, p, z))
    if code == 4.0:
        return _one_state(lugre(wob, w, t_app, j, p, z))
    if code == 5.0:
        return lugre_dwell(wob, w, t_app, j, p, z, z2)
    if code == 6.0:
        return _one_state(rate_state(wob, w, t_app, j, p, z))
    return _one_state(eq19(wob, w, t_app, j, p, z))


@njit(cache=True, inline="always")
def bit_friction_state(wob, w, t_app, j, p, z):
    """bit_friction_states with the second state 0: (torque, dz/dt)."""
    tq, dz, _dz2 = bit_friction_states(wob, w, t_app, j, p, z, 0.0)
    return tq, dz


@njit(cache=True, inline="always")
def bit_friction(wob, w, t_app, j, p):
    """The torque of the scene's bit friction law for a rung without a law state (z = 0; such a rung must
    refuse a law with a state, law_state)."""
    return bit_friction_state(wob, w, t_app, j, p, 0.0)[0]


@njit(cache=True)
def bit_friction_call(wob, w, t_app, j, p, z=0.0):
    """bit_friction_state's torque for Python callers (initial state, tests)."""
    return bit_friction_state(wob, w, t_app, j, p, z)[0]


@njit(cache=True)
def bit_friction_state_call(wob, w, t_app, j, p, z):
    """bit_friction_state for Python callers: (torque, dz/dt)."""
    return bit_friction_state(wob, w, t_app, j, p, z)


@njit(cache=True)
def bit_friction_states_call(wob, w, t_app, j, p, z, z2):
    """bit_friction_states for Python callers: (torque, dz/dt, dz2/dt)."""
    return bit_friction_states(wob, w, t_app, j, p, z, z2)


def law_code(name: str) -> float:
    """Kernel code of a law name; KeyError lists the known names."""
    if name not in BIT_LAW_CODES:
        raise KeyError(f"unknown friction law {name!r} (known: {', '.join(BIT_FRICTION_LAWS)})")
    return BIT_LAW_CODES[name]


def law_state(p) -> str:
    """Name of the state the law in parameter vector p needs ("" when none)."""
    return list(BIT_FRICTION_LAWS.values())[int(p[P_BIT_LAW])].state


def law_states(p) -> tuple[str, ...]:
    """Names of the states the law in parameter vector p needs, in their order in the rung's y (() when none)."""
    row = list(BIT_FRICTION_LAWS.values())[int(p[P_BIT_LAW])]
    return tuple(s for s in (row.state, row.state2) if s)
