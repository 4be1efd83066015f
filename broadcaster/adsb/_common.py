"""Shared pieces of the DF17 encoders: input checks, ICAO parsing, frame assembly.

DF17 extended squitter, 112 bits (DO-260B §2.2.3.1, ICAO Annex 10 Vol IV
§3.1.2.8.6)::

     bit  1      6    9                 33                              89              112
         +-------+----+-----------------+-------------------------------+----------------+
         | DF=17 |CA=5| AA (ICAO, 24)   | ME (56)                       | PI (24)        |
         +-------+----+-----------------+-------------------------------+----------------+

DF=17 with CA=5 ("level 2+ transponder, airborne") makes the first byte 0x8D.
PI is the CRC-24 of the first 88 bits (:mod:`broadcaster.crc`), not overlaid
with the address.
"""

from __future__ import annotations

import math
import operator

from broadcaster.adsb.errors import (
    FieldTypeError,
    InvalidIcaoError,
    NotFiniteError,
    OutOfRangeError,
)
from broadcaster.crc import crc24

__all__ = [
    "DF17_CA5_HEADER",
    "check_flag",
    "check_int",
    "check_real",
    "df17_frame",
    "parse_icao",
]

DF17_CA5_HEADER = (17 << 3) | 5
"""First byte of every frame built here: DF=17, CA=5 (0x8D)."""

_HEX_DIGITS = frozenset("0123456789abcdefABCDEF")
_ICAO_MAX = (1 << 24) - 1


def parse_icao(icao: str | int) -> int:
    """Return the 24-bit ICAO aircraft address as an int.

    Args:
        icao: 6 hexadecimal digits (case-insensitive, no prefix, no spaces) or an
            int with 0 <= icao <= 0xFFFFFF.

    Raises:
        InvalidIcaoError: malformed string or an int out of range.
        FieldTypeError: neither str nor int.
    """
    if isinstance(icao, str):
        if len(icao) != 6 or not _HEX_DIGITS.issuperset(icao):
            raise InvalidIcaoError(
                "icao", icao, f"{icao!r} is not 6 hexadecimal digits (e.g. '4840D6')"
            )
        return int(icao, 16)
    if isinstance(icao, bool):
        raise FieldTypeError("icao", icao, "6 hex digits or an int")
    try:
        address = operator.index(icao)
    except TypeError:
        raise FieldTypeError("icao", icao, "6 hex digits or an int") from None
    if not 0 <= address <= _ICAO_MAX:
        raise InvalidIcaoError(
            "icao", icao, f"{icao!r} is outside 0 <= icao <= 0xFFFFFF (24 bits)", "0..0xFFFFFF"
        )
    return address


def check_real(field: str, value: float, allowed: str, low: float, high: float) -> float:
    """Return ``value`` as a float after checking type, finiteness and range.

    ``low <= value <= high`` must hold; callers with open bounds check the
    rounded code themselves and pass the closed hull here.

    Raises:
        FieldTypeError: not an int or float (bool is refused).
        NotFiniteError: NaN or infinite.
        OutOfRangeError: outside [low, high].
    """
    kind = type(value)
    if kind is not float and kind is not int:
        # bool is an int to Python but never a measurement; numpy scalars are fine.
        if isinstance(value, (bool, str, bytes)):
            raise FieldTypeError(field, value, "a number")
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise FieldTypeError(field, value, "a number") from None
    try:
        number = float(value)
    except OverflowError:
        raise OutOfRangeError(field, value, allowed) from None
    if not math.isfinite(number):
        raise NotFiniteError(field, value, allowed)
    if not low <= number <= high:
        raise OutOfRangeError(field, value, allowed)
    return number


def check_int(field: str, value: int, low: int, high: int) -> int:
    """Return ``value`` as an int after checking type and ``low <= value <= high``.

    Raises:
        FieldTypeError: not an integer (floats and bools are refused).
        OutOfRangeError: outside [low, high].
    """
    if type(value) is not int:
        if isinstance(value, bool):
            raise FieldTypeError(field, value, "an integer")
        try:
            value = operator.index(value)
        except TypeError:
            raise FieldTypeError(field, value, "an integer") from None
    if not low <= value <= high:
        raise OutOfRangeError(field, value, f"{low} <= {field} <= {high}")
    return value


def check_flag(field: str, value: bool | int) -> bool:
    """Return a one-bit flag; accepts bool or the ints 0 and 1.

    Raises:
        FieldTypeError: anything else (e.g. the string ``"yes"``).
    """
    if value is True or value is False:
        return value
    if type(value) is int and value in (0, 1):
        return bool(value)
    raise FieldTypeError(field, value, "a bool (or 0/1)")


def df17_frame(icao: int, me: int) -> bytes:
    """Assemble the 14-byte DF17 frame: DF=17, CA=5, ``icao``, ``me``, parity.

    Args:
        icao: 24-bit address, already checked.
        me: 56-bit ME field, already built.
    """
    head = ((DF17_CA5_HEADER << 80) | (icao << 56) | me).to_bytes(11, "big")
    return head + crc24(head).to_bytes(3, "big")
