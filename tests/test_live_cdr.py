"""The live view's fast CDR encoder gives the bytes rosbags' serializer gives (a peer implementation)."""
import random

import pytest

from drill_twin import interfaces
from drill_twin.live.cdr import encoder


@pytest.mark.parametrize("typename", ["std_msgs/msg/Float64", "drill_twin_msgs/msg/DrillState",
                                      "drill_twin_msgs/msg/StickSlip", "rosgraph_msgs/msg/Clock"])
def test_fast_cdr_equals_rosbags(typename):
    rng = random.Random(7)
    enc = encoder(typename)
    for _ in range(50):
        msg = interfaces.from_dict(typename, {})
        for name, (kind, args) in interfaces.fields(typename):
            if name == "header":
                msg.header.stamp.sec = rng.randrange(0, 2**31)
                msg.header.stamp.nanosec = rng.randrange(0, 10**9)
                msg.header.frame_id = "rig" * rng.randrange(0, 4)
            elif args[0] == "float64":
                setattr(msg, name, rng.uniform(-1e6, 1e6))
            elif args[0] == "string":
                setattr(msg, name, "x" * rng.randrange(0, 9))
            elif args[0] == "bool":
                setattr(msg, name, rng.random() < 0.5)
            elif args[0] == "uint8":
                setattr(msg, name, rng.randrange(0, 4))
            elif name == "clock":
                msg.clock.sec, msg.clock.nanosec = rng.randrange(0, 2**31), rng.randrange(0, 10**9)
        assert enc(msg) == interfaces.serialize(msg, typename)


def test_arrays_fall_back_to_the_generic_serializer():
    assert encoder("diagnostic_msgs/msg/DiagnosticArray") is None
