"""Bad input: every field kind raises a typed ValueError naming the field and range."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from broadcaster.adsb import (
    EncodeError,
    FieldTypeError,
    InvalidCallsignError,
    InvalidIcaoError,
    NotFiniteError,
    OutOfRangeError,
    encode_airborne_position,
    encode_airborne_velocity,
    encode_identification,
)


def _position(**overrides: object) -> bytes:
    icao = overrides.pop("icao", "4840D6")
    kwargs: dict[str, object] = {"lat_deg": 52.0, "lon_deg": 4.0, "alt_ft": 1000.0, "odd": False}
    kwargs.update(overrides)
    return encode_airborne_position(icao, **kwargs)  # type: ignore[arg-type]


def _velocity(**overrides: object) -> bytes:
    icao = overrides.pop("icao", "4840D6")
    kwargs: dict[str, object] = {"east_kt": 10.0, "north_kt": 10.0, "vrate_fpm": 0.0}
    kwargs.update(overrides)
    return encode_airborne_velocity(icao, **kwargs)  # type: ignore[arg-type]


def _identification(**overrides: object) -> bytes:
    icao = overrides.pop("icao", "4840D6")
    callsign = overrides.pop("callsign", "KLM1023")
    return encode_identification(icao, callsign, **overrides)  # type: ignore[arg-type]


ENCODERS: dict[str, Callable[..., bytes]] = {
    "identification": _identification,
    "position": _position,
    "velocity": _velocity,
}


def test_error_classes_are_value_errors() -> None:
    subclasses = (
        OutOfRangeError, NotFiniteError, FieldTypeError, InvalidIcaoError, InvalidCallsignError
    )  # fmt: skip
    for cls in subclasses:
        assert issubclass(cls, EncodeError) and issubclass(cls, ValueError)
    assert issubclass(FieldTypeError, TypeError)


@pytest.mark.parametrize("encoder", ENCODERS)
@pytest.mark.parametrize(
    ("icao", "message"),
    [
        ("4840D", r"icao: '4840D' is not 6 hexadecimal digits"),
        ("4840D60", r"icao: '4840D60' is not 6 hexadecimal digits"),
        ("0x4840", r"icao: '0x4840' is not 6 hexadecimal digits"),
        (" 840D6", r"icao: ' 840D6' is not 6 hexadecimal digits"),
        ("GHIJKL", r"icao: 'GHIJKL' is not 6 hexadecimal digits"),
        ("", r"icao: '' is not 6 hexadecimal digits"),
        (-1, r"icao: -1 is outside 0 <= icao <= 0xFFFFFF"),
        (2**24, r"icao: 16777216 is outside 0 <= icao <= 0xFFFFFF"),
    ],
)
def test_bad_icao(encoder: str, icao: object, message: str) -> None:
    with pytest.raises(InvalidIcaoError, match=message) as caught:
        ENCODERS[encoder](icao=icao)
    assert caught.value.field == "icao" and caught.value.value == icao


@pytest.mark.parametrize("encoder", ENCODERS)
@pytest.mark.parametrize("icao", [4840.0, None, True, b"4840D6"])
def test_icao_of_wrong_type(encoder: str, icao: object) -> None:
    with pytest.raises(FieldTypeError, match=r"^icao: .* is not 6 hex digits or an int"):
        ENCODERS[encoder](icao=icao)


def test_icao_forms_are_equivalent() -> None:
    frames = {
        encode_identification(icao, "KLM1023")
        for icao in ("4840D6", "4840d6", 0x4840D6, np.int64(0x4840D6))
    }
    assert len(frames) == 1


NUMERIC_FIELDS = [
    ("position", "lat_deg", "-90 <= lat_deg <= 90"),
    ("position", "lon_deg", "-180 <= lon_deg <= 180"),
    ("position", "alt_ft", "-1000 <= alt_ft <= 126700"),
    ("velocity", "east_kt", "-4086 < east_kt < 4086 (subtype 1 below 1021.5 kt, else 2)"),
    ("velocity", "north_kt", "-4086 < north_kt < 4086 (subtype 1 below 1021.5 kt, else 2)"),
    ("velocity", "vrate_fpm", "-32608 < vrate_fpm < 32608"),
    ("velocity", "gnss_baro_diff_ft", "-3137.5 < gnss_baro_diff_ft < 3137.5"),
]


@pytest.mark.parametrize(("encoder", "field", "allowed"), NUMERIC_FIELDS)
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, np.float64("nan")])
def test_non_finite_number(encoder: str, field: str, allowed: str, bad: float) -> None:
    with pytest.raises(NotFiniteError, match=rf"^{field}: .* is not a finite number") as caught:
        ENCODERS[encoder](**{field: bad})
    assert caught.value.field == field and allowed in str(caught.value)


@pytest.mark.parametrize("encoder", ["velocity"])
@pytest.mark.parametrize("field", ["east_kt", "north_kt"])
@pytest.mark.parametrize("subtype", [1, 2])
def test_non_finite_speed_with_explicit_subtype(encoder: str, field: str, subtype: int) -> None:
    with pytest.raises(NotFiniteError, match=rf"^{field}: nan is not a finite number \(-"):
        ENCODERS[encoder](**{field: math.nan, "subtype": subtype})


@pytest.mark.parametrize(("encoder", "field", "_"), NUMERIC_FIELDS)
@pytest.mark.parametrize("bad", ["1.0", True, None, [1.0], 1 + 2j])
def test_number_of_wrong_type(encoder: str, field: str, _: str, bad: object) -> None:
    if bad is None and field in ("vrate_fpm", "gnss_baro_diff_ft"):
        # None means 'no data' for these fields: a valid frame, not an error
        assert len(ENCODERS[encoder](**{field: bad})) == 14
        return
    with pytest.raises(FieldTypeError, match=rf"^{field}: .* is not a number"):
        ENCODERS[encoder](**{field: bad})


@pytest.mark.parametrize(
    ("encoder", "field"),
    [
        ("identification", "typecode"),
        ("identification", "category"),
        ("position", "typecode"),
        ("position", "surveillance_status"),
        ("velocity", "subtype"),
        ("velocity", "nac_v"),
    ],
)
@pytest.mark.parametrize("bad", [1.0, "1", True])
def test_integer_field_of_wrong_type(encoder: str, field: str, bad: object) -> None:
    with pytest.raises(FieldTypeError, match=rf"^{field}: .* is not an integer"):
        ENCODERS[encoder](**{field: bad})


@pytest.mark.parametrize(
    ("encoder", "field"),
    [
        ("position", "odd"),
        ("position", "nic_b"),
        ("position", "time_flag"),
        ("velocity", "intent_change"),
        ("velocity", "ifr"),
    ],
)
@pytest.mark.parametrize("bad", ["yes", 2, None, 1.0])
def test_flag_of_wrong_type(encoder: str, field: str, bad: object) -> None:
    with pytest.raises(FieldTypeError, match=rf"^{field}: .* is not a bool"):
        ENCODERS[encoder](**{field: bad})


@pytest.mark.parametrize("bad", [None, 1023, ["KLM"]])
def test_callsign_of_wrong_type(bad: object) -> None:
    with pytest.raises(FieldTypeError, match=r"^callsign: .* is not a string"):
        _identification(callsign=bad)


def test_vrate_source_of_wrong_type() -> None:
    with pytest.raises(FieldTypeError, match=r"^vrate_source: 1 \(int\) is not 'gnss' or 'baro'"):
        _velocity(vrate_source=1)


def test_numpy_numbers_are_accepted() -> None:
    assert _position(lat_deg=np.float64(52.0), alt_ft=np.int32(1000)) == _position()
    assert _velocity(east_kt=np.float32(10.0), nac_v=np.int8(0)) == _velocity()


def test_error_keeps_the_value_and_the_range() -> None:
    with pytest.raises(OutOfRangeError) as caught:
        _position(lat_deg=95.0)
    err = caught.value
    assert (err.field, err.value, err.allowed) == ("lat_deg", 95.0, "-90 <= lat_deg <= 90")
    assert str(err) == "lat_deg: 95.0 is outside -90 <= lat_deg <= 90"


def test_huge_integer_is_out_of_range_not_an_overflow() -> None:
    with pytest.raises(OutOfRangeError, match=r"^alt_ft: "):
        _position(alt_ft=10**400)
