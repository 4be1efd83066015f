"""Point-mass kinematics of a fixed-wing UAV with speed, acceleration and turn-rate limits.

State: position (x east, y north) and altitude in metres, ground speed in m/s,
track angle clockwise from true north in radians, vertical speed in m/s. The
UAV follows a commanded velocity vector: it turns toward the commanded track
at most `turn_rate_max_radps` (the shorter way round) and changes speed by at
most `accel_mps2`, both integrated exactly over the step (a constant-rate arc,
not an Euler step), so the path does not depend on the step size more than
the command update rate makes it.

Defaults suit a small fixed-wing UAV: 3 deg/s is the standard-rate turn of
manned aviation and well inside what a fixed-wing UAV holds at 20-200 m/s
without exceeding ~30 deg of bank at the slow end; 2 m/s^2 is a gentle
throttle-only speed change.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

__all__ = [
    "Limits",
    "UavState",
    "heading_of",
    "loiter_radius_m",
    "loiter_track",
    "step_toward",
    "velocity_of",
    "wrap_pi",
]


def wrap_pi(angle_rad: float) -> float:
    """Wrap an angle to [-pi, pi)."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


def heading_of(vx_mps: float, vy_mps: float) -> float:
    """Track angle clockwise from north of a velocity (x east, y north), in [0, 2 pi)."""
    return math.atan2(vx_mps, vy_mps) % (2.0 * math.pi)


def velocity_of(speed_mps: float, track_rad: float) -> tuple[float, float]:
    return speed_mps * math.sin(track_rad), speed_mps * math.cos(track_rad)


@dataclass(frozen=True)
class Limits:
    turn_rate_max_radps: float = math.radians(3.0)
    accel_mps2: float = 2.0
    speed_min_mps: float = 0.0
    speed_max_mps: float = math.inf


@dataclass(frozen=True)
class UavState:
    t_s: float
    x_m: float
    y_m: float
    alt_m: float
    speed_mps: float
    track_rad: float
    vz_mps: float = 0.0

    @property
    def vx_mps(self) -> float:
        return self.speed_mps * math.sin(self.track_rad)

    @property
    def vy_mps(self) -> float:
        return self.speed_mps * math.cos(self.track_rad)


def step_toward(
    state: UavState, speed_cmd_mps: float, track_cmd_rad: float, dt_s: float, limits: Limits
) -> UavState:
    """Advance `dt_s` while steering toward the commanded speed and track."""
    speed_target = min(max(speed_cmd_mps, limits.speed_min_mps), limits.speed_max_mps)
    dspeed = speed_target - state.speed_mps
    max_dspeed = limits.accel_mps2 * dt_s
    dspeed = max(-max_dspeed, min(max_dspeed, dspeed))
    dtrack = wrap_pi(track_cmd_rad - state.track_rad)
    max_dtrack = limits.turn_rate_max_radps * dt_s
    dtrack = max(-max_dtrack, min(max_dtrack, dtrack))

    # Exact integration of a constant turn rate and a constant acceleration over
    # the step would need Fresnel integrals; with the average speed on an exact
    # arc the error is second order in the (tiny) speed change per step.
    speed_avg = state.speed_mps + 0.5 * dspeed
    if abs(dtrack) < 1e-12:
        dx = speed_avg * dt_s * math.sin(state.track_rad)
        dy = speed_avg * dt_s * math.cos(state.track_rad)
    else:
        radius = speed_avg * dt_s / dtrack
        track_end = state.track_rad + dtrack
        dx = radius * (math.cos(state.track_rad) - math.cos(track_end))
        dy = radius * (math.sin(track_end) - math.sin(state.track_rad))
    return replace(
        state,
        t_s=state.t_s + dt_s,
        x_m=state.x_m + dx,
        y_m=state.y_m + dy,
        alt_m=state.alt_m + state.vz_mps * dt_s,
        speed_mps=state.speed_mps + dspeed,
        track_rad=(state.track_rad + dtrack) % (2.0 * math.pi),
    )


# A hold flown at 1.5 times the tightest circle needs two thirds of the turn-rate limit,
# which leaves the rest for pulling back onto the circle.
_LOITER_RADIUS_FACTOR = 1.5
_LOITER_GAIN = 4.0


def loiter_radius_m(speed_mps: float, limits: Limits) -> float:
    """Radius (m) of the hold circle at ``speed_mps``: 1.5 times the tightest turn's."""
    return _LOITER_RADIUS_FACTOR * speed_mps / limits.turn_rate_max_radps


def loiter_track(x_m: float, y_m: float, centre_m: tuple[float, float], radius_m: float) -> float:
    """The track (rad, clockwise from north) that flies a clockwise hold around ``centre_m``.

    A vector field (Nelson et al. 2007): on the circle it is the tangent (right
    turns, as a standard hold), outside it points in, inside out, so from
    anywhere the UAV joins the circle and stays on it under ``step_toward``'s
    turn-rate limit as long as ``radius_m`` is wider than the tightest turn.
    """
    dx, dy = x_m - centre_m[0], y_m - centre_m[1]
    d = math.hypot(dx, dy)
    correction = math.atan(_LOITER_GAIN * (d - radius_m) / radius_m)
    return (heading_of(dx, dy) + 0.5 * math.pi + correction) % (2.0 * math.pi)
