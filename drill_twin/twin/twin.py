"""The real-time twin: builds the model a scene asks for and steps it frame by frame,
`advance(dt, setpoints) -> outputs`, with stick-slip indicators over a sliding window."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drill_twin.errors import ConfigError, InputError
from drill_twin.models.axial_torsional import OUTPUT_NAMES, RAD_S_TO_RPM, AxialTorsionalModel
from drill_twin.physics import axial_torsional as K
from drill_twin.physics.top_drive import MODE_KINEMATIC, MODE_RPM, MODE_VOLTAGE
from drill_twin.scene.model import Scene
from drill_twin.solve.bdf import BDFIntegrator, Snapshot
from drill_twin.twin.indicators import StickSlipMonitor

SETPOINT_NAMES = ("hook_velocity_m_s", "motor_voltage_v", "rpm_setpoint", "surface_rpm")
# setpoint -> (model input, top-drive mode it selects or None, factor to SI)
_SETPOINTS = {
    "hook_velocity_m_s": (K.IN_V_HOOK, None, 1.0),
    "motor_voltage_v": (K.IN_VOLT, MODE_VOLTAGE, 1.0),
    "rpm_setpoint": (K.IN_W_SET, MODE_RPM, 1.0 / RAD_S_TO_RPM),
    "surface_rpm": (K.IN_W_SURF, MODE_KINEMATIC, 1.0 / RAD_S_TO_RPM),
}


@dataclass
class Setpoints:
    """Rig inputs for the next frame; None leaves a setpoint as it is. Giving motor_voltage_v,
    rpm_setpoint (rpm) or surface_rpm (rpm) also selects that top-drive mode."""

    hook_velocity_m_s: float | None = None  # + down
    motor_voltage_v: float | None = None
    rpm_setpoint: float | None = None
    surface_rpm: float | None = None

    @classmethod
    def from_mapping(cls, values: dict) -> "Setpoints":
        unknown = set(values) - set(SETPOINT_NAMES)
        if unknown:
            raise InputError(f"unknown setpoint(s) {', '.join(sorted(unknown))} (known: {', '.join(SETPOINT_NAMES)})")
        return cls(**{k: (None if v is None else float(v)) for k, v in values.items()})


class Twin:
    """Model + incremental BDF integrator + indicators. Build once; `advance(dt, setpoints)` per frame.

    A setpoint change is a step: the integrator is re-initialised at the frame start from the current
    (interpolated) state, which is where the input jumps. With `setpoint_ramp_s > 0` changes become linear
    ramps and the integrator keeps its history (cheaper when setpoints change every frame).
    """

    def __init__(self, model: AxialTorsionalModel, *, rtol: float = 1e-4, atol: float = 1e-6,
                 method: str = "cvode", jacobian: str = "numba_fd", frame_s: float = 0.01,
                 exact_frames: bool = False, setpoint_ramp_s: float = 0.0, max_step_s: float = 0.0,
                 window_s: float | None = None, initial_setpoints: Setpoints | None = None, y0=None):
        self.model = model
        self.frame_s = frame_s
        self.setpoint_ramp_s = setpoint_ramp_s
        y0 = model.initial_state() if y0 is None else np.asarray(y0, float)
        atol_v = model.atol_vector(atol)
        model.ytyp = np.maximum(atol_v / rtol, 1e-8)
        self.solver = BDFIntegrator(
            model.rhs, y0, 0.0, lband=model.lband, uband=model.uband,
            band_jac=model.jac_band if jacobian == "numba_fd" else None, rtol=rtol, atol=atol_v, method=method,
            max_step=max_step_s, exact_frames=exact_frames,
        )
        self.period_estimate_s = model.first_torsional_period_s()
        self.monitor = StickSlipMonitor(window_s or max(2.5 * self.period_estimate_s, 5.0),
                                        model.torsional_stiffness_nm_rad(),
                                        smoothing_s=model.torsional_wave_time_s(), line=model.torsional_stages())
        if initial_setpoints is not None:
            self._apply(initial_setpoints, force_step=True)
        self.last_outputs = model.outputs(0.0, y0)

    # -- construction ------------------------------------------------------------------------------
    @classmethod
    def from_scene(cls, scene: Scene, **overrides) -> "Twin":
        mod = scene.section("model")
        if mod.fidelity != "axial_torsional":
            raise ConfigError("model.fidelity", f"the real-time twin runs the axial_torsional model, not {mod.fidelity}")
        model = AxialTorsionalModel.from_scene(scene, overrides.pop("segment_m", None),
                                               overrides.pop("bha_segment_m", None))
        sol = scene.section("solver")
        sp = scene.section("setpoints")
        rig = scene.section("rig")
        rpm = (sp.rpm_rad_s if sp.rpm_rad_s is not None else scene.operation.rotary_speed_rad_s) * RAD_S_TO_RPM
        initial = Setpoints(hook_velocity_m_s=sp.hook_velocity_m_s)
        if rig.top_drive_mode == "rpm":
            initial.rpm_setpoint = rpm
        elif rig.top_drive_mode == "kinematic":
            initial.surface_rpm = rpm
        else:
            initial.motor_voltage_v = sp.motor_voltage_v  # None: the steady voltage of the initial state
        opts = dict(rtol=sol.rtol, atol=sol.atol, method=sol.method, jacobian=sol.jacobian, frame_s=sol.frame_s,
                    exact_frames=sol.exact_frames, setpoint_ramp_s=sol.setpoint_ramp_s, max_step_s=sol.max_step_s)
        opts.update(overrides)
        twin = cls(model, initial_setpoints=initial, **opts)
        twin.scene = scene
        return twin

    # -- stepping ----------------------------------------------------------------------------------
    @property
    def t(self) -> float:
        return self.solver.t

    @property
    def y(self) -> np.ndarray:
        return self.solver.y

    def setpoints(self) -> dict:
        m = self.model
        return {name: m.input_at(k, self.t) / f for name, (k, _, f) in _SETPOINTS.items()}

    def _apply(self, sp: Setpoints | dict | None, force_step: bool = False) -> bool:
        """Set the inputs; True when the integrator must restart (a step or a mode switch)."""
        if sp is None:
            return False
        if isinstance(sp, dict):
            sp = Setpoints.from_mapping(sp)
        m = self.model
        t = self.solver.t
        restart = False
        for name, (k, mode, factor) in _SETPOINTS.items():
            val = getattr(sp, name)
            if val is None:
                continue
            if not np.isfinite(val):
                raise InputError(f"setpoint {name} is not a finite number ({val})")
            val *= factor
            if mode is not None and m.prm[K.P_TD_MODE] != mode:
                if mode == MODE_RPM:  # bumpless: start the integral where the current voltage is
                    m.prm[K.P_TD_MODE] = mode
                m.prm[K.P_TD_MODE] = mode
                restart = True
            if val == m.input_at(k, t) and m.inp[4 * k + 3] <= t:
                continue
            if self.setpoint_ramp_s > 0 and not force_step:
                m.set_input(k, val, t, self.setpoint_ramp_s)
            else:
                m.set_input(k, val, t, 0.0)
                restart = True
        if sp.motor_voltage_v is None and m.prm[K.P_TD_MODE] == MODE_VOLTAGE and force_step:
            m.set_input(K.IN_VOLT, m.steady_voltage_v, t, 0.0)
        return restart

    def advance(self, dt: float | None = None, setpoints: Setpoints | dict | None = None) -> dict:
        """Apply setpoints at the current time, integrate dt (default: the scene's frame) and return the
        outputs at the end of the frame (plain dict, SI names plus t_s)."""
        dt = self.frame_s if dt is None else float(dt)
        if not dt > 0:
            raise InputError(f"advance needs a positive time step, got {dt}")
        if self._apply(setpoints):
            self.solver.reinit()
        t_hook0 = self.solver.t
        v_hook0 = self.model.input_at(K.IN_V_HOOK, t_hook0)
        y = self.solver.advance(dt)
        v_hook1 = self.model.input_at(K.IN_V_HOOK, self.solver.t)
        self.model.z_hook_m += 0.5 * (v_hook0 + v_hook1) * dt
        out = self.model.outputs(self.solver.t, y)
        out["hook_position_m"] = self.model.z_hook_m  # drawworks end: integral of hook velocity, + down
        for name, val in out.items():
            if not np.isfinite(val):
                from drill_twin.errors import SolverError
                raise SolverError(f"t={self.t:.6g} s: output {name} is not finite")
        out["t_s"] = self.solver.t
        self.monitor.update(self.solver.t, out["bit_rpm"], out["surface_torque_nm"], out["top_drive_rpm"],
                            out["wob_n"])
        self.last_outputs = out
        return out

    def run(self, duration_s: float, setpoints=None, callback=None) -> dict:
        """Advance in frames over duration_s; returns {name: array} of the frame outputs."""
        n = int(round(duration_s / self.frame_s))
        rec = {name: np.empty(n) for name in ("t_s",) + OUTPUT_NAMES}
        for i in range(n):
            out = self.advance(self.frame_s, setpoints if i == 0 else None)
            for name in rec:
                rec[name][i] = out[name]
            if callback is not None:
                callback(i, out)
        return rec

    # -- state -------------------------------------------------------------------------------------
    def snapshot(self) -> Snapshot:
        return self.solver.snapshot(inp=self.model.inp.copy(), prm=self.model.prm.copy(),
                                    z_hook=self.model.z_hook_m)

    def restore(self, snap: Snapshot):
        self.model.inp[:] = snap.extra["inp"]
        self.model.prm[:] = snap.extra["prm"]
        self.model.z_hook_m = snap.extra["z_hook"]
        self.solver.restore(snap)
        self.monitor.reset()

    def profiles(self) -> dict:
        """Axial force and torque along MD now."""
        return self.model.profiles(self.y)

    def indicators(self):
        return self.monitor.indicators()

    @property
    def stats(self) -> dict:
        return self.solver.stats
