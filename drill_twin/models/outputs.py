"""The one table of twin outputs: name (SI, rpm only where the name says so), unit, meaning, and where each
goes: the DrillState message field of the same name, a Float64 scalar topic. Every rung's `outputs()` gives
the RUNG_OUTPUTS; the twin adds hook_position_m (TWIN_OUTPUTS). The twin's recorder (Twin.run, simulate),
interfaces/twin_messages.py and the bag reader and writer (bag/replay.py) take their lists from here.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Output:
    name: str
    unit: str
    doc: str
    in_state: bool = True  # a DrillState field of the same name
    scalar_topic: str | None = None  # std_msgs/Float64 topic (relative to the node namespace)
    rung: bool = True  # given by the rung's outputs(); False: added by the twin


OUTPUTS = (
    Output("hookload_n", "N", "force in the drill line incl. block weight", scalar_topic="hookload"),
    Output("surface_torque_nm", "N*m", "torque the top drive applies to the string", scalar_topic="surface_torque"),
    Output("top_drive_rpm", "rpm", "quill speed"),
    Output("bit_rpm", "rpm", "bit speed", scalar_topic="bit_rpm"),
    Output("wob_n", "N", "weight on bit"),
    Output("bit_torque_nm", "N*m", "torque on bit"),
    Output("bit_depth_m", "m", "measured depth of the bit"),
    Output("hole_depth_m", "m", "measured depth of the hole bottom"),
    Output("motor_current_a", "A", "top-drive motor current"),
    Output("motor_voltage_v", "V", "top-drive motor voltage", in_state=False),
    Output("motor_torque_nm", "N*m", "motor torque at the quill", in_state=False),
    Output("rop_m_h", "m/h", "rate of penetration (DrillState carries it as rop_m_s)", in_state=False),
    Output("hook_velocity_m_s", "m/s", "hook velocity, + down"),
    Output("hook_position_m", "m", "block travel (integral of the hook velocity), + down", rung=False),
)
BY_NAME = {o.name: o for o in OUTPUTS}
RUNG_OUTPUTS = tuple(o.name for o in OUTPUTS if o.rung)
"""What every rung's outputs(t, y) returns."""
TWIN_OUTPUTS = tuple(o.name for o in OUTPUTS)
"""What Twin.advance returns (plus t_s) and Twin.run records."""
STATE_OUTPUTS = tuple(o.name for o in OUTPUTS if o.in_state)
"""DrillState fields copied from the output of the same name."""
SCALAR_OUTPUTS = {o.scalar_topic: o.name for o in OUTPUTS if o.scalar_topic}
"""Float64 topic -> output."""
