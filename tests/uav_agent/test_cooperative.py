"""The cooperative method: reciprocal cones with UAVs that broadcast category B6.

The head-on half manoeuvre, full responsibility towards non-cooperative intruders, the
held advisory re-tested against the mirrored change, the emitter category on the air,
determinism; and one in-process head-on flight.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pyModeS
import pytest

from broadcaster.frames import TransmittedState, encode_frame
from broadcaster.geo import GeoOrigin
from broadcaster.schedule import FrameKind
from scenarios.assemble import agent_config
from scenarios.schema import load_scenario
from uav_agent.core import AgentCore
from uav_agent.detection import ConflictInfo, Intruder, IntruderSet
from uav_agent.events import Resolution
from uav_agent.guidance import Guidance, GuidanceConfig
from uav_agent.reception import IdentificationReport, Receiver
from uav_agent.resolution import (
    UAV_EMITTER,
    CooperativeResolver,
    PaperResolver,
    ResolutionMethod,
    ResolverConfig,
    Strategy,
    cooperating,
    make_resolver,
)

R_M = 1000.0
CONFIG = ResolverConfig(
    radius_m=R_M, lookahead_s=120.0, dv_max_mps=8.0, dheading_max_rad=math.radians(45.0)
)
OWN_P = np.array([0.0, 0.0])
OWN_V = np.array([40.0, 0.0])
HEAD_ON = Intruder(0x000002, (10_000.0, 0.0), (-40.0, 0.0), 120.0, 0.0)
CONFLICT = (ConflictInfo(HEAD_ON.icao, 125.0, 0.0, False),)


def miss_m(p_rel: np.ndarray, v_rel: np.ndarray) -> float:
    """Closest approach of a straight relative motion, m."""
    t = max(0.0, -float(p_rel @ v_rel) / float(v_rel @ v_rel))
    return float(np.hypot(*(p_rel + t * v_rel)))


def test_factory_builds_the_cooperative_method() -> None:
    assert ResolutionMethod("cooperative") is ResolutionMethod.COOPERATIVE
    assert isinstance(make_resolver("cooperative", CONFIG), CooperativeResolver)


def test_head_on_each_takes_half_and_together_they_pass_at_r_times_margin() -> None:
    intr = IntruderSet.of([HEAD_ON])
    paper = PaperResolver(CONFIG).resolve(OWN_P, OWN_V, intr, CONFLICT)
    coop = CooperativeResolver(CONFIG).resolve(
        OWN_P, OWN_V, intr, CONFLICT, v_own_mps=OWN_V, cooperative=frozenset({HEAD_ON.icao})
    )
    assert paper.strategy is coop.strategy is Strategy.HEADING
    assert coop.dheading_rad > 0.0  # right turn, as the other UAV's (rules of the air)
    assert coop.dheading_rad == pytest.approx(0.5 * paper.dheading_rad, rel=0.02)
    # the other UAV is the mirror image: it takes the same right turn
    h = coop.dheading_rad
    v_other = 40.0 * np.array([-math.cos(h), math.sin(h)])
    p_rel = np.array(HEAD_ON.p_m) - OWN_P
    miss = miss_m(p_rel, v_other - np.asarray(coop.v_new_mps))
    assert miss == pytest.approx(R_M * CONFIG.margin, rel=0.01)


def test_non_cooperative_intruders_get_full_responsibility() -> None:
    intr = IntruderSet.of([HEAD_ON])
    paper = PaperResolver(CONFIG).resolve(OWN_P, OWN_V, intr, CONFLICT)
    coop = CooperativeResolver(CONFIG)
    for cooperative in (frozenset(), frozenset({0x123456})):
        adv = coop.resolve(OWN_P, OWN_V, intr, CONFLICT, v_own_mps=OWN_V, cooperative=cooperative)
        assert adv.strategy is paper.strategy
        assert adv.dheading_rad == paper.dheading_rad
        assert np.array_equal(adv.v_new_mps, paper.v_new_mps)
    # alone, the own advisory clears the intruder flying straight
    p_rel = np.array(HEAD_ON.p_m) - OWN_P
    assert miss_m(p_rel, np.array(HEAD_ON.v_mps) - paper.v_new_mps) >= R_M * CONFIG.margin - 1.0


def test_mixed_crowd_reciprocal_only_with_the_cooperating_one() -> None:
    scripted = Intruder(0x000003, (9000.0, -4000.0), (-36.0, 16.0), 120.0, 0.0)
    intr = IntruderSet.of([HEAD_ON, scripted])
    coop = CooperativeResolver(CONFIG)
    shared = coop.reciprocal_set(intr, OWN_V, frozenset({HEAD_ON.icao}))
    assert shared.intruders[0].v_mps == (0.0, 0.0)  # the mean of (40, 0) and (-40, 0)
    assert shared.intruders[1] == scripted
    conflicts = (*CONFLICT, ConflictInfo(scripted.icao, 120.0, 0.0, False))
    adv = coop.resolve(
        OWN_P, OWN_V, intr, conflicts, v_own_mps=OWN_V, cooperative=frozenset({HEAD_ON.icao})
    )
    assert adv.strategy is not Strategy.INFEASIBLE
    # the scripted intruder is cleared by the own advisory alone
    p_rel = np.array(scripted.p_m) - OWN_P
    w = np.asarray(adv.v_new_mps)
    assert miss_m(p_rel, np.array(scripted.v_mps) - w) >= R_M * CONFIG.margin - 1.0


def test_retest_set_is_the_mirrored_rest_of_the_change() -> None:
    coop = CooperativeResolver(CONFIG)
    intr = IntruderSet.of([HEAD_ON])
    v_held = np.array([39.0, -8.0])
    v_own = np.array([39.5, -4.0])  # halfway through the turn
    mirrored = coop.retest_set(intr, v_own, v_held, frozenset({HEAD_ON.icao}))
    assert mirrored.intruders[0].v_mps == pytest.approx((-40.0 + 0.5, 4.0))
    assert coop.retest_set(intr, v_own, v_held, frozenset()) is intr


def _guidance(method: ResolutionMethod) -> Guidance:
    cfg = GuidanceConfig(
        radius_m=R_M,
        vertical_m=100.0,
        lookahead_s=120.0,
        dv_max_mps=8.0,
        dheading_max_rad=math.radians(45.0),
        method=method,
    )
    return Guidance(cfg, cruise_speed_mps=40.0)


def test_held_advisory_is_not_re_resolved_while_both_are_turning() -> None:
    """Both UAVs half-way through their turns: the cooperative guidance holds its
    advisory; against the same intruder without cooperation the advisory is redone."""
    goal = (20_000.0, 0.0)
    g = _guidance(ResolutionMethod.COOPERATIVE)
    coop = frozenset({HEAD_ON.icao})
    d0 = g.decide(0.0, (0.0, 0.0), (40.0, 0.0), 120.0, 0.0, goal, [HEAD_ON], cooperative=coop)
    assert d0.advisory is not None and d0.advisory.strategy is Strategy.HEADING
    h = d0.advisory.dheading_rad
    # 1 s later, each has turned a third of the way (mirror images of each other)
    v_own = (40.0 * math.cos(h / 3), -40.0 * math.sin(h / 3))
    other = Intruder(HEAD_ON.icao, (9920.0, 0.0), (-v_own[0], -v_own[1]), 120.0, 0.0)
    d1 = g.decide(1.0, (40.0, 0.0), v_own, 120.0, 0.0, goal, [other], cooperative=coop)
    assert d1.advisory is None and d1.mode == "resolving"
    assert d1.v_cmd_mps == d0.v_cmd_mps
    # the same tick seen as a non-cooperative intruder: the held advisory is too small
    d2 = g.decide(1.0, (40.0, 0.0), v_own, 120.0, 0.0, goal, [other], cooperative=frozenset())
    assert d2.advisory is not None


def test_deterministic() -> None:
    rng = np.random.default_rng(8)
    coop = CooperativeResolver(CONFIG)
    for _ in range(20):
        intruders = [
            Intruder(
                0x100 + k,
                tuple(rng.uniform(-8000.0, 8000.0, 2)),
                tuple(rng.uniform(-40.0, 40.0, 2)),
                120.0,
                0.0,
            )
            for k in range(5)
        ]
        intr = IntruderSet.of(intruders)
        cooperative = frozenset(i.icao for i in intruders[::2])
        conflicts = tuple(ConflictInfo(i.icao, 60.0, 0.0, False) for i in intruders)
        a = coop.resolve(OWN_P, OWN_V, intr, conflicts, v_own_mps=OWN_V, cooperative=cooperative)
        b = CooperativeResolver(CONFIG).resolve(
            OWN_P, OWN_V, intr, conflicts, v_own_mps=OWN_V, cooperative=cooperative
        )
        assert (a.strategy, a.dv_mps, a.dheading_rad) == (b.strategy, b.dv_mps, b.dheading_rad)
        assert np.array_equal(a.v_new_mps, b.v_new_mps)


def test_emitter_category_on_the_air() -> None:
    origin = GeoOrigin(52.0, 4.0, 0.0)
    state = TransmittedState(0.0, 0.0, 120.0, 40.0, 0.0, 0.0)
    default = encode_frame(FrameKind.IDENTIFICATION, 0xABCDEF, "UAV1", state, origin)
    plain = encode_frame(FrameKind.IDENTIFICATION, 0xABCDEF, "UAV1", state, origin, emitter=(4, 0))
    assert default == plain  # what every paper run sends, unchanged
    b6 = encode_frame(
        FrameKind.IDENTIFICATION, 0xABCDEF, "UAV1", state, origin, emitter=UAV_EMITTER
    )
    msg = pyModeS.decode(b6.hex())
    assert (msg["typecode"], msg["category"]) == UAV_EMITTER
    rx = Receiver(origin, own_icao=0x111111)
    report = rx.receive(b6, 1.0)
    assert isinstance(report, IdentificationReport) and report.emitter == UAV_EMITTER
    assert rx.emitter(0xABCDEF) == UAV_EMITTER
    assert cooperating({0xABCDEF: rx.emitter(0xABCDEF), 0x2: (4, 0), 0x3: None}) == {0xABCDEF}


def test_head_on_flight_half_manoeuvre_each() -> None:
    """The library head-on flown in process with the cooperative method."""
    scenario = load_scenario("scenarios/head_on.yaml")
    agents = []
    for u in scenario.uavs:
        cfg = agent_config(scenario, u.id)
        guidance = dataclasses.replace(cfg.guidance, method=ResolutionMethod.COOPERATIVE)
        agents.append(AgentCore(dataclasses.replace(cfg, guidance=guidance)))
    turns: dict[str, list[float]] = {a.config.id: [] for a in agents}
    min_sep = math.inf
    n_steps = math.floor(scenario.duration_s / scenario.step_s + 1e-9) + 1
    for step in range(n_steps):
        t_s = step * scenario.step_s
        outs = [a.step(t_s) for a in agents]
        for a, out in zip(agents, outs, strict=True):
            turns[a.config.id] += [e.dheading_rad for e in out.events if isinstance(e, Resolution)]
        (xa, ya), (xb, yb) = ((o.truth.x_m, o.truth.y_m) for o in outs)
        min_sep = min(min_sep, math.hypot(xa - xb, ya - yb))
        for a in agents:
            for b, out in zip(agents, outs, strict=True):
                if b is not a:
                    for f in out.frames:
                        a.hear(f.frame, b.config.icao, f.seq, f.t_sent_s, step, tile=f.tile)
        if all(a.arrived for a in agents):
            break
    assert all(a.arrived for a in agents)
    for dh in turns.values():
        assert len(dh) == 1  # one advisory each, never escalated
        assert 0.0 < dh[0] < math.radians(8.0)  # a right turn, about half the paper's 11.9 deg
    assert R_M < min_sep < 1.05 * R_M * scenario.resolution.margin


def test_an_intruder_that_did_not_take_its_share_gets_full_responsibility() -> None:
    """Own has flown its half of the manoeuvre, the other UAV has not turned: the
    conflict is back, the next advisory clears it alone and the reciprocity with that
    intruder ends until the resume."""
    goal = (20_000.0, 0.0)
    g = _guidance(ResolutionMethod.COOPERATIVE)
    coop = frozenset({HEAD_ON.icao})
    d0 = g.decide(0.0, (0.0, 0.0), (40.0, 0.0), 120.0, 0.0, goal, [HEAD_ON], cooperative=coop)
    assert d0.advisory is not None
    w0 = d0.v_cmd_mps
    p_own = (5.0 * w0[0], 5.0 * w0[1])
    straight = Intruder(HEAD_ON.icao, (9800.0, 0.0), HEAD_ON.v_mps, 120.0, 0.0)
    d1 = g.decide(5.0, p_own, w0, 120.0, 0.0, goal, [straight], cooperative=coop)
    assert d1.advisory is not None  # re-resolved (escalated)
    p_rel = np.array(straight.p_m) - np.array(p_own)
    w1 = np.array(d1.v_cmd_mps)
    assert miss_m(p_rel, np.array(straight.v_mps) - w1) >= R_M * 1.1 - 1.0
    # held from now on against the intruder's own velocity: no further advisory
    p2 = (p_own[0] + w1[0], p_own[1] + w1[1])
    later = Intruder(HEAD_ON.icao, (9760.0, 0.0), HEAD_ON.v_mps, 120.0, 0.0)
    d2 = g.decide(6.0, p2, tuple(w1), 120.0, 0.0, goal, [later], cooperative=coop)
    assert d2.advisory is None and d2.mode == "resolving"
