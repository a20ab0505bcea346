"""Live view: a Foxglove WebSocket server for the twin's topics (server.py, topics.py), paced runs for
`simulate --live` / `replay --live` (pace.py) and the driller's page served over HTTP (page.py, web/,
bag_view.py). A layer after bag/ (it reads bags for the page) and before ros/ (the node uses it)."""
from drill_twin.live.server import DEFAULT_HOST, DEFAULT_PORT, LiveOptions, LiveServer

__all__ = ["DEFAULT_HOST", "DEFAULT_PORT", "LiveOptions", "LiveServer"]
