"""Entry point of `drill_twin_node`: a signal while the heavy modules (rclpy or the DDS layer, numba,
scipy, pint) still import ends the process with one line instead of a traceback from inside an import;
from the node's construction on, drill_twin.ros.node.main handles it (one line too)."""
from __future__ import annotations

import os
import signal
import sys

PROG = "drill_twin_node"


def _interrupted(signum, frame):  # nothing is open yet: leave at once (a requested stop: exit 0)
    os.write(2, f"{PROG}: interrupted during start-up ({signal.Signals(signum).name})\n".encode())
    os._exit(0)


def main(args: list[str] | None = None) -> int:
    old = {s: signal.signal(s, _interrupted) for s in (signal.SIGINT, signal.SIGTERM)}
    from drill_twin.ros.node import main as node_main

    for s, handler in old.items():
        signal.signal(s, handler)
    return node_main(args, prog=PROG)


if __name__ == "__main__":
    sys.exit(main())
