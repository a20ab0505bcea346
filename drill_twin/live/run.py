"""A twin run (simulate or replay) served on the live view: setpoints and frames go to the Foxglove
WebSocket (live.topics.TwinLivePublisher), paced to wall time (live.pace.WallPacer) when asked, with
the run's pacing in /diagnostics. `add_live_options` puts the common --live flags on a subcommand."""
from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from drill_twin.errors import InputError
from drill_twin.live.pace import WallPacer
from drill_twin.live.server import DEFAULT_HOST, DEFAULT_PORT, LiveOptions, LiveServer
from drill_twin.live.topics import TwinLivePublisher, measured_topics, twin_topics


def add_live_options(p, *, speed: bool = True) -> None:
    """--live, --live-port, --live-host, --dashboard-port (and --live-speed for simulate)."""
    g = p.add_argument_group("live view (Foxglove WebSocket, driller's page)")
    g.add_argument("--live", action="store_true",
                   help="serve the run's topics on a Foxglove WebSocket (ROS 2 CDR with ros2msg schemas) while it "
                        "runs; open it in the Foxglove app or in the page of --dashboard-port")
    g.add_argument("--live-port", type=int, default=DEFAULT_PORT, metavar="PORT",
                   help=f"WebSocket port (default {DEFAULT_PORT}; 0: any free port)")
    g.add_argument("--live-host", default=DEFAULT_HOST, metavar="HOST",
                   help=f"address to listen on (default {DEFAULT_HOST}: this machine only; 0.0.0.0: every interface)")
    g.add_argument("--dashboard-port", type=int, default=None, metavar="PORT",
                   help="also serve the driller's page over HTTP on this port (e.g. 8080)")
    if speed:
        g.add_argument("--live-speed", default="1", metavar="FACTOR|max",
                       help="with --live, pace the run at FACTOR x real time (default 1; max: as fast as possible)")


def parse_speed(text: str) -> float | None:
    if str(text) == "max":
        return None
    try:
        v = float(text)
    except ValueError:
        raise InputError(f"speed {text!r}: expected max or a positive factor of real time") from None
    if not v > 0:
        raise InputError(f"speed must be positive, got {text}")
    return v


def options_from_args(args, scene: str | None = None) -> LiveOptions:
    for name in ("live_port", "dashboard_port"):
        v = getattr(args, name, None)
        if v is not None and not 0 <= v <= 65535:
            raise InputError(f"--{name.replace('_', '-')} {v}: expected a port 0-65535")
    return LiveOptions(port=args.live_port, host=args.live_host, dashboard_port=args.dashboard_port, scene=scene)


class LiveRun:
    """Observer of a twin run: setpoints(t_s, sp) and frame(t_s, out, twin) publish; frame() also
    sleeps to the wall-clock deadline when `sleep` (simulate) and measures the RTF either way.
    `references`: {output name: bag.replay.Signal} of a replay, served as /drill_twin/measured/*."""

    def __init__(self, options: LiveOptions, frame_s: float, speed: float | None = 1.0, *, sleep: bool = True,
                 references: Mapping | None = None, model: str = "axial_torsional", log=None):
        self.refs = {name: sig for name, sig in (references or {}).items()}
        self.measured = measured_topics(self.refs)
        self.server = LiveServer(twin_topics(self.measured), options)
        self.publisher = TwinLivePublisher(self.server, model=model)
        self.pacer = WallPacer(frame_s, speed if sleep else None)
        self.speed = speed
        if log is not None:
            page = f", page {self.server.page_url}" if self.server.page_url else ""
            log(f"live view: {self.server.ws_url} (Foxglove WebSocket){page}")

    def setpoints(self, t_s: float, sp: Mapping[str, float]) -> None:
        self.publisher.setpoints(t_s, sp)

    def frame(self, t_s: float, out: Mapping[str, float], twin=None) -> None:
        measured = {}
        for name, topic in self.measured.items():
            sig = self.refs[name]
            if sig.t[0] - 1e-9 <= t_s <= sig.t[-1] + 1e-9:
                measured[topic] = float(np.interp(t_s, sig.t, sig.v))
        self.publisher.frame(t_s, out, twin, pacing=lambda: self.pacing(t_s), measured=measured)
        self.pacer.wait()

    def pacing(self, t_s: float) -> dict:
        stats = self.pacer.stats()
        pacing = {"rtf": stats["rtf"], "lateness_p99_ms": stats["lateness_p99_ms"], "sim_time_s": float(t_s),
                  "viewer_dropped": self.server.dropped}
        if self.speed is not None:
            pacing["speed"] = self.speed
        return pacing

    def close(self) -> None:
        self.server.close()
