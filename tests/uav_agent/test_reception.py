import math

import numpy as np
import pytest

from broadcaster.adsb import (
    encode_airborne_position,
    encode_airborne_velocity,
    encode_identification,
)
from broadcaster.geo import GeoOrigin, plane_to_geodetic
from uav_agent.reception import IdentificationReport, PositionReport, Receiver, VelocityReport

ORIGIN = GeoOrigin(52.0, 4.0, 0.0)
ICAO = 0x4840D6


def position_frame(x_m: float, y_m: float, alt_ft: float, *, odd: bool, icao: int = ICAO) -> bytes:
    lat, lon = plane_to_geodetic(x_m, y_m, ORIGIN)
    return encode_airborne_position(icao, lat, lon, alt_ft, odd=odd)


def test_even_odd_pair_gives_a_global_fix_then_local_fixes():
    rx = Receiver(ORIGIN)
    assert rx.receive(position_frame(1000.0, 2000.0, 3000.0, odd=False), 0.0) is None
    first = rx.receive(position_frame(1010.0, 2000.0, 3000.0, odd=True), 0.5)
    assert isinstance(first, PositionReport) and first.decoded_by == "global"
    # CPR airborne resolution is about 5 m in latitude and less in longitude here
    assert math.hypot(first.x_m - 1010.0, first.y_m - 2000.0) < 6.0
    assert first.alt_m == pytest.approx(3000.0 * 0.3048)
    second = rx.receive(position_frame(1020.0, 2000.0, 3000.0, odd=False), 1.0)
    assert isinstance(second, PositionReport) and second.decoded_by == "local"
    assert math.hypot(second.x_m - 1020.0, second.y_m - 2000.0) < 6.0
    assert rx.stats.pending == 1 and rx.stats.decoded["position"] == 2


def test_pair_older_than_ten_seconds_is_not_used():
    rx = Receiver(ORIGIN)
    rx.receive(position_frame(0.0, 0.0, 1000.0, odd=False), 0.0)
    assert rx.receive(position_frame(0.0, 0.0, 1000.0, odd=True), 10.5) is None
    assert rx.stats.pending == 2


def test_velocity_and_identification_in_si():
    rx = Receiver(ORIGIN)
    v = rx.receive(
        encode_airborne_velocity(ICAO, east_kt=100.0, north_kt=-50.0, vrate_fpm=640.0), 1.0
    )
    assert isinstance(v, VelocityReport)
    # exact: the whole-knot components are recovered from pyModeS's truncated speed
    assert v.vx_mps == pytest.approx(100.0 * 1852 / 3600, abs=1e-9)
    assert v.vy_mps == pytest.approx(-50.0 * 1852 / 3600, abs=1e-9)
    assert v.vz_mps == pytest.approx(640.0 * 0.3048 / 60, abs=1e-6)
    ident = rx.receive(encode_identification(ICAO, "UAV7"), 2.0)
    assert isinstance(ident, IdentificationReport) and ident.callsign == "UAV7"
    assert rx.callsign(ICAO) == "UAV7"


def test_own_address_and_impossible_jump_are_rejected():
    rx = Receiver(ORIGIN, own_icao=ICAO)
    assert rx.receive(position_frame(0.0, 0.0, 1000.0, odd=False), 0.0) is None
    assert rx.stats.rejected["own_address"] == 1
    other = 0xABCDEF
    rx.receive(position_frame(0.0, 0.0, 1000.0, odd=False, icao=other), 0.0)
    assert rx.receive(position_frame(0.0, 0.0, 1000.0, odd=True, icao=other), 0.5) is not None
    # 20 km in half a second: 40 km/s
    assert rx.receive(position_frame(20_000.0, 0.0, 1000.0, odd=False, icao=other), 1.0) is None
    assert rx.stats.rejected["implausible_speed"] == 1


def test_garbage_is_counted_by_reason_and_never_raises():
    rx = Receiver(ORIGIN)
    rng = np.random.default_rng(42)
    good = position_frame(0.0, 0.0, 1000.0, odd=False)
    flipped = bytearray(good)
    flipped[5] ^= 0x10
    cases = {
        "length": [b"", good[:13], good + b"\x00", bytes(28)],
        "crc": [bytes(flipped)],
        "df": [bytes([0x5D]) + good[1:]],
    }
    for expected, frames in cases.items():
        for frame in frames:
            assert rx.receive(frame, 1.0) is None
        assert rx.stats.rejected[expected] >= len(frames), expected
    for _ in range(2000):
        rx.receive(bytes(rng.integers(0, 256, size=int(rng.integers(0, 20)), dtype=np.uint8)), 2.0)
    assert rx.stats.received == 2000 + sum(len(f) for f in cases.values())
    assert rx.stats.received == rx.stats.decoded_total + rx.stats.pending + rx.stats.rejected_total


@pytest.mark.parametrize("supersonic", [False, True])
def test_velocity_components_are_recovered_exactly(supersonic):
    rng = np.random.default_rng(9)
    step = 4 if supersonic else 1
    limit = 4000 if supersonic else 1000
    rx = Receiver(ORIGIN)
    for i in range(1000):
        east, north = (
            int(v) * step for v in rng.integers(-limit // step + 1, limit // step, size=2)
        )
        if supersonic and max(abs(east), abs(north)) < 1024:
            east = 1100 if east >= 0 else -1100
        frame = encode_airborne_velocity(ICAO, east_kt=east, north_kt=north, vrate_fpm=0.0)
        v = rx.receive(frame, float(i))
        assert isinstance(v, VelocityReport)
        assert (round(v.vx_mps * 3600 / 1852, 6), round(v.vy_mps * 3600 / 1852, 6)) == (east, north)
