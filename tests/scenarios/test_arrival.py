"""Arrival: a UAV at its goal lands (leaves the airspace) or loiters (a hold, still avoiding).

The encounter: `early` starts 1.5 km short of its goal (the origin) and arrives at
about 36 s; `passer` flies east along y = 0 from 12 km west and crosses `early`'s goal
at about 300 s. Protected zone R = 1 km, 40 m/s, step 0.1 s; every run is seeded.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from scenarios.assemble import agent_config
from scenarios.inprocess import run_in_process
from scenarios.metrics import summarise, truth_grid, without_landed
from scenarios.record import Event, Record, TruthSample
from scenarios.schema import ScenarioError, parse_scenario, scenario_from_dict, scenario_to_dict
from uav_agent.core import AgentCore, ArrivalAction
from uav_agent.kinematics import Limits, UavState, loiter_radius_m, loiter_track, step_toward


def encounter(action: str | None, *, loss: float = 0.0, duration_s: float = 460.0) -> dict:
    """The scenario of the module docstring; `action` is the scenario's on_arrival."""
    d = {
        "name": "arrival",
        "seed": 3,
        "duration_s": duration_s,
        "step_s": 0.1,
        "separation": {"horizontal_m": 1000, "vertical_m": 100},
        "detection": {"lookahead_s": 120},
        "resolution": {"dv_max_mps": 8, "dheading_max_deg": 45},
        "adsb": {"loss": loss},
        "uavs": [
            {
                "id": "early",
                "start_m": [0, -1500],
                "alt_m": 120,
                "heading_deg": 0,
                "speed_mps": 40,
                "goal_m": [0, 0],
            },
            {
                "id": "passer",
                "start_m": [-12000, 0],
                "alt_m": 120,
                "heading_deg": 90,
                "speed_mps": 40,
                "goal_m": [6000, 0],
                "on_arrival": "land",
            },
        ],
    }
    if action is not None:
        d["on_arrival"] = action
    return d


def fly(d: dict):
    """Run the scenario in process."""
    return run_in_process(parse_scenario(d, source="arrival.yaml"))


# ----------------------------------------------------------------------------- schema


def test_on_arrival_defaults_to_land_and_a_uav_overrides_the_scenario():
    s = parse_scenario(encounter(None), source="x.yaml")
    assert s.on_arrival == "land"
    early, passer = s.uavs
    assert early.on_arrival is None and passer.on_arrival == "land"
    assert agent_config(s, "early").on_arrival is ArrivalAction.LAND
    s = parse_scenario(encounter("loiter"), source="x.yaml")
    assert agent_config(s, "early").on_arrival is ArrivalAction.LOITER
    assert agent_config(s, "passer").on_arrival is ArrivalAction.LAND
    assert scenario_from_dict(scenario_to_dict(s)) == s


@pytest.mark.parametrize(
    ("modify", "field"),
    [
        (lambda d: d.update(on_arrival="hover"), "on_arrival"),
        (lambda d: d.update(on_arrival=1), "on_arrival"),
        (lambda d: d["uavs"][0].update(on_arrival="park"), "uavs[0].on_arrival"),
        (lambda d: d["uavs"][1].update(on_arrival=True), "uavs[1].on_arrival"),
    ],
)
def test_a_bad_on_arrival_names_file_field_and_the_choices(modify, field):
    d = encounter(None)
    modify(d)
    with pytest.raises(ScenarioError) as info:
        parse_scenario(d, source="x.yaml")
    msg = str(info.value)
    assert msg.startswith(f"x.yaml: {field}: ") and "must be one of land, loiter" in msg


# ----------------------------------------------------------------------------- the hold


def test_the_hold_is_a_circle_around_the_goal_within_the_turn_limit():
    limits = Limits(math.radians(3.0), 2.0, 32.0, 48.0)
    radius = loiter_radius_m(40.0, limits)
    assert radius == pytest.approx(1.5 * 40.0 / math.radians(3.0))
    for heading in (0.0, 2.0, 4.0):  # arriving from anywhere
        s = UavState(0.0, 0.0, 0.0, 120.0, 40.0, heading)
        distances = []
        for k in range(6000):
            s = step_toward(s, 40.0, loiter_track(s.x_m, s.y_m, (0.0, 0.0), radius), 0.1, limits)
            if k >= 3000:
                distances.append(math.hypot(s.x_m, s.y_m))
        assert max(abs(d - radius) for d in distances) < 10.0


# ----------------------------------------------------------------------------- core


def test_a_landed_uav_sends_hears_and_reports_nothing():
    s = parse_scenario(encounter("land"), source="x.yaml")
    early = AgentCore(agent_config(s, "early"))
    arrived_at = None
    for k in range(600):
        out = early.step(k * 0.1)
        if arrived_at is None:
            assert out.truth is not None
            if any(e.to_wire() == {"kind": "arrived", "action": "land"} for e in out.events):
                arrived_at = k
        else:
            assert (out.truth, out.frames, out.events, out.tracks) == (None, [], [], [])
    assert arrived_at is not None and 300 < arrived_at < 400
    assert early.arrived and not early.on_air
    assert early.listening_tiles() == frozenset()
    sent, delivered = early.stats()["sent"], early.stats()["delivered"]
    early.hear(b"\x8d" + bytes(13), 0x123456, 0, 59.0, 590)
    assert early.stats()["delivered"] == delivered and early.stats()["sent"] == sent


def test_a_loitering_uav_keeps_flying_and_broadcasting_at_its_goal():
    s = parse_scenario(encounter("loiter"), source="x.yaml")
    early = AgentCore(agent_config(s, "early"))
    sent_at_arrival = None
    far = 0.0
    for k in range(4000):
        out = early.step(k * 0.1)
        assert out.truth is not None
        if early.arrived and sent_at_arrival is None:
            sent_at_arrival = early.stats()["sent"]
        if k > 2500:  # on the circle (joining it from the goal takes a wider swing)
            assert out.truth.speed_mps == pytest.approx(40.0, abs=1e-6)
            far = max(far, math.hypot(out.truth.x_m, out.truth.y_m))
    assert sent_at_arrival is not None and early.stats()["sent"] > sent_at_arrival + 500
    assert far < loiter_radius_m(40.0, early.config.limits) + 50.0


# ----------------------------------------------------------------------------- scoring


def test_the_passer_is_never_scored_against_a_uav_that_landed():
    for loss in (0.0, 1.0):  # heard or deaf: it crosses the landed UAV's goal either way
        r = fly(encounter("land", loss=loss))
        assert r.los_pairs == set()
        t_last = max(t for t, _, _ in r.truth["early"])
        assert 30.0 < t_last < 40.0  # no truth after its arrival
        x_passer = {round(t, 6): x for t, x, _ in r.truth["passer"]}
        assert x_passer[round(t_last, 6)] < -10000.0  # the passer was far away then
        assert max(x for _, x, _ in r.truth["passer"]) > 5000.0  # and crossed its goal later
        assert r.min_separation_m > 4000.0


def test_the_passer_detects_a_loiterer_and_both_avoid():
    r = fly(encounter("loiter"))
    assert r.los_pairs == set()
    assert r.min_separation_m > 1000.0
    assert r.strategies["passer"] and r.strategies["early"]  # both resolved
    assert len(r.truth["early"]) == r.steps  # on the air to the end


def test_a_deaf_passer_loses_separation_with_a_loiterer_and_it_is_scored():
    r = fly(encounter("loiter", loss=1.0))
    assert r.los_pairs == {("early", "passer")}
    assert r.min_separation_m < 1000.0


def test_metrics_ignore_truth_of_a_landed_uav_after_its_landing():
    """Even if a record holds samples after a landing, they are not scored."""
    rec = Record()
    times = np.arange(0, 101) * 1.0
    for t in times:
        for aircraft_id, x in (("a", 0.0), ("b", -5000.0 + 50.0 * t)):
            rec.add_truth(TruthSample(t, aircraft_id, "uav", x, 0.0, 100.0, 0, 0, 0, 90, 50))
    scenario = {"name": "x", "separation": {"horizontal_m": 1000.0, "vertical_m": 100.0}}

    def summary(action: str) -> dict:
        r = Record(truth=list(rec.truth), events=[Event(10.0, "a", "arrived", {"action": action})])
        return summarise(scenario, r, seed=1, wall_time_s=0.0, sim_time_s=100.0)

    landed, loitering = summary("land"), summary("loiter")
    assert loitering["los_count"] == 1 and loitering["min_separation_m"] == 0.0
    assert landed["los_count"] == 0 and landed["min_separation_m"] == pytest.approx(4500.0)
    assert landed["aircraft"]["a"]["arrival_action"] == "land"
    grid = without_landed(truth_grid(rec.truth), {"a": 10.0})
    a = grid.index_of("a")
    assert np.isfinite(grid.pos_m[:11, a]).all() and np.isnan(grid.pos_m[11:, a]).all()
