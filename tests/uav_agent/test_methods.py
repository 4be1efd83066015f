"""The resolution methods behind the protocol (none, paper, mvp, orca); how guidance drives them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uav_agent.detection import ConflictInfo, Intruder, IntruderSet
from uav_agent.guidance import Guidance, GuidanceConfig, Mode
from uav_agent.resolution import (
    MvpResolver,
    NoneResolver,
    OrcaResolver,
    PaperResolver,
    Releasing,
    ResolutionMethod,
    ResolverConfig,
    Steering,
    Strategy,
    make_resolver,
)
from uav_agent.resolution.mvp import MvpInputError, mvp_resolve
from uav_agent.resolution.orca import OrcaInputError

R = 1000.0
CFG = ResolverConfig(radius_m=R, lookahead_s=120.0, dv_max_mps=8.0, margin=1.1)
OWN_P = np.array([0.0, 0.0])
OWN_V = np.array([40.0, 0.0])  # east at 40 m/s
# an intruder 8 km east flying west, 200 m north of own's line: a conflict
INTR = IntruderSet.of([Intruder(7, (8000.0, 200.0), (-40.0, 0.0), 120.0, 0.0)])
CONFLICTS = [ConflictInfo(7, 100.0, 200.0, False)]


@pytest.mark.parametrize(
    ("method", "cls"),
    [
        (ResolutionMethod.NONE, NoneResolver),
        (ResolutionMethod.PAPER, PaperResolver),
        (ResolutionMethod.MVP, MvpResolver),
        (ResolutionMethod.ORCA, OrcaResolver),
    ],
)
def test_make_resolver_builds_every_method_by_enum_and_by_name(method, cls) -> None:
    assert isinstance(make_resolver(method, CFG), cls)
    assert isinstance(make_resolver(method.value, CFG), cls)


def test_every_method_of_the_enum_has_a_resolver_that_answers_a_conflict() -> None:
    for method in ResolutionMethod:
        adv = make_resolver(method, CFG).resolve(OWN_P, OWN_V, INTR, CONFLICTS)
        if method is ResolutionMethod.NONE:
            assert adv.strategy is Strategy.NONE
        else:
            assert adv.strategy is not Strategy.NONE, method
            if method is ResolutionMethod.ORCA:
                # ORCA takes half of the avoidance, the intruder is expected to take the rest
                assert 200.0 < adv.min_range_m < R
            else:
                assert adv.min_range_m > R, method  # flying the advisory straight clears R


def test_the_drive_protocols_are_those_of_the_methods() -> None:
    mvp, orca = make_resolver("mvp", CFG), make_resolver("orca", CFG)
    paper, none = make_resolver("paper", CFG), make_resolver("none", CFG)
    assert isinstance(mvp, Releasing) and not isinstance(mvp, Steering)
    assert isinstance(orca, Steering)
    for r in (paper, none):
        assert not isinstance(r, Releasing) and not isinstance(r, Steering)


def test_mvp_resolver_is_mvp_resolve_in_the_box_and_names_the_mode() -> None:
    adv = MvpResolver(CFG).resolve(OWN_P, OWN_V, INTR, CONFLICTS)
    ref = mvp_resolve(
        OWN_P,
        OWN_V,
        INTR.p_m,
        INTR.v_mps,
        radius_m=R,
        lookahead_s=120.0,
        margin=1.1,
        dv_max_mps=8.0,
        dheading_max_rad=math.pi / 4,
    )
    assert adv.strategy is Strategy.COMPOUND
    assert np.allclose(adv.v_new_mps, ref.v_new_mps, rtol=0, atol=1e-12)
    assert math.isclose(adv.dv_mps, ref.dv_mps, abs_tol=1e-9)
    assert math.isclose(adv.dheading_rad, ref.dheading_rad, abs_tol=1e-12)
    assert abs(adv.dv_mps) <= 8.0 and abs(adv.dheading_rad) <= math.pi / 4
    assert adv.conflict_indices == (0,)
    # the intruder is north of the line: MVP pushes own south, a right turn when flying east
    assert adv.dheading_rad > 0.0
    for mode, strategy in (("speed", Strategy.SPEED), ("heading", Strategy.HEADING)):
        cfg = ResolverConfig(radius_m=R, lookahead_s=120.0, dv_max_mps=8.0, mvp_mode=mode)
        got = MvpResolver(cfg).resolve(OWN_P, OWN_V, INTR, CONFLICTS)
        assert got.strategy is strategy
        assert (got.dheading_rad == 0.0) if mode == "speed" else (got.dv_mps == 0.0)


def test_mvp_resolver_resolves_only_the_conflicts_it_is_given() -> None:
    adv = MvpResolver(CFG).resolve(OWN_P, OWN_V, INTR, [])
    assert adv.strategy is Strategy.NONE and np.array_equal(adv.v_new_mps, OWN_V)


def test_mvp_release_is_bluesky_past_cpa() -> None:
    mvp = MvpResolver(CFG)
    assert not mvp.released(OWN_P, OWN_V, INTR)  # closing
    behind = IntruderSet.of([Intruder(7, (-3000.0, 200.0), (-40.0, 0.0), 120.0, 0.0)])
    assert mvp.released(OWN_P, OWN_V, behind)
    inside = IntruderSet.of([Intruder(7, (-500.0, 200.0), (-40.0, 0.0), 120.0, 0.0)])
    assert not mvp.released(OWN_P, OWN_V, inside)  # past CPA but in loss of separation
    assert mvp.released(OWN_P, OWN_V, IntruderSet.of([]))


def test_orca_steers_within_the_box_around_the_preferred_velocity() -> None:
    orca = OrcaResolver(CFG)
    assert orca.tau_s == 120.0
    adv = orca.steer(OWN_P, OWN_V, OWN_V, INTR)
    assert adv.strategy is Strategy.COMPOUND and adv.conflict_indices == (0,)
    assert abs(adv.dv_mps) <= 8.0 + 1e-9 and abs(adv.dheading_rad) <= math.pi / 4 + 1e-12
    # nobody near: the preferred velocity unchanged
    far = IntruderSet.of([Intruder(7, (0.0, 90000.0), (0.0, 40.0), 120.0, 0.0)])
    free = orca.steer(OWN_P, OWN_V, np.array([0.0, 40.0]), far)
    assert free.strategy is Strategy.NONE and np.array_equal(free.v_new_mps, [0.0, 40.0])


def test_resolvers_reject_bad_parameters_naming_them() -> None:
    with pytest.raises(MvpInputError, match="mvp_mode must be one of speed, heading, combined"):
        make_resolver("mvp", ResolverConfig(mvp_mode="both"))
    with pytest.raises(OrcaInputError, match="orca_tau_s"):
        make_resolver("orca", ResolverConfig(lookahead_s=math.inf))
    assert OrcaResolver(ResolverConfig(lookahead_s=math.inf, orca_tau_s=60.0)).tau_s == 60.0


def _head_on(method: ResolutionMethod) -> list[tuple[float, Mode, bool]]:
    """Two guidance instances driven by exact states, on a straight-line head-on at 40 m/s."""
    cfg = GuidanceConfig(
        radius_m=R, vertical_m=100.0, lookahead_s=120.0, dv_max_mps=8.0, method=method
    )
    west, east = Guidance(cfg, 40.0), Guidance(cfg, 40.0)
    pw, pe = np.array([-6000.0, 0.0]), np.array([6000.0, 0.0])
    vw, ve = np.array([40.0, 0.0]), np.array([-40.0, 0.0])
    log = []
    for k in range(3000):
        t = k * 0.1
        dw = west.decide(t, tuple(pw), tuple(vw), 120.0, 0.0, (6000.0, 0.0),
                         [Intruder(2, tuple(pe), tuple(ve), 120.0, 0.0)])  # fmt: skip
        de = east.decide(t, tuple(pe), tuple(ve), 120.0, 0.0, (-6000.0, 0.0),
                         [Intruder(1, tuple(pw), tuple(vw), 120.0, 0.0)])  # fmt: skip
        vw, ve = np.array(dw.v_cmd_mps), np.array(de.v_cmd_mps)
        pw, pe = pw + 0.1 * vw, pe + 0.1 * ve
        log.append((float(np.hypot(*(pw - pe))), dw.mode, dw.advisory is not None))
    return log


@pytest.mark.parametrize("method", [ResolutionMethod.MVP, ResolutionMethod.ORCA])
def test_guidance_keeps_separation_on_a_head_on_with_each_method(method) -> None:
    log = _head_on(method)
    assert min(d for d, _, _ in log) > R
    assert any(m == Mode.RESOLVING for _, m, _ in log)
    assert log[-1][1] == Mode.DIRECT  # resumed
    advisories = sum(a for _, _, a in log)
    # orca recomputes every tick but reports a resolution only when a conflict is new
    assert 1 <= advisories <= 5
