"""scenarios.deploy: the agent file, read by the same strict typed reader as scenarios."""

from __future__ import annotations

import pytest
import yaml

from scenarios.assemble import agent_config
from scenarios.deploy import load_agent_file
from scenarios.schema import ScenarioError

GOOD = {
    "run": "fleet1",
    "start_utc": 1765600000.0,
    "duration_s": 260,
    "time_scale": 5,
    "log_dir": "logs",
    "uav": {
        "id": "uav1",
        "start_m": [0, 0],
        "alt_m": 120,
        "heading_deg": 90,
        "speed_mps": 40,
        "goal_m": [5000, 0],
    },
    "separation": {"horizontal_m": 1000, "vertical_m": 100},
    "resolution": {"dv_max_mps": 8},
    "zenoh": {"mode": "client", "connect": ["tcp/10.0.0.2:7447"]},
}


def write(tmp_path, data):
    path = tmp_path / "agent.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_good_agent_file_gives_the_typed_process_config(tmp_path):
    path = write(tmp_path, GOOD)
    agent = load_agent_file(path)
    assert agent.uav_id == "uav1"
    node = agent.settings
    assert (node.run, node.proc_id, node.peers, node.clock) == ("fleet1", "uav1", (), "realtime")
    assert (node.duration_s, node.time_scale, node.start_wall_epoch_s) == (260.0, 5.0, 1765600000.0)
    assert node.log_dir == str((tmp_path / "logs").resolve())
    assert agent.process.agent == agent_config(agent.scenario, "uav1")
    assert agent.process.agent.guidance.radius_m == 1000.0
    assert agent.process.agent.guidance.dv_max_mps == 8.0
    assert agent.zenoh.mode == "client" and agent.zenoh.connect == ("tcp/10.0.0.2:7447",)
    assert agent.zenoh.multicast_scouting is True
    assert agent.tls is None


def _with(**changes):
    data = {**GOOD, **changes}
    return {k: v for k, v in data.items() if v is not ...}


@pytest.mark.parametrize(
    ("data", "field", "words"),
    [
        (_with(speed=1), "speed", "unknown key; allowed: adsb, detection"),
        (_with(run=...), "run", "required"),
        (_with(run="a b"), "run", "fleet's run id"),
        (_with(duration_s=-5), "duration_s", "must be a finite number > 0"),
        (_with(start_utc="noon"), "start_utc", "UNIX seconds"),
        (_with(time_scale=0), "time_scale", "> 0"),
        (_with(uav={**GOOD["uav"], "speed_mps": -5}), "uav.speed_mps", "finite number > 0"),
        (_with(uav={**GOOD["uav"], "goal_m": [0, 0]}), "uav.goal_m", "must differ from start_m"),
        (_with(zenoh={"mode": "router"}), "zenoh.mode", "one of peer, client"),
        (_with(zenoh={"connect": "tcp/x"}), "zenoh.connect", "list of endpoints"),
        (_with(zenoh={"port": 1}), "zenoh.port", "unknown key; allowed: mode"),
        (_with(tls={"ca": "ca.pem"}), "tls.cert", "required"),
        (_with(tls={"ca": "ca.pem", "cert": "c.pem", "key": "k.pem"}), "tls.ca", "no such file"),
        (_with(separation={"horizontal_m": 0}), "separation.horizontal_m", "> 0"),
        (_with(tracker={"filter": "magic"}), "tracker.filter", "one of ukf-batched"),
    ],
)
def test_a_bad_field_is_one_line_naming_the_file_and_field(tmp_path, data, field, words):
    path = write(tmp_path, data)
    with pytest.raises(ScenarioError) as err:
        load_agent_file(path)
    line = str(err.value)
    assert "\n" not in line
    assert line.startswith(f"{path}: {field}: "), line
    assert words in line, line


def test_tls_paths_are_relative_to_the_file(tmp_path):
    for name in ("ca.pem", "c.pem", "k.pem"):
        (tmp_path / name).write_text("x")
    path = write(tmp_path, _with(tls={"ca": "ca.pem", "cert": "c.pem", "key": "k.pem"}))
    tls = load_agent_file(path).tls
    assert tls is not None
    assert tls.ca == str((tmp_path / "ca.pem").resolve()) and tls.mtls is True
