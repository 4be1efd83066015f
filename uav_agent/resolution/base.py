"""What every resolution method shares: the names, the advisory, the config, the protocol.

A resolution method turns the own state, the intruder estimates and the conflicts the
detector found into an :class:`Advisory`: the velocity to fly instead of the current
command. Methods are selected by name (:class:`ResolutionMethod`, see
:func:`uav_agent.resolution.make_resolver`); the guidance decides when to call one and
when to resume the direct course, a method only says what to fly. :class:`NoneResolver`
is the base case: it returns the command unchanged, which switches avoidance off.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from uav_agent.detection import ConflictInfo, IntruderSet

__all__ = [
    "COSTS",
    "STRATEGIES",
    "Advisory",
    "Cost",
    "NoneResolver",
    "ResolutionMethod",
    "Resolver",
    "ResolverConfig",
    "Strategy",
]

FloatArray = NDArray[np.float64]


class Strategy(StrEnum):
    """The kind of manoeuvre an advisory asks for."""

    NONE = "none"
    SPEED = "speed"
    HEADING = "heading"
    COMPOUND = "compound"
    INFEASIBLE = "infeasible"


class Cost(StrEnum):
    """How the compound cost weighs a speed change against a heading change."""

    PAPER = "paper"  # k1 |dv| + k2 tan|dh| (eq. 32)
    NORMALISED = "normalised"  # k1 |dv| / dv_max + k2 tan|dh| / tan(dh_max)


class ResolutionMethod(StrEnum):
    """The resolution methods :func:`uav_agent.resolution.make_resolver` can build."""

    NONE = "none"  # no avoidance: the command is flown unchanged
    PAPER = "paper"  # Tong et al. 2023: speed -> heading -> compound, prefer right
    COOPERATIVE = "cooperative"  # the paper's method on reciprocal cones with cooperating UAVs


# the names of the strategies a priority may list, and of the costs (plain strings)
STRATEGIES: tuple[str, ...] = tuple(
    s.value for s in (Strategy.SPEED, Strategy.HEADING, Strategy.COMPOUND)
)
COSTS: tuple[str, ...] = tuple(c.value for c in Cost)


@dataclass(frozen=True, eq=False)
class Advisory:
    """A resolution advisory.

    Attributes:
        strategy: the manoeuvre; NONE when no resolution is needed (or the method is off).
        dv_mps: speed change, m/s.
        dheading_rad: heading change, rad, clockwise positive (a right turn).
        v_new_mps: commanded velocity ``(s + dv) * (sin(h + dh), cos(h + dh))``, m/s, (2,).
        cost: the compound cost of (dv_mps, dheading_rad) in ``cost_kind``, whatever the
            strategy (0 for NONE).
        cost_kind: the cost the method was configured with.
        conflict_indices: indices of the intruders for which ``vo.detect`` reports a conflict
            at the current velocity (loss of separation included, even when diverging).
        min_range_m: smallest predicted range to any intruder within the look-ahead when
            flying ``v_new_mps`` straight, m (inf without intruders).
    """

    strategy: Strategy
    dv_mps: float
    dheading_rad: float
    v_new_mps: FloatArray
    cost: float
    cost_kind: Cost
    conflict_indices: tuple[int, ...]
    min_range_m: float


@dataclass(frozen=True)
class ResolverConfig:
    """The parameters a resolution method may use (each method reads what it needs).

    Attributes:
        radius_m: protected radius R, m; resolutions keep ``radius_m * margin``.
        lookahead_s: detection look-ahead, s (decides which intruders can matter).
        dv_max_mps: largest speed change, m/s.
        dheading_max_rad: largest heading change, rad.
        k1, k2: compound cost weights.
        cost: how the compound cost is formed.
        margin: resolution margin, > 0 (1 = the minimal manoeuvre).
        priority: the strategies to try, in order.
    """

    radius_m: float = 10_000.0
    lookahead_s: float = 300.0
    dv_max_mps: float = 28.0
    dheading_max_rad: float = math.pi / 4
    k1: float = 0.4
    k2: float = 0.6
    cost: Cost = Cost.PAPER
    margin: float = 1.1
    priority: tuple[Strategy, ...] = (Strategy.SPEED, Strategy.HEADING, Strategy.COMPOUND)


class Resolver(Protocol):
    """A resolution method: what to fly instead of the current command."""

    def resolve(
        self,
        p_own_m: FloatArray,
        v_cmd_mps: FloatArray,
        intruders: IntruderSet,
        conflicts: Sequence[ConflictInfo],
        *,
        escalate_from: Strategy | None = None,
    ) -> Advisory:
        """The advisory for own at ``p_own_m`` (2,) commanding ``v_cmd_mps`` (2,).

        ``intruders`` are the current estimates of every intruder, ``conflicts`` the ones
        the detector found for ``v_cmd_mps`` (non-empty). ``escalate_from`` is the strategy
        of the advisory that just failed (a conflict came back against an intruder it was
        for), None otherwise; a method may use it to try a different manoeuvre. An advisory
        with strategy NONE means: keep flying ``v_cmd_mps``.
        """
        ...


class NoneResolver:
    """No avoidance: every call returns the command unchanged (strategy NONE)."""

    def __init__(self, config: ResolverConfig) -> None:
        self.config = config

    def resolve(
        self,
        p_own_m: FloatArray,
        v_cmd_mps: FloatArray,
        intruders: IntruderSet,
        conflicts: Sequence[ConflictInfo],
        *,
        escalate_from: Strategy | None = None,
    ) -> Advisory:
        """The unchanged command ``v_cmd_mps`` as a NONE advisory."""
        w = np.array(v_cmd_mps, dtype=np.float64)
        w.setflags(write=False)
        return Advisory(
            strategy=Strategy.NONE,
            dv_mps=0.0,
            dheading_rad=0.0,
            v_new_mps=w,
            cost=0.0,
            cost_kind=Cost(self.config.cost),
            conflict_indices=(),
            min_range_m=math.inf,
        )
