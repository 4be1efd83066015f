"""broadcaster.feeds.formats: Beast, AVR and SBS formats, checked against pyModeS's own parsers."""

from __future__ import annotations

import math
import random

import pytest
from pyModeS.cli._source import _parse_beast_buffer

from broadcaster.adsb import (
    encode_airborne_position,
    encode_airborne_velocity,
    encode_identification,
)
from broadcaster.feeds.formats import (
    ADSB_CLOCK_HZ,
    COUNTER_MODULUS,
    SBS_FIELD_COUNT,
    AvrLineSplitter,
    BeastParser,
    FeedFormatError,
    SbsEncoder,
    adsb_icao,
    avr_message,
    beast_message,
    counter_of,
    parse_avr,
    sbs_line,
)

ID_FRAME = bytes.fromhex("8D4840D6202CC371C32CE0576098")
EVEN = bytes.fromhex("8D40621D58C382D690C8AC2863A7")
ODD = bytes.fromhex("8D40621D58C386435CC412692AD6")
VELOCITY = bytes.fromhex("8D485020994409940838175B284F")


# --------------------------------------------------------------------------- Beast


def test_beast_message_layout_of_a_long_frame():
    msg = beast_message(ID_FRAME, counter=0x0102030405FE, signal=0x80)
    assert msg == b"\x1a\x33" + bytes.fromhex("0102030405FE") + b"\x80" + ID_FRAME
    assert len(msg) == 2 + 6 + 1 + 14


def test_beast_escapes_every_0x1a_after_the_type_byte():
    frame = bytes([0x8D, 0x1A, 0x1A, 0x00] + [0x1A] * 10)
    msg = beast_message(frame, counter=0x1A001A001A1A, signal=0x1A)
    body = msg[2:]
    # 4 in the counter, 1 signal, 12 in the frame: each one doubled
    assert body.count(b"\x1a") == 2 * (4 + 1 + 12)
    assert b"\x1a\x1a\x1a" not in body.replace(b"\x1a\x1a", b"")
    assert msg[:2] == b"\x1a\x33"


@pytest.mark.parametrize("chunk", [1, 2, 3, 7, 64, 10_000], ids=lambda n: f"chunk{n}")
def test_beast_round_trip_with_escapes_in_any_chunking(chunk):
    rng = random.Random(6)
    sent = []
    stream = bytearray()
    for i in range(300):
        length = (7, 14, 2)[i % 3]
        # plenty of 0x1A: one byte in four
        frame = bytes(0x1A if rng.random() < 0.25 else rng.randrange(256) for _ in range(length))
        counter = rng.choice([0x1A1A1A1A1A1A, COUNTER_MODULUS - 1, rng.randrange(COUNTER_MODULUS)])
        signal = rng.choice([0x1A, 0xFF, 0])
        sent.append((counter, signal, frame))
        stream += beast_message(frame, counter=counter, signal=signal)
    parser = BeastParser()
    got = []
    for start in range(0, len(stream), chunk):
        got += parser.feed(bytes(stream[start : start + chunk]))
    assert [(m.counter, m.signal, m.frame) for m in got] == sent
    assert parser.bad == 0


def test_pymodes_own_beast_parser_reads_our_stream():
    rng = random.Random(7)
    frames = [bytes(rng.choice([0x1A, rng.randrange(256)]) for _ in range(14)) for _ in range(50)]
    counters = [rng.randrange(COUNTER_MODULUS) for _ in frames]
    stream = b"".join(beast_message(f, counter=c) for f, c in zip(frames, counters, strict=True))
    parsed, remainder = _parse_beast_buffer(stream)
    assert parsed == [(c, f.hex().upper()) for f, c in zip(frames, counters, strict=True)]
    assert remainder == b""


def test_beast_parser_resyncs_after_garbage_and_a_cut_message():
    good = beast_message(ID_FRAME, counter=5)
    cut = beast_message(EVEN, counter=6)[:10]  # interrupted by the next marker
    parser = BeastParser()
    msgs = parser.feed(b"junk" + cut + good + b"\x1a\x39xx" + good)
    assert [m.frame for m in msgs] == [ID_FRAME, ID_FRAME]
    assert parser.bad == 3  # the junk, the cut message, the unknown type '9'


def test_beast_parser_skips_status_messages():
    status = b"\x1a\x34" + bytes(7) + b"\x00\x1a\x1a\x00"
    msgs = BeastParser().feed(status + beast_message(VELOCITY, counter=1))
    assert [m.frame for m in msgs] == [VELOCITY]


def test_beast_rejects_bad_input_with_the_value():
    with pytest.raises(FeedFormatError) as err:
        beast_message(b"\x8d" * 5, counter=0)
    assert err.value.value == b"\x8d" * 5
    with pytest.raises(ValueError, match="counter"):
        beast_message(ID_FRAME, counter=COUNTER_MODULUS)
    with pytest.raises(ValueError, match="signal"):
        beast_message(ID_FRAME, counter=0, signal=256)


def test_counter_is_12_mhz_of_simulated_time_and_wraps():
    assert counter_of(0.0) == 0
    assert counter_of(1.5) == 18_000_000
    assert counter_of(COUNTER_MODULUS / ADSB_CLOCK_HZ + 1.0) == ADSB_CLOCK_HZ
    with pytest.raises(ValueError, match="t_s"):
        counter_of(math.nan)


# --------------------------------------------------------------------------- AVR


def test_avr_message_forms():
    assert avr_message(ID_FRAME) == "*8D4840D6202CC371C32CE0576098;"
    assert avr_message(ID_FRAME, counter=0x16E3600) == "@0000016E36008D4840D6202CC371C32CE0576098;"


@pytest.mark.parametrize(
    ("line", "counter"),
    [
        ("*8D4840D6202CC371C32CE0576098;", None),
        ("  *8d4840d6202cc371c32ce0576098;\r\n", None),
        ("@0000016E36008D4840D6202CC371C32CE0576098;", 0x16E3600),
        ("<0000016E3600FF8D4840D6202CC371C32CE0576098;", 0x16E3600),
    ],
    ids=["plain", "lower-crlf", "mlat", "beast-avr"],
)
def test_parse_avr_accepts_what_dump1090_and_readsb_serve(line, counter):
    msg = parse_avr(line)
    assert msg.frame == ID_FRAME and msg.counter == counter


@pytest.mark.parametrize(
    "line", ["8D4840D6;", "*8D4840D6202CC371C32CE05760;", "*ZZ;", "@0012*8D;", "*20BE;"]
)
def test_parse_avr_rejects_malformed_lines(line):
    with pytest.raises(FeedFormatError) as err:
        parse_avr(line)
    assert err.value.value == line


def test_avr_line_splitter_handles_any_chunking_and_overlong_lines():
    text = b"*8D4840D6202CC371C32CE0576098;\n*8D40621D58C382D690C8AC2863A7;\r\n" + b"x" * 300
    text += b"\n@0000016E36008D4840D6202CC371C32CE0576098;"
    splitter = AvrLineSplitter()
    lines = []
    for i in range(0, len(text), 5):
        lines += splitter.feed(text[i : i + 5])
    assert lines[0] == "*8D4840D6202CC371C32CE0576098;"
    assert lines[1] == "*8D40621D58C382D690C8AC2863A7;"
    assert lines[-1] == "@0000016E36008D4840D6202CC371C32CE0576098;"
    assert splitter.bad == 1


# --------------------------------------------------------------------------- SBS

EPOCH_2024 = 1_717_243_200.0  # 2024-06-01T12:00:00Z


def fields(line: str) -> list[str]:
    parts = line.split(",")
    assert len(parts) == SBS_FIELD_COUNT, line
    return parts


def test_sbs_line_has_22_fields_and_basestation_dates():
    f = fields(sbs_line(3, 0x40621D, EPOCH_2024 + 3723.4567, altitude_ft=38000, lat_deg=52.25720,
                        lon_deg=3.91937, on_ground=False))  # fmt: skip
    assert f[:6] == ["MSG", "3", "1", "1", "40621D", "1"]
    assert f[6:10] == ["2024/06/01", "13:02:03.457", "2024/06/01", "13:02:03.457"]
    assert f[10] == "" and f[11] == "38000"
    assert f[12:14] == ["", ""]
    assert f[14:16] == ["52.257200", "3.919370"]
    assert f[16:21] == ["", "", "", "", ""]
    assert f[21] == "0"


def test_sbs_line_rejects_bad_type_and_address():
    with pytest.raises(ValueError, match="transmission_type"):
        sbs_line(9, 1, 0.0)
    with pytest.raises(ValueError, match="icao"):
        sbs_line(1, 1 << 24, 0.0)


def test_sbs_identification_is_msg1_with_the_callsign():
    (line,) = SbsEncoder(EPOCH_2024).encode(0.0, ID_FRAME)
    f = fields(line)
    assert f[1] == "1" and f[4] == "4840D6" and f[10] == "KLM1023"
    assert f[6:8] == ["2024/06/01", "12:00:00.000"]


def test_sbs_position_needs_a_pair_then_decodes_every_frame():
    enc = SbsEncoder(EPOCH_2024)
    assert enc.encode(0.0, ODD) == []  # waits for its partner
    (line,) = enc.encode(1.0, EVEN)
    f = fields(line)
    assert f[1] == "3" and f[4] == "40621D" and f[11] == "38000"
    # pyModeS's documented answer for this pair (even newer): 52.2572, 3.9194
    assert float(f[14]) == pytest.approx(52.2572, abs=1e-4)
    assert float(f[15]) == pytest.approx(3.91937, abs=1e-4)
    assert f[7] == "12:00:01.000"
    assert len(enc.encode(2.0, ODD)) == 1


def test_sbs_position_of_our_encoder_is_within_cpr_resolution():
    rng = random.Random(3)
    enc = SbsEncoder(0.0)
    for i in range(200):
        lat, lon = rng.uniform(-80, 80), rng.uniform(-179, 179)
        alt_ft = rng.randrange(0, 40000, 25)
        enc.encode(10.0 * i, encode_airborne_position(0xABC123, lat, lon, alt_ft, odd=False))
        (line,) = enc.encode(10.0 * i + 0.5, encode_airborne_position(0xABC123, lat, lon, alt_ft,
                                                                        odd=True))  # fmt: skip
        f = fields(line)
        assert int(f[11]) == alt_ft
        # half a CPR step: 360/59/2^18 deg of latitude (2.6 m), longitude scaled likewise
        assert abs(float(f[14]) - lat) < 3e-5
        assert abs(float(f[15]) - lon) * math.cos(math.radians(lat)) < 1e-4


def test_sbs_position_pair_too_far_apart_waits():
    enc = SbsEncoder(0.0)
    enc.encode(0.0, EVEN)
    assert enc.encode(10.5, ODD) == []


def test_sbs_velocity_is_msg4_with_speed_track_and_vertical_rate():
    (line,) = SbsEncoder(EPOCH_2024).encode(0.0, VELOCITY)
    f = fields(line)
    assert f[1] == "4" and f[4] == "485020"
    assert f[12:14] == ["159", "182.9"]
    assert f[16] == "-832"
    assert f[11] == "" and f[14] == "" and f[15] == ""
    frame = encode_airborne_velocity(0x123456, east_kt=60.0, north_kt=-80.0, vrate_fpm=640)
    f = fields(SbsEncoder(0.0).encode(0.0, frame)[0])
    assert f[12] == "100" and float(f[13]) == pytest.approx(143.1, abs=0.05)
    assert f[16] == "640"


def test_sbs_skips_what_it_cannot_show_and_counts_it():
    enc = SbsEncoder(0.0)
    broken = ID_FRAME[:-1] + bytes([ID_FRAME[-1] ^ 1])
    short = bytes.fromhex("5D4840D6EA1F30")
    assert enc.encode(0.0, broken) == [] and enc.encode(0.0, short) == []
    assert enc.skipped == 2
    assert adsb_icao(ID_FRAME) == 0x4840D6 and adsb_icao(broken) is None


def test_sbs_callsign_trailing_spaces_are_trimmed():
    (line,) = SbsEncoder(0.0).encode(0.0, encode_identification(0xABCDEF, "UAV1"))
    assert fields(line)[10] == "UAV1"
