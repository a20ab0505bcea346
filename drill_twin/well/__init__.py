"""Well geometry: minimum-curvature path, lookups along MD and a regular twist frame."""
from drill_twin.well.path import WellPath

__all__ = ["WellPath"]
