"""The one error type a user can cause: :class:`ConfigurationError`.

Every bad scenario field, model file or frame name raises it, with a message that names
the field, the value given and what would be valid (``<field> = <value>: <expected>``).
The diagram scripts print it as one line and exit with status 2.
"""

from __future__ import annotations

from typing import Any


class TjhicDrakeError(Exception):
    """Base class of every error raised on purpose by tjhic_drake.

    Attributes:
        exit_status: the scripts' exit status for it (run.cli.run_main): 2, bad input,
            unless a subclass is a fault of the data or the machine instead (1).
    """

    exit_status = 2


class ConfigurationError(TjhicDrakeError, ValueError):
    """A scenario or model value is invalid (type, size, sign, range, or a name that the
    model does not have).

    Attributes:
        field: the scenario field at fault, e.g. "controller.atjcm.K_v".
    """

    def __init__(self, field: str, message: str):
        super().__init__(message)
        self.field = field

    def __reduce__(self):
        # Picklable (it crosses process boundaries in parallel studies).
        return type(self), (self.field, str(self))


#: The longest error message printed (longer ones keep their start and end).
MAX_MESSAGE_CHARS = 400


def shorten(text: str, limit: int = MAX_MESSAGE_CHARS) -> str:
    """``text`` on one line (whitespace runs collapsed) and at most ``limit`` characters:
    the start and the end are kept, the middle replaced by " ... "."""
    line = " ".join(str(text).split())
    if len(line) <= limit:
        return line
    keep = limit - 5
    return line[: keep * 2 // 3] + " ... " + line[-(keep - keep * 2 // 3):]


def format_value(value: Any) -> str:
    """Short printable form of a bad value for an error message."""
    import numpy as np

    if isinstance(value, np.ndarray):
        return np.array2string(value, precision=6, threshold=20)
    text = repr(value)
    return text if len(text) <= 200 else text[:197] + "..."


def config_error(field: str, value: Any, expected: str) -> ConfigurationError:
    """The standard message: ``<field> = <value>: <expected>``."""
    return ConfigurationError(field, f"{field} = {format_value(value)}: {expected}")
