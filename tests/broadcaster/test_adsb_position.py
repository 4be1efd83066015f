"""Airborne position squitter (BDS 0,5): published frames, CPR, NL, altitude codes."""

from __future__ import annotations

import math

import pyModeS
import pytest
from pyModeS.position import airborne_position_pair, airborne_position_with_ref, cprNL

from broadcaster.adsb import (
    ALT_FT_MAX,
    ALT_FT_MIN,
    NotFiniteError,
    OutOfRangeError,
    altitude_code,
    cpr_encode_airborne,
    cpr_nl,
    encode_airborne_position,
)

CPR_SCALE = 2**17
DLAT_DEG = {False: 360.0 / 60, True: 360.0 / 59}


def _me(frame_hex: str) -> int:
    return (int(frame_hex, 16) >> 24) & ((1 << 56) - 1)


def _time_flag(frame_hex: str) -> bool:
    """T bit (ME bit 21); pyModeS 3 does not report it."""
    return bool(_me(frame_hex) >> 35 & 1)


def _reencode(frame_hex: str, lat_deg: float, lon_deg: float) -> str:
    decoded = pyModeS.decode(frame_hex)
    return encode_airborne_position(
        decoded["icao"],
        lat_deg,
        lon_deg,
        decoded["altitude"],
        odd=decoded["cpr_format"] == 1,
        typecode=decoded["typecode"],
        surveillance_status=decoded["surveillance_status"],
        nic_b=decoded["nic_b"],
        time_flag=_time_flag(frame_hex),
    ).hex()


# Even/odd pairs: The 1090 MHz Riddle (40621D) and pyModeS's suite (40058B).
PUBLISHED_PAIRS = [
    ("8D40621D58C382D690C8AC2863A7", "8D40621D58C386435CC412692AD6", (52.2572, 3.9194)),
    ("8D40058B58C901375147EFD09357", "8D40058B58C904A87F402D3B8C59", (49.8241, 6.0679)),
]


@pytest.mark.parametrize(("even_hex", "odd_hex", "even_position"), PUBLISHED_PAIRS)
def test_published_pair_reproduced_from_decoded_positions(
    even_hex: str, odd_hex: str, even_position: tuple[float, float]
) -> None:
    even, odd = pyModeS.decode(even_hex), pyModeS.decode(odd_hex)
    assert (even["cpr_format"], odd["cpr_format"]) == (0, 1)
    counts = (even["cpr_lat"], even["cpr_lon"], odd["cpr_lat"], odd["cpr_lon"])
    # Each frame's own position: the pair resolved with that frame as the newer.
    lat_e, lon_e = airborne_position_pair(*counts, even_is_newer=True)  # type: ignore[misc]
    lat_o, lon_o = airborne_position_pair(*counts, even_is_newer=False)  # type: ignore[misc]
    assert (lat_e, lon_e) == pytest.approx(even_position, abs=1e-4)
    assert _reencode(even_hex, lat_e, lon_e) == even_hex.lower()
    assert _reencode(odd_hex, lat_o, lon_o) == odd_hex.lower()


# Single frames from pyModeS's suite, resolved locally against a reference:
# 06A153 with the suite's own reference, the altitude vectors (recorded by TU
# Delft) against Amsterdam Schiphol.
EHAM = (52.31, 4.76)
PUBLISHED_SINGLE = [
    ("8D06A15358BF17FF7D4A84B47B95", (30.508474576271183, 36.0), 37025),
    ("8d484fde5803b647ecec4fcdd74f", EHAM, -325),
    ("8d4845575803c647bcec2a980abc", EHAM, -300),
    ("8d3424d25803d64c18ee03351f89", EHAM, -275),
    ("8d4401e458058645a8ea90496290", EHAM, 0),
    ("8d346355580596459cea86756acc", EHAM, 25),
    ("8d346355580b064116e70a269f97", EHAM, 1000),
    ("8d343386581f06318ad4fecab734", EHAM, 5000),
]


@pytest.mark.parametrize(("frame_hex", "reference", "alt_ft"), PUBLISHED_SINGLE)
def test_published_single_frame_reproduced(
    frame_hex: str, reference: tuple[float, float], alt_ft: int
) -> None:
    decoded = pyModeS.decode(frame_hex)
    assert decoded["crc_valid"] is True and decoded["altitude"] == alt_ft
    lat, lon = airborne_position_with_ref(
        decoded["cpr_format"], decoded["cpr_lat"], decoded["cpr_lon"], *reference
    )
    assert _reencode(frame_hex, lat, lon) == frame_hex.lower()


# ---- NL -----------------------------------------------------------------------------


def _nl_closed_form(lat_deg: float) -> int:
    if lat_deg == 0:
        return 59
    if abs(lat_deg) == 87:
        return 2
    if abs(lat_deg) > 87:
        return 1
    a = 1 - math.cos(math.pi / 30)
    return math.floor(2 * math.pi / math.acos(1 - a / math.cos(math.radians(lat_deg)) ** 2))


def test_nl_special_latitudes() -> None:
    assert cpr_nl(0.0) == 59
    assert cpr_nl(87.0) == cpr_nl(-87.0) == 2
    assert cpr_nl(87.000001) == cpr_nl(-90.0) == 1
    assert cpr_nl(86.999999) == 2


def test_nl_matches_closed_form_and_pymodes() -> None:
    lat = -90.0
    while lat <= 90.0:
        assert cpr_nl(lat) == _nl_closed_form(lat) == cprNL(lat), lat
        lat += 0.0173


def _transitions() -> list[tuple[float, int]]:
    """(latitude, NL just below it) for each NL step, found by bisection on pyModeS."""
    found = []
    for nl in range(59, 1, -1):
        low, high = 0.0, 87.0
        while high - low > 1e-13:
            mid = (low + high) / 2
            low, high = (mid, high) if cprNL(mid) >= nl else (low, mid)
        found.append((low, nl))
    return found


TRANSITIONS = _transitions()


def test_nl_on_both_sides_of_every_transition() -> None:
    for boundary, nl in TRANSITIONS:
        for sign in (1, -1):
            for offset in (1e-6, 1e-9, 1e-11):
                assert cpr_nl(sign * (boundary - offset)) == nl
                assert cpr_nl(sign * (boundary + offset)) == nl - 1


def test_rlat_grid_keeps_clear_of_nl_transitions() -> None:
    # Every decodable latitude is a grid point Dlat * k / 2^17. None lies within
    # 5e-8 deg of a transition (87 deg, where NL is defined as 2, aside), so
    # encoder and decoder agree on NL despite rounding in either.
    for boundary, _ in TRANSITIONS[:-1]:
        for dlat in DLAT_DEG.values():
            k = boundary / dlat * CPR_SCALE
            grid = (dlat * j / CPR_SCALE for j in (math.floor(k), math.ceil(k)))
            nearest = min(abs(point - boundary) for point in grid)
            assert nearest > 5e-8, boundary


@pytest.mark.parametrize(("boundary", "nl_below"), TRANSITIONS[:-1])
@pytest.mark.parametrize("odd", [False, True])
def test_nl_comes_from_rlat_not_from_input_latitude(
    boundary: float, nl_below: int, odd: bool
) -> None:
    # Pick an input latitude on one side of the transition whose CPR latitude
    # rounds to the grid point on the other side.
    dlat = DLAT_DEG[odd]
    step = dlat / CPR_SCALE
    above = math.ceil(boundary / step) * step
    if above - boundary < step / 2:  # just below the transition, rounding up over it
        lat = boundary - min(1e-7, (boundary - (above - step / 2)) / 2)
    else:  # just above it, rounding down below it
        lat = boundary + min(1e-7, (above - step / 2 - boundary) / 2)
    rlat = round(lat / step) * step
    assert cpr_nl(lat) != cpr_nl(rlat)
    lon = 100.123456
    yz, xz = cpr_encode_airborne(lat, lon, odd=odd)
    decoded_lat, decoded_lon = airborne_position_with_ref(int(odd), yz, xz, lat, lon)
    dlon = 360 / (cprNL(decoded_lat) - int(odd))
    assert abs(decoded_lat - lat) <= step / 2 + 1e-12
    assert abs(decoded_lon - lon) <= dlon / 2**18 + 1e-12
    # Had NL come from the input latitude, the receiver would be off by far more.
    wrong_dlon = 360 / (cpr_nl(lat) - int(odd))
    wrong_xz = math.floor(CPR_SCALE * (lon % wrong_dlon) / wrong_dlon + 0.5) % CPR_SCALE
    assert wrong_xz != xz
    _, wrong_lon = airborne_position_with_ref(int(odd), yz, wrong_xz, lat, lon)
    assert abs(wrong_lon - lon) > 100 * dlon / 2**18


# ---- CPR edge cases ----------------------------------------------------------------


def _pair_position(lat: float, lon: float, *, even_is_newer: bool) -> tuple[float, float] | None:
    even = pyModeS.decode(encode_airborne_position("ABC123", lat, lon, 10000, odd=False).hex())
    odd = pyModeS.decode(encode_airborne_position("ABC123", lat, lon, 10000, odd=True).hex())
    return airborne_position_pair(
        even["cpr_lat"], even["cpr_lon"], odd["cpr_lat"], odd["cpr_lon"],
        even_is_newer=even_is_newer,
    )  # fmt: skip


def test_antimeridian_both_signs_are_the_same_frame() -> None:
    for odd in (False, True):
        east = encode_airborne_position("ABC123", -33.9, 180.0, 5000, odd=odd)
        west = encode_airborne_position("ABC123", -33.9, -180.0, 5000, odd=odd)
        assert east == west


@pytest.mark.parametrize("lon", [179.999999, -179.999999, 179.99999999, -179.99999999, 0.0])
def test_positions_near_antimeridian_decode_on_the_right_side(lon: float) -> None:
    for even_is_newer in (True, False):
        position = _pair_position(-45.5, lon, even_is_newer=even_is_newer)
        assert position is not None
        wrapped = (position[1] - lon + 180) % 360 - 180
        assert abs(wrapped) < 4e-4


@pytest.mark.parametrize("lat", [90.0, -90.0, 89.99999, -89.99999, 87.0, -87.0, 87.5])
def test_polar_latitudes(lat: float) -> None:
    for even_is_newer in (True, False):
        position = _pair_position(lat, 12.345, even_is_newer=even_is_newer)
        assert position is not None
        assert abs(position[0] - lat) <= 360 / 59 / 2**18 + 1e-12


def test_streaming_decoder_tracks_an_encoded_flight() -> None:
    # A straight track, alternating even/odd frames at 2 Hz, through PipeDecoder.
    frames, times, truth = [], [], []
    for k in range(40):
        t = 0.5 * k
        lat, lon = 51.99 + 0.0001 * t, 4.37 + 0.00015 * t
        frames.append(encode_airborne_position("4CA123", lat, lon, 3000, odd=k % 2 == 1).hex())
        times.append(t)
        truth.append((lat, lon))
    decoded = pyModeS.decode(frames, timestamps=times)
    resolved = [k for k, d in enumerate(decoded) if d.get("latitude") is not None]
    assert len(resolved) >= 30
    for k in resolved:
        lat, lon = decoded[k]["latitude"], decoded[k]["longitude"]
        lat_tol = 360 / 59 / 2**18 + 1e-12
        lon_tol = 360 / (cprNL(lat) - 1) / 2**18 + 1e-12
        # PipeDecoder gives both frames of a pair the newer frame's position, so
        # a frame reports its own truth or its successor's.
        assert any(
            abs(lat - truth[j][0]) <= lat_tol and abs(lon - truth[j][1]) <= lon_tol
            for j in (k, k + 1)
            if j < len(truth)
        ), k


# ---- altitude ----------------------------------------------------------------------


def _decode_altitude(alt_ft: float) -> int | None:
    frame = encode_airborne_position("000ABC", 10.0, 20.0, alt_ft, odd=False)
    return pyModeS.decode(frame.hex())["altitude"]


def test_every_25ft_altitude_decodes_exactly() -> None:
    for alt in range(ALT_FT_MIN, 50175 + 1, 25):
        code = altitude_code(alt)
        assert code & 0x10, alt  # Q bit
        assert _decode_altitude(alt) == alt


def test_every_gillham_altitude_decodes_exactly() -> None:
    for alt in range(50200, ALT_FT_MAX + 1, 100):
        assert not altitude_code(alt) & 0x10, alt
        assert _decode_altitude(alt) == alt


def _gillham_bits(code: int) -> int:
    """Reorder a Q=0 ALT field into D2 D4 A1 A2 A4 B1 B2 B4 C1 C2 C4."""
    bit = {name: (code >> (11 - i)) & 1 for i, name in enumerate(
        ["C1", "A1", "C2", "A2", "C4", "A4", "B1", "Q", "B2", "D2", "B4", "D4"])}  # fmt: skip
    order = ["D2", "D4", "A1", "A2", "A4", "B1", "B2", "B4", "C1", "C2", "C4"]
    return sum(bit[name] << (10 - i) for i, name in enumerate(order))


def test_gillham_is_a_unit_distance_code() -> None:
    # Mode C's defining property: each 100 ft step flips exactly one bit.
    previous = _gillham_bits(altitude_code(50200))
    for alt in range(50300, ALT_FT_MAX + 1, 100):
        current = _gillham_bits(altitude_code(alt))
        assert bin(previous ^ current).count("1") == 1, alt
        previous = current


def test_gillham_100ft_sequence() -> None:
    # C1 C2 C4 run 001 011 010 110 100 up through an even 500-ft block and back
    # down through an odd one. 50,300 ft starts block n500 = 103 (odd).
    c_bits = [_gillham_bits(altitude_code(alt)) & 7 for alt in range(50300, 51300, 100)]
    assert c_bits == [0b100, 0b110, 0b010, 0b011, 0b001, 0b001, 0b011, 0b010, 0b110, 0b100]


@pytest.mark.parametrize(
    ("alt_ft", "expected"),
    [(12.4, 0), (12.6, 25), (-987.6, -1000), (-987.4, -975), (50175.0, 50175), (50180.0, 50175),
     (50187.6, 50200), (50249.9, 50200), (50250.1, 50300), (126700.0, 126700)],
)  # fmt: skip
def test_altitude_rounds_to_the_nearest_step(alt_ft: float, expected: int) -> None:
    assert _decode_altitude(alt_ft) == expected


@pytest.mark.parametrize("alt_ft", [-1000.1, -1012.0, 126700.5, 200000.0])
def test_altitude_outside_the_field_is_rejected(alt_ft: float) -> None:
    with pytest.raises(OutOfRangeError, match=r"alt_ft: .* is outside -1000 <= alt_ft <= 126700"):
        encode_airborne_position("000ABC", 10.0, 20.0, alt_ft, odd=False)


# ---- other fields ------------------------------------------------------------------


def test_header_fields_are_placed() -> None:
    frame = encode_airborne_position(
        "000ABC", 10.0, 20.0, 1000, odd=True, typecode=18, surveillance_status=3,
        nic_b=1, time_flag=True,
    )  # fmt: skip
    decoded = pyModeS.decode(frame.hex())
    assert decoded["typecode"] == 18
    assert decoded["surveillance_status"] == 3
    assert decoded["nic_b"] == 1
    assert decoded["cpr_format"] == 1
    assert _time_flag(frame.hex())


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"typecode": 8}, r"typecode: 8 is outside 9 <= typecode <= 18"),
        ({"typecode": 19}, r"typecode: 19 is outside 9 <= typecode <= 18"),
        ({"typecode": 20}, r"typecode: 20 is outside 9 <= typecode <= 18 .*GNSS-height"),
        ({"surveillance_status": 4}, r"surveillance_status: 4 is outside 0 <= .* <= 3"),
    ],
)
def test_bad_header_fields_are_rejected(kwargs: dict[str, int], message: str) -> None:
    with pytest.raises(OutOfRangeError, match=message):
        encode_airborne_position("000ABC", 10.0, 20.0, 1000, odd=False, **kwargs)


@pytest.mark.parametrize(
    ("lat", "lon", "message"),
    [
        (95.0, 0.0, r"lat_deg: 95.0 is outside -90 <= lat_deg <= 90"),
        (-90.0000001, 0.0, r"lat_deg: -90.0000001 is outside -90 <= lat_deg <= 90"),
        (0.0, 180.5, r"lon_deg: 180.5 is outside -180 <= lon_deg <= 180"),
        (0.0, -360.0, r"lon_deg: -360.0 is outside -180 <= lon_deg <= 180"),
    ],
)
def test_position_outside_the_globe_is_rejected(lat: float, lon: float, message: str) -> None:
    with pytest.raises(OutOfRangeError, match=message):
        encode_airborne_position("000ABC", lat, lon, 1000, odd=False)


@pytest.mark.parametrize("field", ["lat_deg", "lon_deg", "alt_ft"])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_position_is_rejected(field: str, bad: float) -> None:
    values = {"lat_deg": 1.0, "lon_deg": 2.0, "alt_ft": 3.0, field: bad}
    with pytest.raises(NotFiniteError, match=rf"^{field}: .* is not a finite number"):
        encode_airborne_position("000ABC", odd=False, **values)
