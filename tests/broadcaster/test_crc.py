"""CRC-24 Mode S parity: published frames, a bit-by-bit reference, pyModeS."""

from __future__ import annotations

import random

import pyModeS
import pytest

from broadcaster.crc import GENERATOR, crc24, crc_ok, parity, syndrome

# DF17 frames from The 1090 MHz Riddle and pyModeS's test suite.
PUBLISHED_DF17 = [
    "8D4840D6202CC371C32CE0576098",
    "8D406B902015A678D4D220AA4BDA",
    "8D40621D58C382D690C8AC2863A7",
    "8D40621D58C386435CC412692AD6",
    "8D485020994409940838175B284F",
    "8DA05F219B06B6AF189400CBC33F",
]

# Replies whose parity is overlaid with the address: the syndrome is the address.
ADDRESS_PARITY = [
    ("A0001838CA3E51F0A8000047A36A", 0xEF614D),  # DF20
    ("A800178D10010080F50000D5893E", 0x484B02),  # DF21
    ("28001A1BE6B9D0", 0xB516B8),  # DF5, short
]


def _remainder_bitwise(data: bytes) -> int:
    """Long division of data(x) * x^24 by the 25-bit generator, one bit at a time."""
    poly = (1 << 24) | GENERATOR
    value = int.from_bytes(data, "big") << 24
    for bit in range(len(data) * 8 + 23, 23, -1):
        if value >> bit & 1:
            value ^= poly << (bit - 24)
    return value


def test_generator_is_the_mode_s_polynomial() -> None:
    # x^24 + x^23 + ... + x^13 + x^12 + x^10 + x^3 + 1 (Annex 10 Vol IV 3.1.2.3.3.1.2)
    terms = [*range(12, 24), 10, 3, 0]
    assert sum(1 << t for t in terms) == GENERATOR


@pytest.mark.parametrize("frame_hex", PUBLISHED_DF17)
def test_parity_of_published_frames(frame_hex: str) -> None:
    frame = bytes.fromhex(frame_hex)
    assert parity(frame[:11]) == frame[11:]
    assert crc_ok(frame)
    assert crc24(frame) == 0
    assert syndrome(frame) == 0


@pytest.mark.parametrize(("frame_hex", "address"), ADDRESS_PARITY)
def test_syndrome_of_address_parity_reply_is_the_address(frame_hex: str, address: int) -> None:
    frame = bytes.fromhex(frame_hex)
    assert syndrome(frame) == address
    assert not crc_ok(frame)
    assert pyModeS.decode(frame_hex)["icao"] == f"{address:06X}"


@pytest.mark.parametrize("length", [0, 1, 3, 4, 7, 10, 11, 12, 14, 20])
def test_matches_bitwise_long_division(length: int) -> None:
    rng = random.Random(1090 + length)
    for _ in range(300):
        data = rng.randbytes(length)
        assert crc24(data) == _remainder_bitwise(data)
        assert crc24(bytearray(data)) == crc24(memoryview(data)) == crc24(data)


def test_syndrome_agrees_with_pymodes_on_random_frames() -> None:
    rng = random.Random(20240601)
    for _ in range(2000):
        long_frame = bytes([0x8D]) + rng.randbytes(13)
        short_frame = bytes([0x28]) + rng.randbytes(6)
        for frame in (long_frame, short_frame):
            decoded = pyModeS.decode(frame.hex())
            if decoded["df"] in (17, 18):
                assert decoded["crc_valid"] is (syndrome(frame) == 0)
            else:
                assert decoded["icao"] == f"{syndrome(frame):06X}"


def test_every_single_bit_error_is_detected() -> None:
    frame = bytes.fromhex("8D4840D6202CC371C32CE0576098")
    value = int.from_bytes(frame, "big")
    for bit in range(112):
        corrupted = (value ^ (1 << bit)).to_bytes(14, "big")
        assert not crc_ok(corrupted), bit
        if bit < 107:  # the DF field is intact, so pyModeS checks it as DF17
            assert pyModeS.decode(corrupted.hex())["crc_valid"] is False


def test_every_burst_of_up_to_24_bits_is_detected() -> None:
    rng = random.Random(7)
    frame = int("8D40621D58C382D690C8AC2863A7", 16)
    for _ in range(3000):
        width = rng.randint(1, 24)
        start = rng.randint(0, 112 - width)
        burst = (1 | (rng.getrandbits(width - 1) << 1) | (1 << (width - 1))) << start
        assert not crc_ok((frame ^ burst).to_bytes(14, "big"))


@pytest.mark.parametrize("length", [0, 6, 8, 13, 15])
def test_wrong_frame_length_is_an_error(length: int) -> None:
    with pytest.raises(ValueError, match=r"frame: .* \(7 or 14 bytes\)"):
        crc_ok(bytes(length))
