"""ADS-B reception: raw 1090ES frames in, checked reports in local coordinates out.

The path of one frame (DO-260B §2.2.3.2; CPR per Annex A.1.7)::

    bytes -> length 14? -> pyModeS decode -> CRC valid? -> DF17? -> own address?
          -> typecode 1-4   identification -> IdentificationReport
          -> typecode 9-18  airborne position, CPR:
                 local decode against this aircraft's last accepted fix (< 30 s old)
                 else global decode of an even/odd pair received within 10 s
                 -> speed check against the last accepted fix -> PositionReport
          -> typecode 19    airborne velocity, ground speed subtypes 1-2 -> VelocityReport
          -> anything else  rejected ("typecode")

Every frame ends in exactly one counter: `decoded[<kind>]`, `pending` (a
valid position frame still waiting for its CPR partner), or
`rejected[<reason>]`. No exception leaves `Receiver.receive`: a frame that
makes the decoder raise is counted as `rejected["decode_error"]`.

Units: ADS-B's ft, kt and ft/min stop here; reports are SI in the scenario's
local frame (x east, y north in the origin's tangent plane; altitude in metres).
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from dataclasses import dataclass, field

import pyModeS
from pyModeS.position._cpr import airborne_position_pair, airborne_position_with_ref

from broadcaster.geo import GeoOrigin, geodetic_to_plane

__all__ = [
    "IdentificationReport",
    "PositionReport",
    "Receiver",
    "Report",
    "VelocityReport",
]

log = logging.getLogger(__name__)

FT_TO_M = 0.3048
KT_TO_MPS = 1852.0 / 3600.0
FPM_TO_MPS = FT_TO_M / 60.0

# Rejection reasons, each a counter key.
REJECT_REASONS = (
    "length",
    "crc",
    "df",
    "typecode",
    "own_address",
    "decode_error",
    "no_altitude",
    "cpr_zone",
    "implausible_speed",
    "implausible_climb",
    "velocity_subtype",
    "out_of_order",
)


def velocity_components_kt(gs_kt: int, trk_deg: float, *, step_kt: int) -> tuple[float, float]:
    """The east and north components of a ground velocity, from pyModeS's output.

    On the air the components are whole multiples of `step_kt` (1 kt, or 4 kt
    supersonic); pyModeS reports the track exactly (atan2 of the two) but the
    ground speed truncated to whole knots, which alone would lose up to 1 kt.
    The one multiple-of-step pair with that track and that truncated speed is
    found among the few candidates; if none fits (not a frame we would
    expect), the speed is taken as gs + 0.5 kt, the middle of its interval.
    """
    trk_rad = math.radians(trk_deg)
    sin_t, cos_t = math.sin(trk_rad), math.cos(trk_rad)
    along_east = abs(sin_t) >= abs(cos_t)
    major = sin_t if along_east else cos_t
    ratio = (cos_t / sin_t) if along_east else (sin_t / cos_t)
    low = math.floor(gs_kt * abs(major) / step_kt) - 1
    high = math.ceil((gs_kt + 1) * abs(major) / step_kt) + 1
    for n in range(max(low, 0), high + 1):
        a = math.copysign(n * step_kt, major)
        b = round(a * ratio / step_kt) * step_kt
        east, north = (a, b) if along_east else (b, a)
        if (
            int(math.hypot(east, north)) == gs_kt
            and abs(math.degrees(math.atan2(east, north)) % 360.0 - trk_deg % 360.0) < 1e-6
        ):
            return float(east), float(north)
    speed = gs_kt + 0.5
    return speed * sin_t, speed * cos_t


@dataclass(frozen=True)
class PositionReport:
    icao: int
    t_s: float
    x_m: float
    y_m: float
    alt_m: float
    lat_deg: float
    lon_deg: float
    decoded_by: str  # "global" (even/odd pair) or "local" (against the last fix)


@dataclass(frozen=True)
class VelocityReport:
    icao: int
    t_s: float
    vx_mps: float  # east
    vy_mps: float  # north
    vz_mps: float  # up


@dataclass(frozen=True)
class IdentificationReport:
    icao: int
    t_s: float
    callsign: str


Report = PositionReport | VelocityReport | IdentificationReport


@dataclass
class _CprFrame:
    t_s: float
    lat_cpr: int
    lon_cpr: int
    alt_m: float


@dataclass
class _Aircraft:
    even: _CprFrame | None = None
    odd: _CprFrame | None = None
    last_fix: PositionReport | None = None
    last_t_s: float = -math.inf
    callsign: str | None = None


@dataclass
class ReceptionStats:
    """What happened to every frame handed to the receiver."""

    received: int = 0
    pending: int = 0
    decoded: Counter[str] = field(default_factory=Counter)
    rejected: Counter[str] = field(default_factory=Counter)

    @property
    def decoded_total(self) -> int:
        return sum(self.decoded.values())

    @property
    def rejected_total(self) -> int:
        return sum(self.rejected.values())


class Receiver:
    """Decodes the frames one agent hears, aircraft by aircraft.

    own_icao: the agent's own address; frames carrying it are rejected
        (a UAV never tracks itself, and a second transmitter using its
        address is a spoofer).
    pair_window_s: the longest gap between an even and an odd frame that a
        global CPR decode accepts (DO-260B: 10 s).
    local_window_s: the oldest fix a local CPR decode may use as reference.
    max_speed_mps: a fix implying a faster ground speed from the aircraft's
        last accepted fix is rejected. 600 m/s is beyond any UAV and any
        civil aircraft, yet far below the speed implied by a CPR zone error.
    max_climb_mps: same for altitude change (30,000 ft/min ~ 152 m/s).
    """

    def __init__(
        self,
        origin: GeoOrigin,
        *,
        own_icao: int | None = None,
        pair_window_s: float = 10.0,
        local_window_s: float = 30.0,
        max_speed_mps: float = 600.0,
        max_climb_mps: float = 152.4,
    ) -> None:
        self.origin = origin
        self.own_icao = own_icao
        self.pair_window_s = pair_window_s
        self.local_window_s = local_window_s
        self.max_speed_mps = max_speed_mps
        self.max_climb_mps = max_climb_mps
        self.stats = ReceptionStats()
        self._aircraft: dict[int, _Aircraft] = {}

    def callsign(self, icao: int) -> str | None:
        aircraft = self._aircraft.get(icao)
        return aircraft.callsign if aircraft else None

    def forget(self, icao: int) -> None:
        """Drop all state about an aircraft (its track timed out)."""
        self._aircraft.pop(icao, None)

    def receive(self, frame: bytes, t_s: float) -> Report | None:
        """Decode one frame heard at simulated time t_s; None if it gives no report."""
        self.stats.received += 1
        try:
            report, reason = self._receive(frame, t_s)
        except Exception:  # a bad frame must never stop the agent
            log.debug("decoder raised on %s", frame.hex(), exc_info=True)
            report, reason = None, "decode_error"
        if reason == "pending":
            self.stats.pending += 1
        elif reason:
            self.stats.rejected[reason] += 1
            log.debug("rejected %s: %s", frame.hex().upper(), reason)
        return report

    def _receive(self, frame: bytes, t_s: float) -> tuple[Report | None, str]:
        if not isinstance(frame, bytes | bytearray) or len(frame) != 14:
            return None, "length"
        msg = pyModeS.decode(frame.hex())
        if msg.get("df") != 17:
            return None, "df"
        if msg.get("crc_valid") is not True:
            return None, "crc"
        icao = int(msg["icao"], 16)
        if icao == self.own_icao:
            return None, "own_address"
        typecode = msg.get("typecode")
        aircraft = self._aircraft.setdefault(icao, _Aircraft())
        if t_s < aircraft.last_t_s:
            return None, "out_of_order"
        if typecode is not None and 1 <= typecode <= 4:
            callsign = str(msg["callsign"]).strip("_ ")
            aircraft.callsign = callsign
            aircraft.last_t_s = t_s
            self.stats.decoded["identification"] += 1
            return IdentificationReport(icao, t_s, callsign), ""
        if typecode is not None and 9 <= typecode <= 18:
            return self._position(icao, aircraft, msg, t_s)
        if typecode == 19:
            return self._velocity(icao, aircraft, msg, t_s)
        return None, "typecode"

    def _velocity(
        self, icao: int, aircraft: _Aircraft, msg: dict[str, object], t_s: float
    ) -> tuple[Report | None, str]:
        gs_kt, trk_deg, vrate = msg.get("groundspeed"), msg.get("track"), msg.get("vertical_rate")
        subtype = msg.get("subtype")
        if subtype not in (1, 2) or gs_kt is None or trk_deg is None:
            return None, "velocity_subtype"
        east_kt, north_kt = velocity_components_kt(
            int(gs_kt),  # type: ignore[call-overload]
            float(trk_deg),  # type: ignore[arg-type]
            step_kt=1 if subtype == 1 else 4,
        )
        vz_mps = float(vrate) * FPM_TO_MPS if vrate is not None else 0.0  # type: ignore[arg-type]
        aircraft.last_t_s = t_s
        self.stats.decoded["velocity"] += 1
        return VelocityReport(icao, t_s, east_kt * KT_TO_MPS, north_kt * KT_TO_MPS, vz_mps), ""

    def _position(
        self, icao: int, aircraft: _Aircraft, msg: dict[str, object], t_s: float
    ) -> tuple[Report | None, str]:
        altitude_ft = msg.get("altitude")
        if altitude_ft is None:
            return None, "no_altitude"
        cpr = _CprFrame(
            t_s,
            int(msg["cpr_lat"]),  # type: ignore[call-overload]
            int(msg["cpr_lon"]),  # type: ignore[call-overload]
            float(altitude_ft) * FT_TO_M,  # type: ignore[arg-type]
        )
        odd = msg["cpr_format"] == 1
        if odd:
            aircraft.odd = cpr
        else:
            aircraft.even = cpr

        last = aircraft.last_fix
        latlon: tuple[float, float] | None
        if last is not None and t_s - last.t_s <= self.local_window_s:
            latlon = airborne_position_with_ref(
                int(odd), cpr.lat_cpr, cpr.lon_cpr, last.lat_deg, last.lon_deg
            )
            decoded_by = "local"
        else:
            other = aircraft.even if odd else aircraft.odd
            if other is None or t_s - other.t_s > self.pair_window_s:
                aircraft.last_t_s = t_s
                return None, "pending"
            even, odd_frame = (other, cpr) if odd else (cpr, other)
            latlon = airborne_position_pair(
                even.lat_cpr,
                even.lon_cpr,
                odd_frame.lat_cpr,
                odd_frame.lon_cpr,
                even_is_newer=not odd,
            )
            decoded_by = "global"
            if latlon is None:
                return None, "cpr_zone"
        lat_deg, lon_deg = latlon
        x_m, y_m = geodetic_to_plane(lat_deg, lon_deg, self.origin)
        report = PositionReport(icao, t_s, x_m, y_m, cpr.alt_m, lat_deg, lon_deg, decoded_by)
        if last is not None:
            dt_s = max(t_s - last.t_s, 0.1)  # one frame period: allow quantisation jitter
            if math.hypot(x_m - last.x_m, y_m - last.y_m) > self.max_speed_mps * dt_s + 50.0:
                if decoded_by == "local":
                    # The reference may be what is wrong: fall back to a global decode next time.
                    aircraft.last_fix = None
                return None, "implausible_speed"
            if abs(cpr.alt_m - last.alt_m) > self.max_climb_mps * dt_s + 30.0:
                return None, "implausible_climb"
        aircraft.last_fix = report
        aircraft.last_t_s = t_s
        self.stats.decoded["position"] += 1
        return report, ""
