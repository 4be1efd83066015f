"""Guidance: fly to the goal, leave it for a resolution, come back when it is safe.

Two modes, as in the paper (section 4): `direct` (the velocity command points at
the goal at cruise speed) and `resolving` (the velocity command is the
resolution advisory, fixed in space). The rules:

- In `direct`, every tick the own velocity is tested against each track's
  predicted state (VO cone with the protected radius R and the look-ahead; the
  vertical test drops intruders that stay vertically separated). A conflict
  triggers `resolve(...)` with the resolution margin, and the mode becomes
  `resolving`.
- In `resolving`, the advisory velocity is re-tested every tick with radius R;
  a new or changed conflict re-resolves from the current command.
- Hysteresis: the UAV returns to `direct` only when the direct-to-goal
  velocity is free of every cone enlarged by the margin (R * margin, a wider
  test than the one that triggers), and after the advisory has been held at
  least `hold_s`. The band between R and R * margin keeps the UAV from
  flipping between the advisory and the direct course on tracking noise.

Why margin 1.1 by default: the minimal manoeuvre leaves exactly R at the
closest approach, so any tracking error or the few seconds the airframe needs
to turn (3 deg/s) or change speed (2 m/s^2) eats into R. Ten percent is
1 km at the paper's R = 10 km, several times the position error of an ADS-B
track (tens of metres) and the ~0.5 km that a 20 deg turn at 3 deg/s costs at
closing speeds of 200-400 m/s; larger margins buy little and cost path.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from uav_agent.resolution import Advisory, resolve
from uav_agent.vo import detect, vertical_conflict

__all__ = ["Guidance", "GuidanceConfig", "Intruder", "Decision"]


@dataclass(frozen=True)
class GuidanceConfig:
    radius_m: float = 10_000.0
    vertical_m: float = 304.8
    lookahead_s: float = 300.0
    dv_max_mps: float = 28.0
    dheading_max_rad: float = math.pi / 4
    k1: float = 0.4
    k2: float = 0.6
    cost: str = "paper"
    margin: float = 1.1
    priority: tuple[str, ...] = ("speed", "heading", "compound")
    hold_s: float = 10.0


@dataclass(frozen=True)
class Intruder:
    """An intruder as the agent believes it to be (from its track), at the decision time."""

    icao: int
    p_m: tuple[float, float]
    v_mps: tuple[float, float]
    alt_m: float
    vz_mps: float


@dataclass(frozen=True)
class ConflictInfo:
    icao: int
    t_cpa_s: float  # relative to the decision time
    miss_m: float
    los: bool


@dataclass(frozen=True)
class Decision:
    """The velocity to fly and what changed this tick."""

    v_cmd_mps: tuple[float, float]
    mode: str
    conflicts: tuple[ConflictInfo, ...]
    advisory: Advisory | None = None  # set when a new resolution was made this tick
    resumed: bool = False  # set when the UAV went back to direct this tick


@dataclass
class Guidance:
    config: GuidanceConfig
    cruise_speed_mps: float
    mode: str = "direct"
    _v_cmd_mps: tuple[float, float] = (0.0, 0.0)
    _since_s: float = -math.inf
    _resolved_for: frozenset[int] = field(default_factory=frozenset)

    def conflicts(
        self,
        p_own_m: tuple[float, float],
        v_own_mps: tuple[float, float],
        alt_own_m: float,
        vz_own_mps: float,
        intruders: Sequence[Intruder],
        *,
        radius_m: float,
    ) -> list[ConflictInfo]:
        """The intruders in conflict with this own velocity, horizontally and vertically."""
        found = []
        p_own = np.asarray(p_own_m, dtype=float)
        v_own = np.asarray(v_own_mps, dtype=float)
        for intruder in intruders:
            conflict = detect(
                p_own,
                v_own,
                np.asarray(intruder.p_m, dtype=float),
                np.asarray(intruder.v_mps, dtype=float),
                radius_m=radius_m,
                lookahead_s=self.config.lookahead_s,
            )
            if conflict is None:
                continue
            t_in = max(conflict.t_in_s, 0.0)
            t_out = max(conflict.t_cpa_s + (conflict.t_cpa_s - t_in), t_in)
            if not vertical_conflict(
                alt_own_m,
                vz_own_mps,
                intruder.alt_m,
                intruder.vz_mps,
                vertical_sep_m=self.config.vertical_m,
                t_window_s=(t_in, t_out),
            ):
                continue
            found.append(ConflictInfo(intruder.icao, conflict.t_cpa_s, conflict.miss_m, conflict.los))
        return found

    def decide(
        self,
        t_s: float,
        p_own_m: tuple[float, float],
        v_own_mps: tuple[float, float],
        alt_own_m: float,
        vz_own_mps: float,
        goal_m: tuple[float, float],
        intruders: Sequence[Intruder],
    ) -> Decision:
        cfg = self.config
        to_goal = (goal_m[0] - p_own_m[0], goal_m[1] - p_own_m[1])
        dist = math.hypot(*to_goal)
        v_direct = (
            (self.cruise_speed_mps * to_goal[0] / dist, self.cruise_speed_mps * to_goal[1] / dist)
            if dist > 0
            else (0.0, 0.0)
        )
        if self.mode == "direct":
            conflicts = self.conflicts(
                p_own_m, v_direct, alt_own_m, vz_own_mps, intruders, radius_m=cfg.radius_m
            )
            if not conflicts:
                return Decision(v_direct, "direct", ())
            return self._resolve(t_s, p_own_m, v_direct, conflicts, intruders)

        # resolving
        conflicts = self.conflicts(
            p_own_m, self._v_cmd_mps, alt_own_m, vz_own_mps, intruders, radius_m=cfg.radius_m
        )
        if conflicts:
            return self._resolve(t_s, p_own_m, self._v_cmd_mps, conflicts, intruders)
        if t_s - self._since_s >= cfg.hold_s and not self.conflicts(
            p_own_m,
            v_direct,
            alt_own_m,
            vz_own_mps,
            intruders,
            radius_m=cfg.radius_m * cfg.margin,
        ):
            self.mode = "direct"
            self._resolved_for = frozenset()
            return Decision(v_direct, "direct", (), resumed=True)
        return Decision(self._v_cmd_mps, "resolving", ())

    def _resolve(
        self,
        t_s: float,
        p_own_m: tuple[float, float],
        v_from_mps: tuple[float, float],
        conflicts: list[ConflictInfo],
        intruders: Sequence[Intruder],
    ) -> Decision:
        cfg = self.config
        in_conflict = {c.icao for c in conflicts}
        # Every intruder constrains (not only those in conflict now), so that the
        # advisory does not steer into another cone; resolve() itself ignores
        # intruders whose cones the candidate velocities do not enter.
        advisory = resolve(
            np.asarray(p_own_m, dtype=float),
            np.asarray(v_from_mps, dtype=float),
            [(np.asarray(i.p_m, dtype=float), np.asarray(i.v_mps, dtype=float)) for i in intruders],
            radius_m=cfg.radius_m,
            dv_max_mps=cfg.dv_max_mps,
            dheading_max_rad=cfg.dheading_max_rad,
            k1=cfg.k1,
            k2=cfg.k2,
            cost=cfg.cost,
            margin=cfg.margin,
            lookahead_s=cfg.lookahead_s,
            priority=cfg.priority,
        )
        if advisory.strategy == "none":
            # Conflict at R but not at R * margin cannot happen for the same
            # velocity; keep flying what we fly.
            return Decision(v_from_mps, self.mode, tuple(conflicts))
        v_new = (float(advisory.v_new_mps[0]), float(advisory.v_new_mps[1]))
        self.mode = "resolving"
        self._v_cmd_mps = v_new
        self._since_s = t_s
        self._resolved_for = frozenset(in_conflict)
        return Decision(v_new, "resolving", tuple(conflicts), advisory=advisory)
