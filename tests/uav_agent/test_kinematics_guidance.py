import math
from dataclasses import replace

import numpy as np
import pytest

from uav_agent.guidance import Guidance, GuidanceConfig, Intruder, Mode
from uav_agent.kinematics import Limits, UavState, heading_of, step_toward, wrap_pi
from uav_agent.resolution import ResolutionMethod


def test_straight_flight_covers_speed_times_time():
    s = UavState(0.0, 0.0, 0.0, 100.0, 50.0, math.radians(90.0))
    for _ in range(100):
        s = step_toward(s, 50.0, math.radians(90.0), 0.1, Limits())
    assert s.x_m == pytest.approx(500.0) and s.y_m == pytest.approx(0.0, abs=1e-9)
    assert s.t_s == pytest.approx(10.0)


def test_turn_respects_rate_limit_and_lands_on_the_circle():
    rate = math.radians(3.0)
    s = UavState(0.0, 0.0, 0.0, 0.0, 60.0, 0.0)  # north
    for _ in range(300):  # 30 s at the limit: 90 deg to the right
        s = step_toward(s, 60.0, math.radians(179.0), 0.1, Limits(turn_rate_max_radps=rate))
    assert math.degrees(s.track_rad) == pytest.approx(90.0, abs=1e-6)
    radius = 60.0 / rate
    assert s.x_m == pytest.approx(radius, rel=1e-9) and s.y_m == pytest.approx(radius, rel=1e-9)


def test_speed_change_respects_acceleration_and_bounds():
    s = UavState(0.0, 0.0, 0.0, 0.0, 40.0, 0.0)
    limits = Limits(accel_mps2=2.0, speed_min_mps=32.0, speed_max_mps=48.0)
    s = step_toward(s, 100.0, 0.0, 1.0, limits)
    assert s.speed_mps == pytest.approx(42.0)
    for _ in range(20):
        s = step_toward(s, 100.0, 0.0, 1.0, limits)
    assert s.speed_mps == pytest.approx(48.0)


def test_turn_goes_the_short_way_round():
    s = UavState(0.0, 0.0, 0.0, 0.0, 50.0, math.radians(350.0))
    s = step_toward(s, 50.0, math.radians(10.0), 1.0, Limits(turn_rate_max_radps=math.radians(5.0)))
    assert math.degrees(s.track_rad) == pytest.approx(355.0)
    assert wrap_pi(math.radians(350.0)) == pytest.approx(math.radians(-10.0))
    assert math.degrees(heading_of(1.0, 0.0)) == pytest.approx(90.0)


CONFIG = GuidanceConfig(
    radius_m=1000.0, vertical_m=100.0, lookahead_s=120.0, dv_max_mps=8.0, hold_s=5.0
)


def head_on(distance_m: float, offset_m: float = 0.0, alt_m: float = 100.0) -> Intruder:
    return Intruder(0xABCDEF, (distance_m, offset_m), (-40.0, 0.0), alt_m, 0.0)


def test_no_conflict_flies_direct_to_the_goal():
    g = Guidance(CONFIG, cruise_speed_mps=40.0)
    d = g.decide(0.0, (0.0, 0.0), (40.0, 0.0), 100.0, 0.0, (0.0, 10_000.0), [])
    assert d.mode == "direct" and np.allclose(d.v_cmd_mps, (0.0, 40.0))


def test_conflict_beyond_the_lookahead_waits():
    g = Guidance(CONFIG, cruise_speed_mps=40.0)
    d = g.decide(0.0, (0.0, 0.0), (40.0, 0.0), 100.0, 0.0, (20_000.0, 0.0), [head_on(11_000.0)])
    assert d.mode == "direct" and d.advisory is None


def test_head_on_inside_the_lookahead_turns_right_and_holds():
    g = Guidance(CONFIG, cruise_speed_mps=40.0)
    d = g.decide(0.0, (0.0, 0.0), (40.0, 0.0), 100.0, 0.0, (20_000.0, 0.0), [head_on(8000.0)])
    assert d.advisory is not None and d.advisory.strategy == "heading"
    assert d.advisory.dheading_rad > 0  # right turn
    assert d.conflicts[0].t_cpa_s == pytest.approx(100.0)
    # the advisory holds while the intruder is still ahead, even after hold_s
    p_later = (10.0 * d.v_cmd_mps[0], 10.0 * d.v_cmd_mps[1])
    later = g.decide(10.0, p_later, d.v_cmd_mps, 100.0, 0.0, (20_000.0, 0.0), [head_on(7600.0)])
    assert later.mode == "resolving" and later.v_cmd_mps == d.v_cmd_mps


def test_resumes_once_the_intruder_is_behind():
    g = Guidance(CONFIG, cruise_speed_mps=40.0)
    d = g.decide(0.0, (0.0, 0.0), (40.0, 0.0), 100.0, 0.0, (20_000.0, 0.0), [head_on(8000.0)])
    assert g.mode == "resolving"
    passed = Intruder(0xABCDEF, (-3000.0, 0.0), (-40.0, 0.0), 100.0, 0.0)
    r = g.decide(100.0, (4000.0, 1500.0), d.v_cmd_mps, 100.0, 0.0, (20_000.0, 0.0), [passed])
    assert r.resumed and r.mode == "direct"


def test_vertically_separated_intruder_is_no_conflict():
    g = Guidance(CONFIG, cruise_speed_mps=40.0)
    d = g.decide(
        0.0, (0.0, 0.0), (40.0, 0.0), 100.0, 0.0, (20_000.0, 0.0), [head_on(8000.0, alt_m=400.0)]
    )
    assert d.mode == "direct" and not d.conflicts


def test_inside_the_radius_but_opening_is_left_alone():
    g = Guidance(CONFIG, cruise_speed_mps=40.0)
    behind = Intruder(0xABCDEF, (-500.0, 0.0), (-40.0, 0.0), 100.0, 0.0)
    d = g.decide(0.0, (0.0, 0.0), (40.0, 0.0), 100.0, 0.0, (20_000.0, 0.0), [behind])
    assert d.mode == "direct" and not d.conflicts


def test_method_none_keeps_the_direct_course_and_reports_the_conflict() -> None:
    g = Guidance(replace(CONFIG, method=ResolutionMethod.NONE), cruise_speed_mps=40.0)
    d = g.decide(0.0, (0.0, 0.0), (40.0, 0.0), 100.0, 0.0, (20_000.0, 0.0), [head_on(8000.0)])
    assert d.mode == "direct" and d.advisory is None and np.allclose(d.v_cmd_mps, (40.0, 0.0))
    assert [c.icao for c in d.conflicts] == [0xABCDEF]
    assert g.mode is Mode.DIRECT


def test_an_unknown_method_is_refused_when_the_guidance_is_built() -> None:
    allowed = ", ".join(m.value for m in ResolutionMethod)
    with pytest.raises(ValueError, match=f"method must be one of {allowed}"):
        Guidance(replace(CONFIG, method="bluesky"), cruise_speed_mps=40.0)  # type: ignore[arg-type]
