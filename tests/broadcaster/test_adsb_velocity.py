"""Airborne velocity squitter (BDS 0,9, subtypes 1-2): published frames, fields, limits."""

from __future__ import annotations

import math
import re

import pyModeS
import pytest

from broadcaster.adsb import OutOfRangeError, encode_airborne_velocity


def ground_velocity_kt(decoded: dict[str, object]) -> tuple[int, int]:
    """The integer (east, north) components behind pyModeS's groundspeed and track.

    pyModeS reports ``int(hypot(e, n))`` and ``atan2(e, n)``; exactly one pair of
    multiples of the subtype's step reproduces both, and it is found by search.
    """
    gs, track = decoded["groundspeed"], decoded["track"]
    assert isinstance(gs, int) and isinstance(track, float)
    step = 4 if decoded["subtype"] == 2 else 1
    s, c = math.sin(math.radians(track)), math.cos(math.radians(track))
    found = set()

    def counts(share: float) -> range:
        # |component| = G * share for some G in [gs, gs + 1).
        return range(math.floor(gs * share / step), math.ceil((gs + 1) * share / step) + 1)

    for e_count in counts(abs(s)):
        east = int(math.copysign(e_count * step, s))
        for n_count in counts(abs(c)):
            north = int(math.copysign(n_count * step, c))
            if int(math.sqrt(east * east + north * north)) != gs:
                continue
            trk = math.degrees(math.atan2(east, north))
            if (trk + 360 if trk < 0 else trk) == track:
                found.add((east, north))
    assert len(found) == 1, (gs, track, found)
    return found.pop()


def _me(frame_hex: str) -> int:
    return (int(frame_hex, 16) >> 24) & ((1 << 56) - 1)


# The 1090 MHz Riddle (485020) and pyModeS's vertical-rate vectors.
PUBLISHED = [
    "8D485020994409940838175B284F",
    "8d3461cf9908388930080f948ea1",
    "8d3461cf9908558e100c1071eb67",
    "8d3461cf99085a8f10400f80e6ac",
    "8d394c0f990c4932780838866883",
]


@pytest.mark.parametrize("frame_hex", PUBLISHED)
def test_published_frame_reproduced_from_its_decoded_fields(frame_hex: str) -> None:
    decoded = pyModeS.decode(frame_hex)
    assert decoded["crc_valid"] is True and decoded["subtype"] == 1
    east, north = ground_velocity_kt(decoded)
    me = _me(frame_hex)
    frame = encode_airborne_velocity(
        decoded["icao"],
        east_kt=east,
        north_kt=north,
        vrate_fpm=decoded["vertical_rate"],
        subtype=decoded["subtype"],
        vrate_source=decoded["vr_source"].lower(),
        gnss_baro_diff_ft=decoded["geo_minus_baro"],
        nac_v=decoded["nac_v"],
        # pyModeS 3 does not report the intent-change and IFR flags.
        intent_change=bool(me >> 47 & 1),
        ifr=bool(me >> 46 & 1),
    )
    assert frame.hex() == frame_hex.lower()


def test_riddle_frame_components() -> None:
    # 8D485020994409940838175B284F: 159 kt, track 182.88 deg, -832 ft/min.
    frame = encode_airborne_velocity(
        "485020", east_kt=-8.0, north_kt=-159.0, vrate_fpm=-832, gnss_baro_diff_ft=550, ifr=True
    )
    assert frame.hex().upper() == "8D485020994409940838175B284F"
    decoded = pyModeS.decode(frame.hex())
    assert decoded["groundspeed"] == 159
    assert decoded["track"] == pytest.approx(182.88, abs=0.01)
    assert ground_velocity_kt(decoded) == (-8, -159)


@pytest.mark.parametrize(
    ("east_kt", "north_kt", "track_deg"),
    [(0, 100, 0.0), (100, 0, 90.0), (0, -100, 180.0), (-100, 0, 270.0), (50, 50, 45.0)],
)
def test_direction_bits_follow_the_compass(
    east_kt: float, north_kt: float, track_deg: float
) -> None:
    decoded = pyModeS.decode(
        encode_airborne_velocity("ABCDEF", east_kt=east_kt, north_kt=north_kt, vrate_fpm=0).hex()
    )
    assert decoded["track"] == pytest.approx(track_deg)
    assert ground_velocity_kt(decoded) == (east_kt, north_kt)


def test_subtype_is_chosen_by_speed() -> None:
    def subtype(east: float, north: float) -> int:
        frame = encode_airborne_velocity("ABCDEF", east_kt=east, north_kt=north, vrate_fpm=0)
        return int(pyModeS.decode(frame.hex())["subtype"])

    assert subtype(1021.49, -1021.49) == 1
    assert subtype(1021.5, 0) == 2
    assert subtype(0, -1400) == 2
    decoded = pyModeS.decode(
        encode_airborne_velocity("ABCDEF", east_kt=1401.9, north_kt=-2.1, vrate_fpm=0).hex()
    )
    assert ground_velocity_kt(decoded) == (1400, -4)  # 4 kt steps


def test_explicit_supersonic_subtype_at_low_speed() -> None:
    frame = encode_airborne_velocity("ABCDEF", east_kt=10, north_kt=0, vrate_fpm=0, subtype=2)
    decoded = pyModeS.decode(frame.hex())
    assert decoded["subtype"] == 2 and ground_velocity_kt(decoded) == (12, 0)


@pytest.mark.parametrize(
    ("vrate_fpm", "decoded_fpm"),
    [(0, 0), (31.9, 0), (32.1, 64), (-32.1, -64), (-832, -832), (32575, 32576), (-32607, -32576)],
)
def test_vertical_rate_steps_and_sign(vrate_fpm: float, decoded_fpm: int) -> None:
    frame = encode_airborne_velocity("ABCDEF", east_kt=1, north_kt=1, vrate_fpm=vrate_fpm)
    assert pyModeS.decode(frame.hex())["vertical_rate"] == decoded_fpm


def test_vertical_rate_source_and_missing_data() -> None:
    baro = encode_airborne_velocity(
        "ABCDEF", east_kt=1, north_kt=1, vrate_fpm=None, vrate_source="baro",
        gnss_baro_diff_ft=None,
    )  # fmt: skip
    decoded = pyModeS.decode(baro.hex())
    assert decoded["vr_source"] == "BARO"
    assert decoded["vertical_rate"] is None and decoded["geo_minus_baro"] is None


@pytest.mark.parametrize(
    ("diff_ft", "decoded_ft"), [(0, 0), (-12.4, 0), (-12.6, -25), (3125, 3125)]
)
def test_gnss_baro_difference(diff_ft: float, decoded_ft: int) -> None:
    frame = encode_airborne_velocity(
        "ABCDEF", east_kt=1, north_kt=1, vrate_fpm=0, gnss_baro_diff_ft=diff_ft
    )
    assert pyModeS.decode(frame.hex())["geo_minus_baro"] == decoded_ft


def test_flags_and_nac_v_are_placed() -> None:
    frame = encode_airborne_velocity(
        "ABCDEF", east_kt=1, north_kt=1, vrate_fpm=0, nac_v=5, intent_change=True, ifr=True
    )
    me = int.from_bytes(frame[4:11], "big")
    assert (me >> 47 & 1, me >> 46 & 1, me >> 43 & 7) == (1, 1, 5)
    assert me >> 8 & 3 == 0  # reserved bits
    assert pyModeS.decode(frame.hex())["nac_v"] == 5


@pytest.mark.parametrize(
    ("field", "value", "extra", "allowed"),
    [
        ("east_kt", 1021.5, {"subtype": 1}, "-1021.5 < east_kt < 1021.5 (subtype 1)"),
        ("north_kt", -1100.0, {"subtype": 1}, "-1021.5 < north_kt < 1021.5 (subtype 1)"),
        ("east_kt", 4086.0, {}, "-4086 < east_kt < 4086 (subtype 2, chosen for this speed)"),
        ("north_kt", -5000, {}, "-4086 < north_kt < 4086 (subtype 2, chosen for this speed)"),
        ("vrate_fpm", 32608, {}, "-32608 < vrate_fpm < 32608"),
        ("vrate_fpm", -40000.0, {}, "-32608 < vrate_fpm < 32608"),
        ("gnss_baro_diff_ft", 3137.5, {}, "-3137.5 < gnss_baro_diff_ft < 3137.5"),
        ("subtype", 3, {}, "subtype in {1, 2}"),
        ("subtype", 0, {}, "subtype in {1, 2}"),
        ("nac_v", 8, {}, "0 <= nac_v <= 7"),
        ("vrate_source", "GNSS", {}, "vrate_source in {'gnss', 'baro'}"),
    ],
)
def test_values_beyond_the_fields_are_rejected(
    field: str, value: object, extra: dict[str, object], allowed: str
) -> None:
    values: dict[str, object] = {"east_kt": 10.0, "north_kt": 10.0, "vrate_fpm": 0.0}
    values.update(extra)
    values[field] = value
    message = f"{field}: {value!r} is outside {allowed}"
    with pytest.raises(OutOfRangeError, match=re.escape(message)):
        encode_airborne_velocity("ABCDEF", **values)  # type: ignore[arg-type]
