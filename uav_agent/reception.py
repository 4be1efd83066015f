"""ADS-B reception: raw 1090ES frames in, checked reports in local coordinates out.

The path of one frame (DO-260B §2.2.3.2; CPR per Annex A.1.7)::

    bytes -> length 14? -> DF17? -> CRC valid? -> own address? -> pyModeS's decoder
          of the typecode's register (ME field as an int):
          -> typecode 1-4   identification -> IdentificationReport
          -> typecode 9-18  airborne position, CPR:
                 local decode against this aircraft's newest fix (< 30 s old)
                 else global decode of an even/odd pair received within 10 s
                 -> plausibility (speed, climb, dead reckoning, replay, second
                    transmitter, ghost; `uav_agent.plausibility`) -> PositionReport
          -> typecode 20-22 airborne position with GNSS height (HAE) instead of
                 the barometric altitude (sent when that is unavailable): the same
                 CPR path, the altitude is the GNSS height
          -> typecode 19    airborne velocity, ground speed subtypes 1-2
                 -> plausibility (speed, climb, acceleration, turn, agreement
                    with the position history) -> VelocityReport;
                 subtypes 3-4 (airspeed and heading: not a ground velocity)
                 rejected ("velocity_subtype")
          -> typecode 5-8   surface position: rejected ("surface_position"; a
                 taxiing aircraft is no intruder, and surface CPR needs its own decode)
          -> anything else  rejected ("typecode": 0, 23-31, e.g. aircraft status 28,
                 target state 29, operational status 31)

Other downlink formats (DF4/5/11/20/21 replies, DF18 TIS-B) are "df", or
"length" for the 56-bit ones.

Every frame ends in exactly one counter: `decoded[<kind>]`, `pending` (a
valid position frame still waiting for its CPR partner), or
`rejected[<reason>]` (`REJECT_REASONS`). No exception leaves
`Receiver.receive`: a frame that makes the decoder raise is counted as
`rejected["decode_error"]`.

What costs what (the receive path runs for every frame an agent hears): the DF,
the CRC (one table CRC-24, `broadcaster.crc`), the address and the typecode are
read from the bytes once, here; pyModeS then decodes only the register the
typecode names, with its documented per-register decoders
(`pyModeS.decoder.bds.bds05/08/09.decode_bdsXX(payload)`, what `pyModeS.decode`
calls after its own hex parsing, CRC and header fields), so garbage costs a
table CRC, not a decode, and a valid frame is decoded once. The velocity
components are the frame's own east/west and north/south fields (whole knots,
DO-260B §2.2.3.2.6.1.6-7, read from the same payload), not rebuilt from
pyModeS's truncated ground speed and track.

The receiver also bounds its memory: an aircraft not heard for
`state_timeout_s` is forgotten, and at most `max_aircraft` are remembered (the
stalest go first), so a flood of random addresses cannot grow it.

Units: ADS-B's ft, kt and ft/min stop here; reports are SI in the scenario's
local frame (x east, y north in the origin's tangent plane; altitude in metres).
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from dataclasses import dataclass, field, replace
from typing import Any, NamedTuple

from pyModeS.decoder.bds.bds05 import decode_bds05
from pyModeS.decoder.bds.bds08 import decode_bds08
from pyModeS.decoder.bds.bds09 import decode_bds09
from pyModeS.position import airborne_position_pair, airborne_position_with_ref

from broadcaster.crc import crc24
from broadcaster.geo import GeoOrigin, geodetic_to_plane
from uav_agent.plausibility import (
    REASONS as PLAUSIBILITY_REASONS,
)
from uav_agent.plausibility import (
    Fix,
    OwnShip,
    PlausibilityConfig,
    TrafficPlausibility,
    Velocity,
)

__all__ = [
    "REJECT_REASONS",
    "IdentificationReport",
    "OwnShip",
    "PlausibilityConfig",
    "PositionReport",
    "Receiver",
    "ReceptionStats",
    "Report",
    "VelocityReport",
    "velocity_components_kt",
]

log = logging.getLogger(__name__)

FT_TO_M = 0.3048
KT_TO_MPS = 1852.0 / 3600.0
FPM_TO_MPS = FT_TO_M / 60.0

_BYTES = (bytes, bytearray)  # a tuple: `bytes | bytearray` would be built anew per frame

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
    "velocity_subtype",
    "surface_position",
    "out_of_order",
    # implausible_speed, implausible_climb, ...: uav_agent.plausibility.RejectReason
    *(reason.value for reason in PLAUSIBILITY_REASONS),
)


def velocity_components_kt(payload: int) -> tuple[int, int] | None:
    """The east and north ground-velocity components, kt, of a velocity ME field.

    `payload` is the 56-bit ME field of an airborne velocity message (TC 19) of
    subtype 1 or 2 (ground speed; the caller checks the subtype). Each component
    is a direction bit and a 10-bit magnitude of value + 1 (0: not available),
    in 1 kt steps, or 4 kt supersonic (subtype 2). None if either is not available.
    """
    ew_mag = (payload >> 32) & 0x3FF
    ns_mag = (payload >> 21) & 0x3FF
    if ew_mag == 0 or ns_mag == 0:
        return None
    step_kt = 4 if (payload >> 48) & 0x7 == 2 else 1
    east = (ew_mag - 1) * step_kt
    north = (ns_mag - 1) * step_kt
    return (-east if (payload >> 42) & 1 else east), (-north if (payload >> 31) & 1 else north)


# The reports and the plausibility's Fix and Velocity are NamedTuples (immutable, built
# in C): one of each is made per frame, and a frozen dataclass costs several times more.
class PositionReport(NamedTuple):
    icao: int
    t_s: float
    x_m: float
    y_m: float
    alt_m: float
    lat_deg: float
    lon_deg: float
    decoded_by: str  # "global" (even/odd pair) or "local" (against the last fix)


class VelocityReport(NamedTuple):
    icao: int
    t_s: float
    vx_mps: float  # east
    vy_mps: float  # north
    vz_mps: float  # up


class IdentificationReport(NamedTuple):
    icao: int
    t_s: float
    callsign: str
    # (typecode, category): the emitter category set (4 = A ... 1 = D) and the category in
    # it, as broadcast (e.g. (3, 6): set B, unmanned aerial vehicle; (4, 0): no information)
    emitter: tuple[int, int] = (4, 0)


Report = PositionReport | VelocityReport | IdentificationReport


class _CprFrame(NamedTuple):
    t_s: float
    lat_cpr: int
    lon_cpr: int
    alt_m: float


@dataclass
class _Aircraft:
    even: _CprFrame | None = None
    odd: _CprFrame | None = None
    last_t_s: float = -math.inf
    heard_t_s: float = -math.inf
    callsign: str | None = None
    emitter: tuple[int, int] | None = None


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
    max_speed_mps, max_climb_mps: override the plausibility limits (600 m/s,
        beyond any UAV and any civil aircraft, yet far below the speed implied
        by a CPR zone error; 30,000 ft/min ~ 152 m/s).
    plausibility: the limits and tolerances of `uav_agent.plausibility`.
    state_timeout_s, max_aircraft: the memory bound (see the module docstring).

    The ghost test needs to know where the own ship is: call `set_own_ship`
    once per tick (AgentCore does); without it that one test is off.
    """

    def __init__(
        self,
        origin: GeoOrigin,
        *,
        own_icao: int | None = None,
        pair_window_s: float = 10.0,
        local_window_s: float = 30.0,
        max_speed_mps: float | None = None,
        max_climb_mps: float | None = None,
        plausibility: PlausibilityConfig | None = None,
        state_timeout_s: float = 120.0,
        max_aircraft: int = 4096,
    ) -> None:
        config = plausibility if plausibility is not None else PlausibilityConfig()
        if max_speed_mps is not None:
            config = replace(config, max_speed_mps=max_speed_mps)
        if max_climb_mps is not None:
            config = replace(config, max_climb_mps=max_climb_mps)
        self.origin = origin
        self.own_icao = own_icao
        self.pair_window_s = pair_window_s
        self.local_window_s = local_window_s
        self.state_timeout_s = state_timeout_s
        self.max_aircraft = max_aircraft
        self.plausibility = TrafficPlausibility(config)
        self.stats = ReceptionStats()
        self._aircraft: dict[int, _Aircraft] = {}
        self._next_sweep_s = -math.inf

    @property
    def max_speed_mps(self) -> float:
        return self.plausibility.config.max_speed_mps

    @property
    def max_climb_mps(self) -> float:
        return self.plausibility.config.max_climb_mps

    def set_own_ship(self, own: OwnShip) -> None:
        """Where the receiving aircraft is now, and its protected zone."""
        self.plausibility.set_own_ship(own)

    def callsign(self, icao: int) -> str | None:
        aircraft = self._aircraft.get(icao)
        return aircraft.callsign if aircraft else None

    def emitter(self, icao: int) -> tuple[int, int] | None:
        """The (typecode, category) last heard in an identification of ``icao``, if any."""
        aircraft = self._aircraft.get(icao)
        return aircraft.emitter if aircraft else None

    def forget(self, icao: int) -> None:
        """Drop all state about an aircraft (its track timed out); a suspicion stays."""
        self._aircraft.pop(icao, None)
        self.plausibility.forget(icao)

    def receive(self, frame: bytes, t_s: float, time_resolution_s: float = 0.0) -> Report | None:
        """Decode one frame heard at simulated time t_s; None if it gives no report.

        `time_resolution_s`: how coarse its source's times are, as it declared
        (FrameMeta; 0: exact). Above the plausibility config's own, the checks of
        the frame's address use it (`TrafficPlausibility.declare_time_resolution`).
        """
        self.stats.received += 1
        try:
            report, reason = self._receive(frame, t_s, time_resolution_s)
        except Exception:  # a bad frame must never stop the agent
            log.debug("decoder raised on %r", frame, exc_info=True)
            report, reason = None, "decode_error"
        if reason == "pending":
            self.stats.pending += 1
        elif reason:
            self.stats.rejected[reason] += 1
            if log.isEnabledFor(logging.DEBUG):
                log.debug("rejected %s: %s", bytes(frame).hex().upper(), reason)
        return report

    def _receive(
        self, frame: bytes, t_s: float, time_resolution_s: float
    ) -> tuple[Report | None, str]:
        if not isinstance(frame, _BYTES) or len(frame) != 14:
            return None, "length"
        if frame[0] >> 3 != 17:
            return None, "df"
        if crc24(frame[:11]) != int.from_bytes(frame[11:], "big"):
            return None, "crc"
        if not math.isfinite(t_s):
            return None, "out_of_order"
        icao = int.from_bytes(frame[1:4], "big")
        if icao == self.own_icao:
            return None, "own_address"
        if t_s >= self._next_sweep_s or len(self._aircraft) >= self.max_aircraft:
            self._sweep(t_s)
        aircraft = self._aircraft.get(icao)
        if aircraft is None:
            aircraft = self._aircraft[icao] = _Aircraft()
            self.plausibility.forget(icao)  # evicted earlier: start afresh
        if t_s < aircraft.last_t_s:
            return None, "out_of_order"
        aircraft.heard_t_s = t_s
        self.plausibility.heard(icao, t_s)
        if time_resolution_s:
            self.plausibility.declare_time_resolution(icao, time_resolution_s)
        payload = int.from_bytes(frame[4:11], "big")
        typecode = payload >> 51
        if 1 <= typecode <= 4:
            msg = decode_bds08(payload)
            callsign = str(msg["callsign"]).strip("_ ")
            aircraft.callsign = callsign
            emitter = (typecode, int(msg["category"]))
            aircraft.emitter = emitter
            aircraft.last_t_s = t_s
            self.stats.decoded["identification"] += 1
            return IdentificationReport(icao, t_s, callsign, emitter), ""
        if 9 <= typecode <= 18 or 20 <= typecode <= 22:  # 20-22: GNSS height, else the same
            return self._position(icao, aircraft, decode_bds05(payload, tc=typecode), t_s)
        if typecode == 19:
            return self._velocity(icao, aircraft, payload, t_s)
        if 5 <= typecode <= 8:
            return None, "surface_position"
        return None, "typecode"

    def _sweep(self, t_s: float) -> None:
        """Forget aircraft not heard for state_timeout_s; keep at most max_aircraft."""
        self._next_sweep_s = t_s + 10.0
        old = [i for i, a in self._aircraft.items() if t_s - a.heard_t_s > self.state_timeout_s]
        excess = len(self._aircraft) - len(old) - (self.max_aircraft * 3) // 4
        if excess > 0:
            by_age = sorted(
                (i for i, a in self._aircraft.items() if t_s - a.heard_t_s <= self.state_timeout_s),
                key=lambda i: self._aircraft[i].heard_t_s,
            )
            old += by_age[:excess]
        for icao in old:
            self.forget(icao)
        self.plausibility.prune(t_s, 4 * self.max_aircraft)

    def _velocity(
        self, icao: int, aircraft: _Aircraft, payload: int, t_s: float
    ) -> tuple[Report | None, str]:
        msg = decode_bds09(payload)
        components = velocity_components_kt(payload) if msg["subtype"] in (1, 2) else None
        if components is None:
            return None, "velocity_subtype"
        east_kt, north_kt = components
        vrate = msg["vertical_rate"]
        vz_mps = float(vrate) * FPM_TO_MPS if vrate is not None else 0.0
        v = Velocity(t_s, east_kt * KT_TO_MPS, north_kt * KT_TO_MPS, vz_mps)
        rejected = self.plausibility.velocity(icao, v)
        if rejected is not None:
            return None, rejected.value
        aircraft.last_t_s = t_s
        self.stats.decoded["velocity"] += 1
        return VelocityReport(icao, t_s, v.vx_mps, v.vy_mps, v.vz_mps), ""

    def _position(
        self, icao: int, aircraft: _Aircraft, msg: dict[str, Any], t_s: float
    ) -> tuple[Report | None, str]:
        altitude_ft = msg.get("altitude")
        if altitude_ft is None:
            return None, "no_altitude"
        cpr = _CprFrame(t_s, int(msg["cpr_lat"]), int(msg["cpr_lon"]), float(altitude_ft) * FT_TO_M)
        odd = msg["cpr_format"] == 1
        if odd:
            aircraft.odd = cpr
        else:
            aircraft.even = cpr

        ref = self.plausibility.reference(icao, t_s, self.local_window_s)
        latlon: tuple[float, float] | None
        if ref is not None:
            latlon = airborne_position_with_ref(
                int(odd), cpr.lat_cpr, cpr.lon_cpr, ref.lat_deg, ref.lon_deg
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
        if latlon is None or not (math.isfinite(latlon[0]) and math.isfinite(latlon[1])):
            return None, "cpr_zone"
        lat_deg, lon_deg = latlon
        if not -90.0 <= lat_deg <= 90.0:
            return None, "cpr_zone"
        x_m, y_m = geodetic_to_plane(lat_deg, lon_deg, self.origin)
        if not (math.isfinite(x_m) and math.isfinite(y_m)):
            return None, "cpr_zone"
        rejected = self.plausibility.position(icao, Fix(t_s, x_m, y_m, cpr.alt_m, lat_deg, lon_deg))
        if rejected is not None:
            return None, rejected.value
        aircraft.last_t_s = t_s
        self.stats.decoded["position"] += 1
        return PositionReport(icao, t_s, x_m, y_m, cpr.alt_m, lat_deg, lon_deg, decoded_by), ""
