"""Regenerate the sample bags in this folder: runs the twin over two scenes and records them
(`python bags/make_samples.py`). Each bag holds the node's topics: /drill_twin/cmd/* (the setpoints
applied), /drill_twin/state (DrillState) and /drill_twin/{hookload, surface_torque, bit_rpm} (Float64) every
frame, and /drill_twin/stick_slip (indicators once a second)."""
from __future__ import annotations

from pathlib import Path

from drill_twin.bag.replay import record_twin

HERE = Path(__file__).resolve().parent
SCENES = HERE.parent / "config" / "scenes"

SAMPLES = {
    # pull 3 m out of the hole at 0.3 m/s, stop, run back in: hookload swings with the block's acceleration
    "tripping_vertical.mcap": (SCENES / "vertical.yaml", 28.0, [
        (0.0, {"rpm_setpoint": 0.0, "hook_velocity_m_s": 0.0}),
        (1.0, {"hook_velocity_m_s": -0.3}), (11.0, {"hook_velocity_m_s": 0.0}),
        (14.0, {"hook_velocity_m_s": 0.3}), (24.0, {"hook_velocity_m_s": 0.0})]),
    # drilling 5000 m vertical at 60 rpm, 120 kN: torsional stick-slip (period about 8 s); rpm up to 90 at 20 s
    "drilling_stick_slip.mcap": (SCENES / "stick_slip_vertical_5000m.yaml", 30.0, [
        (20.0, {"rpm_setpoint": 90.0})]),
}


def main() -> None:
    for name, (scene, duration, schedule) in SAMPLES.items():
        rec = record_twin(scene, HERE / name, duration, schedule)
        size = (HERE / name).stat().st_size
        print(f"{name}: {scene.name}, {duration:g} s, {len(rec['t_s'])} frames, {size / 1e3:.0f} kB")


if __name__ == "__main__":
    main()
