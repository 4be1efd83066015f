"""Aircraft identification and category message (BDS 0,8), TC 1-4.

DO-260B §2.2.3.2.5 (ICAO Doc 9871 Table A-2-8). ME field, 56 bits, numbered
as in the standard (ME bit 1 = frame bit 33)::

    ME bits  1-5   6-8   9-14   15-20  21-26  27-32  33-38  39-44  45-50  51-56
            +-----+-----+------+------+------+------+------+------+------+------+
            | TC  | CA  | C1   | C2   | C3   | C4   | C5   | C6   | C7   | C8   |
            |1..4 | cat | 6 b  | 6 b  | 6 b  | 6 b  | 6 b  | 6 b  | 6 b  | 6 b  |
            +-----+-----+------+------+------+------+------+------+------+------+

TC selects the emitter-category set (4 = set A, 3 = B, 2 = C, 1 = D) and CA the
category within it (0 = no information). C1..C8 are the callsign, left to right,
in the 6-bit subset of IA-5 (DO-260B Table 2-68): ``A``-``Z`` = 1-26,
space = 32, ``0``-``9`` = 48-57; every other code is unassigned. Callsigns
shorter than 8 characters are padded on the right with spaces.
"""

from __future__ import annotations

from broadcaster.adsb._common import check_int, df17_frame, parse_icao
from broadcaster.adsb.errors import FieldTypeError, InvalidCallsignError

__all__ = ["CALLSIGN_ALPHABET", "CALLSIGN_LENGTH", "encode_identification"]

CALLSIGN_LENGTH = 8
"""Characters in the callsign field; shorter callsigns are space-padded."""

CALLSIGN_ALPHABET = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789 "
"""Every character the 6-bit callsign field can carry."""

# A-Z -> 1..26, space -> 32, 0-9 -> 48..57: the low six bits of the ASCII code.
_CHAR_CODE: dict[str, int] = {char: ord(char) & 0x3F for char in CALLSIGN_ALPHABET}


def encode_identification(
    icao: str | int,
    callsign: str,
    *,
    typecode: int = 4,
    category: int = 0,
) -> bytes:
    """Encode a DF17 aircraft identification and category squitter.

    Args:
        icao: 24-bit address, 6 hex digits (case-insensitive) or an int.
        callsign: 0 to 8 characters from ``A-Z``, ``0-9`` and space (upper case
            only); padded on the right with spaces to 8.
        typecode: 1 to 4, the emitter-category set (4 = set A, 1 = set D).
        category: 0 to 7, the emitter category within the set (0 = no
            information).

    Returns:
        The 14-byte (112-bit) frame, parity included.

    Raises:
        InvalidIcaoError, InvalidCallsignError, OutOfRangeError, FieldTypeError:
            all :class:`ValueError`; nothing is truncated or case-folded.
    """
    address = parse_icao(icao)
    tc = check_int("typecode", typecode, 1, 4)
    cat = check_int("category", category, 0, 7)
    if not isinstance(callsign, str):
        raise FieldTypeError("callsign", callsign, "a string")
    if len(callsign) > CALLSIGN_LENGTH:
        raise InvalidCallsignError(
            "callsign",
            callsign,
            f"{callsign!r} has {len(callsign)} characters, at most {CALLSIGN_LENGTH} are allowed",
            "0 to 8 of A-Z, 0-9, space",
        )
    chars = 0
    codes = _CHAR_CODE
    for position, char in enumerate(callsign.ljust(CALLSIGN_LENGTH)):
        code = codes.get(char)
        if code is None:
            raise InvalidCallsignError(
                "callsign",
                callsign,
                f"{callsign!r} has {char!r} at position {position}; "
                "allowed characters are A-Z, 0-9 and space",
                "A-Z, 0-9, space",
            )
        chars = (chars << 6) | code
    me = (tc << 51) | (cat << 48) | chars
    return df17_frame(address, me)
