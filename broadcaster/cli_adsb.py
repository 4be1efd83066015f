"""``uavsim adsb``: encode DF17 frames from the command line, decode them with pyModeS.

::

    uavsim adsb encode identification --icao 4840D6 --callsign KLM1023
    uavsim adsb encode position --icao 40621D --lat-deg 52.2572 --lon-deg 3.9194 \\
        --alt-ft 38000 [--odd]
    uavsim adsb encode velocity --icao 485020 --east-kt -8 --north-kt -159 \\
        --vrate-fpm -832 [--subtype auto|1|2] [--vrate-source gnss|baro]
    uavsim adsb decode 8D40621D58C382D690C8AC2863A7 8D40621D58C386435CC412692AD6

``encode`` prints the 28-hex-digit frame. ``decode`` prints every field pyModeS
reports, with its unit; frames are taken as given in time order, and once an
even and an odd position of one aircraft have both been seen, the global CPR
position of the pair is printed after the newer one.

Exit codes: 0 success; 1 a DF17/DF18 frame failed its CRC (it is still
printed); 2 bad input, reported on one line ``uavsim adsb: <field>: <problem>``.

The top-level ``uavsim`` parser calls :func:`register` and then
``args.func(args)``; :func:`main` does the same on its own.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Sequence
from typing import Any

import pyModeS
from pyModeS.position import airborne_position_pair

from broadcaster.adsb import (
    EncodeError,
    encode_airborne_position,
    encode_airborne_velocity,
    encode_identification,
)

__all__ = [
    "cmd_decode",
    "cmd_encode_identification",
    "cmd_encode_position",
    "cmd_encode_velocity",
    "main",
    "register",
]

PREFIX = "uavsim adsb"
EXIT_OK = 0
EXIT_CRC_FAILED = 1
EXIT_BAD_INPUT = 2

_UNITS = {
    "altitude": "ft",
    "selected_altitude_mcp": "ft",
    "selected_altitude_fms": "ft",
    "geo_minus_baro": "ft",
    "groundspeed": "kt",
    "airspeed": "kt",
    "track": "deg",
    "heading": "deg",
    "latitude": "deg",
    "longitude": "deg",
    "vertical_rate": "ft/min",
    "baro_pressure_setting": "hPa",
}


class _InputError(Exception):
    """A command-line value that cannot be used; printed as one line."""

    def __init__(self, field: str, problem: str) -> None:
        super().__init__(f"{field}: {problem}")


def _fail(message: object) -> int:
    print(f"{PREFIX}: {message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def _number(field: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise _InputError(field, f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise _InputError(field, f"{text!r} is not a finite number")
    return value


def _optional_number(field: str, text: str) -> float | None:
    return None if text.strip().lower() == "none" else _number(field, text)


def _integer(field: str, text: str) -> int:
    try:
        return int(text, 10)
    except ValueError:
        raise _InputError(field, f"{text!r} is not an integer") from None


def _run(encode: Callable[[], bytes]) -> int:
    try:
        frame = encode()
    except (EncodeError, _InputError) as err:
        return _fail(err)
    print(frame.hex().upper())
    return EXIT_OK


def cmd_encode_identification(args: argparse.Namespace) -> int:
    """Print the identification frame for ``--icao``, ``--callsign``, ... ."""
    return _run(
        lambda: encode_identification(
            args.icao,
            args.callsign,
            typecode=_integer("typecode", args.typecode),
            category=_integer("category", args.category),
        )
    )


def cmd_encode_position(args: argparse.Namespace) -> int:
    """Print the airborne position frame (even unless ``--odd``)."""
    return _run(
        lambda: encode_airborne_position(
            args.icao,
            _number("lat_deg", args.lat_deg),
            _number("lon_deg", args.lon_deg),
            _number("alt_ft", args.alt_ft),
            odd=args.odd,
            typecode=_integer("typecode", args.typecode),
            surveillance_status=_integer("surveillance_status", args.surveillance_status),
            nic_b=_integer("nic_b", args.nic_b),
            time_flag=args.time_flag,
        )
    )


def _subtype(text: str) -> int | None:
    return None if text.strip().lower() == "auto" else _integer("subtype", text)


def cmd_encode_velocity(args: argparse.Namespace) -> int:
    """Print the airborne velocity frame (ground speed, subtype 1 or 2)."""
    return _run(
        lambda: encode_airborne_velocity(
            args.icao,
            east_kt=_number("east_kt", args.east_kt),
            north_kt=_number("north_kt", args.north_kt),
            vrate_fpm=_optional_number("vrate_fpm", args.vrate_fpm),
            subtype=_subtype(args.subtype),
            vrate_source=args.vrate_source,
            gnss_baro_diff_ft=_optional_number("gnss_baro_diff_ft", args.gnss_baro_diff_ft),
            nac_v=_integer("nac_v", args.nac_v),
            intent_change=args.intent_change,
            ifr=args.ifr,
        )
    )


def _frame_hex(text: str) -> str:
    digits = text.strip()
    if len(digits) not in (14, 28) or any(c not in "0123456789abcdefABCDEF" for c in digits):
        raise _InputError("hex", f"{text!r} is not a frame of 14 or 28 hex digits")
    return digits.upper()


def _format_value(key: str, value: Any) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        text = f"{value:.6f}" if key in ("latitude", "longitude") else f"{value:.3f}"
    else:
        text = str(value)
    unit = _UNITS.get(key)
    return f"{text} {unit}" if unit else text


def _print_field(key: str, value: Any) -> None:
    print(f"  {key:<24} {_format_value(key, value)}")


def cmd_decode(args: argparse.Namespace) -> int:
    """Decode each frame with pyModeS and print its fields with units."""
    try:
        frames = [_frame_hex(text) for text in args.hex]
    except _InputError as err:
        return _fail(err)
    status = EXIT_OK
    # Per ICAO, the CPR counts of the last even and odd airborne positions.
    last_cpr: dict[str, dict[int, tuple[int, int]]] = {}
    for frame in frames:
        try:
            decoded = pyModeS.decode(frame)
        except (pyModeS.DecodeError, ValueError) as err:
            return _fail(f"hex: {frame}: {err}")
        print(frame)
        for key, value in decoded.items():
            if key == "crc_valid":
                text = {True: "ok", False: "FAILED", None: "n/a (parity holds the address)"}
                print(f"  {'crc':<24} {text[value]}")
                if value is False:
                    status = EXIT_CRC_FAILED
            else:
                _print_field(key, value)
        if decoded.get("bds") == "0,5" and decoded.get("crc_valid") and "cpr_format" in decoded:
            fmt = int(decoded["cpr_format"])
            seen = last_cpr.setdefault(str(decoded["icao"]), {})
            seen[fmt] = (int(decoded["cpr_lat"]), int(decoded["cpr_lon"]))
            if len(seen) == 2:
                (lat_e, lon_e), (lat_o, lon_o) = seen[0], seen[1]
                position = airborne_position_pair(
                    lat_e, lon_e, lat_o, lon_o, even_is_newer=fmt == 0
                )
                if position is None:
                    print(f"  {'position':<24} n/a (even and odd frames in different NL zones)")
                else:
                    print(f"  {'position':<24} even/odd pair, this frame newest")
                    _print_field("latitude", position[0])
                    _print_field("longitude", position[1])
    return status


def _needs_subcommand(
    parser: argparse.ArgumentParser, choices: str
) -> Callable[[argparse.Namespace], int]:
    def handler(_: argparse.Namespace) -> int:
        return _fail(f"command: missing, expected {choices} (see '{parser.prog} --help')")

    return handler


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``adsb`` command to a parser's subcommands; sets ``func`` on each leaf."""
    adsb = subparsers.add_parser(
        "adsb",
        help="encode and decode ADS-B 1090ES (DF17) frames",
        description="Encode DF17 frames bit-exactly (DO-260B); decode any frame with pyModeS.",
    )
    adsb.set_defaults(func=_needs_subcommand(adsb, "encode or decode"))
    commands = adsb.add_subparsers(title="commands", metavar="{encode,decode}")

    encode = commands.add_parser("encode", help="print the frame of one message, in hex")
    encode.set_defaults(func=_needs_subcommand(encode, "identification, position or velocity"))
    kinds = encode.add_subparsers(title="messages", metavar="{identification,position,velocity}")

    def add_icao(parser: argparse.ArgumentParser) -> None:
        parser.add_argument(
            "--icao", required=True, help="24-bit address, 6 hex digits (e.g. 4840D6)"
        )

    ident = kinds.add_parser("identification", help="callsign and category (TC 1-4)")
    add_icao(ident)
    ident.add_argument("--callsign", required=True, help="up to 8 of A-Z, 0-9, space")
    ident.add_argument("--typecode", default="4", help="1-4, category set (default 4 = A)")
    ident.add_argument("--category", default="0", help="0-7 (default 0 = no information)")
    ident.set_defaults(func=cmd_encode_identification)

    position = kinds.add_parser("position", help="airborne position, baro altitude (TC 9-18)")
    add_icao(position)
    position.add_argument("--lat-deg", required=True, help="latitude, deg, -90..90")
    position.add_argument("--lon-deg", required=True, help="longitude, deg, -180..180")
    position.add_argument("--alt-ft", required=True, help="barometric altitude, ft")
    position.add_argument("--odd", action="store_true", help="odd CPR format (default even)")
    position.add_argument("--typecode", default="11", help="9-18 (default 11)")
    position.add_argument("--surveillance-status", default="0", help="0-3 (default 0)")
    position.add_argument("--nic-b", default="0", help="NIC supplement-B, 0 or 1")
    position.add_argument("--time-flag", action="store_true", help="UTC-synchronised time")
    position.set_defaults(func=cmd_encode_position)

    velocity = kinds.add_parser("velocity", help="airborne ground velocity (TC 19, subtype 1-2)")
    add_icao(velocity)
    velocity.add_argument("--east-kt", required=True, help="east velocity, kt (west < 0)")
    velocity.add_argument("--north-kt", required=True, help="north velocity, kt (south < 0)")
    velocity.add_argument(
        "--vrate-fpm", required=True, help="vertical rate, ft/min (climb > 0), or 'none'"
    )
    velocity.add_argument("--subtype", default="auto", help="1, 2 or auto (default)")
    velocity.add_argument("--vrate-source", default="gnss", help="gnss (default) or baro")
    velocity.add_argument(
        "--gnss-baro-diff-ft", default="0", help="GNSS minus baro altitude, ft, or 'none'"
    )
    velocity.add_argument("--nac-v", default="0", help="0-7 (default 0)")
    velocity.add_argument("--intent-change", action="store_true", help="intent change flag")
    velocity.add_argument("--ifr", action="store_true", help="IFR capability flag")
    velocity.set_defaults(func=cmd_encode_velocity)

    decode = commands.add_parser("decode", help="decode frames with pyModeS, fields with units")
    decode.add_argument("hex", nargs="+", help="frames, 14 or 28 hex digits, oldest first")
    decode.set_defaults(func=cmd_decode)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``uavsim adsb ...`` on its own (``python -m broadcaster.cli_adsb adsb ...``)."""
    parser = argparse.ArgumentParser(prog="uavsim")
    subparsers = parser.add_subparsers(title="commands", metavar="{adsb}", required=True)
    register(subparsers)
    args = parser.parse_args(argv)
    handler: Callable[[argparse.Namespace], int] = args.func
    return handler(args)


if __name__ == "__main__":
    raise SystemExit(main())
