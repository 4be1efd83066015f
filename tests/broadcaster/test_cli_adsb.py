"""``uavsim adsb`` in-process: argparse through register(), handlers' output and exit codes."""

from __future__ import annotations

import argparse

import pytest

from broadcaster import cli_adsb


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """Parse like the top-level uavsim CLI does, call the handler, capture output."""
    parser = argparse.ArgumentParser(prog="uavsim")
    register_into = parser.add_subparsers(required=True)
    cli_adsb.register(register_into)
    args = parser.parse_args(argv)
    code = args.func(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_encode_identification(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["adsb", "encode", "identification", "--icao", "4840d6", "--callsign", "KLM1023"]
    assert run(argv, capsys) == (0, "8D4840D6202CC371C32CE0576098\n", "")


@pytest.mark.parametrize(
    ("lat", "lon", "extra", "frame"),
    [
        ("52.2572021484375", "3.91937255859375", [], "8D40621D58C382D690C8AC2863A7"),
        ("52.26578017412606", "3.938912527901786", ["--odd"], "8D40621D58C386435CC412692AD6"),
    ],
)
def test_encode_position(
    lat: str, lon: str, extra: list[str], frame: str, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["adsb", "encode", "position", "--icao", "40621D", "--lat-deg", lat, "--lon-deg", lon]
    argv += ["--alt-ft", "38000", *extra]
    assert run(argv, capsys) == (0, frame + "\n", "")


def test_encode_velocity(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["adsb", "encode", "velocity", "--icao", "485020", "--east-kt", "-8"]
    argv += ["--north-kt", "-159", "--vrate-fpm", "-832", "--gnss-baro-diff-ft", "550", "--ifr"]
    assert run(argv, capsys) == (0, "8D485020994409940838175B284F\n", "")


def test_encode_velocity_options(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["adsb", "encode", "velocity", "--icao", "485020", "--east-kt", "10", "--north-kt"]
    argv += ["0", "--vrate-fpm", "none", "--subtype", "2", "--vrate-source", "baro"]
    argv += ["--gnss-baro-diff-ft", "none", "--nac-v", "3", "--intent-change"]
    code, out, _ = run(argv, capsys)
    assert code == 0
    code, out, _ = run(["adsb", "decode", out.strip()], capsys)
    assert code == 0
    assert "subtype                  2\n" in out
    assert "groundspeed              12 kt\n" in out
    assert "vr_source                BARO\n" in out
    assert "vertical_rate            n/a\n" in out
    assert "nac_v                    3\n" in out


def test_decode_pair_prints_the_global_position(capsys: pytest.CaptureFixture[str]) -> None:
    # Odd first, even last: the even frame is the newer and defines the position.
    argv = ["adsb", "decode", "8D40621D58C386435CC412692AD6", "8d40621d58c382d690c8ac2863a7"]
    code, out, err = run(argv, capsys)
    assert (code, err) == (0, "")
    assert out.count("altitude                 38000 ft\n") == 2
    even_part = out.split("8D40621D58C382D690C8AC2863A7\n")[1]
    assert "position                 even/odd pair, this frame newest\n" in even_part
    assert "latitude                 52.257202 deg\n" in even_part
    assert "longitude                3.919373 deg\n" in even_part


def test_decode_prints_units(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(["adsb", "decode", "8D485020994409940838175B284F"], capsys)
    assert code == 0
    assert "groundspeed              159 kt\n" in out
    assert "track                    182.880 deg\n" in out
    assert "vertical_rate            -832 ft/min\n" in out
    assert "geo_minus_baro           550 ft\n" in out
    assert "crc                      ok\n" in out


def test_gillham_altitude_round_trip(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["adsb", "encode", "position", "--icao", "ABCDEF", "--lat-deg=-33.9"]
    argv += ["--lon-deg=-151.2", "--alt-ft", "61234"]
    _, frame, _ = run(argv, capsys)
    code, out, _ = run(["adsb", "decode", frame.strip()], capsys)
    assert code == 0 and "altitude                 61200 ft\n" in out


def test_crc_failure_is_exit_1(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(["adsb", "decode", "8D4840D6202CC371C32CE0576099"], capsys)
    assert code == 1 and "crc                      FAILED\n" in out and err == ""


@pytest.mark.parametrize(
    ("command", "message"),
    [
        (
            "position --icao 40621D --lat-deg 95 --lon-deg 3 --alt-ft 0",
            "lat_deg: 95.0 is outside -90 <= lat_deg <= 90",
        ),
        (
            "position --icao 40621D --lat-deg abc --lon-deg 3 --alt-ft 0",
            "lat_deg: 'abc' is not a number",
        ),
        (
            "position --icao 40621D --lat-deg 1 --lon-deg nan --alt-ft 0",
            "lon_deg: 'nan' is not a finite number",
        ),
        (
            "position --icao 40621 --lat-deg 1 --lon-deg 3 --alt-ft 0",
            "icao: '40621' is not 6 hexadecimal digits (e.g. '4840D6')",
        ),
        (
            "position --icao 40621D --lat-deg 1 --lon-deg 3 --alt-ft 1e6",
            "alt_ft: 1000000.0 is outside -1000 <= alt_ft <= 126700",
        ),
        (
            "identification --icao 4840D6 --callsign KLM-1023",
            "callsign: 'KLM-1023' has '-' at position 3; allowed characters are A-Z, 0-9 and space",
        ),
        (
            "identification --icao 4840D6 --callsign KLM --typecode x",
            "typecode: 'x' is not an integer",
        ),
        (
            "velocity --icao 4840D6 --east-kt 1100 --north-kt 0 --vrate-fpm 0 --subtype 1",
            "east_kt: 1100.0 is outside -1021.5 < east_kt < 1021.5 (subtype 1)",
        ),
        (
            "velocity --icao 4840D6 --east-kt 1 --north-kt 0 --vrate-fpm 0 --vrate-source radar",
            "vrate_source: 'radar' is outside vrate_source in {'gnss', 'baro'}",
        ),
    ],
)
def test_bad_encode_input_is_one_line_and_exit_2(
    command: str, message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["adsb", "encode", *command.split()]
    assert run(argv, capsys) == (2, "", f"uavsim adsb: {message}\n")


@pytest.mark.parametrize(
    "frame", ["ZZ", "8D4840D6202CC371C32CE057609", "8D4840D6202CC371C32CE05760XX"]
)
def test_bad_hex_is_one_line_and_exit_2(frame: str, capsys: pytest.CaptureFixture[str]) -> None:
    # Nothing is decoded when any frame is bad, not even the good one before it.
    code, out, err = run(["adsb", "decode", "8D4840D6202CC371C32CE0576098", frame], capsys)
    assert (code, out) == (2, "")
    assert err == f"uavsim adsb: hex: {frame!r} is not a frame of 14 or 28 hex digits\n"


@pytest.mark.parametrize("argv", [["adsb"], ["adsb", "encode"]])
def test_missing_subcommand_is_exit_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(argv, capsys)
    assert (code, out) == (2, "")
    assert err.startswith("uavsim adsb: command: missing") and err.count("\n") == 1


def test_main_runs_the_same_commands(capsys: pytest.CaptureFixture[str]) -> None:
    code = cli_adsb.main(
        ["adsb", "encode", "identification", "--icao", "406B90", "--callsign", "EZY85MH"]
    )
    assert code == 0
    assert capsys.readouterr().out == "8D406B902015A678D4D220AA4BDA\n"
