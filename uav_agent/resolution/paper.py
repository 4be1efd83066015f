"""The paper's resolution method (Tong et al. 2023, sec. 3.2 and 4), with prefer-right.

:func:`resolve` is the method on explicit arguments: the first strategy of the priority
(speed -> heading -> compound) that has a solution, solved exactly by
:class:`~uav_agent.resolution.geometry.ResolutionProblem`, else the maximin fallback.
:class:`PaperResolver` is the same method behind the :class:`~uav_agent.resolution.base.Resolver`
protocol, as the guidance uses it:

* it resolves against the whole cones (no look-ahead truncation) of every intruder that
  could come within reach during the look-ahead: the look-ahead decides *when* to act, not
  how far; truncated cones would accept a manoeuvre that merely pushes the entry time past
  the look-ahead, to be redone at the next tick;
* escalation: after a failed advisory the priority starts at the strategy after the
  failed one (see :meth:`PaperResolver.priority`);
* prefer-right: a left turn is replaced by a right turn up to ``RIGHT_TURN_ALLOWANCE``
  times as large (plus 2 deg) when one clears every cone (see :meth:`PaperResolver.prefer_right`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uav_agent import vo
from uav_agent.detection import ConflictInfo, IntruderSet
from uav_agent.resolution.base import (
    COSTS,
    STRATEGIES,
    Advisory,
    Cost,
    ResolverConfig,
    Strategy,
)
from uav_agent.resolution.geometry import ResolutionProblem

__all__ = ["RIGHT_TURN_ALLOWANCE", "PaperResolver", "resolve"]

FloatArray = NDArray[np.float64]

RIGHT_TURN_ALLOWANCE = 1.5
_RIGHT_TURN_STEPS = 720  # right-turn candidates in (0, limit]


def _check(
    *,
    radius_m: float,
    dv_max_mps: float,
    dheading_max_rad: float,
    k1: float,
    k2: float,
    cost: str,
    margin: float,
    lookahead_s: float,
    priority: Sequence[str],
) -> tuple[Cost, tuple[Strategy, ...]]:
    """Raise ValueError naming the parameter out of range; return (cost, priority) typed."""
    if not radius_m > 0.0 or not math.isfinite(radius_m):
        raise ValueError(f"radius_m must be finite and > 0, got {radius_m!r}")
    if not dv_max_mps >= 0.0 or not math.isfinite(dv_max_mps):
        raise ValueError(f"dv_max_mps must be finite and >= 0, got {dv_max_mps!r}")
    if not 0.0 <= dheading_max_rad < 0.5 * math.pi:
        raise ValueError(f"dheading_max_rad must satisfy 0 <= . < pi/2, got {dheading_max_rad!r}")
    if not (k1 >= 0.0 and k2 >= 0.0 and math.isfinite(k1 + k2)):
        raise ValueError(f"k1 and k2 must be finite and >= 0, got {k1!r}, {k2!r}")
    if cost not in COSTS:
        raise ValueError(f"cost must be one of {COSTS}, got {cost!r}")
    if not margin > 0.0 or not math.isfinite(margin):
        raise ValueError(f"margin must be finite and > 0, got {margin!r}")
    if not lookahead_s > 0.0:
        raise ValueError(f"lookahead_s must be > 0 (math.inf for none), got {lookahead_s!r}")
    order = tuple(priority)
    if not order or any(p not in STRATEGIES for p in order) or len(set(order)) != len(order):
        raise ValueError(f"priority must be distinct entries of {STRATEGIES}, got {priority!r}")
    return Cost(cost), tuple(Strategy(p) for p in order)


def _resolve_arrays(
    p_own: FloatArray,
    v_own: FloatArray,
    P: FloatArray,
    V: FloatArray,
    *,
    radius_m: float,
    dv_max_mps: float,
    dheading_max_rad: float,
    k1: float,
    k2: float,
    cost: Cost,
    margin: float,
    lookahead_s: float,
    order: tuple[Strategy, ...],
    speed_range: tuple[float, float] | None = None,
) -> Advisory:
    """:func:`resolve` on checked arguments: P, V (n, 2) intruder positions, velocities;
    ``speed_range`` as in :class:`~uav_agent.resolution.geometry.ResolutionProblem`."""
    r_res = radius_m * margin
    conflicts: tuple[int, ...] = ()

    def advisory(
        strategy: Strategy, dv: float, dh: float, problem: ResolutionProblem | None
    ) -> Advisory:
        if problem is None:
            w = v_own.copy()
            c = 0.0
            indices: tuple[int, ...] = ()
            rmin = math.inf
        else:
            w = problem.velocity(np.array(dv), np.array(dh))
            c = float(problem.cost(np.array(dv), np.array(dh)))
            rmin = float(problem.min_range(w[None, :])[0])
            indices = conflicts
        if strategy is Strategy.NONE:
            w = v_own.copy()
        w.setflags(write=False)
        return Advisory(
            strategy=strategy,
            dv_mps=dv,
            dheading_rad=dh,
            v_new_mps=w,
            cost=c,
            cost_kind=cost,
            conflict_indices=indices,
            min_range_m=rmin,
        )

    if len(P) == 0:
        return advisory(Strategy.NONE, 0.0, 0.0, None)
    problem = ResolutionProblem(
        p_own,
        v_own,
        P,
        V,
        radius_m=r_res,
        lookahead_s=lookahead_s,
        dv_max=dv_max_mps,
        dh_max=dheading_max_rad,
        k1=k1,
        k2=k2,
        cost=cost,
        speed_range=speed_range,
    )
    conflicts, needed = problem.conflicts_now(v_own)
    if not needed:
        return advisory(Strategy.NONE, 0.0, 0.0, problem)
    solvers = {
        Strategy.SPEED: problem.speed,
        Strategy.HEADING: problem.heading,
        Strategy.COMPOUND: problem.compound,
    }
    for strategy in order:
        solution = solvers[strategy]()
        if solution is not None:
            return advisory(strategy, solution[0], solution[1], problem)
    dv, dh = problem.maximin(order)
    return advisory(Strategy.INFEASIBLE, dv, dh, problem)


def resolve(
    p_own_m: ArrayLike,
    v_own_mps: ArrayLike,
    intruders: Sequence[tuple[ArrayLike, ArrayLike]],
    *,
    radius_m: float,
    dv_max_mps: float = 28.0,
    dheading_max_rad: float = math.pi / 4,
    k1: float = 0.4,
    k2: float = 0.6,
    cost: str = "paper",
    margin: float = 1.0,
    lookahead_s: float = math.inf,
    priority: Sequence[str] = ("speed", "heading", "compound"),
) -> Advisory:
    """Resolve the conflicts of own with ``intruders`` by a speed, heading or compound change.

    Args:
        p_own_m: own position (x east, y north), m.
        v_own_mps: own velocity, m/s; its norm and track are the s and h of the manoeuvre.
        intruders: sequence of ``(p_int_m, v_int_mps)`` 2-vector pairs (e.g. UKF predictions).
        radius_m: protected radius R, m; the resolution uses ``radius_m * margin``.
        dv_max_mps: largest speed change, m/s (paper: 28); also ``s + dv >= 0``.
        dheading_max_rad: largest heading change, rad, ``0 <= . < pi/2`` (paper: pi/4).
        k1, k2: compound cost weights, >= 0 (paper: 0.4, 0.6).
        cost: "paper" (``k1 |dv| + k2 tan|dh|``) or "normalised"
            (``k1 |dv| / dv_max + k2 tan|dh| / tan(dh_max)``).
        margin: resolution margin, > 0 (1 = the paper's minimal manoeuvre, leaving exactly R).
        lookahead_s: look-ahead T, s; ``math.inf`` for none (the paper). Cones are truncated
            the same way as in :func:`uav_agent.vo.detect`.
        priority: the strategies to try, in order (paper: speed, heading, compound).

    Returns:
        An :class:`Advisory`: "none" if the current velocity has no conflict at the
        resolution radius (an intruder already inside it counts only while the range is
        still closing), else the first strategy of ``priority`` with a solution, else
        "infeasible" with the maximin-range velocity.

    Raises:
        ValueError: a parameter out of its range (the message names the range).
    """
    cost_kind, order = _check(
        radius_m=radius_m,
        dv_max_mps=dv_max_mps,
        dheading_max_rad=dheading_max_rad,
        k1=k1,
        k2=k2,
        cost=cost,
        margin=margin,
        lookahead_s=lookahead_s,
        priority=priority,
    )
    p_own = np.asarray(p_own_m, dtype=np.float64)
    v_own = np.asarray(v_own_mps, dtype=np.float64)
    if p_own.shape != (2,) or v_own.shape != (2,):
        raise ValueError(
            f"p_own_m and v_own_mps must be 2-vectors, got {p_own.shape} and {v_own.shape}"
        )
    P = np.array([np.asarray(p, dtype=np.float64) for p, _ in intruders]).reshape(-1, 2)
    V = np.array([np.asarray(v, dtype=np.float64) for _, v in intruders]).reshape(-1, 2)
    if len(P) != len(intruders) or len(V) != len(intruders):
        raise ValueError("intruders must be a sequence of (p_int_m, v_int_mps) 2-vector pairs")
    return _resolve_arrays(
        p_own,
        v_own,
        P,
        V,
        radius_m=radius_m,
        dv_max_mps=dv_max_mps,
        dheading_max_rad=dheading_max_rad,
        k1=k1,
        k2=k2,
        cost=cost_kind,
        margin=margin,
        lookahead_s=lookahead_s,
        order=order,
    )


class PaperResolver:
    """The paper's method as the guidance uses it (see the module docstring).

    Stateless between calls: escalation comes in as ``escalate_from``.

    Raises:
        ValueError: at construction, a parameter of ``config`` out of its range.
    """

    def __init__(self, config: ResolverConfig) -> None:
        self.cost, self.order = _check(
            radius_m=config.radius_m,
            dv_max_mps=config.dv_max_mps,
            dheading_max_rad=config.dheading_max_rad,
            k1=config.k1,
            k2=config.k2,
            cost=config.cost,
            margin=config.margin,
            lookahead_s=config.lookahead_s,
            priority=config.priority,
        )
        self.config = config

    def priority(self, escalate_from: Strategy | None) -> tuple[Strategy, ...]:
        """The strategies to try: the configured order, escalated after a failed advisory.

        A conflict that comes back during a resolution, against an intruder the advisory
        was for, means the intruder manoeuvred too (two cooperating UAVs resolving against
        each other). Trying the same kind of manoeuvre again is how two UAVs on
        near-parallel tracks end up slowing down together for ever; so the next advisory
        starts at the strategy after the failed one in the priority order (speed ->
        heading -> compound), which, with right turns preferred, breaks the symmetry. The
        full order when there is none after it (or the failed one is not in the order).
        """
        order = self.order
        if escalate_from is not None and escalate_from in order:
            escalated = order[order.index(escalate_from) + 1 :]
            if escalated:
                return escalated
        return order

    def resolve(
        self,
        p_own_m: FloatArray,
        v_cmd_mps: FloatArray,
        intruders: IntruderSet,
        conflicts: Sequence[ConflictInfo],
        *,
        escalate_from: Strategy | None = None,
    ) -> Advisory:
        """The advisory against every intruder within reach during the look-ahead."""
        return self.resolve_against(p_own_m, v_cmd_mps, intruders, intruders, escalate_from)

    def relevant(
        self, p_own_m: FloatArray, v_cmd_mps: FloatArray, intruders: IntruderSet
    ) -> list[int]:
        """The rows of ``intruders`` that could come within ``R * margin`` during the
        look-ahead, the own at ``p_own_m`` flying at most ``|v_cmd_mps| + dv_max`` and each
        intruder its own speed: the ones whose cones the method resolves against."""
        cfg = self.config
        p0, p1 = float(p_own_m[0]), float(p_own_m[1])
        speed_bound = math.hypot(float(v_cmd_mps[0]), float(v_cmd_mps[1])) + cfg.dv_max_mps
        reach = cfg.radius_m * cfg.margin
        return [
            k
            for k, i in enumerate(intruders.intruders)
            if math.hypot(i.p_m[0] - p0, i.p_m[1] - p1)
            < reach + (speed_bound + math.hypot(*i.v_mps)) * cfg.lookahead_s
        ]

    def resolve_against(
        self,
        p_own_m: FloatArray,
        v_cmd_mps: FloatArray,
        intruders: IntruderSet,
        cones: IntruderSet,
        escalate_from: Strategy | None,
        speed_range_mps: tuple[float, float] | None = None,
    ) -> Advisory:
        """The paper's advisory, which intruders can matter decided on ``intruders``, the
        cones built from ``cones`` (the same intruders, in the same order, with the cone
        apex each is resolved against: their own velocity for this method, a shared one
        for the cooperative method). ``speed_range_mps`` (lo, hi), when given, the speeds
        the airframe flies: a speed manoeuvre must end inside them (this method gives
        None: its box is centred on the cruise speed, which the airframe's range is
        built around)."""
        cfg = self.config
        relevant = self.relevant(p_own_m, v_cmd_mps, intruders)
        P = cones.p_m[relevant].reshape(-1, 2)
        V = cones.v_mps[relevant].reshape(-1, 2)
        p_own = np.asarray(p_own_m, dtype=np.float64)
        v_own = np.asarray(v_cmd_mps, dtype=np.float64)
        advisory = _resolve_arrays(
            p_own,
            v_own,
            P,
            V,
            radius_m=cfg.radius_m,
            dv_max_mps=cfg.dv_max_mps,
            dheading_max_rad=cfg.dheading_max_rad,
            k1=cfg.k1,
            k2=cfg.k2,
            cost=self.cost,
            margin=cfg.margin,
            lookahead_s=math.inf,
            order=self.priority(escalate_from),
            speed_range=speed_range_mps,
        )
        if advisory.strategy is Strategy.HEADING and advisory.dheading_rad < 0.0:
            advisory = self.prefer_right(p_own, v_own, advisory, P, V)
        return advisory

    def prefer_right(
        self,
        p_own_m: FloatArray,
        v_from_mps: FloatArray,
        advisory: Advisory,
        P: FloatArray,
        V: FloatArray,
    ) -> Advisory:
        """The rules of the air: turn right unless the left turn is much smaller.

        In a near head-on both UAVs find a left and a right turn of almost the same
        size; tracking noise decides which is smaller, and if one picks left and
        the other right they turn toward the same side and stay in conflict. The
        smallest right turn on a grid of ``_RIGHT_TURN_STEPS`` steps up to
        ``RIGHT_TURN_ALLOWANCE`` times the left one (plus 2 deg) that clears every
        whole cone (radius R * margin) of the intruders P, V (n, 2) is taken instead;
        the left turn stays if none does.
        """
        cfg = self.config
        vx, vy = float(v_from_mps[0]), float(v_from_mps[1])
        speed = math.hypot(vx, vy)
        heading = math.atan2(vx, vy)
        left = abs(float(advisory.dheading_rad))
        limit = min(RIGHT_TURN_ALLOWANCE * left + math.radians(2.0), cfg.dheading_max_rad)
        dhs = np.linspace(0.0, limit, _RIGHT_TURN_STEPS + 1)[1:]
        # math.sin/cos per candidate: the same values as the scalar formula, bit for bit
        W = np.array(
            [[speed * math.sin(heading + dh), speed * math.cos(heading + dh)] for dh in dhs]
        ).reshape(-1, 2)
        D = P - np.asarray(p_own_m, dtype=np.float64)
        rel = W[:, None, :] - V[None, :, :]
        conflict, _ = vo.cone_mask(D[None, :, :], rel, cfg.radius_m * cfg.margin, math.inf)
        clear = np.flatnonzero(~conflict.any(axis=1))
        if len(clear) == 0:
            return advisory
        j = int(clear[0])
        dh = float(dhs[j])
        tan_ratio = 1.0 if self.cost is Cost.PAPER else 1.0 / math.tan(cfg.dheading_max_rad)
        cost = cfg.k2 * math.tan(dh) * tan_ratio
        v_new = W[j].copy()
        v_new.setflags(write=False)
        return replace(advisory, dheading_rad=dh, v_new_mps=v_new, cost=cost)
