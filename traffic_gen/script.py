"""Scripted intruders: they fly their script and never avoid anyone.

An intruder starts at `start_m` with `heading_deg` and `speed_mps`, and then:

- with `waypoints_m`, steers toward each waypoint in turn at its turn-rate
  limit (`turn_rate_dps`, or 3 deg/s if that is 0) and flies straight on after
  the last one;
- without waypoints, turns at the constant `turn_rate_dps` (positive = right,
  clockwise) for the whole run (0: straight);
- `speed_changes` set a new speed at the given times (instantaneously: a
  script, not an airframe).

Motion is integrated with the same exact-arc step as the UAVs
(uav_agent.kinematics is not imported: traffic_gen sits beside uav_agent, both
on broadcaster, so the few lines are here).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

__all__ = ["IntruderScript", "IntruderState"]

_DEFAULT_WAYPOINT_TURN_DPS = 3.0
_WAYPOINT_CAPTURE_M = 50.0


@dataclass(frozen=True)
class IntruderScript:
    """One intruder's script (see the module docstring); read and written by
    broadcaster.config as part of the traffic process's configuration."""

    id: str
    icao: int
    callsign: str
    start_m: tuple[float, float]
    alt_m: float
    heading_deg: float
    speed_mps: float
    turn_rate_dps: float = 0.0
    waypoints_m: tuple[tuple[float, float], ...] = ()
    speed_changes: tuple[tuple[float, float], ...] = ()  # (t_s, speed_mps), sorted by time


@dataclass
class IntruderState:
    script: IntruderScript
    t_s: float = 0.0
    x_m: float = 0.0
    y_m: float = 0.0
    speed_mps: float = 0.0
    track_rad: float = 0.0
    _waypoint: int = 0
    _change: int = 0
    turn_rate_radps: float = field(default=0.0)

    @classmethod
    def start(cls, script: IntruderScript) -> IntruderState:
        return cls(
            script,
            0.0,
            script.start_m[0],
            script.start_m[1],
            script.speed_mps,
            math.radians(script.heading_deg) % (2 * math.pi),
        )

    @property
    def vx_mps(self) -> float:
        return self.speed_mps * math.sin(self.track_rad)

    @property
    def vy_mps(self) -> float:
        return self.speed_mps * math.cos(self.track_rad)

    def advance(self, dt_s: float) -> None:
        """Fly the script from t_s to t_s + dt_s."""
        s = self.script
        while self._change < len(s.speed_changes) and s.speed_changes[self._change][0] <= self.t_s:
            self.speed_mps = s.speed_changes[self._change][1]
            self._change += 1
        if self._waypoint < len(s.waypoints_m):
            wx, wy = s.waypoints_m[self._waypoint]
            if math.hypot(wx - self.x_m, wy - self.y_m) <= max(
                _WAYPOINT_CAPTURE_M, self.speed_mps * dt_s
            ):
                self._waypoint += 1
        if self._waypoint < len(s.waypoints_m):
            wx, wy = s.waypoints_m[self._waypoint]
            want = math.atan2(wx - self.x_m, wy - self.y_m)
            error = (want - self.track_rad + math.pi) % (2 * math.pi) - math.pi
            rate = math.radians(abs(s.turn_rate_dps) or _DEFAULT_WAYPOINT_TURN_DPS)
            dtrack = max(-rate * dt_s, min(rate * dt_s, error))
        else:
            dtrack = math.radians(s.turn_rate_dps) * dt_s if not s.waypoints_m else 0.0
        self.turn_rate_radps = dtrack / dt_s if dt_s > 0 else 0.0
        d_m = self.speed_mps * dt_s
        if abs(dtrack) < 1e-12:
            self.x_m += d_m * math.sin(self.track_rad)
            self.y_m += d_m * math.cos(self.track_rad)
        else:
            radius = d_m / dtrack
            end = self.track_rad + dtrack
            self.x_m += radius * (math.cos(self.track_rad) - math.cos(end))
            self.y_m += radius * (math.sin(end) - math.sin(self.track_rad))
        self.track_rad = (self.track_rad + dtrack) % (2 * math.pi)
        self.t_s += dt_s
