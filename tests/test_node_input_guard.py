"""The node's setpoint guard (drill_twin.ros.input_guard): NaN, infinity and out-of-limit values are
rejected (or clamped) and counted, stale setpoints are held or ramped to the safe value, only changes
reach the twin, and only the most recently commanded top-drive channel is in effect."""
import math

import pytest

from drill_twin.ros.input_guard import InputGuard

LIMITS = {"hook_velocity": (-0.5, 0.5), "motor_voltage": (0.0, 800.0), "rpm": (0.0, 250.0)}


def guard(**kw):
    return InputGuard(LIMITS, **kw)


def test_bad_values_are_rejected_counted_and_the_last_good_value_stays():
    g = guard(timeout_s=0.0)
    assert g.offer("hook_velocity", 0.1, 0.0) == "accepted"
    assert g.frame_setpoints(0.01) == {"hook_velocity": 0.1}
    assert g.frame_setpoints(0.02) == {}                       # no change: nothing re-applied
    assert g.offer("hook_velocity", math.nan, 0.03) == "nan"
    assert g.offer("hook_velocity", math.inf, 0.04) == "inf"
    assert g.offer("hook_velocity", -math.inf, 0.05) == "inf"
    assert g.offer("hook_velocity", 0.6, 0.06) == "out_of_limits"
    assert g.offer("hook_velocity", "x", 0.07) == "nan"
    assert g.frame_setpoints(0.08) == {}
    st = g.status(0.08)["hook_velocity"]
    assert st["value"] == 0.1 and st["accepted"] == 1
    assert st["rejected"] == {"nan": 2, "inf": 2, "out_of_limits": 1}
    assert math.isnan(st["last_rejected"])                     # the "x"
    assert g.totals()["rejected"] == 5 and g.events == 5
    assert g.offer("hook_velocity", 0.5, 0.09) == "accepted"   # limits are inclusive


def test_clamp_mode_applies_the_nearest_limit():
    g = guard(limit_action="clamp")
    assert g.offer("rpm", 400.0, 0.0) == "clamped"
    assert g.frame_setpoints(0.0) == {"rpm": 250.0}
    assert g.offer("rpm", math.nan, 0.0) == "nan"              # NaN is never clamped
    assert g.totals()["clamped"] == 1 and g.totals()["rejected"] == 1


def test_timeout_hold_last_marks_stale_and_keeps_the_value():
    g = guard(timeout_s=1.0, timeout_action="hold_last")
    g.offer("hook_velocity", 0.2, 10.0)
    g.frame_setpoints(10.0)
    assert g.frame_setpoints(10.9) == {} and not g.any_stale()
    assert g.frame_setpoints(11.1) == {}
    assert g.any_stale() and g.status(11.1)["hook_velocity"]["timeouts"] == 1
    assert g.status(11.1)["hook_velocity"]["value"] == 0.2
    assert g.status(11.1)["hook_velocity"]["age_s"] == pytest.approx(1.1)
    g.offer("hook_velocity", 0.3, 12.0)                        # fresh value: no longer stale
    assert not g.any_stale() and g.frame_setpoints(12.0) == {"hook_velocity": 0.3}


def test_timeout_ramp_to_safe_goes_linearly_to_the_safe_value():
    g = guard(timeout_s=0.5, timeout_action="ramp_to_safe", safe={"hook_velocity": 0.0}, ramp_time_s=2.0)
    g.offer("hook_velocity", 0.4, 0.0)
    g.frame_setpoints(0.0)
    assert g.frame_setpoints(0.6) == {}                        # stale from here, ramp starts at 0.4
    assert g.frame_setpoints(1.6)["hook_velocity"] == pytest.approx(0.2)
    assert g.frame_setpoints(2.1)["hook_velocity"] == pytest.approx(0.1)
    assert g.frame_setpoints(3.0)["hook_velocity"] == 0.0
    assert g.frame_setpoints(4.0) == {}                        # at the safe value: no more changes
    assert g.status(4.0)["hook_velocity"]["timeouts"] == 1


def test_never_commanded_channels_do_not_time_out():
    g = guard(timeout_s=0.1, timeout_action="ramp_to_safe")
    assert g.frame_setpoints(100.0) == {} and not g.any_stale()


def test_only_the_latest_top_drive_command_is_in_effect():
    g = guard(timeout_s=1.0, timeout_action="ramp_to_safe", safe={"rpm": 0.0, "motor_voltage": 0.0})
    g.offer("rpm", 100.0, 0.0)
    g.offer("motor_voltage", 400.0, 0.1)
    assert g.frame_setpoints(0.1) == {"motor_voltage": 400.0}  # the rpm command was superseded
    st = g.status(0.1)
    assert st["motor_voltage"]["active"] and not st["rpm"]["active"]
    # rpm is out of effect: it neither times out nor ramps; the voltage does
    out = g.frame_setpoints(2.0)
    assert "rpm" not in out and g.status(2.0)["motor_voltage"]["stale"] and not g.status(2.0)["rpm"]["stale"]
    assert g.values_in_effect() == {"motor_voltage": pytest.approx(out.get("motor_voltage", 400.0))}


def test_bad_configuration():
    with pytest.raises(ValueError):
        InputGuard(LIMITS, timeout_action="explode")
    with pytest.raises(ValueError):
        InputGuard(LIMITS, limit_action="ignore")
    with pytest.raises(ValueError):
        InputGuard({"rpm": (10.0, 0.0)})
