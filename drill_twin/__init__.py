"""drill_twin."""
