"""``OptionError``: a rejected argument, naming it (a leaf module: everything may raise it)."""

from __future__ import annotations


class OptionError(ValueError):
    """A ``ValueError`` naming the argument or option that is wrong.

    ``field`` is the name as the Python API spells it (``"selection_noise_bits"``,
    ``"goal[1]"``); ``str()`` is the message for Python callers, cells written as tuples.
    ``wire`` is the same problem without the name, cells written as JSON lists
    (``"[1, 1] is an obstacle"``), for a service that answers ``"<its name>: <wire>"``.

    >>> err = OptionError("start", "start (1, 1) is an obstacle", wire="[1, 1] is an obstacle")
    >>> str(err), err.field, err.wire
    ('start (1, 1) is an obstacle', 'start', '[1, 1] is an obstacle')
    >>> OptionError("max_replans", "max_replans must be >= 0, got -1").wire
    'must be >= 0, got -1'
    """

    def __init__(self, field: str, message: str, *, wire: str | None = None) -> None:
        super().__init__(message)
        self.field = field
        self.wire = strip_name(message, field) if wire is None else wire


def strip_name(message: str, field: str) -> str:
    """``message`` without its leading ``field`` name (and the ``:`` after it, if any)."""
    if message.startswith(field):
        rest = message[len(field) :]
        if rest[:1] in (" ", ":"):
            return rest.lstrip(":").lstrip()
    return message


def named(field: str, exc: ValueError) -> OptionError:
    """``exc`` as an :class:`OptionError` naming ``field`` (kept as it is if it already is one)."""
    if isinstance(exc, OptionError):
        return exc
    return OptionError(field, str(exc))
