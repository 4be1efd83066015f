"""Typed errors of the ADS-B encoder, all rooted at :class:`ValueError`.

Every error names the offending keyword (``field``), keeps the rejected value
(``value``) and, where a range applies, states it (``allowed``). ``str(err)``
reads ``"<field>: <problem>"``, e.g.
``"lat_deg: 95.0 is outside -90 <= lat_deg <= 90"``, so a command-line shell
can print it as it stands.

The encoder never clips: a value that the message field cannot carry is an
error, not a saturated code.
"""

from __future__ import annotations

__all__ = [
    "EncodeError",
    "FieldTypeError",
    "InvalidCallsignError",
    "InvalidIcaoError",
    "NotFiniteError",
    "OutOfRangeError",
]


class EncodeError(ValueError):
    """A value cannot be encoded into an ADS-B message.

    Attributes:
        field: the keyword argument that holds the bad value, e.g. ``"lat_deg"``.
        value: the rejected value, unchanged.
        allowed: the allowed values in words, e.g. ``"-90 <= lat_deg <= 90"``.
        problem: what is wrong, without the field name.
    """

    def __init__(self, field: str, value: object, problem: str, allowed: str = "") -> None:
        super().__init__(f"{field}: {problem}")
        self.field = field
        self.value = value
        self.problem = problem
        self.allowed = allowed


class OutOfRangeError(EncodeError):
    """A finite number lies outside what the message field can carry."""

    def __init__(self, field: str, value: object, allowed: str) -> None:
        super().__init__(field, value, f"{value!r} is outside {allowed}", allowed)


class NotFiniteError(EncodeError):
    """A number is NaN or infinite."""

    def __init__(self, field: str, value: object, allowed: str) -> None:
        super().__init__(field, value, f"{value!r} is not a finite number ({allowed})", allowed)


class FieldTypeError(EncodeError, TypeError):
    """A value has the wrong type (e.g. a string where a number is expected).

    Also a :class:`TypeError`, so either ``except`` catches it.
    """

    def __init__(self, field: str, value: object, expected: str) -> None:
        super().__init__(
            field, value, f"{value!r} ({type(value).__name__}) is not {expected}", expected
        )


class InvalidIcaoError(EncodeError):
    """The ICAO 24-bit aircraft address is malformed or out of range."""


class InvalidCallsignError(EncodeError):
    """The callsign is too long or holds characters outside the 6-bit alphabet."""
