"""The drillstring turned into per-segment property arrays along MD."""
from drill_twin.string.segments import StringSegments, component_ranges, discretise

__all__ = ["StringSegments", "component_ranges", "discretise"]
