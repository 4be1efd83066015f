"""Mode S CRC-24 parity (ICAO Annex 10 Vol IV §3.1.2.3.3, DO-260B §2.2.3.1.2).

The Mode S parity field PI is the remainder of the message bits, multiplied by
``x**24``, divided by the generator polynomial

    G(x) = x^24 + x^23 + ... + x^13 + x^12 + x^10 + x^3 + 1
         = 0x1FFF409   (0xFFF409 with the implicit x^24 term dropped)

For an extended squitter (DF17/DF18) PI is that remainder as it stands; for the
Comm-B replies it is overlaid with the address, which is why
:func:`syndrome` of a DF20/21 frame is the aircraft address and not zero.

The register is 24 bits wide and consumes one byte per table lookup (Sarwate's
byte-wise algorithm), most significant bit first, no reflection, initial value
zero, no final XOR. The two Mode S data lengths (4 and 11 bytes) take a faster
path: the CRC is linear, so the remainder is the XOR of one precomputed
remainder per (byte position, byte value), 11 lookups and no shifting.

>>> parity(bytes.fromhex("8D4840D6202CC371C32CE0")).hex().upper()
'576098'
>>> crc_ok(bytes.fromhex("8D4840D6202CC371C32CE0576098"))
True
"""

from __future__ import annotations

__all__ = [
    "GENERATOR",
    "crc24",
    "crc_ok",
    "parity",
    "syndrome",
]

GENERATOR = 0xFFF409
"""The 24 low-order coefficients of the Mode S generator polynomial."""

_FRAME_LENGTHS_BYTES = (7, 14)


def _build_table() -> tuple[int, ...]:
    table = []
    for byte in range(256):
        reg = byte << 16
        for _ in range(8):
            reg = ((reg << 1) ^ GENERATOR) if reg & 0x800000 else (reg << 1)
        table.append(reg & 0xFFFFFF)
    return tuple(table)


_TABLE: tuple[int, ...] = _build_table()


def _crc24_bytewise(data: bytes | bytearray | memoryview) -> int:
    table = _TABLE
    reg = 0
    for byte in data:
        reg = ((reg << 8) & 0xFFFFFF) ^ table[(reg >> 16) ^ byte]
    return reg


def _build_position_tables() -> tuple[tuple[int, ...], ...]:
    """Entry [i][b]: remainder of byte value b at index i of an 11-byte message.

    The last byte's remainders are the byte table itself; each earlier position
    is the next one advanced through one more zero byte.
    """
    table = _TABLE
    tables = [table]
    for _ in range(10):
        tables.append(tuple(((reg << 8) & 0xFFFFFF) ^ table[reg >> 16] for reg in tables[-1]))
    return tuple(reversed(tables))


_POS = _build_position_tables()
(_P0, _P1, _P2, _P3, _P4, _P5, _P6, _P7, _P8, _P9, _P10) = _POS


def crc24(data: bytes | bytearray | memoryview) -> int:
    """Return the CRC-24 remainder of ``data(x) * x**24`` modulo the generator.

    For the first 88 bits of a DF17 frame (11 bytes: DF, CA, AA, ME) this is the
    parity field PI to append. The result is zero exactly when ``data`` itself is
    divisible by the generator, so ``crc24(frame) == 0`` for a whole valid frame.

    Args:
        data: message bytes, most significant bit first (any length).

    Returns:
        The 24-bit remainder, 0 <= result < 2**24.
    """
    length = len(data)
    if length == 11:
        b0, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10 = data
        return (
            _P0[b0] ^ _P1[b1] ^ _P2[b2] ^ _P3[b3] ^ _P4[b4] ^ _P5[b5]
            ^ _P6[b6] ^ _P7[b7] ^ _P8[b8] ^ _P9[b9] ^ _P10[b10]
        )  # fmt: skip
    if length == 4:
        b0, b1, b2, b3 = data
        return _P7[b0] ^ _P8[b1] ^ _P9[b2] ^ _P10[b3]
    return _crc24_bytewise(data)


def parity(frame_without_pi: bytes | bytearray | memoryview) -> bytes:
    """Return the 3-byte parity field PI for a message without its parity.

    Args:
        frame_without_pi: the leading 4 bytes (short, 56-bit) or 11 bytes (long,
            112-bit) of a Mode S frame.

    Returns:
        PI as 3 bytes, big-endian, ready to append.
    """
    return crc24(frame_without_pi).to_bytes(3, "big")


def syndrome(frame: bytes | bytearray | memoryview) -> int:
    """Return the 24-bit CRC syndrome of a whole 56- or 112-bit Mode S frame.

    This is the remainder of the whole frame (parity included) divided by the
    generator, the quantity pyModeS and dump1090 call the CRC of a message:
    0 for a valid DF11 (interrogator code 0) or DF17/DF18 frame, the aircraft
    address for a valid DF4/5/20/21 reply.

    Raises:
        ValueError: if ``frame`` is not 7 or 14 bytes long.
    """
    length = len(frame)
    if length not in _FRAME_LENGTHS_BYTES:
        raise ValueError(f"frame: {length} bytes is not a Mode S frame length (7 or 14 bytes)")
    return crc24(frame[:-3]) ^ int.from_bytes(frame[-3:], "big")


def crc_ok(frame: bytes | bytearray | memoryview) -> bool:
    """Return True if a 56- or 112-bit frame's parity field matches its data.

    Only meaningful for frames whose parity is not overlaid with an address
    (DF11 with interrogator code 0, DF17, DF18).

    Raises:
        ValueError: if ``frame`` is not 7 or 14 bytes long.
    """
    return syndrome(frame) == 0
