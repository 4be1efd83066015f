"""Identification squitter (BDS 0,8): published frames and field behaviour."""

from __future__ import annotations

import pyModeS
import pytest

from broadcaster.adsb import (
    CALLSIGN_ALPHABET,
    InvalidCallsignError,
    OutOfRangeError,
    encode_identification,
)

# (frame, source): The 1090 MHz Riddle (KLM1023) and pyModeS's suite (EZY85MH).
PUBLISHED = [
    "8D4840D6202CC371C32CE0576098",
    "8D406B902015A678D4D220AA4BDA",
]


@pytest.mark.parametrize("frame_hex", PUBLISHED)
def test_published_frame_reproduced_from_its_decoded_fields(frame_hex: str) -> None:
    decoded = pyModeS.decode(frame_hex)
    assert decoded["crc_valid"] is True
    frame = encode_identification(
        decoded["icao"],
        decoded["callsign"],
        typecode=decoded["typecode"],
        category=decoded["category"],
    )
    assert frame.hex().upper() == frame_hex


def test_klm1023_field_by_field() -> None:
    frame = encode_identification("4840d6", "KLM1023")
    assert frame[0] == 0x8D  # DF17, CA5
    assert frame[1:4] == bytes.fromhex("4840D6")
    me = int.from_bytes(frame[4:11], "big")
    assert me >> 51 == 4 and (me >> 48) & 7 == 0
    chars = [(me >> (42 - 6 * i)) & 0x3F for i in range(8)]
    # K L M 1 0 2 3 space
    assert chars == [11, 12, 13, 49, 48, 50, 51, 32]


def test_short_callsign_is_space_padded_and_case_kept_strict() -> None:
    frame = encode_identification(0x4840D6, "AB")
    me = int.from_bytes(frame[4:11], "big")
    assert me & ((1 << 36) - 1) == int("100000" * 6, 2)  # six trailing spaces
    assert pyModeS.decode(frame.hex())["callsign"] == "AB"
    with pytest.raises(InvalidCallsignError, match=r"callsign: 'ab' has 'a' at position 0"):
        encode_identification(0x4840D6, "ab")


def test_every_alphabet_character_round_trips_in_every_slot() -> None:
    for slot in range(8):
        for char in CALLSIGN_ALPHABET:
            callsign = "X" * slot + char + "Y" * (7 - slot)
            decoded = pyModeS.decode(encode_identification("ABCDEF", callsign).hex())
            assert decoded["callsign"] == callsign.strip()


def test_empty_callsign_is_eight_spaces() -> None:
    frame = encode_identification("000001", "")
    assert int.from_bytes(frame[5:11], "big") == int("100000" * 8, 2)
    assert pyModeS.decode(frame.hex())["callsign"] == ""


@pytest.mark.parametrize(("typecode", "category"), [(1, 0), (2, 7), (3, 3), (4, 1)])
def test_typecode_and_category_fields(typecode: int, category: int) -> None:
    frame = encode_identification("A1B2C3", "N12345", typecode=typecode, category=category)
    decoded = pyModeS.decode(frame.hex())
    assert (decoded["typecode"], decoded["category"]) == (typecode, category)


@pytest.mark.parametrize(
    ("callsign", "message"),
    [
        ("KLM10234X", r"callsign: 'KLM10234X' has 9 characters, at most 8 are allowed"),
        ("KLM-1023", r"callsign: 'KLM-1023' has '-' at position 3; allowed characters are A-Z"),
        ("ÄBC", r"has 'Ä' at position 0"),
        ("AB\t", r"has '\\t' at position 2"),
    ],
)
def test_bad_callsign_is_rejected(callsign: str, message: str) -> None:
    with pytest.raises(InvalidCallsignError, match=message) as caught:
        encode_identification("4840D6", callsign)
    assert caught.value.field == "callsign" and caught.value.value == callsign


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"typecode": 0}, r"typecode: 0 is outside 1 <= typecode <= 4"),
        ({"typecode": 5}, r"typecode: 5 is outside 1 <= typecode <= 4"),
        ({"category": 8}, r"category: 8 is outside 0 <= category <= 7"),
        ({"category": -1}, r"category: -1 is outside 0 <= category <= 7"),
    ],
)
def test_bad_typecode_or_category_is_rejected(kwargs: dict[str, int], message: str) -> None:
    with pytest.raises(OutOfRangeError, match=message):
        encode_identification("4840D6", "KLM1023", **kwargs)
