"""A cooperative variant of the paper's method: hybrid reciprocal cones, steered every tick.

The paper's method resolves every conflict as if the other aircraft held its course, and
holds its advisory, fixed in space, until the conflict is over. Both fail in a crowd:
when two UAVs that both run it meet, each one takes the whole manoeuvre (twice what is
needed), every UAV's over-reaction becomes the next UAV's conflict, and an advisory held
for minutes among many intruders flies a UAV away from its goal. The cooperative method
keeps the paper's cones, its exact solution and its priority (speed -> heading ->
compound, prefer-right) and changes two things:

* **Hybrid reciprocal cones.** An intruder that broadcasts the emitter category of a UAV
  running this method (:data:`UAV_EMITTER`, ADS-B category B6 "unmanned aerial vehicle"
  in its identification message) is assumed to take its share of the manoeuvre when the
  two pass each other on the right of the line of sight: its cone's right leg is the
  reciprocal cone's (apex ``v_int + share * (v_own - v_int)``, ``share`` = 1/2, the mean
  velocity of van den Berg et al. 2008's reciprocal velocity obstacle, with ``v_own`` the
  own *flown* velocity) and its left leg the paper cone's (apex ``v_int``): the hybrid
  reciprocal velocity obstacle of Snape et al. 2011, with the shared side fixed
  (:meth:`CooperativeResolver.hybrid_set`). Every other intruder (scripted traffic,
  manned aircraft, a UAV whose identification has not been heard yet) gets the paper's
  cone: full responsibility.
* **Steered, not held** (a :class:`~uav_agent.resolution.base.Steering` method, like
  ORCA). While a resolution is engaged, the advisory is solved again at every tick from
  the direct-to-goal velocity, against the whole cones (radius ``R * margin``) of every
  intruder that could come within reach during the look-ahead, with a hysteresis against
  switching sides (:meth:`CooperativeResolver.steer`). The manoeuvre box is always
  centred on the current goal bearing, so a UAV kept off its course for minutes flies a
  spiral that still closes on its goal, and it takes back each part of its manoeuvre as
  soon as the cones let it. When no velocity of that box clears every cone, the paper's
  own box is tried, around the flown velocity (the paper resolves from the velocity being
  flown): a UAV that the crowd has already turned away keeps turning away, up to
  ``dheading_max`` from its present course, instead of flying the least bad velocity of
  the box around its goal bearing.

Why both. Steering needs reciprocity: with full responsibility both UAVs of a pair turn
away, see the direct course clear at the next tick, turn back, and oscillate into each
other (the classic velocity-obstacle oscillation that reciprocal velocity obstacles were
made for). The plain reciprocal cone still swings, because it moves with the own velocity
and the other side becomes the nearer one; sharing one fixed side, the same for both UAVs
of a pair, converges. Where the own velocity has settled on the command, the reciprocal
test is the paper's test on the true relative velocity, so a partner that does not turn
is cleared alone. The experiments behind these choices: ``docs/crowd-experiments.md``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence, Set
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from uav_agent import vo
from uav_agent.detection import ConflictInfo, IntruderSet
from uav_agent.resolution.base import Advisory, ResolverConfig, Strategy, make_advisory
from uav_agent.resolution.paper import PaperResolver

__all__ = ["SHARE", "UAV_EMITTER", "CooperativeResolver", "cooperating"]

FloatArray = NDArray[np.float64]

UAV_EMITTER: tuple[int, int] = (3, 6)
"""(typecode, category) a UAV running the cooperative method broadcasts: set B, category 6,
"unmanned aerial vehicle" (DO-260B emitter category B6)."""

SHARE = 0.5
"""The part of a pairwise manoeuvre each cooperating UAV takes."""


def cooperating(emitters: dict[int, tuple[int, int] | None]) -> frozenset[int]:
    """The addresses whose identification says they run the cooperative method."""
    return frozenset(icao for icao, e in emitters.items() if e == UAV_EMITTER)


class CooperativeResolver:
    """The paper's method on hybrid reciprocal cones for cooperating intruders, steered
    every tick (module docstring).

    Stateless between calls, like :class:`~uav_agent.resolution.paper.PaperResolver`:
    the guidance drives it as a :class:`~uav_agent.resolution.base.Steering` method
    (:meth:`steer` at every tick of a resolution, with the previous tick's command).
    Without ``cooperative`` (the plain :class:`~uav_agent.resolution.base.Resolver`
    protocol call) one call is the paper's advisory.

    Raises:
        ValueError: at construction, a parameter of ``config`` out of its range.
    """

    def __init__(self, config: ResolverConfig, share: float = SHARE) -> None:
        if not 0.0 < share <= 1.0:
            raise ValueError(f"share must satisfy 0 < . <= 1, got {share!r}")
        self.config = config
        self.share = share
        self._paper = PaperResolver(config)

    def hybrid_set(
        self,
        intruders: IntruderSet,
        p_own_m: FloatArray,
        v_own_mps: FloatArray,
        cooperative: Set[int],
    ) -> IntruderSet:
        """``intruders`` with each cooperating one's velocity moved to its hybrid apex.

        The hybrid reciprocal cone (Snape et al. 2011, "The hybrid reciprocal velocity
        obstacle") of a cooperating intruder has the reciprocal cone's right leg (apex
        ``v_int + share * (v_own - v_int)``) and the paper cone's left leg (apex
        ``v_int``), both cones of radius ``R * margin``: passing the intruder on the right
        of the line of sight costs the own ``share`` of the manoeuvre, passing on the left
        the whole. Its apex is where the lines of those two legs meet. "Right of the line
        of sight" is the same side for both UAVs of a pair (a half-turn of the plane keeps
        sides), so two cooperating UAVs agree on the side they share, and a right turn
        head-on is the cheap one for both (the rules of the air). Inside ``R * margin``
        (no cone) the apex is the reciprocal one.
        """
        if not cooperative:
            return intruders
        reach = self.config.radius_m * self.config.margin
        ox, oy = float(p_own_m[0]), float(p_own_m[1])
        vx, vy = float(v_own_mps[0]), float(v_own_mps[1])
        s = self.share
        out = []
        for i in intruders.intruders:
            if i.icao not in cooperative:
                out.append(i)
                continue
            ax, ay = i.v_mps  # the paper's apex
            rx, ry = ax + s * (vx - ax), ay + s * (vy - ay)  # the reciprocal apex
            dx, dy = i.p_m[0] - ox, i.p_m[1] - oy
            dist = math.hypot(dx, dy)
            if dist > reach:
                sin_a = reach / dist
                cos_a = math.sqrt(1.0 - sin_a * sin_a)
                ux, uy = dx / dist, dy / dist
                # leg directions, x east and y north: left counterclockwise of the line of
                # sight, right clockwise
                lx, ly = ux * cos_a - uy * sin_a, ux * sin_a + uy * cos_a
                qx, qy = ux * cos_a + uy * sin_a, -ux * sin_a + uy * cos_a
                # r + t q = a + u l  ->  t = cross(a - r, l) / cross(q, l)
                t = ((ax - rx) * ly - (ay - ry) * lx) / (qx * ly - qy * lx)
                rx, ry = rx + t * qx, ry + t * qy
            out.append(replace(i, v_mps=(rx, ry)))
        return IntruderSet.of(out)

    def resolve(
        self,
        p_own_m: FloatArray,
        v_cmd_mps: FloatArray,
        intruders: IntruderSet,
        conflicts: Sequence[ConflictInfo],
        *,
        escalate_from: Strategy | None = None,
        v_own_mps: FloatArray | None = None,
        cooperative: Set[int] = frozenset(),
    ) -> Advisory:
        """The paper's advisory from ``v_cmd_mps`` against the hybrid cones of the
        ``cooperative`` intruders (apexes from the flown ``v_own_mps``, the command if
        None) and the paper's cones of the rest.

        Which intruders can matter is decided on their own velocities, as the paper's
        method decides it (a reciprocal apex can be near zero in a head-on).
        """
        v_own = v_cmd_mps if v_own_mps is None else v_own_mps
        shared = self.hybrid_set(intruders, p_own_m, v_own, cooperative)
        return self._paper.resolve_against(p_own_m, v_cmd_mps, intruders, shared, escalate_from)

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
        """The advisory to fly now: :meth:`resolve` from the preferred (direct-to-goal)
        velocity ``v_pref_mps``, the apexes from the flown ``v_own_mps``.

        Strategy ``none`` when the preferred velocity clears every cone at ``R * margin``.
        Side hysteresis: a new advisory on the other side of the preferred course than
        ``v_prev_mps`` (the previous tick's command) is taken only when ``v_prev_mps`` has
        left the box or enters a whole cone of radius R; otherwise ``v_prev_mps`` is kept.
        Without it a UAV between two gaps of similar cost swings 90 deg from one to the
        other and back as the cones move, and flies through the conflict while it turns.

        Infeasible around the goal: when no velocity of the box around ``v_pref_mps``
        clears every cone (strategy ``infeasible``), the paper's own box is tried, around
        the flown velocity ``v_own_mps`` (the paper resolves from the velocity being
        flown, so its advisories may take a UAV further than ``dheading_max`` from its
        goal bearing). A manoeuvre there that clears every cone (speed, heading or
        compound) is flown, its ``dv_mps`` and ``dheading_rad`` relative to the flown
        velocity; otherwise the maximin of the box around the goal. A speed manoeuvre there
        must end at a speed the airframe flies, ``|v_pref_mps| +- dv_max`` (the speeds of
        the box around the goal): a UAV already at its top speed beside a slightly faster
        aircraft would otherwise be told to go faster still, could not, and would fly
        beside it, away from its goal, for as long as the other flies (converging20's
        u09). Heading and compound manoeuvres keep the paper's box: one that asks for a
        speed out of range still turns the UAV, which flies its track at its limit, and
        keeping them to the airframe's speeds as well lost separation in the crowds
        (``docs/crowd-experiments.md``). In a
        converging crowd the cones close the whole box around the goal bearing for
        minutes, and this is what lets a UAV keep turning away instead of holding on to
        the least bad velocity inside it.
        """
        shared = self.hybrid_set(intruders, p_own_m, v_own_mps, cooperative)
        adv = self._steer_goal_box(p_own_m, v_pref_mps, intruders, shared, v_prev_mps)
        if adv.strategy is not Strategy.INFEASIBLE:
            return adv
        cruise_mps = math.hypot(float(v_pref_mps[0]), float(v_pref_mps[1]))
        dv_max = self.config.dv_max_mps
        around_own = self._paper.resolve_against(
            p_own_m,
            v_own_mps,
            intruders,
            shared,
            None,
            speed_range_mps=(max(0.0, cruise_mps - dv_max), cruise_mps + dv_max),
        )
        if around_own.strategy in (Strategy.SPEED, Strategy.HEADING, Strategy.COMPOUND):
            return around_own
        return adv

    def _steer_goal_box(
        self,
        p_own_m: FloatArray,
        v_pref_mps: FloatArray,
        intruders: IntruderSet,
        shared: IntruderSet,
        v_prev_mps: FloatArray | None,
    ) -> Advisory:
        """:meth:`steer` in the box around ``v_pref_mps``, with the side hysteresis
        (``shared``: the intruders with their hybrid apexes)."""
        adv = self._paper.resolve_against(p_own_m, v_pref_mps, intruders, shared, None)
        if v_prev_mps is None:
            return adv
        px, py = float(v_pref_mps[0]), float(v_pref_mps[1])
        wx, wy = float(v_prev_mps[0]), float(v_prev_mps[1])
        side_prev = px * wy - py * wx
        side_new = px * float(adv.v_new_mps[1]) - py * float(adv.v_new_mps[0])
        if side_prev * side_new >= 0.0:
            return adv
        cfg = self.config
        dheading = abs(math.atan2(px * wy - py * wx, px * wx + py * wy))
        if (
            abs(math.hypot(wx, wy) - math.hypot(px, py)) > cfg.dv_max_mps + 1e-9
            or dheading > cfg.dheading_max_rad + 1e-9
        ):
            return adv
        rows = self._paper.relevant(p_own_m, v_pref_mps, intruders)
        D = shared.p_m[rows].reshape(-1, 2) - np.asarray(p_own_m, dtype=np.float64)
        rel = np.array([wx, wy]) - shared.v_mps[rows].reshape(-1, 2)
        conflict, _ = vo.cone_mask(D, rel, cfg.radius_m, math.inf)
        if bool(conflict.any()):
            return adv
        p_own = np.asarray(p_own_m, dtype=np.float64)
        v_pref = np.asarray(v_pref_mps, dtype=np.float64)
        return make_advisory(cfg, adv.strategy, p_own, v_pref, np.array([wx, wy]), (), intruders)
