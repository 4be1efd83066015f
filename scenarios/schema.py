"""Scenario files: the YAML format, its validation, and the frozen dataclasses.

A scenario file is one YAML mapping. Every key is checked: an unknown key is an
error at every level (a typo never passes silently), and so is a duplicate key
in one mapping. A bad file raises :class:`ScenarioError` (a ``ValueError``)
whose message is one line naming the file, the field path and what is allowed::

    scenarios/x.yaml: uavs[2].speed_mps: -5 must be a finite number > 0
    x.yaml: separation.horizontal_mm: unknown key; allowed: horizontal_m, vertical_m

Format (defaults in brackets; SI units, the unit is in every name)::

    name: str [A-Za-z0-9_-]+                          (required)
    description: str                                  [""]
    seed: int >= 0                                    [0]  (--seed overrides it)
    duration_s: number > 0                            (required)
    step_s: number, 0 < step_s <= 1                   [0.1]
    clock: lockstep | realtime                        [lockstep]
    time_scale: number > 0 (realtime only)            [1.0]
    origin:      {lat_deg [52.0], lon_deg [4.0], alt_m [0.0]}
    separation:  {horizontal_m [10000], vertical_m [304.8]}
    detection:   {lookahead_s [300]}
    resolution:  {dv_max_mps [28], dheading_max_deg [45], k1 [0.4], k2 [0.6],
                  cost: paper | normalised [paper], margin >= 1 [1.1],
                  priority: non-empty list of distinct names from
                            speed, heading, compound [speed, heading, compound],
                  hold_s >= 0 (minimum time a resolution is held) [10]}
    adsb:        {loss in [0, 1] [0], latency_s [0], latency_jitter_s [0],
                  position_noise_m [0],
                  surveillance_range_m > 0 or null [null: unlimited]}
    tracker:     {filter: ukf-batched | ukf | ekf | kf [ukf-batched],
                  track_timeout_s [10]}
                  (ukf-batched: the paper's UKF for all tracks in one numpy step,
                  bit-identical to filterpy's; ukf: filterpy itself, the reference)
    performance: {turn_rate_max_dps [3.0], accel_mps2 [2.0]}
    uavs: (required, non-empty list of)
      {id, icao?, callsign?, start_m: [x, y], alt_m, heading_deg, speed_mps, goal_m: [x, y]}
    intruders: (optional list of)
      {id, icao?, callsign?, start_m, alt_m, heading_deg, speed_mps,
       turn_rate_dps [0], waypoints_m [[]], speed_changes [[]] of {t_s, speed_mps}}

Frame and angles: x east, y north, metres from the origin; ``alt_m`` of an
aircraft is its height above the WGS-84 ellipsoid (see ``broadcaster.geo``),
limited to what ADS-B can encode (-1,000 ft to 50,175 ft). Headings are
clockwise from true north in [0, 360) (the ADS-B convention); a positive
``turn_rate_dps`` is a right turn. The paper measures angles from the x axis;
the library files convert once, in their headers.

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
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, ClassVar, TypeVar

import yaml

__all__ = [
    "ADS_B_ALT_MAX_M",
    "ADS_B_ALT_MIN_M",
    "LIBRARY_DIR",
    "AdsbConfig",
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
COSTS = ("paper", "normalised")
FILTERS = ("ukf-batched", "ukf", "ekf", "kf")

_NAME_RE = re.compile(r"[A-Za-z0-9_-]+")
_ICAO_RE = re.compile(r"[0-9A-Fa-f]{6}")
_CALLSIGN_RE = re.compile(r"[A-Z0-9 ]{1,8}")


class ScenarioError(ValueError):
    """A scenario file or mapping is invalid. The message is one line:
    ``<source>: <field path>: <what is wrong and what is allowed>``."""


# --------------------------------------------------------------------------- dataclasses


@dataclass(frozen=True)
class Origin:
    """Origin of the local ENU frame: geodetic latitude, longitude, ellipsoidal height."""

    lat_deg: float = 52.0
    lon_deg: float = 4.0
    alt_m: float = 0.0


@dataclass(frozen=True)
class Separation:
    """Protected zone: a cylinder of radius ``horizontal_m`` and half-height ``vertical_m``."""

    horizontal_m: float = 10000.0
    vertical_m: float = 304.8


@dataclass(frozen=True)
class Detection:
    """Conflict detection: conflicts whose loss of separation starts later are ignored."""

    lookahead_s: float = 300.0


@dataclass(frozen=True)
class ResolutionConfig:
    """Resolution limits and the priority rule (paper section 3.2 and 4)."""

    dv_max_mps: float = 28.0
    dheading_max_deg: float = 45.0
    k1: float = 0.4
    k2: float = 0.6
    cost: str = "paper"
    margin: float = 1.1
    priority: tuple[str, ...] = STRATEGIES
    hold_s: float = 10.0

    @property
    def dheading_max_rad(self) -> float:
        return math.radians(self.dheading_max_deg)


@dataclass(frozen=True)
class AdsbConfig:
    """Channel model: per-message loss probability, latency, jitter, position noise (1 sigma).

    surveillance_range_m: how far a UAV's receiver hears; None (the default) is
    unlimited, the paper's perfect surveillance. A finite range is applied per
    5 km tile of the key space (broadcaster.tiles), so a UAV receives only the
    frames of senders in a tile within range: its cost grows with the traffic
    around it, not with the fleet.
    """

    loss: float = 0.0
    latency_s: float = 0.0
    latency_jitter_s: float = 0.0
    position_noise_m: float = 0.0
    surveillance_range_m: float | None = None


@dataclass(frozen=True)
class TrackerConfig:
    filter: str = "ukf-batched"
    track_timeout_s: float = 10.0


@dataclass(frozen=True)
class Performance:
    """Point-mass UAV limits; the defaults suit a fixed-wing UAV."""

    turn_rate_max_dps: float = 3.0
    accel_mps2: float = 2.0

    @property
    def turn_rate_max_radps(self) -> float:
        return math.radians(self.turn_rate_max_dps)


def _velocity(heading_deg: float, speed_mps: float) -> tuple[float, float]:
    h = math.radians(heading_deg)
    return (speed_mps * math.sin(h), speed_mps * math.cos(h))


@dataclass(frozen=True)
class UavSpec:
    """A cooperative UAV: flies from ``start_m`` to ``goal_m`` and avoids."""

    id: str
    icao: str
    callsign: str
    start_m: tuple[float, float]
    alt_m: float
    heading_deg: float
    speed_mps: float
    goal_m: tuple[float, float]

    kind: ClassVar[str] = "uav"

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


@dataclass(frozen=True)
class SpeedChange:
    t_s: float
    speed_mps: float


@dataclass(frozen=True)
class IntruderSpec:
    """A scripted intruder: flies its script, broadcasts ADS-B, never avoids."""

    id: str
    icao: str
    callsign: str
    start_m: tuple[float, float]
    alt_m: float
    heading_deg: float
    speed_mps: float
    turn_rate_dps: float = 0.0
    waypoints_m: tuple[tuple[float, float], ...] = ()
    speed_changes: tuple[SpeedChange, ...] = ()

    kind: ClassVar[str] = "intruder"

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


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    seed: int
    duration_s: float
    step_s: float
    clock: str
    time_scale: float
    origin: Origin
    separation: Separation
    detection: Detection
    resolution: ResolutionConfig
    adsb: AdsbConfig
    tracker: TrackerConfig
    performance: Performance
    uavs: tuple[UavSpec, ...]
    intruders: tuple[IntruderSpec, ...] = ()
    source: str = field(default="<memory>", compare=False)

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


def _show(value: object) -> str:
    """A value as the user wrote it, on one short line."""
    if value is True:
        text = "true"
    elif value is False:
        text = "false"
    elif value is None:
        text = "null"
    elif isinstance(value, str):
        text = repr(value)
    elif isinstance(value, float) and value.is_integer():
        text = str(int(value))
    elif isinstance(value, list | tuple):
        text = "[" + ", ".join(_show(v) for v in value) + "]"
    else:
        text = str(value)
    text = " ".join(text.split())
    return text if len(text) <= 60 else text[:57] + "..."


def _kind(value: object) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, list | tuple):
        return "a list"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, int | float):
        return "a number"
    if value is None:
        return "nothing:"
    return type(value).__name__


class _Ctx:
    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, path: str, message: str) -> ScenarioError:
        where = f"{self.source}: {path}: " if path else f"{self.source}: "
        return ScenarioError(" ".join((where + message).split()))

    def value_error(self, path: str, value: object, allowed: str) -> ScenarioError:
        return self.fail(path, f"{_show(value)} must be {allowed}")


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


_T = TypeVar("_T")


class _Section:
    """One mapping being read: every key must be taken, unknown keys are errors."""

    def __init__(self, ctx: _Ctx, path: str, data: object, allowed: Sequence[str]) -> None:
        if not isinstance(data, Mapping):
            what = "the top level" if not path else "this field"
            raise ctx.fail(path, f"{what} must be a mapping, got {_kind(data)} {_show(data)}")
        for key in data:
            if not isinstance(key, str):
                raise ctx.fail(path, f"key {_show(key)} must be a string")
            if key not in allowed:
                raise ctx.fail(_join(path, key), f"unknown key; allowed: {', '.join(allowed)}")
        self.ctx = ctx
        self.path = path
        self.data = data

    def has(self, key: str) -> bool:
        return key in self.data

    def get(self, key: str, check: Callable[[_Ctx, str, Any], _T], default: _T | None = None) -> _T:
        """The checked value of ``key``; required when ``default`` is None."""
        if key not in self.data:
            if default is None:
                raise self.ctx.fail(_join(self.path, key), "required field missing")
            return default
        return check(self.ctx, _join(self.path, key), self.data[key])


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _number(
    low: float | None = None,
    high: float | None = None,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> Callable[[_Ctx, str, Any], float]:
    """Checker for a finite number in a range (bool is not a number)."""
    if low is not None and high is not None:
        lo = ">" if low_open else ">="
        hi = "<" if high_open else "<="
        allowed = f"a finite number {lo} {low:g} and {hi} {high:g}"
    elif low is not None:
        allowed = f"a finite number {'>' if low_open else '>='} {low:g}"
    elif high is not None:
        allowed = f"a finite number {'<' if high_open else '<='} {high:g}"
    else:
        allowed = "a finite number"

    def check(ctx: _Ctx, path: str, value: Any) -> float:
        if not _is_number(value) or not math.isfinite(value):
            raise ctx.value_error(path, value, allowed)
        x = float(value)
        if low is not None and (x < low or (low_open and x == low)):
            raise ctx.value_error(path, value, allowed)
        if high is not None and (x > high or (high_open and x == high)):
            raise ctx.value_error(path, value, allowed)
        return x

    return check


_positive = _number(0.0, low_open=True)
_non_negative = _number(0.0)
_finite = _number()


def _integer_seed(ctx: _Ctx, path: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ctx.value_error(path, value, "an integer >= 0")
    return int(value)


def _text(ctx: _Ctx, path: str, value: Any) -> str:
    if not isinstance(value, str):
        raise ctx.value_error(path, value, "a string")
    return value


def _name(ctx: _Ctx, path: str, value: Any) -> str:
    if not isinstance(value, str) or not _NAME_RE.fullmatch(value):
        raise ctx.value_error(path, value, "a non-empty string of A-Z a-z 0-9 _ -")
    return value


def _enum(choices: Sequence[str]) -> Callable[[_Ctx, str, Any], str]:
    def check(ctx: _Ctx, path: str, value: Any) -> str:
        if not isinstance(value, str) or value not in choices:
            raise ctx.value_error(path, value, f"one of {', '.join(choices)}")
        return value

    return check


def _priority(ctx: _Ctx, path: str, value: Any) -> tuple[str, ...]:
    allowed = f"a non-empty list of distinct names from {', '.join(STRATEGIES)}"
    if not isinstance(value, list) or not value:
        raise ctx.value_error(path, value, allowed)
    for i, item in enumerate(value):
        if not isinstance(item, str) or item not in STRATEGIES:
            raise ctx.value_error(f"{path}[{i}]", item, f"one of {', '.join(STRATEGIES)}")
        if item in value[:i]:
            raise ctx.fail(f"{path}[{i}]", f"{_show(item)} is listed twice; {allowed}")
    return tuple(value)


def _icao(ctx: _Ctx, path: str, value: Any) -> str:
    if isinstance(value, int) and not isinstance(value, bool):
        raise ctx.fail(
            path,
            f"{_show(value)} was read as a number; an ICAO address must be a quoted "
            "string of 6 hex digits, e.g. '4CA123'",
        )
    if not isinstance(value, str) or not _ICAO_RE.fullmatch(value):
        raise ctx.value_error(path, value, "6 hex digits, e.g. '4CA123'")
    icao = value.upper()
    if icao in ("000000", "FFFFFF"):
        raise ctx.value_error(path, value, "a valid address (not 000000 or FFFFFF)")
    return icao


def _callsign(ctx: _Ctx, path: str, value: Any) -> str:
    allowed = "1-8 characters of the ADS-B alphabet (upper-case A-Z, 0-9, space)"
    if not isinstance(value, str) or not _CALLSIGN_RE.fullmatch(value) or not value.strip():
        raise ctx.value_error(path, value, allowed)
    return value.rstrip()


def _point(ctx: _Ctx, path: str, value: Any) -> tuple[float, float]:
    lim = _POSITION_LIMIT_M
    allowed = f"a pair [x, y] of finite numbers (metres) within +-{lim:g} of the origin"
    if (
        not isinstance(value, list | tuple)
        or len(value) != 2
        or not all(_is_number(v) and math.isfinite(v) and abs(v) <= lim for v in value)
    ):
        raise ctx.value_error(path, value, allowed)
    return (float(value[0]), float(value[1]))


def _list(ctx: _Ctx, path: str, value: Any) -> list[Any]:
    if not isinstance(value, list):
        raise ctx.value_error(path, value, "a list")
    return value


_heading = _number(0.0, 360.0, high_open=True)
_altitude = _number(ADS_B_ALT_MIN_M, ADS_B_ALT_MAX_M)

_TOP_KEYS = (
    "name",
    "description",
    "seed",
    "duration_s",
    "step_s",
    "clock",
    "time_scale",
    "origin",
    "separation",
    "detection",
    "resolution",
    "adsb",
    "tracker",
    "performance",
    "uavs",
    "intruders",
)
_COMMON_AIRCRAFT_KEYS = ("id", "icao", "callsign", "start_m", "alt_m", "heading_deg", "speed_mps")
_UAV_KEYS = (*_COMMON_AIRCRAFT_KEYS, "goal_m")
_INTRUDER_KEYS = (*_COMMON_AIRCRAFT_KEYS, "turn_rate_dps", "waypoints_m", "speed_changes")


def _section(ctx: _Ctx, s: _Section, key: str, keys: Sequence[str]) -> _Section | None:
    if not s.has(key):
        return None
    return _Section(ctx, key, s.data[key], keys)


def _parse_origin(ctx: _Ctx, top: _Section) -> Origin:
    d = Origin()
    s = _section(ctx, top, "origin", ("lat_deg", "lon_deg", "alt_m"))
    if s is None:
        return d
    return Origin(
        lat_deg=s.get("lat_deg", _number(-90.0, 90.0), d.lat_deg),
        lon_deg=s.get("lon_deg", _number(-180.0, 180.0), d.lon_deg),
        alt_m=s.get("alt_m", _number(-1.0e4, 1.0e5), d.alt_m),
    )


def _parse_separation(ctx: _Ctx, top: _Section) -> Separation:
    d = Separation()
    s = _section(ctx, top, "separation", ("horizontal_m", "vertical_m"))
    if s is None:
        return d
    return Separation(
        horizontal_m=s.get("horizontal_m", _positive, d.horizontal_m),
        vertical_m=s.get("vertical_m", _positive, d.vertical_m),
    )


def _parse_detection(ctx: _Ctx, top: _Section) -> Detection:
    d = Detection()
    s = _section(ctx, top, "detection", ("lookahead_s",))
    if s is None:
        return d
    return Detection(lookahead_s=s.get("lookahead_s", _positive, d.lookahead_s))


def _parse_resolution(ctx: _Ctx, top: _Section) -> ResolutionConfig:
    d = ResolutionConfig()
    keys = ("dv_max_mps", "dheading_max_deg", "k1", "k2", "cost", "margin", "priority", "hold_s")
    s = _section(ctx, top, "resolution", keys)
    if s is None:
        return d
    return ResolutionConfig(
        dv_max_mps=s.get("dv_max_mps", _non_negative, d.dv_max_mps),
        dheading_max_deg=s.get("dheading_max_deg", _number(0.0, 180.0), d.dheading_max_deg),
        k1=s.get("k1", _non_negative, d.k1),
        k2=s.get("k2", _non_negative, d.k2),
        cost=s.get("cost", _enum(COSTS), d.cost),
        margin=s.get("margin", _number(1.0), d.margin),
        priority=s.get("priority", _priority, d.priority),
        hold_s=s.get("hold_s", _non_negative, d.hold_s),
    )


def _parse_adsb(ctx: _Ctx, top: _Section) -> AdsbConfig:
    d = AdsbConfig()
    keys = ("loss", "latency_s", "latency_jitter_s", "position_noise_m", "surveillance_range_m")
    s = _section(ctx, top, "adsb", keys)
    if s is None:
        return d
    return AdsbConfig(
        loss=s.get("loss", _number(0.0, 1.0), d.loss),
        latency_s=s.get("latency_s", _non_negative, d.latency_s),
        latency_jitter_s=s.get("latency_jitter_s", _non_negative, d.latency_jitter_s),
        position_noise_m=s.get("position_noise_m", _non_negative, d.position_noise_m),
        surveillance_range_m=(  # absent or null: unlimited
            s.get("surveillance_range_m", _positive)
            if s.data.get("surveillance_range_m") is not None
            else None
        ),
    )


def _parse_tracker(ctx: _Ctx, top: _Section) -> TrackerConfig:
    d = TrackerConfig()
    s = _section(ctx, top, "tracker", ("filter", "track_timeout_s"))
    if s is None:
        return d
    return TrackerConfig(
        filter=s.get("filter", _enum(FILTERS), d.filter),
        track_timeout_s=s.get("track_timeout_s", _positive, d.track_timeout_s),
    )


def _parse_performance(ctx: _Ctx, top: _Section) -> Performance:
    d = Performance()
    s = _section(ctx, top, "performance", ("turn_rate_max_dps", "accel_mps2"))
    if s is None:
        return d
    return Performance(
        turn_rate_max_dps=s.get("turn_rate_max_dps", _positive, d.turn_rate_max_dps),
        accel_mps2=s.get("accel_mps2", _positive, d.accel_mps2),
    )


def _aircraft_common(ctx: _Ctx, s: _Section) -> dict[str, Any]:
    aircraft_id = s.get("id", _name)
    icao = s.get("icao", _icao, "") or derive_icao(aircraft_id)
    callsign = s.get("callsign", _callsign, "") or derive_callsign(aircraft_id)
    return {
        "id": aircraft_id,
        "icao": icao,
        "callsign": callsign,
        "start_m": s.get("start_m", _point),
        "alt_m": s.get("alt_m", _altitude),
        "heading_deg": s.get("heading_deg", _heading),
        "speed_mps": s.get("speed_mps", _positive),
    }


def _parse_uav(ctx: _Ctx, path: str, data: object) -> UavSpec:
    s = _Section(ctx, path, data, _UAV_KEYS)
    common = _aircraft_common(ctx, s)
    goal = s.get("goal_m", _point)
    if math.dist(goal, common["start_m"]) < 1e-6:
        raise ctx.fail(f"{path}.goal_m", f"{_show(list(goal))} must differ from start_m")
    return UavSpec(**common, goal_m=goal)


def _parse_speed_changes(ctx: _Ctx, path: str, value: Any) -> tuple[SpeedChange, ...]:
    out: list[SpeedChange] = []
    for i, item in enumerate(_list(ctx, path, value)):
        s = _Section(ctx, f"{path}[{i}]", item, ("t_s", "speed_mps"))
        change = SpeedChange(
            t_s=s.get("t_s", _non_negative), speed_mps=s.get("speed_mps", _positive)
        )
        if out and change.t_s <= out[-1].t_s:
            raise ctx.fail(
                f"{path}[{i}].t_s",
                f"{_show(change.t_s)} must be later than the previous change "
                f"({_show(out[-1].t_s)}); list speed changes in time order",
            )
        out.append(change)
    return tuple(out)


def _parse_waypoints(ctx: _Ctx, path: str, value: Any) -> tuple[tuple[float, float], ...]:
    return tuple(_point(ctx, f"{path}[{i}]", p) for i, p in enumerate(_list(ctx, path, value)))


def _parse_intruder(ctx: _Ctx, path: str, data: object) -> IntruderSpec:
    s = _Section(ctx, path, data, _INTRUDER_KEYS)
    common = _aircraft_common(ctx, s)
    turn_rate = s.get("turn_rate_dps", _number(-30.0, 30.0), 0.0)
    no_waypoints: tuple[tuple[float, float], ...] = ()
    waypoints = s.get("waypoints_m", _parse_waypoints, no_waypoints)
    if waypoints and turn_rate < 0.0:
        raise ctx.fail(
            f"{path}.turn_rate_dps",
            f"{_show(turn_rate)} must be >= 0 when waypoints_m is given "
            "(it is then the turn-rate limit for steering to the waypoints)",
        )
    previous = common["start_m"]
    for i, p in enumerate(waypoints):
        if math.dist(p, previous) < 1e-6:
            what = "start_m" if i == 0 else f"waypoints_m[{i - 1}]"
            raise ctx.fail(f"{path}.waypoints_m[{i}]", f"{_show(list(p))} must differ from {what}")
        previous = p
    no_changes: tuple[SpeedChange, ...] = ()
    speed_changes = s.get("speed_changes", _parse_speed_changes, no_changes)
    return IntruderSpec(
        **common, turn_rate_dps=turn_rate, waypoints_m=waypoints, speed_changes=speed_changes
    )


def parse_scenario(data: object, *, source: str) -> Scenario:
    """Validate plain data (as loaded from YAML or JSON) into a :class:`Scenario`.

    ``source`` names the origin of the data in error messages (usually a path).
    Raises :class:`ScenarioError` with a one-line message on any problem.
    """
    ctx = _Ctx(source)
    top = _Section(ctx, "", data, _TOP_KEYS)
    name = top.get("name", _name)
    description = top.get("description", _text, "")
    seed = top.get("seed", _integer_seed, 0)
    duration_s = top.get("duration_s", _positive)
    step_s = top.get("step_s", _number(0.0, 1.0, low_open=True), 0.1)
    if step_s > duration_s:
        raise ctx.fail("step_s", f"{_show(step_s)} must be <= duration_s ({_show(duration_s)})")
    clock = top.get("clock", _enum(CLOCKS), "lockstep")
    time_scale = top.get("time_scale", _positive, 1.0)

    uav_data = top.get("uavs", _list)
    if not uav_data:
        raise ctx.fail("uavs", "[] must be a non-empty list of UAVs")
    uavs = tuple(_parse_uav(ctx, f"uavs[{i}]", u) for i, u in enumerate(uav_data))
    no_intruders: list[Any] = []
    intruder_data = top.get("intruders", _list, no_intruders)
    intruders = tuple(
        _parse_intruder(ctx, f"intruders[{i}]", u) for i, u in enumerate(intruder_data)
    )

    paths = [f"uavs[{i}]" for i in range(len(uavs))]
    paths += [f"intruders[{i}]" for i in range(len(intruders))]
    aircraft: list[UavSpec | IntruderSpec] = [*uavs, *intruders]
    seen_id: dict[str, str] = {}
    seen_icao: dict[str, str] = {}
    for path, a in zip(paths, aircraft, strict=True):
        if a.id in seen_id:
            raise ctx.fail(f"{path}.id", f"{_show(a.id)} is already used by {seen_id[a.id]}")
        seen_id[a.id] = path
        if a.icao in seen_icao:
            other = seen_icao[a.icao]
            raise ctx.fail(
                f"{path}.icao",
                f"{a.icao} (of {a.id!r}) is also the address of {other!r}; "
                "ICAO addresses must be unique; give one of them an explicit icao",
            )
        seen_icao[a.icao] = a.id

    return Scenario(
        name=name,
        description=description,
        seed=seed,
        duration_s=duration_s,
        step_s=step_s,
        clock=clock,
        time_scale=time_scale,
        origin=_parse_origin(ctx, top),
        separation=_parse_separation(ctx, top),
        detection=_parse_detection(ctx, top),
        resolution=_parse_resolution(ctx, top),
        adsb=_parse_adsb(ctx, top),
        tracker=_parse_tracker(ctx, top),
        performance=_parse_performance(ctx, top),
        uavs=uavs,
        intruders=intruders,
        source=source,
    )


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
        _integer_seed(_Ctx(source), "--seed", seed)
    scenario = parse_scenario(data, source=source)
    if seed is not None:
        scenario = replace(scenario, seed=seed)
    return scenario


# --------------------------------------------------------------------------- plain data


def _aircraft_dict(a: UavSpec | IntruderSpec) -> dict[str, Any]:
    d: dict[str, Any] = {
        "id": a.id,
        "icao": a.icao,
        "callsign": a.callsign,
        "start_m": list(a.start_m),
        "alt_m": a.alt_m,
        "heading_deg": a.heading_deg,
        "speed_mps": a.speed_mps,
    }
    if isinstance(a, UavSpec):
        d["goal_m"] = list(a.goal_m)
    else:
        d["turn_rate_dps"] = a.turn_rate_dps
        d["waypoints_m"] = [list(p) for p in a.waypoints_m]
        d["speed_changes"] = [{"t_s": c.t_s, "speed_mps": c.speed_mps} for c in a.speed_changes]
    return d


def scenario_to_dict(s: Scenario, *, include_source: bool = True) -> dict[str, Any]:
    """Plain data (JSON-serialisable) with every field, derived ones made explicit.

    Without ``source`` the result is a valid scenario mapping again:
    ``scenario_from_dict(scenario_to_dict(s)) == s``.
    """
    r = s.resolution
    d: dict[str, Any] = {
        "name": s.name,
        "description": s.description,
        "seed": s.seed,
        "duration_s": s.duration_s,
        "step_s": s.step_s,
        "clock": s.clock,
        "time_scale": s.time_scale,
        "origin": {
            "lat_deg": s.origin.lat_deg,
            "lon_deg": s.origin.lon_deg,
            "alt_m": s.origin.alt_m,
        },
        "separation": {
            "horizontal_m": s.separation.horizontal_m,
            "vertical_m": s.separation.vertical_m,
        },
        "detection": {"lookahead_s": s.detection.lookahead_s},
        "resolution": {
            "dv_max_mps": r.dv_max_mps,
            "dheading_max_deg": r.dheading_max_deg,
            "k1": r.k1,
            "k2": r.k2,
            "cost": r.cost,
            "margin": r.margin,
            "priority": list(r.priority),
            "hold_s": r.hold_s,
        },
        "adsb": {
            "loss": s.adsb.loss,
            "latency_s": s.adsb.latency_s,
            "latency_jitter_s": s.adsb.latency_jitter_s,
            "position_noise_m": s.adsb.position_noise_m,
            "surveillance_range_m": s.adsb.surveillance_range_m,
        },
        "tracker": {"filter": s.tracker.filter, "track_timeout_s": s.tracker.track_timeout_s},
        "performance": {
            "turn_rate_max_dps": s.performance.turn_rate_max_dps,
            "accel_mps2": s.performance.accel_mps2,
        },
        "uavs": [_aircraft_dict(u) for u in s.uavs],
        "intruders": [_aircraft_dict(i) for i in s.intruders],
    }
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
