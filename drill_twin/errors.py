"""Errors a user can act on: the CLI prints them as one line and exits 2, never a traceback."""


class DrillTwinError(Exception):
    """Base class for every error that reaches the user as a one-line message."""


class ConfigError(DrillTwinError):
    """A scene or parameter file is wrong; the message names the key and the problem."""

    def __init__(self, key: str, problem: str):
        self.key = key
        self.problem = problem
        super().__init__(f"{key}: {problem}" if key else problem)


class InputError(DrillTwinError):
    """A data file (CSV, bag) or command-line value cannot be used as given."""


class SolverError(DrillTwinError):
    """The integrator failed; the message says where (time) and why (SUNDIALS flag)."""
