"""The cooperative method: reciprocal cones with UAVs that broadcast category B6.

The head-on half manoeuvre, full responsibility towards non-cooperative intruders, the
advisory steered every tick from the direct course (a UAV kept off course keeps closing
on its goal; an intruder that does not take its share is cleared alone), the emitter
category on the air, determinism; and in-process flights: a head-on, and super8.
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
from scenarios.campaign.spec import ChannelSpec
from scenarios.compare import case_scenario
from scenarios.inprocess import summarise_in_process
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


def test_hybrid_apex_right_leg_reciprocal_left_leg_the_papers() -> None:
    """The hybrid cone's right leg lies on the reciprocal cone's (apex: the mean velocity)
    and its left leg on the paper cone's (apex: the intruder's velocity)."""
    reach = R_M * CONFIG.margin
    coop = CooperativeResolver(CONFIG)
    rng = np.random.default_rng(11)
    for _ in range(50):
        p_int = rng.uniform(-8000.0, 8000.0, 2)
        if np.hypot(*p_int) <= reach:
            continue
        v_int = rng.uniform(-40.0, 40.0, 2)
        intr = IntruderSet.of([Intruder(0x7, tuple(p_int), tuple(v_int), 120.0, 0.0)])
        apex = np.array(coop.hybrid_set(intr, OWN_P, OWN_V, {0x7}).intruders[0].v_mps)
        dist = float(np.hypot(*p_int))
        a = math.asin(reach / dist)
        u = p_int / dist
        left = np.array(
            [u[0] * math.cos(a) - u[1] * math.sin(a), u[0] * math.sin(a) + u[1] * math.cos(a)]
        )
        right = np.array(
            [u[0] * math.cos(a) + u[1] * math.sin(a), -u[0] * math.sin(a) + u[1] * math.cos(a)]
        )
        mean = 0.5 * (OWN_V + v_int)

        def cross(x: np.ndarray, y: np.ndarray) -> float:
            return float(x[0] * y[1] - x[1] * y[0])

        assert cross(apex - mean, right) == pytest.approx(0.0, abs=1e-9)
        assert cross(apex - v_int, left) == pytest.approx(0.0, abs=1e-9)


def test_mixed_crowd_reciprocal_only_with_the_cooperating_one() -> None:
    scripted = Intruder(0x000003, (9000.0, -4000.0), (-36.0, 16.0), 120.0, 0.0)
    intr = IntruderSet.of([HEAD_ON, scripted])
    coop = CooperativeResolver(CONFIG)
    shared = coop.hybrid_set(intr, OWN_P, OWN_V, frozenset({HEAD_ON.icao}))
    assert shared.intruders[0].v_mps != HEAD_ON.v_mps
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


def test_steered_every_tick_from_the_direct_course() -> None:
    """The advisory is solved again at every tick from the direct-to-goal velocity: once
    the own has flown past the intruder's reach the command is the direct course again,
    and the box is centred on the goal bearing of that tick, not on the first advisory."""
    g = _guidance(ResolutionMethod.COOPERATIVE)
    assert g.config.method is ResolutionMethod.COOPERATIVE
    coop = frozenset({HEAD_ON.icao})
    goal = (20_000.0, 0.0)
    d0 = g.decide(0.0, (0.0, 0.0), (40.0, 0.0), 120.0, 0.0, goal, [HEAD_ON], cooperative=coop)
    assert d0.advisory is not None and d0.mode == "resolving"
    # 1 s later with the goal moved 10 km north of the own course: the new command is
    # within the box around the new goal bearing (the held advisory would be 45+ deg off)
    goal_north = (10_000.0, 10_000.0)
    other = Intruder(HEAD_ON.icao, (9960.0, 0.0), (-40.0, 0.0), 120.0, 0.0)
    d1 = g.decide(1.0, (40.0, 0.0), d0.v_cmd_mps, 120.0, 0.0, goal_north, [other], cooperative=coop)
    bearing = math.atan2(goal_north[0] - 40.0, goal_north[1])
    heading = math.atan2(d1.v_cmd_mps[0], d1.v_cmd_mps[1])
    assert abs(heading - bearing) <= math.radians(45.0) + 1e-9
    assert d1.advisory is None  # the same intruder: no new resolution event
    # the intruder gone: back to the direct course once the hold has passed
    d2 = g.decide(20.0, (800.0, 0.0), d1.v_cmd_mps, 120.0, 0.0, goal, [], cooperative=coop)
    assert d2.resumed and d2.v_cmd_mps == pytest.approx((40.0, 0.0))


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


def test_an_intruder_that_does_not_take_its_share_is_cleared_alone() -> None:
    """The other UAV broadcasts B6 but flies straight on. Steered tick by tick (the own
    velocity following the command), the reciprocal apex moves with the own velocity, and
    where the command settles the own clears the intruder's whole cone alone."""
    g = _guidance(ResolutionMethod.COOPERATIVE)
    coop = frozenset({HEAD_ON.icao})
    goal = (20_000.0, 0.0)
    p_own, v_own = (0.0, 0.0), (40.0, 0.0)
    halves = []
    for tick in range(40):  # 20 s at 0.5 s: the intruder 1.6 km closer
        t_s = 0.5 * tick
        other = Intruder(HEAD_ON.icao, (10_000.0 - 20.0 * tick, 0.0), (-40.0, 0.0), 120.0, 0.0)
        d = g.decide(t_s, p_own, v_own, 120.0, 0.0, goal, [other], cooperative=coop)
        halves.append(math.atan2(-d.v_cmd_mps[1], d.v_cmd_mps[0]))
        v_own = d.v_cmd_mps
        p_own = (p_own[0] + 0.5 * v_own[0], p_own[1] + 0.5 * v_own[1])
    assert halves[0] < halves[-1]  # the turn grew from the half towards the whole
    p_rel = np.array(other.p_m) - np.array(p_own)
    assert miss_m(p_rel, np.array(other.v_mps) - np.array(v_own)) >= R_M * 1.1 - 1.0


@pytest.mark.slow
def test_super8_held_with_every_uav_home() -> None:
    """BlueSky's SUPER 8 (the library's super8), every UAV on the cooperative method,
    perfect ADS-B, in process (the lockstep run's cores): no pair loses separation and
    every UAV reaches its goal in the scenario's duration. The method as it was before it
    was steered left one UAV 13 km short."""
    scenario = case_scenario(
        load_scenario("scenarios/super8.yaml"), ResolutionMethod.COOPERATIVE, ChannelSpec("perfect")
    )
    summary = summarise_in_process(scenario)
    assert summary["los_count"] == 0
    uavs = [a for a in summary["aircraft"].values() if a["kind"] == "uav"]
    assert len(uavs) == 8 and all(a["arrived"] for a in uavs)
    assert summary["min_separation_m"] > scenario.separation.horizontal_m


def test_side_hysteresis_keeps_a_clear_command_on_its_side() -> None:
    """An intruder head-on, 600 m right of the own course: the cheapest advisory from the
    direct course is a small left turn. A previous command on the right that is still in
    the box and clear of the whole cone at R is kept; one that is not clear, or none, gives
    the new advisory."""
    coop = CooperativeResolver(CONFIG)
    intruder = Intruder(0x000004, (10_000.0, -600.0), (-40.0, 0.0), 120.0, 0.0)
    intr = IntruderSet.of([intruder])
    fresh = coop.steer(OWN_P, OWN_V, OWN_V, intr)
    assert fresh.strategy is not Strategy.NONE and fresh.v_new_mps[1] > 0.0  # left: north
    right_40 = 40.0 * np.array([math.cos(math.radians(40.0)), -math.sin(math.radians(40.0))])
    kept = coop.steer(OWN_P, right_40, OWN_V, intr, v_prev_mps=right_40)
    assert np.allclose(kept.v_new_mps, right_40)
    right_3 = 40.0 * np.array([math.cos(math.radians(3.0)), -math.sin(math.radians(3.0))])
    p_rel = np.array(intruder.p_m) - OWN_P
    assert miss_m(p_rel, np.array(intruder.v_mps) - right_3) < R_M  # in the cone at R
    changed = coop.steer(OWN_P, right_3, OWN_V, intr, v_prev_mps=right_3)
    assert changed.v_new_mps[1] > 0.0


def test_infeasible_around_the_goal_turns_on_from_the_flown_velocity() -> None:
    """When the cones close the whole box around the goal bearing, the paper's box around
    the flown velocity is tried: a UAV already turned 50 deg right keeps turning right to a
    heading that clears the cone (outside the goal box), instead of the maximin inside it."""
    coop = CooperativeResolver(CONFIG)
    # a stationary non-cooperative aircraft 1.3 km north: its cone (R x margin = 1.1 km)
    # covers every heading within 57.8 deg of north, so the whole box around north
    block = IntruderSet.of([Intruder(0x000009, (0.0, 1300.0), (0.0, 0.0), 120.0, 0.0)])
    v_pref = np.array([0.0, 30.0])  # the goal is north
    goal_box = PaperResolver(CONFIG).resolve_against(OWN_P, v_pref, block, block, None)
    assert goal_box.strategy is Strategy.INFEASIBLE
    h = math.radians(50.0)
    v_own = 30.0 * np.array([math.sin(h), math.cos(h)])  # flown: 50 deg, inside the cone
    adv = coop.steer(OWN_P, v_own, v_pref, block, v_prev_mps=v_own)
    assert adv.strategy is Strategy.HEADING
    w = np.asarray(adv.v_new_mps)
    heading = math.degrees(math.atan2(w[0], w[1]))
    edge = math.degrees(math.asin(R_M * CONFIG.margin / 1300.0))  # the cone's right leg
    assert edge - 1e-6 <= heading <= 50.0 + 45.0  # clear of the cone, in the paper's box
    assert miss_m(np.array([0.0, 1300.0]), -w) >= R_M * CONFIG.margin - 1.0
    # flown on the goal bearing, the two boxes are the same: the maximin stands
    stuck = coop.steer(OWN_P, v_pref, v_pref, block, v_prev_mps=v_pref)
    assert stuck.strategy is Strategy.INFEASIBLE


def test_the_fallback_asks_for_no_speed_the_airframe_cannot_fly() -> None:
    """converging20's u09: at its top speed (cruise + dv_max) beside a slightly faster
    scripted aircraft, with its goal on the far side of it. The paper's box around the
    flown velocity would match the other's speed, which the airframe cannot fly, and the
    UAV flew beside it, away from its goal, for 400 s; with speed manoeuvres kept to the
    airframe's speeds, the fallback turns away instead."""
    coop = CooperativeResolver(CONFIG)
    cruise = 35.5
    beside = IntruderSet.of([Intruder(0x000009, (-660.0, 930.0), (44.8, 0.0), 120.0, 0.0)])
    v_pref = cruise * np.array([math.sin(math.radians(-13.0)), math.cos(math.radians(-13.0))])
    v_own = np.array([cruise + CONFIG.dv_max_mps, 0.0])  # east, as fast as it flies
    paper = PaperResolver(CONFIG)
    assert paper.resolve_against(OWN_P, v_pref, beside, beside, None).strategy is (
        Strategy.INFEASIBLE
    )
    unbounded = paper.resolve_against(OWN_P, v_own, beside, beside, None)
    assert unbounded.strategy is Strategy.SPEED
    assert math.hypot(*unbounded.v_new_mps) > cruise + CONFIG.dv_max_mps + 1.0
    adv = coop.steer(OWN_P, v_own, v_pref, beside, v_prev_mps=v_own)
    assert adv.strategy in (Strategy.HEADING, Strategy.COMPOUND)
    w = np.asarray(adv.v_new_mps)
    assert math.hypot(*w) <= cruise + CONFIG.dv_max_mps + 1e-9
    assert math.degrees(math.atan2(w[0], w[1])) > 90.0  # away to the right, off its goal
    assert miss_m(np.array([-660.0, 930.0]), w - np.array([44.8, 0.0])) >= (
        R_M * CONFIG.margin - 1.0
    )
