"""Scenario files: the YAML format, its validation, and the frozen dataclasses.

A scenario file is one YAML mapping. Every key is checked: an unknown key is an
error at every level (a typo never passes silently), and so is a duplicate key
in one mapping. A bad file raises :class:`ScenarioError` (a ``ValueError``)
whose message is one line naming the file, the field path and what is allowed::

    scenarios/x.yaml: uavs[2].speed_mps: -5 must be a finite number > 0
    x.yaml: separation.horizontal_mm: unknown key; allowed: horizontal_m, vertical_m

The dataclasses below are the single source of the format: their fields'
types and metadata (``broadcaster.config.setting``) drive the one strict
reader and the one writer (``scenario_to_dict``), and ``uavsim validate
--fields`` lists them. In summary (defaults in brackets; SI units, the unit is
in every name)::

    name: str [A-Za-z0-9_-]+                          (required)
    description: str                                  [""]
    seed: int >= 0                                    [0]  (--seed overrides it)
    duration_s: number > 0                            (required)
    step_s: number, 0 < step_s <= 1                   [0.1]
    clock: lockstep | realtime                        [lockstep]
    time_scale: number > 0 (realtime only)            [1.0]
    on_arrival: land | loiter (what a UAV does at its goal) [land]
    origin:      {lat_deg [52.0], lon_deg [4.0], alt_m [0.0]}
    separation:  {horizontal_m [10000], vertical_m [304.8]}
    detection:   {lookahead_s [300]}
    resolution:  {dv_max_mps [28], dheading_max_deg [45], k1 [0.4], k2 [0.6],
                  cost: paper | normalised [paper], margin >= 1 [1.1],
                  priority: non-empty list of distinct names from
                            speed, heading, compound [speed, heading, compound],
                  hold_s >= 0 (minimum time a resolution is held) [10],
                  method: none | paper | mvp | orca | cooperative [paper],
                  mvp_mode: speed | heading | combined [combined] (mvp only),
                  orca_tau_s > 0 or null [null: lookahead_s] (orca only)}
                  (the resolution method every UAV flies unless its own
                  ``method`` says otherwise: paper, Tong et al. 2023; mvp,
                  BlueSky's Modified Voltage Potential; orca, reciprocal
                  velocity obstacles; cooperative, the paper's method on
                  reciprocal cones; none, no avoidance)
    adsb:        {loss in [0, 1] [0], latency_s [0], latency_jitter_s [0],
                  position_noise_m [0],
                  surveillance_range_m > 0 or null [null: unlimited],
                  channel: {model: ideal | loss | 1090 [loss],
                            the 1090 model's (docs/channel-1090.md):
                            uav_tx_class, intruder_tx_class: A0 | A1 | A2 | A3 | uas
                              [uas, A1] (DO-260B classes; uas: uas_tx_power_w [1] W),
                            tx_antenna_gain_dbi [0], rx_antenna_gain_dbi [0],
                            rx_class: A0 | A1 | A2 | A3 [A1] (its minimum trigger level),
                            capture_db >= 0 or null (off) [6],
                            fruit_mode_ac_per_s, fruit_mode_s_short_per_s,
                            fruit_mode_s_long_per_s >= 0 [0], powers uniform in
                            [fruit_power_min_dbm, fruit_power_max_dbm] [-90, -50],
                            background: list of virtual emitters [[]]
                              {count >= 0, radius_m > 0, tx_class [uas],
                               alt_min_m [0], alt_max_m [150], rate_per_s [6.2]}}}
    tracker:     {filter: ukf-batched | ukf | ekf | kf [ukf-batched],
                  track_timeout_s [10]}
                  (ukf-batched: the paper's UKF for all tracks in one numpy step,
                  bit-identical to filterpy's; ukf: filterpy itself, the reference)
    performance: {turn_rate_max_dps [3.0], accel_mps2 [2.0]}
    uavs: (required, non-empty list of)
      {id, icao?, callsign?, start_m: [x, y], alt_m, heading_deg, speed_mps, goal_m: [x, y],
       method: one of resolution.method's names or null [null: resolution.method],
       on_arrival: land | loiter or null [null: the scenario's on_arrival],
       depart_s: number >= 0, < duration_s (when it enters the air) [0],
       clock_offset_s: number in [-5, 5] [0]}
      (a per-UAV method makes a mixed fleet; clock_offset_s, a fault for tests: see below)
    intruders: (optional list of)
      {id, icao?, callsign?, start_m, alt_m, heading_deg, speed_mps,
       turn_rate_dps [0], waypoints_m [[]], speed_changes [[]] of {t_s, speed_mps}}

Frame and angles: x east, y north, metres from the origin; ``alt_m`` of an
aircraft is its height above the WGS-84 ellipsoid (see ``broadcaster.geo``),
limited to what ADS-B can encode (-1,000 ft to 50,175 ft). Headings are
clockwise from true north in [0, 360) (the ADS-B convention); a positive
``turn_rate_dps`` is a right turn. The paper measures angles from the x axis;
the library files convert once, in their headers.

At its goal a UAV lands or loiters (``on_arrival``; a UAV's own overrides the
scenario's): ``land`` leaves the airspace (it stops transmitting, has no truth
from then on and is out of the scoring); ``loiter`` flies a hold around the goal
at cruise speed and goes on broadcasting and avoiding. Either way it is done for
the end of the run.

A UAV with ``depart_s`` > 0 enters the air at the first step with t >= ``depart_s``
(``t_k = k * step_s``), at ``start_m``, ``alt_m``, ``heading_deg`` and
``speed_mps``, as a UAV with the default 0 does at t = 0. Before that it is not
on the air, the mirror of ``land``: it transmits nothing, hears nothing, has no
truth and is out of the scoring.

``clock_offset_s`` skews one UAV's companion clock: with ``clock: realtime`` its
process runs this many simulated seconds ahead of the true (GNSS) time, behind if
negative (wall seconds at ``time_scale`` 1; ``offset / time_scale`` wall seconds
otherwise): it starts, ticks and stamps the frames it hears by its own clock, as a
companion computer with a bad GNSS time would. Lockstep has no wall clock and ignores
it. The results of a skewed run show it in ``processes.json``: the delivery latency of
the frames a skewed sender puts on the air shifts by about minus its offset.

The ``performance`` defaults (3 deg/s, i.e. a standard-rate turn, and 2 m/s^2)
suit a fixed-wing UAV; a multirotor would have a much larger turn rate.

Intruders are scripted (``traffic_gen.script``) and never avoid anyone. With
``waypoints_m`` they steer to each waypoint in turn, at most at
``turn_rate_dps`` (>= 0 there; 0 means 3 deg/s), and fly straight on after the
last; without waypoints they turn at the constant ``turn_rate_dps`` (0:
straight). ``speed_changes`` set a new speed at the given times.

Derived fields (deterministic, documented here once):

- ``icao``: when absent, the first 3 bytes of ``sha256(id)`` as 6 upper-case
  hex digits; 000000 and FFFFFF (not valid addresses) are skipped by hashing
  ``id + "#1"``, ``id + "#2"``, ... instead. The address depends only on the
  id, so ``uav1`` is the same aircraft in every scenario. Duplicate addresses
  among all aircraft (given or derived) are an error naming both ids.
- ``callsign``: when absent, the id upper-cased with every character outside
  A-Z0-9 removed, truncated to 8; if that leaves nothing, ``"UAV"`` followed by
  the derived address as a decimal number modulo 100000 (five digits).
  A given callsign must be 1-8 characters of the ADS-B identification alphabet
  that this simulator uses (A-Z, 0-9, space), upper case.
"""

from __future__ import annotations

import hashlib
import math
import re
import sys
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, ClassVar

import yaml

from broadcaster.config import (
    ConfigError,
    FieldError,
    field_docs,
    from_data,
    must,
    setting,
    show,
    to_data,
)
from uav_agent.resolution import MvpMode, ResolutionMethod

__all__ = [
    "ADS_B_ALT_MAX_M",
    "ADS_B_ALT_MIN_M",
    "LIBRARY_DIR",
    "AdsbConfig",
    "BackgroundGroup",
    "ChannelConfig",
    "Detection",
    "IntruderSpec",
    "Origin",
    "Performance",
    "ResolutionConfig",
    "Scenario",
    "ScenarioError",
    "Separation",
    "SpeedChange",
    "TrackerConfig",
    "UavSpec",
    "derive_callsign",
    "derive_icao",
    "find_scenario",
    "library_scenarios",
    "load_scenario",
    "parse_scenario",
    "scenario_field_docs",
    "scenario_from_dict",
    "scenario_to_dict",
    "validate_main",
]

LIBRARY_DIR = Path(__file__).resolve().parent
"""The scenario library: the ``*.yaml`` files next to this module."""

# Altitude field of DF17 airborne position with Q = 1: -1,000 ft .. 50,175 ft.
ADS_B_ALT_MIN_M = -1000 * 0.3048
ADS_B_ALT_MAX_M = 50175 * 0.3048
# Positions further than this from the origin are a units mistake, not a scenario.
_POSITION_LIMIT_M = 1.0e6

STRATEGIES = ("speed", "heading", "compound")
CLOCKS = ("lockstep", "realtime")
# A UAV's companion clock may be off GNSS time by at most this (s; UavSpec.clock_offset_s).
CLOCK_OFFSET_MAX_S = 5.0
COSTS = ("paper", "normalised")
FILTERS = ("ukf-batched", "ukf", "ekf", "kf")
METHODS: tuple[str, ...] = tuple(m.value for m in ResolutionMethod)
MVP_MODES: tuple[str, ...] = tuple(m.value for m in MvpMode)
ARRIVAL_ACTIONS = ("land", "loiter")
CHANNEL_MODELS = ("ideal", "loss", "1090")
TX_CLASSES = ("A0", "A1", "A2", "A3", "uas")
RX_CLASSES = ("A0", "A1", "A2", "A3")

_NAME_RE = re.compile(r"[A-Za-z0-9_-]+")
_ICAO_RE = re.compile(r"[0-9A-Fa-f]{6}")
_CALLSIGN_RE = re.compile(r"[A-Z0-9 ]{1,8}")


class ScenarioError(ConfigError):
    """A scenario file or mapping is invalid. The message is one line:
    ``<source>: <field path>: <what is wrong and what is allowed>``."""


# --------------------------------------------------------------------------- field checks
# Checks for the fields whose rule is more than a type and a range; each takes
# the value as written and returns it read, or raises config.FieldError.


def _name(value: Any) -> str:
    if not isinstance(value, str) or not _NAME_RE.fullmatch(value):
        raise must(value, "a non-empty string of A-Z a-z 0-9 _ -")
    return value


def _priority(value: Any) -> tuple[str, ...]:
    allowed = f"a non-empty list of distinct names from {', '.join(STRATEGIES)}"
    if not isinstance(value, list) or not value:
        raise must(value, allowed)
    for i, item in enumerate(value):
        if not isinstance(item, str) or item not in STRATEGIES:
            raise FieldError(f"{show(item)} must be one of {', '.join(STRATEGIES)}", at=f"[{i}]")
        if item in value[:i]:
            raise FieldError(f"{show(item)} is listed twice; {allowed}", at=f"[{i}]")
    return tuple(value)


def _icao(value: Any) -> str:
    if isinstance(value, int) and not isinstance(value, bool):
        raise FieldError(
            f"{show(value)} was read as a number; an ICAO address must be a quoted "
            "string of 6 hex digits, e.g. '4CA123'"
        )
    if not isinstance(value, str) or not _ICAO_RE.fullmatch(value):
        raise must(value, "6 hex digits, e.g. '4CA123'")
    icao = value.upper()
    if icao in ("000000", "FFFFFF"):
        raise must(value, "a valid address (not 000000 or FFFFFF)")
    return icao


def _callsign(value: Any) -> str:
    allowed = "1-8 characters of the ADS-B alphabet (upper-case A-Z, 0-9, space)"
    if not isinstance(value, str) or not _CALLSIGN_RE.fullmatch(value) or not value.strip():
        raise must(value, allowed)
    return value.rstrip()


_POINT_ALLOWED = (
    f"a pair [x, y] of finite numbers (metres) within +-{_POSITION_LIMIT_M:g} of the origin"
)


def _point(value: Any) -> tuple[float, float]:
    lim = _POSITION_LIMIT_M
    if (
        not isinstance(value, list | tuple)
        or len(value) != 2
        or not all(
            isinstance(v, int | float)
            and not isinstance(v, bool)
            and math.isfinite(v)
            and abs(v) <= lim
            for v in value
        )
    ):
        raise must(value, _POINT_ALLOWED)
    return (float(value[0]), float(value[1]))


def _waypoints(value: Any) -> tuple[tuple[float, float], ...]:
    if not isinstance(value, list):
        raise must(value, "a list")
    out = []
    for i, p in enumerate(value):
        try:
            out.append(_point(p))
        except FieldError as exc:
            raise FieldError(exc.message, at=f"[{i}]") from None
    return tuple(out)


def _integer_seed(path: str, value: Any, source: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ScenarioError(f"{source}: {path}: {show(value)} must be an integer >= 0")
    return int(value)


# --------------------------------------------------------------------------- dataclasses
# The single source of the format: the fields' types and metadata drive the
# reader (broadcaster.config.from_data) and the writer (scenario_to_dict).


@dataclass(frozen=True)
class Origin:
    """Origin of the local ENU frame: geodetic latitude, longitude, ellipsoidal height."""

    lat_deg: float = setting(default=52.0, ge=-90.0, le=90.0, unit="deg")
    lon_deg: float = setting(default=4.0, ge=-180.0, le=180.0, unit="deg")
    alt_m: float = setting(default=0.0, ge=-1.0e4, le=1.0e5, unit="m")


@dataclass(frozen=True)
class Separation:
    """Protected zone: a cylinder of radius ``horizontal_m`` and half-height ``vertical_m``."""

    horizontal_m: float = setting(default=10000.0, gt=0.0, unit="m")
    vertical_m: float = setting(default=304.8, gt=0.0, unit="m")


@dataclass(frozen=True)
class Detection:
    """Conflict detection: conflicts whose loss of separation starts later are ignored."""

    lookahead_s: float = setting(default=300.0, gt=0.0, unit="s")


@dataclass(frozen=True)
class ResolutionConfig:
    """Resolution limits and the priority rule (paper section 3.2 and 4)."""

    dv_max_mps: float = setting(default=28.0, ge=0.0, unit="m/s")
    dheading_max_deg: float = setting(default=45.0, ge=0.0, le=180.0, unit="deg")
    k1: float = setting(default=0.4, ge=0.0)
    k2: float = setting(default=0.6, ge=0.0)
    cost: str = setting(default="paper", choices=COSTS)
    margin: float = setting(default=1.1, ge=1.0)
    priority: tuple[str, ...] = setting(
        default=STRATEGIES,
        check=_priority,
        allowed=f"non-empty list of distinct names from {', '.join(STRATEGIES)}",
    )
    hold_s: float = setting(default=10.0, ge=0.0, unit="s", doc="minimum time a resolution is held")
    method: str = setting(
        default="paper", choices=METHODS, doc="every UAV's method unless it names its own"
    )
    mvp_mode: str = setting(
        default="combined", choices=MVP_MODES, doc="the part of MVP's velocity change flown"
    )
    orca_tau_s: float | None = setting(
        default=None, gt=0.0, unit="s", doc="ORCA's time horizon; null: lookahead_s"
    )

    @property
    def dheading_max_rad(self) -> float:
        return math.radians(self.dheading_max_deg)


def _channel_model(value: Any) -> str:
    # YAML reads an unquoted 1090 as a number
    if value == 1090 and not isinstance(value, bool):
        return "1090"
    if isinstance(value, str) and value in CHANNEL_MODELS:
        return value
    raise must(value, f"one of {', '.join(CHANNEL_MODELS)}")


@dataclass(frozen=True)
class BackgroundGroup:
    """Virtual ADS-B emitters around every receiver (1090 model only): `count` of them
    uniform in area within `radius_m`, heights in [alt_min_m, alt_max_m], each sending
    `rate_per_s` extended squitters (6.2: the full DO-260B mix) at its class's power."""

    count: int = setting(ge=0)
    radius_m: float = setting(gt=0.0, unit="m")
    tx_class: str = setting(default="uas", choices=TX_CLASSES)
    alt_min_m: float = setting(default=0.0, ge=-1.0e4, le=1.0e5, unit="m")
    alt_max_m: float = setting(default=150.0, ge=-1.0e4, le=1.0e5, unit="m")
    rate_per_s: float = setting(default=6.2, ge=0.0, unit="1/s")

    def config_finish(self) -> BackgroundGroup:
        if self.alt_max_m < self.alt_min_m:
            raise FieldError(
                f"{show(self.alt_max_m)} must be >= alt_min_m ({show(self.alt_min_m)})",
                at="alt_max_m",
            )
        return self


@dataclass(frozen=True)
class ChannelConfig:
    """Which channel model the UAVs' receivers apply, and the 1090 model's parameters.

    ideal: every frame arrives when sent (loss, latency and noise must be 0); loss: the
    seeded independent loss, latency and noise of the adsb section (the default); 1090:
    the 1090 MHz channel as physics on top of those (broadcaster.channel.rf1090:
    free-space link budget with DO-260B transmitter and receiver classes, overlap of
    every simulated frame with capture, fruit, virtual background emitters).
    The other fields apply to the 1090 model only.
    """

    model: str = setting(default="loss", check=_channel_model, allowed="ideal | loss | 1090")
    uav_tx_class: str = setting(default="uas", choices=TX_CLASSES, doc="the UAVs' transmitters")
    intruder_tx_class: str = setting(default="A1", choices=TX_CLASSES)
    uas_tx_power_w: float = setting(default=1.0, gt=0.0, le=1000.0, unit="W")
    tx_antenna_gain_dbi: float = setting(default=0.0, ge=-30.0, le=30.0, unit="dBi")
    rx_class: str = setting(default="A1", choices=RX_CLASSES, doc="the UAVs' receivers (MTL)")
    rx_antenna_gain_dbi: float = setting(default=0.0, ge=-30.0, le=30.0, unit="dBi")
    capture_db: float | None = setting(default=6.0, ge=0.0, le=60.0, unit="dB", doc="null: off")
    fruit_mode_ac_per_s: float = setting(default=0.0, ge=0.0, unit="1/s")
    fruit_mode_s_short_per_s: float = setting(default=0.0, ge=0.0, unit="1/s")
    fruit_mode_s_long_per_s: float = setting(default=0.0, ge=0.0, unit="1/s")
    fruit_power_min_dbm: float = setting(default=-90.0, ge=-200.0, le=100.0, unit="dBm")
    fruit_power_max_dbm: float = setting(default=-50.0, ge=-200.0, le=100.0, unit="dBm")
    background: tuple[BackgroundGroup, ...] = ()

    def config_finish(self) -> ChannelConfig:
        if self.fruit_power_max_dbm < self.fruit_power_min_dbm:
            raise FieldError(
                f"{show(self.fruit_power_max_dbm)} must be >= fruit_power_min_dbm "
                f"({show(self.fruit_power_min_dbm)})",
                at="fruit_power_max_dbm",
            )
        return self


_DEFAULT_CHANNELCONFIG = ChannelConfig()


@dataclass(frozen=True)
class AdsbConfig:
    """Channel model: per-message loss probability, latency, jitter, position noise (1 sigma).

    surveillance_range_m: how far a UAV's receiver hears; None (the default) is
    unlimited, the paper's perfect surveillance. A finite range is applied per
    5 km tile of the key space (broadcaster.tiles), so a UAV receives only the
    frames of senders in a tile within range: its cost grows with the traffic
    around it, not with the fleet.
    """

    loss: float = setting(default=0.0, ge=0.0, le=1.0)
    latency_s: float = setting(default=0.0, ge=0.0, unit="s")
    latency_jitter_s: float = setting(default=0.0, ge=0.0, unit="s")
    position_noise_m: float = setting(default=0.0, ge=0.0, unit="m")
    surveillance_range_m: float | None = setting(
        default=None, gt=0.0, unit="m", doc="null: unlimited"
    )
    channel: ChannelConfig = setting(default=_DEFAULT_CHANNELCONFIG)  # noqa: RUF009 (frozen)

    def config_finish(self) -> AdsbConfig:
        if self.channel.model == "ideal":
            for name in ("loss", "latency_s", "latency_jitter_s", "position_noise_m"):
                if getattr(self, name) != 0.0:
                    raise FieldError(
                        f"{show(getattr(self, name))} must be 0 with channel.model ideal "
                        "(every frame arrives when sent)",
                        at=name,
                    )
        return self


@dataclass(frozen=True)
class TrackerConfig:
    """Which tracking filter the UAVs run and when a silent track is dropped."""

    filter: str = setting(default="ukf-batched", choices=FILTERS)
    track_timeout_s: float = setting(default=10.0, gt=0.0, unit="s")


@dataclass(frozen=True)
class Performance:
    """Point-mass UAV limits; the defaults suit a fixed-wing UAV."""

    turn_rate_max_dps: float = setting(default=3.0, gt=0.0, unit="deg/s")
    accel_mps2: float = setting(default=2.0, gt=0.0, unit="m/s^2")

    @property
    def turn_rate_max_radps(self) -> float:
        return math.radians(self.turn_rate_max_dps)


def _velocity(heading_deg: float, speed_mps: float) -> tuple[float, float]:
    h = math.radians(heading_deg)
    return (speed_mps * math.sin(h), speed_mps * math.cos(h))


_ICAO_DOC = "6 hex digits (derived from id when absent)"
_CALLSIGN_DOC = "1-8 of A-Z 0-9 space (derived from id when absent)"


@dataclass(frozen=True)
class UavSpec:
    """A cooperative UAV: flies from ``start_m`` to ``goal_m`` and avoids."""

    id: str = setting(check=_name, allowed="str [A-Za-z0-9_-]+")
    icao: str = setting(check=_icao, absent="", allowed=_ICAO_DOC)
    callsign: str = setting(check=_callsign, absent="", allowed=_CALLSIGN_DOC)
    start_m: tuple[float, float] = setting(check=_point, allowed="[x, y]", unit="m")
    alt_m: float = setting(ge=ADS_B_ALT_MIN_M, le=ADS_B_ALT_MAX_M, unit="m")
    heading_deg: float = setting(ge=0.0, lt=360.0, unit="deg")
    speed_mps: float = setting(gt=0.0, unit="m/s")
    goal_m: tuple[float, float] = setting(check=_point, allowed="[x, y]", unit="m")
    method: str | None = setting(default=None, choices=METHODS, doc="null: resolution.method")
    on_arrival: str | None = setting(
        default=None, choices=ARRIVAL_ACTIONS, doc="null: the scenario's on_arrival"
    )
    depart_s: float = setting(
        default=0.0,
        ge=0.0,
        unit="s",
        doc="when it enters the air (< duration_s); not on the air before",
    )
    clock_offset_s: float = setting(
        default=0.0,
        ge=-CLOCK_OFFSET_MAX_S,
        le=CLOCK_OFFSET_MAX_S,
        unit="s",
        doc="realtime: its companion clock is this far ahead of GNSS time (a fault)",
    )

    kind: ClassVar[str] = "uav"

    def config_finish(self) -> UavSpec:
        """Derive an absent icao/callsign; the goal must differ from the start."""
        if math.dist(self.goal_m, self.start_m) < 1e-6:
            raise FieldError(f"{show(list(self.goal_m))} must differ from start_m", at="goal_m")
        return replace(
            self,
            icao=self.icao or derive_icao(self.id),
            callsign=self.callsign or derive_callsign(self.id),
        )

    @property
    def icao_int(self) -> int:
        return int(self.icao, 16)

    @property
    def heading_rad(self) -> float:
        return math.radians(self.heading_deg)

    @property
    def velocity_mps(self) -> tuple[float, float]:
        """Initial (vx east, vy north), m/s."""
        return _velocity(self.heading_deg, self.speed_mps)

    def method_in(self, resolution: ResolutionConfig) -> str:
        """The resolution method this UAV flies: its own, else the scenario's."""
        return self.method if self.method is not None else resolution.method


@dataclass(frozen=True)
class SpeedChange:
    """A scripted intruder's new speed from ``t_s`` on."""

    t_s: float = setting(ge=0.0, unit="s")
    speed_mps: float = setting(gt=0.0, unit="m/s")


@dataclass(frozen=True)
class IntruderSpec:
    """A scripted intruder: flies its script, broadcasts ADS-B, never avoids."""

    id: str = setting(check=_name, allowed="str [A-Za-z0-9_-]+")
    icao: str = setting(check=_icao, absent="", allowed=_ICAO_DOC)
    callsign: str = setting(check=_callsign, absent="", allowed=_CALLSIGN_DOC)
    start_m: tuple[float, float] = setting(check=_point, allowed="[x, y]", unit="m")
    alt_m: float = setting(ge=ADS_B_ALT_MIN_M, le=ADS_B_ALT_MAX_M, unit="m")
    heading_deg: float = setting(ge=0.0, lt=360.0, unit="deg")
    speed_mps: float = setting(gt=0.0, unit="m/s")
    turn_rate_dps: float = setting(default=0.0, ge=-30.0, le=30.0, unit="deg/s")
    waypoints_m: tuple[tuple[float, float], ...] = setting(
        default=(), check=_waypoints, allowed="list of [x, y]", unit="m"
    )
    speed_changes: tuple[SpeedChange, ...] = ()

    kind: ClassVar[str] = "intruder"

    def config_finish(self) -> IntruderSpec:
        """Derive an absent icao/callsign; check the script's cross-field rules."""
        if self.waypoints_m and self.turn_rate_dps < 0.0:
            raise FieldError(
                f"{show(self.turn_rate_dps)} must be >= 0 when waypoints_m is given "
                "(it is then the turn-rate limit for steering to the waypoints)",
                at="turn_rate_dps",
            )
        previous = self.start_m
        for i, p in enumerate(self.waypoints_m):
            if math.dist(p, previous) < 1e-6:
                what = "start_m" if i == 0 else f"waypoints_m[{i - 1}]"
                raise FieldError(f"{show(list(p))} must differ from {what}", at=f"waypoints_m[{i}]")
            previous = p
        for i in range(1, len(self.speed_changes)):
            change, before = self.speed_changes[i], self.speed_changes[i - 1]
            if change.t_s <= before.t_s:
                raise FieldError(
                    f"{show(change.t_s)} must be later than the previous change "
                    f"({show(before.t_s)}); list speed changes in time order",
                    at=f"speed_changes[{i}].t_s",
                )
        return replace(
            self,
            icao=self.icao or derive_icao(self.id),
            callsign=self.callsign or derive_callsign(self.id),
        )

    @property
    def icao_int(self) -> int:
        return int(self.icao, 16)

    @property
    def heading_rad(self) -> float:
        return math.radians(self.heading_deg)

    @property
    def turn_rate_radps(self) -> float:
        return math.radians(self.turn_rate_dps)

    @property
    def velocity_mps(self) -> tuple[float, float]:
        """Initial (vx east, vy north), m/s."""
        return _velocity(self.heading_deg, self.speed_mps)


_DEFAULT_ORIGIN = Origin()
_DEFAULT_SEPARATION = Separation()
_DEFAULT_DETECTION = Detection()
_DEFAULT_RESOLUTIONCONFIG = ResolutionConfig()
_DEFAULT_ADSBCONFIG = AdsbConfig()
_DEFAULT_TRACKERCONFIG = TrackerConfig()
_DEFAULT_PERFORMANCE = Performance()


@dataclass(frozen=True)
class Scenario:
    """A whole scenario file, validated, with every derived field explicit."""

    name: str = setting(check=_name, allowed="str [A-Za-z0-9_-]+")
    description: str = setting(absent="")
    seed: int = setting(ge=0, absent=0, doc="--seed overrides it")
    duration_s: float = setting(gt=0.0, unit="s")
    step_s: float = setting(gt=0.0, le=1.0, absent=0.1, unit="s")
    clock: str = setting(choices=CLOCKS, absent="lockstep")
    time_scale: float = setting(gt=0.0, absent=1.0, doc="realtime only")
    on_arrival: str = setting(
        choices=ARRIVAL_ACTIONS, absent="land", doc="what a UAV does at its goal"
    )
    origin: Origin = setting(absent=_DEFAULT_ORIGIN)  # noqa: RUF009 (frozen)
    separation: Separation = setting(absent=_DEFAULT_SEPARATION)  # noqa: RUF009 (frozen)
    detection: Detection = setting(absent=_DEFAULT_DETECTION)  # noqa: RUF009 (frozen)
    resolution: ResolutionConfig = setting(absent=_DEFAULT_RESOLUTIONCONFIG)  # noqa: RUF009 (frozen)
    adsb: AdsbConfig = setting(absent=_DEFAULT_ADSBCONFIG)  # noqa: RUF009 (frozen)
    tracker: TrackerConfig = setting(absent=_DEFAULT_TRACKERCONFIG)  # noqa: RUF009 (frozen)
    performance: Performance = setting(absent=_DEFAULT_PERFORMANCE)  # noqa: RUF009 (frozen)
    uavs: tuple[UavSpec, ...] = setting(doc="non-empty")
    intruders: tuple[IntruderSpec, ...] = ()
    source: str = setting(default="<memory>", compare=False, data=False)

    def config_finish(self) -> Scenario:
        """Rules across fields: step within duration, at least one UAV, every
        departure before the end, ids and ICAO addresses unique among all aircraft."""
        if self.step_s > self.duration_s:
            raise FieldError(
                f"{show(self.step_s)} must be <= duration_s ({show(self.duration_s)})",
                at="step_s",
            )
        if not self.uavs:
            raise FieldError("[] must be a non-empty list of UAVs", at="uavs")
        for i, u in enumerate(self.uavs):
            if u.depart_s >= self.duration_s:
                raise FieldError(
                    f"{show(u.depart_s)} must be < duration_s ({show(self.duration_s)}), "
                    "or the UAV never enters the air",
                    at=f"uavs[{i}].depart_s",
                )
        paths = [f"uavs[{i}]" for i in range(len(self.uavs))]
        paths += [f"intruders[{i}]" for i in range(len(self.intruders))]
        seen_id: dict[str, str] = {}
        seen_icao: dict[str, str] = {}
        for path, a in zip(paths, self.aircraft, strict=True):
            if a.id in seen_id:
                raise FieldError(
                    f"{show(a.id)} is already used by {seen_id[a.id]}", at=f"{path}.id"
                )
            seen_id[a.id] = path
            if a.icao in seen_icao:
                other = seen_icao[a.icao]
                raise FieldError(
                    f"{a.icao} (of {a.id!r}) is also the address of {other!r}; "
                    "ICAO addresses must be unique; give one of them an explicit icao",
                    at=f"{path}.icao",
                )
            seen_icao[a.icao] = a.id
        return self

    @property
    def aircraft(self) -> tuple[UavSpec | IntruderSpec, ...]:
        """All aircraft, UAVs first, in file order."""
        return (*self.uavs, *self.intruders)

    @property
    def aircraft_ids(self) -> tuple[str, ...]:
        return tuple(a.id for a in self.aircraft)

    @property
    def icao_by_id(self) -> dict[str, str]:
        return {a.id: a.icao for a in self.aircraft}

    @property
    def n_steps(self) -> int:
        """Number of simulation steps (the last one ends at or after ``duration_s``)."""
        return math.ceil(self.duration_s / self.step_s - 1e-9)

    def on_arrival_of(self, uav: UavSpec) -> str:
        """What ``uav`` does at its goal: its own ``on_arrival``, else the scenario's."""
        return uav.on_arrival or self.on_arrival

    def aircraft_by_id(self, aircraft_id: str) -> UavSpec | IntruderSpec:
        for a in self.aircraft:
            if a.id == aircraft_id:
                return a
        raise KeyError(aircraft_id)


# --------------------------------------------------------------------------- derivation


def derive_icao(aircraft_id: str) -> str:
    """Stable 24-bit address for an id: first 3 bytes of sha256, never 000000/FFFFFF."""
    n = 0
    while True:
        text = aircraft_id if n == 0 else f"{aircraft_id}#{n}"
        icao = hashlib.sha256(text.encode("utf-8")).hexdigest()[:6].upper()
        if icao not in ("000000", "FFFFFF"):
            return icao
        n += 1


def derive_callsign(aircraft_id: str) -> str:
    """Callsign from an id: upper-cased, only A-Z0-9 kept, at most 8 characters."""
    cs = re.sub(r"[^A-Z0-9]", "", aircraft_id.upper())[:8]
    if not cs:
        cs = f"UAV{int(derive_icao(aircraft_id), 16) % 100000:05d}"
    return cs


# --------------------------------------------------------------------------- validation


def parse_scenario(data: object, *, source: str) -> Scenario:
    """Validate plain data (as loaded from YAML or JSON) into a :class:`Scenario`.

    ``source`` names the origin of the data in error messages (usually a path).
    Raises :class:`ScenarioError` with a one-line message on any problem.
    """
    try:
        scenario = from_data(Scenario, data, source=source)
    except ConfigError as exc:
        raise ScenarioError(str(exc)) from None
    return replace(scenario, source=source)


def scenario_field_docs() -> list[str]:
    """One line per field of the scenario format (``uavsim validate --fields``)."""
    return field_docs(Scenario)


# --------------------------------------------------------------------------- YAML loading


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that rejects duplicate keys in a mapping (PyYAML keeps the last)."""


def _construct_mapping(loader: _StrictLoader, node: yaml.MappingNode) -> dict[Any, Any]:
    loader.flatten_mapping(node)
    out: dict[Any, Any] = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node)
        try:
            duplicate = key in out
        except TypeError:
            duplicate = False
        if duplicate:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark
            )
        out[key] = loader.construct_object(value_node)
    return out


_StrictLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
    _construct_mapping,  # type: ignore[arg-type]
)


def _yaml_error(source: str, exc: yaml.YAMLError) -> ScenarioError:
    mark = getattr(exc, "problem_mark", None)
    where = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark is not None else source
    problem = getattr(exc, "problem", None) or str(exc)
    context = getattr(exc, "context", None)
    context_mark = getattr(exc, "context_mark", None)
    if context and context_mark is not None and (mark is None or context_mark.line != mark.line):
        context = f"{context} (line {context_mark.line + 1})"
    text = f"{context}: {problem}" if context else str(problem)
    return ScenarioError(" ".join(f"{where}: YAML syntax error: {text}".split()))


def load_scenario(path: str | Path, *, seed: int | None = None) -> Scenario:
    """Read and validate a scenario file. ``seed`` (from ``--seed``) overrides the file's.

    Raises :class:`ScenarioError` (one line: file, field, what is allowed) for a
    missing or unreadable file, a YAML syntax error (with its line), or any
    invalid field.
    """
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(f"{source}: file not found") from None
    except IsADirectoryError:
        raise ScenarioError(f"{source}: is a directory, not a scenario file") from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{source}: not UTF-8 text ({exc.reason})") from None
    except OSError as exc:
        raise ScenarioError(f"{source}: cannot read: {exc.strerror}") from None
    try:
        data = yaml.load(text, Loader=_StrictLoader)  # a SafeLoader subclass
    except yaml.YAMLError as exc:
        raise _yaml_error(source, exc) from None
    if data is None:
        raise ScenarioError(f"{source}: empty file; the top level must be a mapping")
    if seed is not None:
        _integer_seed("--seed", seed, source)
    scenario = parse_scenario(data, source=source)
    if seed is not None:
        scenario = replace(scenario, seed=seed)
    return scenario


# --------------------------------------------------------------------------- plain data


def scenario_to_dict(s: Scenario, *, include_source: bool = True) -> dict[str, Any]:
    """Plain data (JSON-serialisable) with every field, derived ones made explicit.

    Without ``source`` the result is a valid scenario mapping again:
    ``scenario_from_dict(scenario_to_dict(s)) == s``.
    """
    d: dict[str, Any] = to_data(s)
    if include_source:
        d["source"] = s.source
    return d


def scenario_from_dict(data: Mapping[str, Any], *, source: str | None = None) -> Scenario:
    """Inverse of :func:`scenario_to_dict` (a ``source`` key in ``data`` is honoured)."""
    plain = dict(data)
    stored_source = plain.pop("source", None)
    name = source or (stored_source if isinstance(stored_source, str) else None) or "<dict>"
    return parse_scenario(plain, source=name)


# --------------------------------------------------------------------------- library / CLI


def library_scenarios() -> dict[str, Path]:
    """The shipped library: file stem -> path, sorted by name."""
    return {p.stem: p for p in sorted(LIBRARY_DIR.glob("*.yaml"))}


def find_scenario(name_or_path: str | Path) -> Path:
    """A path as given if it exists, else the library file of that name (``head_on``)."""
    p = Path(name_or_path)
    if p.exists() or p.suffix in (".yaml", ".yml") or len(p.parts) > 1:
        return p
    return library_scenarios().get(str(name_or_path), p)


def validate_main(path: str | Path) -> int:
    """``uavsim validate FILE``: print a one-line summary and return 0, or the
    one-line error on stderr and return 2."""
    try:
        s = load_scenario(find_scenario(path))
    except ScenarioError as exc:
        print(exc, file=sys.stderr)
        return 2
    print(
        f"OK: {s.name}: {len(s.uavs)} uavs, {len(s.intruders)} intruders, "
        f"{s.duration_s:g} s at step {s.step_s:g} s ({s.clock})"
    )
    return 0


if __name__ == "__main__":
    sys.exit(max((validate_main(a) for a in sys.argv[1:]), default=2))
