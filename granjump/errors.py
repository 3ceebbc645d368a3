"""Errors that the command line reports as one clear line, never as a traceback."""


class InputError(ValueError):
    """A user-supplied value is out of its allowed range.

    The message names the field, the value given and what would work, e.g.
    ``"restitution e = 1.3 is outside [0, 1]"``.
    """


class SimulationError(RuntimeError):
    """A run cannot go on (a numerical blow-up, say); the message says which grain, when, and what to change."""
