"""Which topics the live view serves and the twin -> message mapping for `simulate --live` and
`replay --live` (the node hands its own messages to the server).

The node's topics (bag.topics, the default node namespace): Float64 hookload, surface_torque, bit_rpm and
DrillState state every frame, StickSlip stick_slip, /diagnostics, the setpoints as applied
(cmd/hook_velocity, cmd/motor_voltage, cmd/rpm) and /clock when the node runs faster than real time.
A replay also serves the bag's measured quantities on /drill_twin/measured/<quantity> at the twin's frames.
"""
from __future__ import annotations

from collections.abc import Mapping

from drill_twin.bag import topics as T

DIAGNOSTICS_TOPIC = "/diagnostics"
CLOCK_TOPIC = "/clock"
DIAGNOSTICS = "diagnostic_msgs/msg/DiagnosticArray"
CLOCK = "rosgraph_msgs/msg/Clock"
CMD_SURFACE_RPM_TOPIC = f"{T.NAMESPACE}/cmd/surface_rpm"

NODE_TOPICS: dict[str, str] = {
    T.HOOKLOAD_TOPIC: T.FLOAT64, T.SURFACE_TORQUE_TOPIC: T.FLOAT64, T.BIT_RPM_TOPIC: T.FLOAT64,
    T.STATE_TOPIC: T.DRILL_STATE, T.STICK_SLIP_TOPIC: T.STICK_SLIP, DIAGNOSTICS_TOPIC: DIAGNOSTICS,
    T.CMD_HOOK_VELOCITY_TOPIC: T.FLOAT64, T.CMD_MOTOR_VOLTAGE_TOPIC: T.FLOAT64, T.CMD_RPM_TOPIC: T.FLOAT64,
}
"""Topics the node serves (plus /clock when real_time is false)."""

# twin setpoint names -> the command topic they are served on (as TwinBagWriter records them)
SETPOINT_TOPICS = {"hook_velocity_m_s": T.CMD_HOOK_VELOCITY_TOPIC, "motor_voltage_v": T.CMD_MOTOR_VOLTAGE_TOPIC,
                   "rpm_setpoint": T.CMD_RPM_TOPIC, "surface_rpm": CMD_SURFACE_RPM_TOPIC}
SCALARS = {T.HOOKLOAD_TOPIC: "hookload", T.SURFACE_TORQUE_TOPIC: "surface_torque", T.BIT_RPM_TOPIC: "bit_rpm"}


def typename_of(msg) -> str:
    """'pkg/msg/Name' of an rclpy message (module pkg.msg._name) or of one of our DDS layer's messages
    (module ...msgs.pkg); InputError when the type is not in the shared typestore."""
    from drill_twin.interfaces import normalize

    parts = type(msg).__module__.split(".")
    pkg = parts[parts.index("msg") - 1] if "msg" in parts else parts[-1]
    return normalize(f"{pkg}/msg/{type(msg).__name__}")


def twin_topics(measured: Mapping[str, str] | None = None) -> dict[str, str]:
    """Topics of `simulate --live` / `replay --live`: the node's (surface_rpm command included) plus
    the measured quantities of a replay ({output name: topic})."""
    out = dict(NODE_TOPICS)
    out[CMD_SURFACE_RPM_TOPIC] = T.FLOAT64
    for topic in (measured or {}).values():
        out[topic] = T.FLOAT64
    return out


def measured_topics(output_names) -> dict[str, str]:
    """{twin output name: /drill_twin/measured/<quantity>} for the outputs a bag measures."""
    by_field = {q.state_field: q.topic for q in T.QUANTITIES.values() if q.state_field}
    return {name: by_field[name] for name in output_names if name in by_field}


class TwinLivePublisher:
    """Twin frames -> live view messages, with the mapping of the node and the bag writer
    (interfaces.twin_messages): DrillState and the scalars every frame, StickSlip every
    `stick_slip_period_s`, a DiagnosticArray with the run's pacing once a second."""

    def __init__(self, server, *, model: str = "axial_torsional", frame_id: str | None = None,
                 stick_slip_period_s: float = 0.5, name: str = "drill_twin"):
        from drill_twin.interfaces.twin_messages import DEFAULT_FRAME_ID

        self.server = server
        self.model = model
        self.frame_id = DEFAULT_FRAME_ID if frame_id is None else frame_id
        self.period = stick_slip_period_s
        self._next_ss = stick_slip_period_s
        self._next_diag = 0.0
        self.name = name

    def setpoints(self, t_s: float, sp: Mapping[str, float]) -> None:
        ns = int(round(t_s * 1e9))
        for key, v in sp.items():
            if v is not None and key in SETPOINT_TOPICS:
                self.server.publish(SETPOINT_TOPICS[key], {"data": float(v)}, ns)

    def frame(self, t_s: float, out: Mapping[str, float], twin=None, pacing=None,
              measured: Mapping[str, float] | None = None) -> None:
        """One frame of outputs at simulation time t_s; `measured`: {topic: value} of a replayed bag."""
        from drill_twin.interfaces.twin_messages import (SCALAR_OUTPUTS, drill_state_fields, stick_slip_fields,
                                                         with_header)

        ns = int(round(t_s * 1e9))
        pub = self.server.publish
        pub(T.STATE_TOPIC, with_header(drill_state_fields(out, self.model), ns, self.frame_id), ns)
        for topic, key in SCALARS.items():
            pub(topic, {"data": float(out[SCALAR_OUTPUTS[key]])}, ns)
        for topic, value in (measured or {}).items():
            pub(topic, {"data": float(value)}, ns)
        if twin is not None and t_s + 1e-9 >= self._next_ss:
            self._next_ss += self.period
            pub(T.STICK_SLIP_TOPIC, with_header(stick_slip_fields(twin.indicators()), ns, self.frame_id), ns)
        if pacing is not None and t_s + 1e-9 >= self._next_diag:
            self._next_diag += 1.0
            values = pacing() if callable(pacing) else pacing
            pub(DIAGNOSTICS_TOPIC, diagnostics_dict(ns, self.name, values, twin), ns)


def diagnostics_dict(stamp_ns: int, name: str, pacing: Mapping[str, float], twin=None) -> dict:
    """A DiagnosticArray (as a dict) with a pacing status (rtf, lateness_p99_ms, ...) and the solver's
    statistics, with the key names of the node's /diagnostics."""
    from drill_twin.interfaces.twin_messages import stamp

    def kv(k, v):
        return {"key": str(k), "value": f"{v:.6g}" if isinstance(v, float) else str(v)}
    rtf = float(pacing.get("rtf", 0.0))
    target = pacing.get("speed")
    late = target is not None and rtf < 0.95 * float(target)
    msg = (f"RTF {rtf:.2f}" + (f" (target {float(target):g})" if target else " (as fast as possible)"))
    status = [{"level": 1 if late else 0, "name": f"{name}: pacing", "message": msg, "hardware_id": name,
               "values": [kv(k, v) for k, v in pacing.items()]}]
    if twin is not None:
        status.append({"level": 0, "name": f"{name}: solver", "message": "ok", "hardware_id": name,
                       "values": [kv(k, v) for k, v in dict(twin.stats).items()]})
    return {"header": {"stamp": stamp(stamp_ns), "frame_id": ""}, "status": status}
