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
- Escalation: a conflict that returns during a resolution, against an
  intruder the advisory was for, is resolved with the next strategy in the
  priority order (see `_priority`).
- Hysteresis: the UAV returns to `direct` only when every intruder it
  resolved against is past its closest approach (the paper: hold the
  resolution until the conflict is over, then fly direct to the goal), the
  direct-to-goal velocity is free of every cone enlarged by the margin
  (R * margin, a wider test than the one that triggers), and the advisory has
  been held at least `hold_s`. Without the first rule two cooperating UAVs
  both resume as soon as each one's own manoeuvre makes the direct course
  look clear, and so re-create the conflict a second later.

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
from dataclasses import dataclass, field, replace

import numpy as np

from uav_agent.resolution import Advisory, resolve
from uav_agent.vo import detect, detect_many, vertical_conflict

__all__ = ["Decision", "Guidance", "GuidanceConfig", "Intruder"]

RIGHT_TURN_ALLOWANCE = 1.5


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
    _last_strategy: str = "none"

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
        if not intruders:
            return []
        p_own = np.asarray(p_own_m, dtype=float)
        v_own = np.asarray(v_own_mps, dtype=float)
        p_int = np.array([i.p_m for i in intruders], dtype=float)
        v_int = np.array([i.v_mps for i in intruders], dtype=float)
        found = detect_many(
            p_own, v_own, p_int, v_int, radius_m=radius_m, lookahead_s=self.config.lookahead_s
        )
        conflicts = []
        for k in np.flatnonzero(found.conflict).tolist():
            intruder = intruders[k]
            if found.los[k] and float((p_int[k] - p_own) @ (v_int[k] - v_own)) >= 0.0:
                continue  # inside the radius but already opening: flying on is the cure
            t_in = max(float(found.t_in_s[k]), 0.0)
            t_out = max(float(found.t_out_s[k]), t_in)
            if not vertical_conflict(
                alt_own_m,
                vz_own_mps,
                intruder.alt_m,
                intruder.vz_mps,
                vertical_sep_m=self.config.vertical_m,
                t_window_s=(t_in, t_out),
            ):
                continue
            conflicts.append(
                ConflictInfo(
                    intruder.icao,
                    float(found.t_cpa_s[k]),
                    float(found.miss_m[k]),
                    bool(found.los[k]),
                )
            )
        return conflicts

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
        if (
            t_s - self._since_s >= cfg.hold_s
            and self._passed(p_own_m, intruders)
            and not self.conflicts(
                p_own_m,
                v_direct,
                alt_own_m,
                vz_own_mps,
                intruders,
                radius_m=cfg.radius_m * cfg.margin,
            )
        ):
            self.mode = "direct"
            self._resolved_for = frozenset()
            return Decision(v_direct, "direct", (), resumed=True)
        return Decision(self._v_cmd_mps, "resolving", ())

    def _priority(self, in_conflict: set[int]) -> tuple[str, ...]:
        """The strategies to try: the configured order, escalated on a failed advisory.

        A conflict that comes back during a resolution, against an intruder the
        advisory was for, means the intruder manoeuvred too (two cooperating
        UAVs resolving against each other). Trying the same kind of manoeuvre
        again is how two UAVs on near-parallel tracks end up slowing down
        together for ever; so the next advisory starts at the next strategy in
        the priority order (speed -> heading -> compound), which, with right
        turns preferred, breaks the symmetry.
        """
        order = self.config.priority
        if self.mode != "resolving" or not (in_conflict & self._resolved_for):
            return order
        if self._last_strategy in order:
            escalated = order[order.index(self._last_strategy) + 1 :]
            if escalated:
                return escalated
        return order

    def _passed(self, p_own_m: tuple[float, float], intruders: Sequence[Intruder]) -> bool:
        """Every intruder this resolution was for is gone or past its closest approach."""
        for i in intruders:
            if i.icao in self._resolved_for:
                rel_p = (i.p_m[0] - p_own_m[0], i.p_m[1] - p_own_m[1])
                rel_v = (i.v_mps[0] - self._v_cmd_mps[0], i.v_mps[1] - self._v_cmd_mps[1])
                if rel_p[0] * rel_v[0] + rel_p[1] * rel_v[1] < 0.0:
                    return False
        return True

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
        # The look-ahead decides *when* to act, not how far: cones truncated at the
        # look-ahead would accept a manoeuvre that merely pushes the entry time past
        # it (a few tenths of a m/s of slowing), to be redone next tick. So resolve
        # against the whole cones of every intruder that could come within reach
        # during the look-ahead.
        speed_bound = math.hypot(*v_from_mps) + cfg.dv_max_mps
        relevant = [
            i
            for i in intruders
            if math.hypot(i.p_m[0] - p_own_m[0], i.p_m[1] - p_own_m[1])
            < cfg.radius_m * cfg.margin + (speed_bound + math.hypot(*i.v_mps)) * cfg.lookahead_s
        ]
        advisory = resolve(
            np.asarray(p_own_m, dtype=float),
            np.asarray(v_from_mps, dtype=float),
            [(np.asarray(i.p_m, dtype=float), np.asarray(i.v_mps, dtype=float)) for i in relevant],
            radius_m=cfg.radius_m,
            dv_max_mps=cfg.dv_max_mps,
            dheading_max_rad=cfg.dheading_max_rad,
            k1=cfg.k1,
            k2=cfg.k2,
            cost=cfg.cost,
            margin=cfg.margin,
            lookahead_s=math.inf,
            priority=self._priority(in_conflict),
        )
        if advisory.strategy == "heading" and advisory.dheading_rad < 0.0:
            advisory = self._prefer_right(p_own_m, v_from_mps, advisory, relevant)
        if advisory.strategy == "none":
            # Conflict at R but not at R * margin cannot happen for the same
            # velocity; keep flying what we fly.
            return Decision(v_from_mps, self.mode, tuple(conflicts))
        v_new = (float(advisory.v_new_mps[0]), float(advisory.v_new_mps[1]))
        self._resolved_for = (
            self._resolved_for | in_conflict if self.mode == "resolving" else frozenset(in_conflict)
        )
        self.mode = "resolving"
        self._v_cmd_mps = v_new
        self._since_s = t_s
        self._last_strategy = advisory.strategy
        return Decision(v_new, "resolving", tuple(conflicts), advisory=advisory)

    def _prefer_right(
        self,
        p_own_m: tuple[float, float],
        v_from_mps: tuple[float, float],
        advisory: Advisory,
        intruders: Sequence[Intruder],
    ) -> Advisory:
        """The rules of the air: turn right unless the left turn is much smaller.

        In a near head-on both UAVs find a left and a right turn of almost the same
        size; tracking noise decides which is smaller, and if one picks left and
        the other right they turn toward the same side and stay in conflict. A
        right turn up to `RIGHT_TURN_ALLOWANCE` times the left one (plus 2 deg)
        is taken instead, when it clears every cone.
        """
        cfg = self.config
        speed = math.hypot(*v_from_mps)
        heading = math.atan2(v_from_mps[0], v_from_mps[1])
        left = abs(float(advisory.dheading_rad))
        limit = min(RIGHT_TURN_ALLOWANCE * left + math.radians(2.0), cfg.dheading_max_rad)
        p_own = np.asarray(p_own_m, dtype=float)
        radius = cfg.radius_m * cfg.margin
        for dh in np.linspace(0.0, limit, 721)[1:]:
            v = np.array([speed * math.sin(heading + dh), speed * math.cos(heading + dh)])
            if all(
                detect(
                    p_own,
                    v,
                    np.asarray(i.p_m, dtype=float),
                    np.asarray(i.v_mps, dtype=float),
                    radius_m=radius,
                )
                is None
                for i in intruders
            ):
                tan_ratio = 1.0 if cfg.cost == "paper" else 1.0 / math.tan(cfg.dheading_max_rad)
                cost = cfg.k2 * math.tan(dh) * tan_ratio
                return replace(advisory, dheading_rad=float(dh), v_new_mps=v, cost=cost)
        return advisory
