"""Guidance: fly to the goal, leave it for a resolution, come back when it is safe.

Two modes, as in the paper (section 4): `direct` (the velocity command points at
the goal at cruise speed) and `resolving` (the velocity command is the
resolution advisory, fixed in space). The guidance decides *when*; what to fly
instead is the resolution method's (`uav_agent.resolution`, chosen by
`GuidanceConfig.method`), and which intruders are in conflict the detector's
(`uav_agent.detection`). The rules:

- In `direct`, every tick the detector tests the direct-to-goal velocity
  against every track's predicted state (VO cone with the protected radius R
  and the look-ahead, plus the vertical window). A conflict asks the resolver
  for an advisory, and the mode becomes `resolving` (an advisory of strategy
  "none" keeps the command and the mode).
- In `resolving`, the advisory velocity is re-tested every tick with radius R;
  a new or changed conflict re-resolves from the current command.
- Escalation: a conflict that returns during a resolution, against an
  intruder the advisory was for, is passed to the resolver as a failed
  advisory (`escalate_from`, its strategy); the paper's method then starts at
  the next strategy in its priority order.
- Hysteresis: the UAV returns to `direct` only when every intruder it
  resolved against is past its closest approach (the paper: hold the
  resolution until the conflict is over, then fly direct to the goal), the
  direct-to-goal velocity is free of every cone enlarged by the margin
  (R * margin, a wider test than the one that triggers), and the advisory has
  been held at least `hold_s`. Without the first rule two cooperating UAVs
  both resume as soon as each one's own manoeuvre makes the direct course
  look clear, and so re-create the conflict a second later.

How a method is driven. The rules above are the paper's ("decide and hold"),
and every method without a rule of its own gets them. Two kinds of method have
one (``uav_agent.resolution``'s protocols):

- a `Releasing` method (MVP) is held like the paper's, but resumes by its own
  rule (BlueSky's PastCPA, every intruder it resolved against released) once
  the held command is conflict-free and `hold_s` has passed, without the
  direct-course test (as in BlueSky: a conflict of the direct course is
  detected and resolved again at the next tick);
- a `Steering` method (ORCA, the cooperative method) is recomputed at every tick
  of a resolution: a conflict of the direct-to-goal velocity starts it, each
  tick it steers from the own velocity towards the direct-to-goal velocity (the
  preferred velocity and the centre of its box) against every intruder not
  vertically separated within the look-ahead, and it resumes when the direct
  course is free of every cone enlarged by the margin and `hold_s` has passed. A
  resolution event is made when it starts and whenever a new intruder comes into
  conflict, not at every tick.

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
from enum import StrEnum

import numpy as np

from uav_agent.detection import ConflictInfo, Detector, DetectorConfig, Intruder, IntruderSet
from uav_agent.resolution import (
    Advisory,
    Cost,
    Releasing,
    ResolutionMethod,
    Resolver,
    ResolverConfig,
    Steering,
    Strategy,
    make_resolver,
)

__all__ = ["ConflictInfo", "Decision", "Guidance", "GuidanceConfig", "Intruder", "Mode"]


class Mode(StrEnum):
    """What the velocity command is: direct to the goal, or a resolution advisory."""

    DIRECT = "direct"
    RESOLVING = "resolving"


@dataclass(frozen=True)
class GuidanceConfig:
    """Separation, detection and resolution parameters of one UAV's guidance.

    ``radius_m``, ``vertical_m`` and ``lookahead_s`` configure the detector; the rest
    (with ``radius_m`` and ``lookahead_s``) the resolution method ``method``
    (``mvp_mode`` and ``orca_tau_s`` only the methods of those names, see
    :class:`~uav_agent.resolution.ResolverConfig`); ``hold_s`` is the shortest time an
    advisory is held before a resume.
    """

    radius_m: float = 10_000.0
    vertical_m: float = 304.8
    lookahead_s: float = 300.0
    dv_max_mps: float = 28.0
    dheading_max_rad: float = math.pi / 4
    k1: float = 0.4
    k2: float = 0.6
    cost: Cost = Cost.PAPER
    margin: float = 1.1
    priority: tuple[Strategy, ...] = (Strategy.SPEED, Strategy.HEADING, Strategy.COMPOUND)
    hold_s: float = 10.0
    method: ResolutionMethod = ResolutionMethod.PAPER
    mvp_mode: str = "combined"
    orca_tau_s: float | None = None

    def detector_config(self) -> DetectorConfig:
        """The detector's part of this config."""
        return DetectorConfig(
            radius_m=self.radius_m, vertical_sep_m=self.vertical_m, lookahead_s=self.lookahead_s
        )

    def resolver_config(self) -> ResolverConfig:
        """The resolution method's part of this config."""
        return ResolverConfig(
            radius_m=self.radius_m,
            lookahead_s=self.lookahead_s,
            dv_max_mps=self.dv_max_mps,
            dheading_max_rad=self.dheading_max_rad,
            k1=self.k1,
            k2=self.k2,
            cost=self.cost,
            margin=self.margin,
            priority=self.priority,
            mvp_mode=self.mvp_mode,
            orca_tau_s=self.orca_tau_s,
        )


@dataclass(frozen=True)
class Decision:
    """The velocity to fly and what changed this tick."""

    v_cmd_mps: tuple[float, float]
    mode: Mode
    conflicts: tuple[ConflictInfo, ...]
    advisory: Advisory | None = None  # set when a new resolution was made this tick
    resumed: bool = False  # set when the UAV went back to direct this tick


@dataclass
class Guidance:
    """The guidance state machine of one UAV (see the module docstring)."""

    config: GuidanceConfig
    cruise_speed_mps: float
    mode: Mode = Mode.DIRECT
    _v_cmd_mps: tuple[float, float] = (0.0, 0.0)
    _since_s: float = -math.inf
    _resolved_for: frozenset[int] = field(default_factory=frozenset)
    _last_strategy: Strategy = Strategy.NONE
    _detector: Detector = field(init=False, repr=False)
    _resolver: Resolver = field(init=False, repr=False)
    _releasing: Releasing | None = field(init=False, repr=False, default=None)
    _steering: Steering | None = field(init=False, repr=False, default=None)

    def __post_init__(self) -> None:
        self._detector = Detector(self.config.detector_config())
        self._resolver = make_resolver(self.config.method, self.config.resolver_config())
        if isinstance(self._resolver, Steering):
            self._steering = self._resolver
        elif isinstance(self._resolver, Releasing):
            self._releasing = self._resolver

    def decide(
        self,
        t_s: float,
        p_own_m: tuple[float, float],
        v_own_mps: tuple[float, float],
        alt_own_m: float,
        vz_own_mps: float,
        goal_m: tuple[float, float],
        intruders: Sequence[Intruder],
        v_pref_mps: tuple[float, float] | None = None,
        *,
        cooperative: frozenset[int] = frozenset(),
    ) -> Decision:
        """The velocity command at time ``t_s`` for own at ``p_own_m`` with these intruders.

        The course it leaves for a resolution and comes back to is direct to
        ``goal_m`` at cruise speed, or ``v_pref_mps`` when given (a hold at the goal).
        ``cooperative``: the intruders known to run the cooperative method (used by that
        method only: their cones are hybrid reciprocal ones, see
        :mod:`uav_agent.resolution.cooperative`).
        """
        cfg = self.config
        detect = self._detector.detect
        intr = IntruderSet.of(intruders)
        to_goal = (goal_m[0] - p_own_m[0], goal_m[1] - p_own_m[1])
        dist = math.hypot(*to_goal)
        if v_pref_mps is not None:
            v_direct = v_pref_mps
        elif dist > 0:
            v_direct = (
                self.cruise_speed_mps * to_goal[0] / dist,
                self.cruise_speed_mps * to_goal[1] / dist,
            )
        else:
            v_direct = (0.0, 0.0)
        if self._steering is not None:
            return self._steer(
                self._steering,
                t_s,
                p_own_m,
                v_own_mps,
                alt_own_m,
                vz_own_mps,
                v_direct,
                intr,
                cooperative,
            )
        if self.mode == Mode.DIRECT:
            conflicts = detect(p_own_m, v_direct, alt_own_m, vz_own_mps, intr)
            if not conflicts:
                return Decision(v_direct, Mode.DIRECT, ())
            return self._resolve(t_s, p_own_m, v_direct, conflicts, intr)

        # resolving
        conflicts = detect(p_own_m, self._v_cmd_mps, alt_own_m, vz_own_mps, intr)
        if conflicts:
            return self._resolve(t_s, p_own_m, self._v_cmd_mps, conflicts, intr)
        if self._releasing is not None:
            if t_s - self._since_s >= cfg.hold_s and self._releasing.released(
                np.asarray(p_own_m, dtype=np.float64),
                np.asarray(self._v_cmd_mps, dtype=np.float64),
                IntruderSet.of([i for i in intruders if i.icao in self._resolved_for]),
            ):
                return self._resume(v_direct)
            return Decision(self._v_cmd_mps, Mode.RESOLVING, ())
        if (
            t_s - self._since_s >= cfg.hold_s
            and self._passed(p_own_m, intruders)
            and not detect(
                p_own_m,
                v_direct,
                alt_own_m,
                vz_own_mps,
                intr,
                radius_m=cfg.radius_m * cfg.margin,
            )
        ):
            return self._resume(v_direct)
        return Decision(self._v_cmd_mps, Mode.RESOLVING, ())

    def _resume(self, v_direct: tuple[float, float]) -> Decision:
        self.mode = Mode.DIRECT
        self._resolved_for = frozenset()
        return Decision(v_direct, Mode.DIRECT, (), resumed=True)

    def _steer(
        self,
        steering: Steering,
        t_s: float,
        p_own_m: tuple[float, float],
        v_own_mps: tuple[float, float],
        alt_own_m: float,
        vz_own_mps: float,
        v_direct: tuple[float, float],
        intruders: IntruderSet,
        cooperative: frozenset[int],
    ) -> Decision:
        """A tick of a method recomputed every tick (see the module docstring)."""
        cfg = self.config
        detect = self._detector.detect
        conflicts = detect(p_own_m, v_direct, alt_own_m, vz_own_mps, intruders)
        if self.mode == Mode.DIRECT and not conflicts:
            return Decision(v_direct, Mode.DIRECT, ())
        if (
            self.mode == Mode.RESOLVING
            and t_s - self._since_s >= cfg.hold_s
            and not detect(
                p_own_m,
                v_direct,
                alt_own_m,
                vz_own_mps,
                intruders,
                radius_m=cfg.radius_m * cfg.margin,
            )
        ):
            return self._resume(v_direct)
        advisory = steering.steer(
            np.asarray(p_own_m, dtype=np.float64),
            np.asarray(v_own_mps, dtype=np.float64),
            np.asarray(v_direct, dtype=np.float64),
            self._vertical_neighbours(alt_own_m, vz_own_mps, intruders),
            cooperative=cooperative,
            v_prev_mps=np.asarray(self._v_cmd_mps) if self.mode == Mode.RESOLVING else None,
        )
        in_conflict = frozenset(c.icao for c in conflicts)
        if self.mode == Mode.DIRECT:
            if advisory.strategy == Strategy.NONE:
                return Decision(v_direct, Mode.DIRECT, conflicts)
            self.mode = Mode.RESOLVING
            self._since_s = t_s
            self._resolved_for = frozenset()
        new = in_conflict - self._resolved_for
        self._resolved_for |= in_conflict
        v_new = (float(advisory.v_new_mps[0]), float(advisory.v_new_mps[1]))
        self._v_cmd_mps = v_new
        self._last_strategy = advisory.strategy
        return Decision(v_new, Mode.RESOLVING, conflicts, advisory=advisory if new else None)

    def _vertical_neighbours(
        self, alt_own_m: float, vz_own_mps: float, intruders: IntruderSet
    ) -> IntruderSet:
        """The intruders vertically closer than the separation at some time of the look-ahead."""
        if len(intruders) == 0:
            return intruders
        cfg = self.config
        dz0 = intruders.alt_m - float(alt_own_m)
        vz = intruders.vz_mps - float(vz_own_mps)
        horizon = cfg.lookahead_s if math.isfinite(cfg.lookahead_s) else 1e9
        with np.errstate(divide="ignore", invalid="ignore"):
            t_star = np.where(vz == 0.0, 0.0, np.clip(-dz0 / vz, 0.0, horizon))
        close = np.abs(dz0 + vz * t_star) < cfg.vertical_m
        if bool(close.all()):
            return intruders
        return IntruderSet.of([i for i, c in zip(intruders.intruders, close, strict=True) if c])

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
        conflicts: tuple[ConflictInfo, ...],
        intruders: IntruderSet,
    ) -> Decision:
        in_conflict = {c.icao for c in conflicts}
        # escalation: a conflict back during a resolution against an intruder it was for
        failed = self.mode == Mode.RESOLVING and bool(in_conflict & self._resolved_for)
        p_own = np.asarray(p_own_m, dtype=np.float64)
        v_from = np.asarray(v_from_mps, dtype=np.float64)
        escalate_from = self._last_strategy if failed else None
        advisory = self._resolver.resolve(
            p_own, v_from, intruders, conflicts, escalate_from=escalate_from
        )
        if advisory.strategy == Strategy.NONE:
            # Conflict at R but not at R * margin cannot happen for the same
            # velocity; keep flying what we fly.
            return Decision(v_from_mps, self.mode, conflicts)
        v_new = (float(advisory.v_new_mps[0]), float(advisory.v_new_mps[1]))
        self._resolved_for = (
            self._resolved_for | in_conflict
            if self.mode == Mode.RESOLVING
            else frozenset(in_conflict)
        )
        self.mode = Mode.RESOLVING
        self._v_cmd_mps = v_new
        self._since_s = t_s
        self._last_strategy = advisory.strategy
        return Decision(v_new, Mode.RESOLVING, conflicts, advisory=advisory)
