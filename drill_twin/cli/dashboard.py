"""`drill-twin dashboard`: serve the driller's page (live/web) over HTTP. It reads the live stream of a
node (`-p live.enabled:=true`), `simulate --live` or `replay --live` from their Foxglove WebSocket, and
opens bags (MCAP from the node, `simulate --record`, `import`) to scrub and replay through the twin."""
from __future__ import annotations

import sys
import time

EPILOG = """\
Examples:
  drill-twin simulate config/scenes/stick_slip_vertical_5000m.yaml --duration 600 --live &
  drill-twin dashboard                     # then open http://127.0.0.1:8080/
  drill-twin dashboard --no-live --bag bags/drilling_stick_slip.mcap \\
      --scene config/scenes/stick_slip_vertical_5000m.yaml
The page fetches nothing from the internet (uPlot ships inside the package).
"""


def register(subparsers) -> None:
    import argparse

    from drill_twin.live.page import DEFAULT_DASHBOARD_PORT
    from drill_twin.live.server import DEFAULT_HOST, DEFAULT_PORT

    p = subparsers.add_parser(
        "dashboard", help="serve the driller's page (live charts, stick-slip, health, bags)",
        description="Serve the driller's page: strip charts of top-drive and bit RPM, surface and bit torque, "
                    "hookload and WOB over a chosen window, the stick-slip panel, solver and pacing health from "
                    "/diagnostics, and bags opened from disk (scrub, replay through the twin against the "
                    "measured topics).", epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--port", type=int, default=DEFAULT_DASHBOARD_PORT, help=f"HTTP port (default {DEFAULT_DASHBOARD_PORT})")
    p.add_argument("--host", default=DEFAULT_HOST, help=f"address to listen on (default {DEFAULT_HOST})")
    p.add_argument("--live-port", type=int, default=DEFAULT_PORT,
                   help=f"port of the Foxglove WebSocket the page reads, on the page's host (default {DEFAULT_PORT})")
    p.add_argument("--live-url", default=None, metavar="ws://HOST:PORT", help="the WebSocket on another host")
    p.add_argument("--no-live", action="store_true", help="bags only: do not connect to a live stream")
    p.add_argument("--bag", metavar="FILE.mcap", help="open this bag when the page loads")
    p.add_argument("--scene", metavar="SCENE.yaml", help="scene for replaying bags through the twin in the page")
    p.add_argument("--duration", type=float, default=0.0, metavar="S", help="stop after S seconds (0: Ctrl-C)")
    p.set_defaults(func=run)


def run(args) -> int:
    from drill_twin.errors import InputError
    from drill_twin.live.page import PageServer

    if args.bag:
        from pathlib import Path

        if not Path(args.bag).exists():
            raise InputError(f"{args.bag}: no such bag file")
    ws_url = "" if args.no_live else args.live_url
    page = PageServer(port=args.port, host=args.host, ws_port=args.live_port, ws_url=ws_url, scene=args.scene,
                      preload=str(args.bag) if args.bag else None)
    print(f"driller's page on {page.url} (Ctrl-C stops)", file=sys.stderr, flush=True)
    try:
        t_end = time.monotonic() + args.duration if args.duration > 0 else None
        while t_end is None or time.monotonic() < t_end:
            time.sleep(0.2)
    except KeyboardInterrupt:
        pass
    finally:
        page.close()
    return 0
