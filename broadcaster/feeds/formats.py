"""The wire formats of ADS-B tools: Beast binary, AVR text, SBS/BaseStation.

Pure functions and small stateful codecs, no sockets, no Zenoh, no clock: time
comes in as simulated seconds. ``broadcaster.feeds.server`` serves these over
TCP; ``scenarios.ingest`` parses them back. Conventional ports (dump1090):
30002 AVR raw out, 30003 SBS out, 30005 Beast out, 30001 raw in.

Beast binary (Mode-S Beast protocol, as dump1090/readsb serve it on 30005)::

    <1A> <type> <timestamp: 6 bytes, big-endian> <signal: 1 byte> <frame>

    type  '1' (0x31) Mode A/C, 2 bytes    '2' (0x32) Mode S short, 7 bytes
          '3' (0x33) Mode S long, 14 bytes   '4' (0x34) receiver status
    every 0x1A byte after the type byte (timestamp, signal or frame) is sent
    twice (0x1A 0x1A); a single 0x1A starts the next message.

The timestamp is a 48-bit counter of a 12 MHz clock. Here it is derived from
simulated time, ``round(t_s * 12e6) mod 2**48`` (the same counter as the
``@`` lines of a run's ``adsb.log``). The simulator has no signal model, so
the signal byte is a constant (default 0xFF, full scale).

AVR raw (30002), one message a line::

    *8D4840D6202CC371C32CE0576098;                 plain frame
    @0000016E36008D4840D6202CC371C32CE0576098;     12-hex 12 MHz counter, frame
    <0000016E3600FF8D4840D6202CC371C32CE0576098;   counter, signal byte, frame

upper-case hex, ``;`` then ``\\n``. The parser accepts all three.

SBS / BaseStation (30003), one CSV line of 22 fields, ``\\r\\n`` line ends::

     1 MSG            2 transmission type   3 session id   4 aircraft id
     5 hex ident      6 flight id           7 date generated   8 time generated
     9 date logged   10 time logged        11 callsign     12 altitude (ft)
    13 ground speed (kt)   14 track (deg)  15 latitude     16 longitude
    17 vertical rate (ft/min)   18 squawk  19 alert  20 emergency  21 SPI
    22 is on ground

Transmission types produced: 1 identification (callsign), 3 airborne position
(altitude, latitude, longitude), 4 airborne velocity (ground speed, track,
vertical rate). Dates are ``YYYY/MM/DD`` and times ``HH:MM:SS.mmm``, UTC,
``epoch_s + t_s`` (the caller picks the epoch). Fields a message does not
carry are empty; session, aircraft and flight id are 1 as dump1090 writes
them. Positions come from the stateful CPR decoder in :class:`SbsEncoder`
(global even/odd pairs within 10 s, else local against the last fix within
30 s), with pyModeS doing the bit-level decoding.
"""

from __future__ import annotations

import datetime as _dt
import math
import re
from dataclasses import dataclass, field

import pyModeS
from pyModeS.position import airborne_position_pair, airborne_position_with_ref

from broadcaster.crc import crc_ok

__all__ = [
    "ADSB_CLOCK_HZ",
    "BEAST_ESCAPE",
    "BEAST_SIGNAL_DEFAULT",
    "BEAST_TYPE_LONG",
    "BEAST_TYPE_MODE_AC",
    "BEAST_TYPE_SHORT",
    "BEAST_TYPE_STATUS",
    "COUNTER_MODULUS",
    "DEFAULT_PORTS",
    "FORMATS",
    "SBS_FIELD_COUNT",
    "AvrLineSplitter",
    "AvrMessage",
    "BeastMessage",
    "BeastParser",
    "FeedFormatError",
    "SbsEncoder",
    "adsb_icao",
    "avr_message",
    "beast_message",
    "counter_of",
    "parse_avr",
    "sbs_line",
]

ADSB_CLOCK_HZ = 12_000_000
COUNTER_MODULUS = 1 << 48
BEAST_ESCAPE = 0x1A
BEAST_TYPE_MODE_AC = 0x31
BEAST_TYPE_SHORT = 0x32
BEAST_TYPE_LONG = 0x33
BEAST_TYPE_STATUS = 0x34
BEAST_SIGNAL_DEFAULT = 0xFF
SBS_FIELD_COUNT = 22
FORMATS = ("beast", "avr", "sbs")
DEFAULT_PORTS = {"beast": 30005, "avr": 30002, "sbs": 30003}

_BEAST_TYPE_OF_LENGTH = {2: BEAST_TYPE_MODE_AC, 7: BEAST_TYPE_SHORT, 14: BEAST_TYPE_LONG}
_BEAST_LENGTH_OF_TYPE = {t: n for n, t in _BEAST_TYPE_OF_LENGTH.items()}
_ESC = bytes([BEAST_ESCAPE])
_ESC2 = _ESC * 2


class FeedFormatError(ValueError):
    """A message of a wire format is malformed; ``value`` keeps the bad input."""

    def __init__(self, message: str, value: object = None) -> None:
        super().__init__(message)
        self.value = value


def counter_of(t_s: float) -> int:
    """The 48-bit 12 MHz counter at simulated time ``t_s`` (s)."""
    if not math.isfinite(t_s):
        raise FeedFormatError(f"t_s: {t_s!r} is not a finite time", t_s)
    return round(t_s * ADSB_CLOCK_HZ) % COUNTER_MODULUS


def _check_frame(frame: bytes, lengths: tuple[int, ...]) -> None:
    if not isinstance(frame, bytes | bytearray) or len(frame) not in lengths:
        size = len(frame) if isinstance(frame, bytes | bytearray) else type(frame).__name__
        raise FeedFormatError(
            f"frame: {size} bytes; allowed lengths {', '.join(map(str, lengths))}", frame
        )


# --------------------------------------------------------------------------- Beast


def beast_message(frame: bytes, *, counter: int, signal: int = BEAST_SIGNAL_DEFAULT) -> bytes:
    """One Beast message for ``frame`` (2, 7 or 14 bytes), 0x1A bytes escaped.

    ``counter`` is the 48-bit 12 MHz timestamp (0 <= counter < 2**48), ``signal``
    the signal byte (0-255).
    """
    _check_frame(frame, (2, 7, 14))
    if not 0 <= counter < COUNTER_MODULUS:
        raise FeedFormatError(f"counter: {counter!r} must be 0 <= counter < 2**48", counter)
    if not 0 <= signal <= 255:
        raise FeedFormatError(f"signal: {signal!r} must be 0-255", signal)
    body = counter.to_bytes(6, "big") + bytes([signal]) + bytes(frame)
    return bytes([BEAST_ESCAPE, _BEAST_TYPE_OF_LENGTH[len(frame)]]) + body.replace(_ESC, _ESC2)


@dataclass(frozen=True, slots=True)
class BeastMessage:
    """A parsed Beast message: type byte, 12 MHz counter, signal byte, payload."""

    type: int
    counter: int
    signal: int
    frame: bytes


@dataclass
class BeastParser:
    """Incremental Beast parser for a byte stream (TCP or file), any chunking.

    ``feed(chunk)`` returns the complete messages of types '1', '2' and '3';
    status messages ('4') are skipped. A message cut short by an unescaped
    0x1A, an unknown type byte or bytes outside any message are counted in
    ``bad`` (and ``skipped_bytes``) and the parser resynchronises on the next
    0x1A. The buffer is bounded: an endless stream with no marker is dropped.
    """

    max_buffer_bytes: int = 1 << 16
    bad: int = 0
    skipped_bytes: int = 0
    status: int = 0
    _buf: bytearray = field(default_factory=bytearray, repr=False)

    def feed(self, chunk: bytes) -> list[BeastMessage]:
        buf = self._buf
        buf += chunk
        out: list[BeastMessage] = []
        i = 0
        n = len(buf)
        while i < n:
            if buf[i] != BEAST_ESCAPE:
                j = buf.find(_ESC, i)
                j = n if j < 0 else j
                self.skipped_bytes += j - i
                self.bad += 1
                i = j
                continue
            if i + 1 >= n:
                break  # the type byte has not come yet
            kind = buf[i + 1]
            if kind == BEAST_ESCAPE:
                # An escaped 0x1A outside a message: garbage, skip both bytes.
                self.skipped_bytes += 2
                self.bad += 1
                i += 2
                continue
            if kind == BEAST_TYPE_STATUS:
                end = self._next_marker(buf, i + 2)
                if end < 0:
                    break
                self.status += 1
                i = end
                continue
            length = _BEAST_LENGTH_OF_TYPE.get(kind)
            if length is None:
                # Unknown type: drop it and everything up to the next marker, once.
                j = buf.find(_ESC, i + 2)
                j = n if j < 0 else j
                self.bad += 1
                self.skipped_bytes += j - i
                i = j
                continue
            body, nxt = _unescape(buf, i + 2, 7 + length)
            if nxt < 0:
                break  # incomplete: wait for more bytes
            if body is None:
                self.bad += 1  # cut short by the next message's marker
                self.skipped_bytes += nxt - i
                i = nxt
                continue
            out.append(
                BeastMessage(kind, int.from_bytes(body[:6], "big"), body[6], bytes(body[7:]))
            )
            i = nxt
        del buf[:i]
        if len(buf) > self.max_buffer_bytes:
            self.bad += 1
            self.skipped_bytes += len(buf)
            buf.clear()
        return out

    @staticmethod
    def _next_marker(buf: bytearray, start: int) -> int:
        """Index of the next unescaped 0x1A at or after ``start``; -1 if not yet known."""
        j = start
        n = len(buf)
        while True:
            j = buf.find(_ESC, j)
            if j < 0 or j + 1 >= n:
                return -1
            if buf[j + 1] == BEAST_ESCAPE:
                j += 2
                continue
            return j


def _unescape(buf: bytearray, start: int, count: int) -> tuple[bytearray | None, int]:
    """Read ``count`` unescaped bytes from ``buf[start:]``.

    Returns (body, index after it); (None, -1) if the buffer ends first; (None,
    index of the marker) if an unescaped 0x1A interrupts the body.
    """
    n = len(buf)
    end = start + count
    if end <= n and buf.find(_ESC, start, end) < 0:
        return buf[start:end], end  # the usual case: nothing escaped
    body = bytearray()
    j = start
    while len(body) < count:
        if j >= n:
            return None, -1
        b = buf[j]
        if b == BEAST_ESCAPE:
            if j + 1 >= n:
                return None, -1
            if buf[j + 1] != BEAST_ESCAPE:
                return None, j
            j += 1
        body.append(b)
        j += 1
    return body, j


# --------------------------------------------------------------------------- AVR


def avr_message(frame: bytes, *, counter: int | None = None) -> str:
    """AVR text of ``frame`` (7 or 14 bytes): ``*HEX;``, or ``@`` + 12-hex counter + ``HEX;``.

    No line end; a stream adds ``\\n``.
    """
    _check_frame(frame, (7, 14))
    if counter is None:
        return f"*{frame.hex().upper()};"
    if not 0 <= counter < COUNTER_MODULUS:
        raise FeedFormatError(f"counter: {counter!r} must be 0 <= counter < 2**48", counter)
    return f"@{counter:012X}{frame.hex().upper()};"


@dataclass(frozen=True, slots=True)
class AvrMessage:
    """A parsed AVR line: the frame and its 12 MHz counter (``None`` for ``*`` lines)."""

    frame: bytes
    counter: int | None


_AVR_RE = re.compile(
    r"^(?:\*(?P<plain>[0-9A-Fa-f]+)"
    r"|@(?P<ts>[0-9A-Fa-f]{12})(?P<timed>[0-9A-Fa-f]+)"
    r"|<(?P<bts>[0-9A-Fa-f]{12})[0-9A-Fa-f]{2}(?P<beast>[0-9A-Fa-f]+));?$"
)


def parse_avr(line: str) -> AvrMessage:
    """Parse one AVR line (``*...;``, ``@...;`` or ``<...;``), whitespace ignored.

    Raises:
        FeedFormatError: not one of those forms, or a frame that is not 7 or 14
            bytes (Mode A/C lines are not Mode S and are rejected too).
    """
    text = line.strip()
    m = _AVR_RE.match(text)
    if m is None:
        raise FeedFormatError(f"not an AVR line: {line!r}", line)
    hex_frame = m.group("plain") or m.group("timed") or m.group("beast")
    ts = m.group("ts") or m.group("bts")
    if len(hex_frame) not in (14, 28):
        raise FeedFormatError(
            f"AVR frame of {len(hex_frame)} hex digits; allowed 14 or 28: {line!r}", line
        )
    return AvrMessage(bytes.fromhex(hex_frame), int(ts, 16) if ts else None)


@dataclass
class AvrLineSplitter:
    """Splits an AVR byte stream into lines (``\\n``, ``\\r\\n`` or ``;``-terminated).

    Lines longer than ``max_line`` bytes are dropped and counted in ``bad``.
    """

    max_line: int = 256
    bad: int = 0
    _buf: bytearray = field(default_factory=bytearray, repr=False)

    def feed(self, chunk: bytes) -> list[str]:
        self._buf += chunk
        out: list[str] = []
        start = 0
        buf = self._buf
        for i, b in enumerate(buf):
            if b in (0x0A, 0x0D) or b == 0x3B:  # \n, \r, ;
                piece = bytes(buf[start : i + 1]).strip()
                start = i + 1
                if piece and piece != b";":
                    out.append(piece.decode("ascii", "replace"))
        del buf[:start]
        if len(buf) > self.max_line:
            self.bad += 1
            buf.clear()
        return out


# --------------------------------------------------------------------------- SBS


def _date_time(epoch_s: float) -> tuple[str, str]:
    ms_total = round(epoch_s * 1000.0)
    when = _dt.datetime(1970, 1, 1, tzinfo=_dt.UTC) + _dt.timedelta(milliseconds=ms_total)
    return (
        f"{when.year:04d}/{when.month:02d}/{when.day:02d}",
        f"{when.hour:02d}:{when.minute:02d}:{when.second:02d}.{when.microsecond // 1000:03d}",
    )


def _num(value: float | None, fmt: str) -> str:
    return "" if value is None else fmt % value


def sbs_line(
    transmission_type: int,
    icao: int,
    time_s: float,
    *,
    callsign: str | None = None,
    altitude_ft: float | None = None,
    ground_speed_kt: float | None = None,
    track_deg: float | None = None,
    lat_deg: float | None = None,
    lon_deg: float | None = None,
    vertical_rate_fpm: float | None = None,
    on_ground: bool | None = None,
) -> str:
    """One SBS ``MSG`` line (22 fields, no line end).

    ``time_s`` is the UTC time of the message as Unix seconds (epoch + simulated
    time); it fills both the generated and the logged date and time. Absent
    values leave their field empty.
    """
    if transmission_type not in range(1, 9):
        raise FeedFormatError(
            f"transmission_type: {transmission_type!r} must be 1-8", transmission_type
        )
    if not 0 <= icao < 1 << 24:
        raise FeedFormatError(f"icao: {icao!r} must be a 24-bit address", icao)
    date, clock = _date_time(time_s)
    fields = [
        "MSG",
        str(transmission_type),
        "1",
        "1",
        f"{icao:06X}",
        "1",
        date,
        clock,
        date,
        clock,
        callsign or "",
        _num(altitude_ft, "%d"),
        _num(ground_speed_kt, "%d"),
        _num(track_deg, "%.1f"),
        _num(lat_deg, "%.6f"),
        _num(lon_deg, "%.6f"),
        _num(vertical_rate_fpm, "%d"),
        "",
        "",
        "",
        "",
        "" if on_ground is None else ("-1" if on_ground else "0"),
    ]
    return ",".join(fields)


def adsb_icao(frame: bytes) -> int | None:
    """The address of a DF17/DF18 extended squitter with a valid CRC, else ``None``."""
    if len(frame) != 14 or frame[0] >> 3 not in (17, 18) or not crc_ok(frame):
        return None
    return int.from_bytes(frame[1:4], "big")


@dataclass
class _CprHalf:
    t_s: float
    lat_cpr: int
    lon_cpr: int


@dataclass
class _SbsAircraft:
    even: _CprHalf | None = None
    odd: _CprHalf | None = None
    fix_t_s: float = -math.inf
    fix_lat_deg: float = 0.0
    fix_lon_deg: float = 0.0


@dataclass
class SbsEncoder:
    """Turns extended squitters into SBS lines, keeping per-aircraft CPR state.

    ``encode(t_s, frame)`` returns 0 or 1 lines: MSG,1 for identification
    (TC 1-4), MSG,3 for an airborne position (TC 9-18, 20-22) once its
    latitude and longitude are known, MSG,4 for an airborne ground velocity
    (TC 19 subtypes 1-2). Anything else -- other downlink formats, bad CRC,
    surface positions, airspeed velocities -- gives no line and is counted in
    ``skipped``. ``epoch_s`` is the UTC Unix time of simulated time 0.

    CPR: a global decode of the newest even and odd frames when they are at
    most ``pair_window_s`` apart; else a local decode against the last fix if
    it is at most ``local_window_s`` old; else the frame waits for its partner
    (no line).
    """

    epoch_s: float
    pair_window_s: float = 10.0
    local_window_s: float = 30.0
    skipped: int = 0
    _aircraft: dict[int, _SbsAircraft] = field(default_factory=dict, repr=False)

    def encode(self, t_s: float, frame: bytes) -> list[str]:
        icao = adsb_icao(frame)
        if icao is None:
            self.skipped += 1
            return []
        msg = pyModeS.decode(frame.hex())
        typecode = msg.get("typecode")
        time_s = self.epoch_s + t_s
        line: str | None = None
        if isinstance(typecode, int) and 1 <= typecode <= 4:
            callsign = str(msg.get("callsign") or "").strip("_ #")
            line = sbs_line(1, icao, time_s, callsign=callsign or None)
        elif isinstance(typecode, int) and (9 <= typecode <= 18 or 20 <= typecode <= 22):
            line = self._position(icao, msg, t_s, time_s)
        elif typecode == 19 and msg.get("subtype") in (1, 2) and msg.get("groundspeed") is not None:
            line = sbs_line(
                4,
                icao,
                time_s,
                ground_speed_kt=_as_float(msg.get("groundspeed")),
                track_deg=_as_float(msg.get("track")),
                vertical_rate_fpm=_as_float(msg.get("vertical_rate")),
                on_ground=False,
            )
        if line is None:
            self.skipped += 1
            return []
        return [line]

    def _position(self, icao: int, msg: dict[str, object], t_s: float, time_s: float) -> str | None:
        lat_cpr, lon_cpr = msg.get("cpr_lat"), msg.get("cpr_lon")
        if not isinstance(lat_cpr, int) or not isinstance(lon_cpr, int):
            return None
        ac = self._aircraft.setdefault(icao, _SbsAircraft())
        odd = msg.get("cpr_format") == 1
        half = _CprHalf(t_s, lat_cpr, lon_cpr)
        if odd:
            ac.odd = half
        else:
            ac.even = half
        other = ac.even if odd else ac.odd
        latlon: tuple[float, float] | None = None
        if other is not None and abs(t_s - other.t_s) <= self.pair_window_s:
            even, odd_half = (other, half) if odd else (half, other)
            latlon = airborne_position_pair(
                even.lat_cpr,
                even.lon_cpr,
                odd_half.lat_cpr,
                odd_half.lon_cpr,
                even_is_newer=even.t_s >= odd_half.t_s,
            )
        if latlon is None and t_s - ac.fix_t_s <= self.local_window_s:
            latlon = airborne_position_with_ref(
                int(odd), lat_cpr, lon_cpr, ac.fix_lat_deg, ac.fix_lon_deg
            )
        if latlon is None:
            return None
        ac.fix_t_s, ac.fix_lat_deg, ac.fix_lon_deg = t_s, latlon[0], latlon[1]
        return sbs_line(
            3,
            icao,
            time_s,
            altitude_ft=_as_float(msg.get("altitude")),
            lat_deg=latlon[0],
            lon_deg=latlon[1],
            on_ground=False,
        )


def _as_float(value: object) -> float | None:
    return float(value) if isinstance(value, int | float) else None
