"""What an agent core reports each tick: its events, its truth and its track records.

Each is a frozen dataclass holding the values; ``to_wire()`` gives the plain dict the
shell publishes and the run records (events.jsonl, trajectories): its keys, their order
and the rounding are part of the recorded format, so a change here changes every record.
ICAO addresses are held as ints and written as six upper-case hex digits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum
from typing import Any, ClassVar

from uav_agent.guidance import Mode
from uav_agent.resolution import ResolutionMethod, Strategy

__all__ = [
    "ArrivalAction",
    "Arrived",
    "ConflictCleared",
    "ConflictDetected",
    "Event",
    "EventKind",
    "OwnTruth",
    "Resolution",
    "Resume",
    "TrackDropped",
    "TrackRecord",
    "TrackStarted",
]


def _hex(icao: int) -> str:
    return f"{icao:06X}"


class EventKind(StrEnum):
    """The kinds of event (the ``kind`` key of the wire form)."""

    TRACK_STARTED = "track_started"
    TRACK_DROPPED = "track_dropped"
    CONFLICT_DETECTED = "conflict_detected"
    CONFLICT_CLEARED = "conflict_cleared"
    RESOLUTION = "resolution"
    RESUME = "resume"
    ARRIVED = "arrived"


@dataclass(frozen=True)
class TrackStarted:
    """A track of intruder ``icao`` was started."""

    kind: ClassVar[EventKind] = EventKind.TRACK_STARTED
    icao: int

    def to_wire(self) -> dict[str, Any]:
        return {"kind": self.kind.value, "icao": _hex(self.icao)}


@dataclass(frozen=True)
class TrackDropped:
    """The track of intruder ``icao`` went stale and was dropped."""

    kind: ClassVar[EventKind] = EventKind.TRACK_DROPPED
    icao: int

    def to_wire(self) -> dict[str, Any]:
        return {"kind": self.kind.value, "icao": _hex(self.icao)}


@dataclass(frozen=True)
class ConflictDetected:
    """A new conflict with ``intruder``; ``t_cpa_s`` is absolute simulated time, s."""

    kind: ClassVar[EventKind] = EventKind.CONFLICT_DETECTED
    intruder: int
    t_cpa_s: float
    miss_m: float
    los: bool

    def to_wire(self) -> dict[str, Any]:
        return {
            "kind": self.kind.value,
            "intruder": _hex(self.intruder),
            "t_cpa_s": round(self.t_cpa_s, 6),
            "miss_m": round(self.miss_m, 3),
            "los": bool(self.los),
        }


@dataclass(frozen=True)
class ConflictCleared:
    """The conflict with ``intruder`` is over (or its track was dropped)."""

    kind: ClassVar[EventKind] = EventKind.CONFLICT_CLEARED
    intruder: int

    def to_wire(self) -> dict[str, Any]:
        return {"kind": self.kind.value, "intruder": _hex(self.intruder)}


@dataclass(frozen=True)
class Resolution:
    """A new resolution advisory of method ``method``, against the ``intruders`` in conflict."""

    kind: ClassVar[EventKind] = EventKind.RESOLUTION
    strategy: Strategy
    dv_mps: float
    dheading_rad: float
    intruders: tuple[int, ...]
    method: ResolutionMethod

    def to_wire(self) -> dict[str, Any]:
        return {
            "kind": self.kind.value,
            "method": str(self.method),
            "strategy": str(self.strategy),
            "dv_mps": round(float(self.dv_mps), 6),
            "dheading_deg": round(math.degrees(float(self.dheading_rad)), 6),
            "intruders": sorted(_hex(i) for i in self.intruders),
        }


@dataclass(frozen=True)
class Resume:
    """The UAV went back to the direct course."""

    kind: ClassVar[EventKind] = EventKind.RESUME

    def to_wire(self) -> dict[str, Any]:
        return {"kind": self.kind.value}


class ArrivalAction(StrEnum):
    """What a UAV does at its goal.

    ``land``: it leaves the airspace: from the tick after its arrival it sends no
    frames, hears nothing and has no truth (it is no longer an aircraft).
    ``loiter``: it flies a hold around the goal at cruise speed, and goes on
    broadcasting, detecting and resolving.
    """

    LAND = "land"
    LOITER = "loiter"


@dataclass(frozen=True)
class Arrived:
    """The UAV reached its goal and does ``action`` from now on."""

    kind: ClassVar[EventKind] = EventKind.ARRIVED
    action: ArrivalAction

    def to_wire(self) -> dict[str, Any]:
        return {"kind": self.kind.value, "action": str(self.action)}


Event = (
    TrackStarted | TrackDropped | ConflictDetected | ConflictCleared | Resolution | Resume | Arrived
)


@dataclass(frozen=True)
class OwnTruth:
    """The own state at the start of a tick, as the simulation knows it (not as sent)."""

    x_m: float
    y_m: float
    alt_m: float
    vx_mps: float
    vy_mps: float
    vz_mps: float
    heading_deg: float
    speed_mps: float
    mode: Mode
    arrived: bool

    def to_wire(self) -> dict[str, Any]:
        return {
            "x_m": self.x_m,
            "y_m": self.y_m,
            "alt_m": self.alt_m,
            "vx_mps": self.vx_mps,
            "vy_mps": self.vy_mps,
            "vz_mps": self.vz_mps,
            "heading_deg": self.heading_deg,
            "speed_mps": self.speed_mps,
            "mode": str(self.mode),
            "arrived": self.arrived,
        }


@dataclass(frozen=True)
class TrackRecord:
    """One track of the agent's tracker at a tick: what it believes about ``target_icao``."""

    target_icao: int
    x_m: float
    y_m: float
    alt_m: float
    vx_mps: float
    vy_mps: float

    def to_wire(self) -> dict[str, Any]:
        return {
            "target_icao": _hex(self.target_icao),
            "x_m": self.x_m,
            "y_m": self.y_m,
            "alt_m": self.alt_m,
            "vx_mps": self.vx_mps,
            "vy_mps": self.vy_mps,
        }
