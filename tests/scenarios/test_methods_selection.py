"""Choosing the resolution method: per scenario, per UAV; what the records say; head_on."""

from __future__ import annotations

import pytest

from scenarios.assemble import agent_config
from scenarios.inprocess import run_in_process
from scenarios.metrics import summarise
from scenarios.record import Record
from scenarios.report import format_table
from scenarios.schema import (
    LIBRARY_DIR,
    ScenarioError,
    load_scenario,
    parse_scenario,
    scenario_from_dict,
    scenario_to_dict,
)
from uav_agent.events import Resolution
from uav_agent.resolution import ResolutionMethod, Strategy


def _data(**resolution: object) -> dict:
    return {
        "name": "m",
        "duration_s": 10,
        "resolution": dict(resolution),
        "uavs": [
            {"id": "a", "start_m": [0, 0], "alt_m": 100, "heading_deg": 90, "speed_mps": 30,
             "goal_m": [5000, 0]},
            {"id": "b", "start_m": [0, 900], "alt_m": 100, "heading_deg": 90, "speed_mps": 30,
             "goal_m": [5000, 900]},
        ],
    }  # fmt: skip


def test_the_method_defaults_to_paper_for_every_uav() -> None:
    s = parse_scenario(_data(), source="m.yaml")
    assert s.resolution.method == "paper"
    assert all(u.method is None for u in s.uavs)
    assert agent_config(s, "a").guidance.method is ResolutionMethod.PAPER


@pytest.mark.parametrize("method", [m.value for m in ResolutionMethod])
def test_resolution_method_takes_every_name_of_the_enum(method: str) -> None:
    s = parse_scenario(_data(method=method), source="m.yaml")
    assert s.resolution.method == method
    for u in s.uavs:
        assert agent_config(s, u.id).guidance.method is ResolutionMethod(method)


def test_an_unknown_method_names_file_field_and_the_allowed_values() -> None:
    with pytest.raises(ScenarioError) as e:
        parse_scenario(_data(method="bluesky"), source="m.yaml")
    allowed = ", ".join(m.value for m in ResolutionMethod)
    assert str(e.value) == f"m.yaml: resolution.method: 'bluesky' must be one of {allowed}"


def test_a_uav_may_fly_its_own_method_and_round_trips() -> None:
    data = _data(method="mvp")
    data["uavs"][1]["method"] = "orca"
    s = parse_scenario(data, source="m.yaml")
    assert agent_config(s, "a").guidance.method is ResolutionMethod.MVP
    assert agent_config(s, "b").guidance.method is ResolutionMethod.ORCA
    assert scenario_from_dict(scenario_to_dict(s)) == s
    data["uavs"][0]["method"] = "vo"
    with pytest.raises(ScenarioError) as e:
        parse_scenario(data, source="m.yaml")
    assert str(e.value).startswith("m.yaml: uavs[0].method: 'vo' must be one of none, paper,")


def test_the_resolution_event_records_the_method() -> None:
    e = Resolution(Strategy.COMPOUND, 1.0, 0.1, (0xABCDEF,), ResolutionMethod.MVP)
    wire = e.to_wire()
    assert wire["method"] == "mvp" and wire["strategy"] == "compound"
    assert list(wire) == ["kind", "method", "strategy", "dv_mps", "dheading_deg", "intruders"]


def test_the_summary_and_the_table_name_each_uavs_method() -> None:
    data = _data(method="orca")
    data["uavs"][0]["method"] = "none"
    data["separation"] = {"horizontal_m": 1000}
    data["intruders"] = [
        {"id": "x", "start_m": [0, -5000], "alt_m": 100, "heading_deg": 0, "speed_mps": 40}
    ]
    scenario_dict = scenario_to_dict(parse_scenario(data, source="m.yaml"))
    summary = summarise(scenario_dict, Record(), seed=1, wall_time_s=0.0, sim_time_s=0.0)
    aircraft = summary["aircraft"]
    assert aircraft["a"]["method"] == "none"
    assert aircraft["b"]["method"] == "orca"
    assert aircraft["x"]["method"] is None
    table = format_table(summary)
    header = table.splitlines()[2]
    assert "method" in header.split()
    rows = {line.split()[0]: line.split() for line in table.splitlines()[4:7]}
    assert rows["a"][3] == "none" and rows["b"][3] == "orca" and rows["x"][3] == "-"


@pytest.mark.parametrize("method", ["none", "paper", "mvp", "orca"])
def test_head_on_in_process_with_each_method(method: str) -> None:
    s = load_scenario(LIBRARY_DIR / "head_on.yaml")
    d = scenario_to_dict(s)
    d["resolution"]["method"] = method
    result = run_in_process(d)
    if method == "none":
        # R = 1 km and a 0 m miss: without avoidance they lose separation
        assert result.los_pairs == {("east", "west")}
        assert result.min_separation_m < 100.0
        assert result.strategies == {"east": [], "west": []}
    else:
        assert result.los_pairs == set(), method
        assert result.min_separation_m > 1000.0
        assert all(result.strategies[u] for u in ("east", "west"))


def test_mvp_mode_and_orca_tau_reach_the_guidance_and_bad_values_name_the_field() -> None:
    s = parse_scenario(_data(method="mvp", mvp_mode="speed", orca_tau_s=60), source="m.yaml")
    guidance = agent_config(s, "a").guidance
    assert (guidance.mvp_mode, guidance.orca_tau_s) == ("speed", 60.0)
    default = agent_config(parse_scenario(_data(), source="m.yaml"), "a").guidance
    assert (default.mvp_mode, default.orca_tau_s) == ("combined", None)
    assert scenario_from_dict(scenario_to_dict(s)) == s
    with pytest.raises(ScenarioError) as e:
        parse_scenario(_data(mvp_mode="sideways"), source="m.yaml")
    assert str(e.value) == (
        "m.yaml: resolution.mvp_mode: 'sideways' must be one of speed, heading, combined"
    )
    with pytest.raises(ScenarioError) as e:
        parse_scenario(_data(orca_tau_s=0), source="m.yaml")
    assert "resolution.orca_tau_s" in str(e.value) and "> 0" in str(e.value)


def test_mvp_speed_mode_flies_speed_changes_only_in_head_on() -> None:
    """BlueSky's RMETHH SPD: the whole head-on is solved by speed, never by a turn."""
    d = scenario_to_dict(load_scenario(LIBRARY_DIR / "head_on.yaml"))
    d["resolution"].update(method="mvp", mvp_mode="speed")
    result = run_in_process(d)
    flown = {s for u in ("east", "west") for s in result.strategies[u]}
    assert flown == {"speed"}, flown
