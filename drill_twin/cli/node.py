"""`drill-twin node [--scene FILE] [--params FILE] [--duration S]`: run the ROS 2 node `drill_twin`
(on rclpy when it is installed, else on drill_twin's DDS layer) until Ctrl-C / SIGTERM or the duration."""
from __future__ import annotations

import argparse
from pathlib import Path

from drill_twin.errors import InputError


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "node", help="run the ROS 2 node drill_twin (setpoints in, rig measurements out, real time)",
        description="Run the twin as the ROS 2 node /drill_twin: it subscribes ~/cmd/hook_velocity (m/s, + down), "
                    "~/cmd/motor_voltage (V) and ~/cmd/rpm, and publishes ~/hookload, ~/surface_torque, "
                    "~/bit_rpm, ~/state, ~/stick_slip, /diagnostics (and /clock when real_time is false). "
                    "Parameters come from --params (a ROS params file, see config/drill_twin.yaml) and the "
                    "options below; anything after --ros-args goes to ROS (e.g. --ros-args -p real_time:=false). "
                    "ROS_DOMAIN_ID and ROS_AUTOMATIC_DISCOVERY_RANGE (default here: LOCALHOST) apply.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--scene", metavar="FILE", help="scene YAML (overrides the params file's scene_file)")
    p.add_argument("--params", metavar="FILE", help="ROS 2 params file (/drill_twin: ros__parameters: ...)")
    p.add_argument("--duration", type=float, metavar="S",
                   help="stop after S seconds of simulated time (default: run until Ctrl-C / SIGTERM)")
    p.add_argument("--opcua", metavar="URL", nargs="?", const="opc.tcp://127.0.0.1:4840",
                   help="also serve an OPC UA endpoint (default URL opc.tcp://127.0.0.1:4840): Objects/Twin/"
                        "Outputs, Setpoints, Diagnostics; security and certificates: opcua.* parameters")
    p.add_argument("--ros-args", dest="ros_args", nargs=argparse.REMAINDER, metavar="ARG",
                   help="the rest of the command line goes to ROS (-p name:=value, --params-file, -r from:=to)")
    p.set_defaults(func=run)


def ros_arguments(args) -> list[str]:
    """The rclpy argument list for the node (program name first)."""
    extra = list(args.ros_args or [])
    ros = []
    if args.params:
        if not Path(args.params).is_file():
            raise InputError(f"--params {args.params}: no such file")
        ros += ["--params-file", str(args.params)]
    if args.scene:
        if not Path(args.scene).is_file():
            raise InputError(f"--scene {args.scene}: no such file")
        ros += ["-p", f"scene_file:={Path(args.scene).resolve()}"]
    if args.duration is not None:
        if not args.duration > 0:
            raise InputError(f"--duration {args.duration:g}: must be positive")
        ros += ["-p", f"duration_s:={float(args.duration)!r}"]
    if args.opcua:
        ros += ["-p", f"opcua.url:={args.opcua}"]
    ros += extra
    return ["drill-twin-node"] + (["--ros-args", *ros] if ros else [])


def run(args) -> int:
    from drill_twin.ros.node import main

    return main(ros_arguments(args), prog="drill-twin node")
