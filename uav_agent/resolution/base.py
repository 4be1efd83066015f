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
from collections.abc import Sequence, Set
from dataclasses import dataclass
from enum import StrEnum
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from uav_agent.detection import ConflictInfo, IntruderSet

__all__ = [
    "COSTS",
    "STRATEGIES",
    "Advisory",
    "Cost",
    "NoneResolver",
    "Releasing",
    "ResolutionMethod",
    "Resolver",
    "ResolverConfig",
    "Steering",
    "Strategy",
    "compound_cost",
    "make_advisory",
    "min_range_m",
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
    MVP = "mvp"  # BlueSky's Modified Voltage Potential, resumed past CPA
    ORCA = "orca"  # optimal reciprocal collision avoidance, recomputed every tick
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
        mvp_mode: the part of the MVP velocity the ``mvp`` method flies: "speed",
            "heading" or "combined" (BlueSky's swresospd / swresohdg / both).
        orca_tau_s: the ``orca`` method's time horizon, s, > 0; None for the look-ahead.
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
    mvp_mode: str = "combined"
    orca_tau_s: float | None = None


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


@runtime_checkable
class Releasing(Protocol):
    """A method with its own resume rule (MVP's past-CPA release, as BlueSky has it).

    The guidance holds such a method's advisory like any other, but goes back to the
    direct course when :meth:`released` says so, instead of testing the direct course.
    """

    def released(self, p_own_m: FloatArray, v_cmd_mps: FloatArray, intruders: IntruderSet) -> bool:
        """Whether own at ``p_own_m`` flying ``v_cmd_mps`` may stop avoiding ``intruders``.

        ``intruders`` are the current estimates of the intruders the resolution was for
        (those without an estimate any more are not passed; an empty set is released).
        """
        ...


@runtime_checkable
class Steering(Protocol):
    """A method that is recomputed every tick while it is engaged (ORCA, cooperative).

    It steers from the own velocity now towards a preferred velocity; the guidance calls
    :meth:`steer` at every tick of a resolution instead of holding one advisory.
    """

    def steer(
        self,
        p_own_m: FloatArray,
        v_own_mps: FloatArray,
        v_pref_mps: FloatArray,
        intruders: IntruderSet,
        *,
        cooperative: Set[int] = frozenset(),
        v_prev_mps: FloatArray | None = None,
    ) -> Advisory:
        """The velocity to fly now, for own at ``p_own_m`` flying ``v_own_mps`` (2,).

        ``v_pref_mps`` is where it wants to go (the direct-to-goal velocity), which is
        also the centre of the manoeuvre box; ``intruders`` are the neighbours to avoid
        (the caller leaves out the vertically separated ones); ``cooperative`` the ones
        known to run the cooperative method (a method that cannot tell, or assumes
        everyone shares, ignores it); ``v_prev_mps`` the command of the previous tick of
        this resolution (None at its start), for a method with hysteresis.
        """
        ...


def compound_cost(config: ResolverConfig, dv_mps: float, dheading_rad: float) -> float:
    """The compound cost of ``(dv_mps, dheading_rad)`` in ``config.cost`` (see :class:`Cost`)."""
    tan_dh = math.tan(min(abs(dheading_rad), 0.5 * math.pi))
    if Cost(config.cost) is Cost.PAPER:
        return config.k1 * abs(dv_mps) + config.k2 * tan_dh
    return config.k1 * abs(dv_mps) / config.dv_max_mps + config.k2 * tan_dh / math.tan(
        config.dheading_max_rad
    )


def min_range_m(
    p_own_m: FloatArray, w_mps: FloatArray, P: FloatArray, V: FloatArray, lookahead_s: float
) -> float:
    """Smallest predicted range to intruders P, V (n, 2) within the look-ahead, flying ``w``.

    Straight flight of own and intruders; inf without intruders.
    """
    if len(P) == 0:
        return math.inf
    D = P - np.asarray(p_own_m, dtype=np.float64)
    rel = np.asarray(w_mps, dtype=np.float64)[None, :] - V
    vv = rel[:, 0] ** 2 + rel[:, 1] ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(vv > 0.0, (D[:, 0] * rel[:, 0] + D[:, 1] * rel[:, 1]) / vv, 0.0)
    t = np.minimum(np.maximum(t, 0.0), lookahead_s)
    miss = D - rel * t[:, None]
    return float(np.hypot(miss[:, 0], miss[:, 1]).min())


def make_advisory(
    config: ResolverConfig,
    strategy: Strategy,
    p_own_m: FloatArray,
    v_from_mps: FloatArray,
    v_new_mps: FloatArray,
    conflict_indices: tuple[int, ...],
    intruders: IntruderSet,
) -> Advisory:
    """The advisory of a method that computed ``v_new_mps`` from ``v_from_mps`` (both (2,)),
    own at ``p_own_m``.

    ``dv_mps`` and ``dheading_rad`` are the ground-speed and track changes between the two
    (a hovering ``v_from`` has track 0, north); the cost is :func:`compound_cost` of them,
    ``min_range_m`` :func:`min_range_m` against every intruder of ``intruders`` within the
    look-ahead. A NONE strategy flies ``v_from_mps`` unchanged.
    """
    v_from = np.asarray(v_from_mps, dtype=np.float64)
    w = np.array(v_from if strategy is Strategy.NONE else v_new_mps, dtype=np.float64)
    w.setflags(write=False)
    s = math.hypot(float(v_from[0]), float(v_from[1]))
    h = math.atan2(float(v_from[0]), float(v_from[1])) if s > 0.0 else 0.0
    s_new = math.hypot(float(w[0]), float(w[1]))
    h_new = math.atan2(float(w[0]), float(w[1])) if s_new > 0.0 else h
    dv = s_new - s
    dh = (h_new - h + math.pi) % (2.0 * math.pi) - math.pi
    none = strategy is Strategy.NONE
    return Advisory(
        strategy=strategy,
        dv_mps=0.0 if none else dv,
        dheading_rad=0.0 if none else dh,
        v_new_mps=w,
        cost=0.0 if none else compound_cost(config, dv, dh),
        cost_kind=Cost(config.cost),
        conflict_indices=conflict_indices,
        min_range_m=min_range_m(p_own_m, w, intruders.p_m, intruders.v_mps, config.lookahead_s),
    )
