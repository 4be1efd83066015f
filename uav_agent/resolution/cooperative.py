"""A cooperative variant of the paper's method: reciprocal cones with the UAVs that share it.

The paper's method resolves every conflict as if the other aircraft held its course, so
when two UAVs that both run it meet, each one takes the whole manoeuvre: twice what is
needed, and in a crowd every UAV's over-reaction becomes the next UAV's conflict. The
cooperative method keeps the paper's detector, its cones and its priority (speed ->
heading -> compound, escalation, prefer-right); what changes is where the cone of a
cooperating intruder has its apex:

* an intruder that broadcasts the emitter category of a UAV running this method
  (:data:`UAV_EMITTER`, ADS-B category B6 "unmanned aerial vehicle" in its identification
  message) is assumed to take its share of the manoeuvre: its cone's apex is moved from
  ``v_int`` to ``v_int + share * (v_own - v_int)`` (``share`` = 1/2: the mean velocity, the
  reciprocal velocity obstacle of van den Berg et al. 2008). A velocity w clears that cone
  exactly when the relative velocity ``(w - v_own) / share + v_own - v_int`` clears the
  paper's cone, i.e. when the intruder's mirror change (``(1 - share) / share`` times
  ours, opposite) completes the separation;
* every other intruder (scripted traffic, manned aircraft, a UAV whose identification has
  not been heard yet) gets the paper's cone: full responsibility;
* the apex uses the own *flown* velocity, so re-resolving while the own turn is under way
  keeps the same split;
* consistency while the manoeuvre builds up: the guidance re-tests a held advisory w
  against the intruders as they will be once they have mirrored the rest of the own
  change, ``v_int - (1 - share) / share * (w - v_own)`` (:meth:`CooperativeResolver.retest_set`);
  both UAVs turn at the same rate, so the test stays clear while both are still turning,
  and a held advisory is not re-resolved (and escalated) every tick;
* a cooperating intruder whose conflict comes back during the resolution did not take
  its share (it was busy with others, or resolved differently): the guidance takes it out
  of ``cooperative`` until the resume, so the next advisory clears its paper cone alone.
  Without this rule each re-resolution again expects half of the rest from the other
  UAV, which is already content, and the advisories creep up by halves, escalating.

Prefer-right makes both UAVs of a head-on turn right (the right-of-way rule), so they
never pick the same side of the reciprocal cone.
"""

from __future__ import annotations

from collections.abc import Sequence, Set
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from uav_agent.detection import ConflictInfo, IntruderSet
from uav_agent.resolution.base import Advisory, ResolverConfig, Strategy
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
    """The paper's method on reciprocal cones for cooperating intruders (module docstring).

    Stateless between calls, like :class:`~uav_agent.resolution.paper.PaperResolver`.
    Without ``cooperative`` (the plain :class:`~uav_agent.resolution.base.Resolver`
    protocol call) it is the paper's method.

    Raises:
        ValueError: at construction, a parameter of ``config`` out of its range.
    """

    def __init__(self, config: ResolverConfig, share: float = SHARE) -> None:
        if not 0.0 < share <= 1.0:
            raise ValueError(f"share must satisfy 0 < . <= 1, got {share!r}")
        self.config = config
        self.share = share
        self._paper = PaperResolver(config)

    def reciprocal_set(
        self, intruders: IntruderSet, v_own_mps: FloatArray, cooperative: Set[int]
    ) -> IntruderSet:
        """``intruders`` with each cooperating one's velocity moved to the reciprocal apex."""
        if not cooperative:
            return intruders
        vx, vy = float(v_own_mps[0]), float(v_own_mps[1])
        s = self.share
        return IntruderSet.of(
            [
                replace(
                    i,
                    v_mps=(i.v_mps[0] + s * (vx - i.v_mps[0]), i.v_mps[1] + s * (vy - i.v_mps[1])),
                )
                if i.icao in cooperative
                else i
                for i in intruders.intruders
            ]
        )

    def retest_set(
        self,
        intruders: IntruderSet,
        v_own_mps: FloatArray,
        v_held_mps: FloatArray,
        cooperative: Set[int],
    ) -> IntruderSet:
        """``intruders`` as they will be once the cooperating ones mirrored the rest of the
        own change from ``v_own_mps`` to the held advisory ``v_held_mps``."""
        if not cooperative:
            return intruders
        k = (1.0 - self.share) / self.share
        dx = k * (float(v_held_mps[0]) - float(v_own_mps[0]))
        dy = k * (float(v_held_mps[1]) - float(v_own_mps[1]))
        return IntruderSet.of(
            [
                replace(i, v_mps=(i.v_mps[0] - dx, i.v_mps[1] - dy)) if i.icao in cooperative else i
                for i in intruders.intruders
            ]
        )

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
        """The paper's advisory against the reciprocal cones of the ``cooperative``
        intruders (apex from the flown ``v_own_mps``, the command if None) and the paper's
        cones of the rest.

        Which intruders can matter is decided on their own velocities, as the paper's
        method decides it (a reciprocal apex can be near zero in a head-on).
        """
        v_own = v_cmd_mps if v_own_mps is None else v_own_mps
        shared = self.reciprocal_set(intruders, v_own, cooperative)
        return self._paper.resolve_against(p_own_m, v_cmd_mps, intruders, shared, escalate_from)
