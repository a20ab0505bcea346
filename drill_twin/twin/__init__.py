"""The real-time twin: model + incremental BDF stepping + stick-slip indicators."""
from drill_twin.twin.indicators import StickSlipIndicators, StickSlipMonitor
from drill_twin.twin.twin import SETPOINT_NAMES, Setpoints, Twin

__all__ = ["Twin", "Setpoints", "SETPOINT_NAMES", "StickSlipMonitor", "StickSlipIndicators"]
