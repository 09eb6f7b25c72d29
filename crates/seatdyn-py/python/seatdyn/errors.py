"""The exceptions seatdyn raises.

Every error is a :class:`SeatdynError`. Bad input is also a :class:`ValueError`
(:class:`ModelError` for a problem located in an input file, :class:`InputError` for
a bad argument); a name the model lacks is an :class:`UnknownNameError`, also a
:class:`KeyError`; a run that fails (the integrator cannot meet its tolerance, a model
diverges) is a :class:`RunError`, also a :class:`RuntimeError`.
"""

from typing import Optional


class SeatdynError(Exception):
    """Base class of every seatdyn error."""


class ModelError(SeatdynError, ValueError):
    """A problem in a model, study or identification file, or in a parameter change.

    ``file`` names the file (empty for a parameter change or an input given as an
    argument), ``line`` is the 1-based line when known, ``field`` the dotted field path
    (``elements.cushion.k3``) when the problem belongs to a field, ``argument`` the
    argument the problem is in (``"set"`` for a parameter change, ``"inputs"``), else
    None; ``str(e)`` is the message the command line prints for a file's problem.
    """

    def __init__(
        self,
        message: str,
        file: str = "",
        line: Optional[int] = None,
        field: Optional[str] = None,
        argument: Optional[str] = None,
    ):
        super().__init__(message)
        self.file = file
        self.line = line
        self.field = field
        self.argument = argument


class InputError(SeatdynError, ValueError):
    """A bad argument: a value out of range, a NaN in an array, a wrong shape.

    ``argument`` is the keyword of the argument at fault when the library knows it
    (``"duration"``), else None.
    """

    def __init__(self, message: str, argument: Optional[str] = None):
        super().__init__(message)
        self.argument = argument


class UnknownNameError(SeatdynError, KeyError):
    """A channel, input or other name the model does not have; the message lists the
    names it has (or says it has none)."""

    def __str__(self) -> str:
        # KeyError would show the message quoted, as a key.
        return str(self.args[0]) if self.args else ""


class RunError(SeatdynError, RuntimeError):
    """A computation that failed on valid input (for example a diverging model)."""


class InternalError(SeatdynError, RuntimeError):
    """A defect in seatdyn itself (a Rust panic caught before it could abort Python)."""
