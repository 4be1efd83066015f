"""Bad input through the real command lines, in subprocesses.

tests/scenarios/test_schema.py checks every kind of schema error at the
`parse_scenario` level; here the user's view: `python -m scenarios.cli
validate FILE` and `run FILE` on bad files, and the agent process on a bad
`--config-json` (its typed configuration, as `uavsim run` writes it). Each
must exit 2 with exactly one line on stderr that names the file and the
field (and what is allowed), with no traceback, and `run` must not start
anything or write its output folder.
"""

from __future__ import annotations

import copy
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]

BASE: dict[str, Any] = {
    "name": "bad_input",
    "duration_s": 60,
    "uavs": [
        {
            "id": "a",
            "start_m": [0, 0],
            "alt_m": 100,
            "heading_deg": 90,
            "speed_mps": 30,
            "goal_m": [5000, 0],
        },
        {
            "id": "b",
            "start_m": [0, 2000],
            "alt_m": 100,
            "heading_deg": 90,
            "speed_mps": 30,
            "goal_m": [5000, 2000],
        },
    ],
    "intruders": [
        {"id": "x", "start_m": [0, -5000], "alt_m": 100, "heading_deg": 0, "speed_mps": 40}
    ],
}


def cli(*args: str, timeout_s: float = 120.0) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, *args], capture_output=True, text=True, timeout=timeout_s, cwd=REPO
    )


def modified(path: str, value: Any = None, *, drop: bool = False) -> str:
    """BASE as YAML with one field set (or dropped); path like 'uavs[1].speed_mps'."""
    data = copy.deepcopy(BASE)
    *parents, last = path.replace("]", "").replace("[", ".").split(".")
    node: Any = data
    for key in parents:
        node = node[int(key)] if isinstance(node, list) else node[key]
    key: Any = int(last) if isinstance(node, list) else last
    if drop:
        del node[key]
    else:
        node[key] = value
    return yaml.safe_dump(data, sort_keys=False)


GOOD_YAML = yaml.safe_dump(BASE, sort_keys=False)

# (id, file text, field path as printed, words of "what is allowed")
CASES = [
    ("string for a number", modified("uavs[0].speed_mps", "fast"), "uavs[0].speed_mps", "number"),
    ("number for a point", modified("uavs[1].start_m", 5), "uavs[1].start_m", "[x, y]"),
    ("mapping for a list", modified("uavs", {"a": 1}), "uavs", "list"),
    ("list for a mapping", modified("adsb", [0.1]), "adsb", "mapping"),
    ("unknown top-level key", modified("durration_s", 5), "durration_s", "allowed: name,"),
    ("unknown nested key", modified("adsb", {"los": 0.1}), "adsb.los", "allowed: loss,"),
    ("unknown aircraft key", modified("uavs[1].spede_mps", 3), "uavs[1].spede_mps", "allowed"),
    (
        "missing uav field",
        modified("uavs[0].heading_deg", drop=True),
        "uavs[0].heading_deg",
        "required",
    ),
    ("missing duration", modified("duration_s", drop=True), "duration_s", "required"),
    ("missing uavs", modified("uavs", drop=True), "uavs", "required"),
    ("negative speed", modified("uavs[1].speed_mps", -30), "uavs[1].speed_mps", "> 0"),
    ("zero intruder speed", modified("intruders[0].speed_mps", 0), "intruders[0].speed_mps", "> 0"),
    ("NaN speed", modified("uavs[0].speed_mps", float("nan")), "uavs[0].speed_mps", "finite"),
    ("infinite speed", modified("uavs[0].speed_mps", float("inf")), "uavs[0].speed_mps", "finite"),
    ("duplicate id", modified("uavs[1].id", "a"), "uavs[1].id", "already used by uavs[0]"),
    (
        "duplicate id of an intruder",
        modified("intruders[0].id", "b"),
        "intruders[0].id",
        "already used by uavs[1]",
    ),
    (
        "duplicate ICAO address",
        yaml.safe_dump(
            {
                **BASE,
                "uavs": [
                    {**BASE["uavs"][0], "icao": "ABC123"},
                    {**BASE["uavs"][1], "icao": "abc123"},
                ],
            },
            sort_keys=False,
        ),
        "uavs[1].icao",
        "ABC123",
    ),
    (
        "goal equal to start",
        modified("uavs[0].goal_m", [0, 0]),
        "uavs[0].goal_m",
        "differ from start_m",
    ),
    ("icao not hex", modified("uavs[0].icao", "XYZ123"), "uavs[0].icao", "6 hex digits"),
    ("YAML syntax error", GOOD_YAML + "  - {id: c, start_m: [0, 0\n", "YAML syntax error", "line"),
    ("duplicate YAML key", GOOD_YAML + "duration_s: 30\n", "duplicate key 'duration_s'", "YAML"),
    ("not a mapping", "- a\n- b\n", "the top level must be a mapping", "list"),
    ("empty file", "", "empty file", "mapping"),
]


def assert_one_line_error(proc: subprocess.CompletedProcess[str], *words: str) -> str:
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert proc.stderr.endswith("\n")
    for word in words:
        assert word in lines[0], (word, lines[0])
    return lines[0]


@pytest.mark.parametrize("command", ["validate", "run"])
@pytest.mark.parametrize(("kind", "text", "field", "allowed"), CASES, ids=[c[0] for c in CASES])
def test_bad_scenario_file_is_exit_2_with_one_line(tmp_path, command, kind, text, field, allowed):
    path = tmp_path / "bad scenario.yaml"  # a space in the name: it must still be named whole
    path.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    args = ["-m", "scenarios.cli", command, str(path)]
    if command == "run":
        args += ["--out", str(out), "--quiet"]
    line = assert_one_line_error(cli(*args), str(path), field, allowed)
    assert line.startswith(f"{path}:"), "the file comes first"
    assert not out.exists(), "nothing was started"


@pytest.mark.parametrize("command", ["validate", "run"])
def test_missing_file_is_exit_2_with_one_line(tmp_path, command):
    path = tmp_path / "nowhere.yaml"
    assert_one_line_error(
        cli("-m", "scenarios.cli", command, str(path)), str(path), "file not found"
    )


def test_the_good_file_passes_so_each_case_changes_one_thing(tmp_path):
    path = tmp_path / "good.yaml"
    path.write_text(GOOD_YAML, encoding="utf-8")
    proc = cli("-m", "scenarios.cli", "validate", str(path))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("OK: bad_input: 2 uavs, 1 intruders")


# ----------------------------------------------------------------------------- the agent process


def agent(config_json: Path) -> subprocess.CompletedProcess[str]:
    return cli("-m", "uav_agent", "--config-json", str(config_json))


@pytest.fixture
def resolved_json(tmp_path) -> Path:
    """A valid agent process configuration (UAV a), as `uavsim run` writes it."""
    from broadcaster.config import dump_json
    from scenarios.assemble import agent_process
    from scenarios.schema import parse_scenario

    path = tmp_path / "a.json"
    scenario = parse_scenario(BASE, source="base")
    path.write_text(dump_json(agent_process(scenario, "badinput", "a")))
    return path


def test_unknown_uav_id_is_an_error_naming_the_known_ids():
    # The runner builds each agent's configuration by id; an id that is not a UAV
    # of the scenario is a one-line error naming the ids that exist.
    from scenarios.assemble import agent_config
    from scenarios.schema import ScenarioError, parse_scenario

    with pytest.raises(ScenarioError) as err:
        agent_config(parse_scenario(BASE, source="base"), "nobody")
    line = str(err.value)
    assert "\n" not in line
    assert "'nobody'" in line
    assert "a, b" in line  # the ids that exist


@pytest.mark.parametrize(
    ("kind", "content"),
    [
        ("YAML, not JSON", GOOD_YAML),
        ("truncated JSON", '{"name": "x", "uavs": ['),
        ("binary", "\udcff"),
    ],
)
def test_agent_with_unreadable_config_json_is_exit_2_with_one_line(tmp_path, kind, content):
    path = tmp_path / "a.json"
    if content == "\udcff":
        path.write_bytes(b"\xff\xfe\x00junk")
    else:
        path.write_text(content)
    assert_one_line_error(agent(path), str(path), "--config-json")


def test_agent_with_missing_config_json_is_exit_2_with_one_line(tmp_path):
    path = tmp_path / "missing.json"
    assert_one_line_error(agent(path), str(path))


def test_agent_with_a_uav_missing_a_field_is_exit_2_with_one_line(tmp_path, resolved_json):
    data = json.loads(resolved_json.read_text())
    del data["agent"]["goal_m"]
    path = tmp_path / "broken.json"
    path.write_text(json.dumps(data))
    line = assert_one_line_error(agent(path), str(path), "agent.goal_m")
    assert "required" in line


def test_agent_with_a_wrong_type_field_is_exit_2_naming_the_field(tmp_path, resolved_json):
    data = json.loads(resolved_json.read_text())
    data["agent"]["guidance"]["k1"] = "fast"
    path = tmp_path / "broken.json"
    path.write_text(json.dumps(data))
    assert_one_line_error(agent(path), str(path), "agent.guidance.k1", "must be a number")


@pytest.mark.parametrize("content", ["{}", "[1, 2]", '{"uavs": [], "name": "x"}'])
def test_agent_with_json_that_is_not_a_config_is_exit_2_with_one_line(tmp_path, content):
    path = tmp_path / "a.json"
    path.write_text(content)
    assert_one_line_error(agent(path), str(path))


def test_traffic_with_a_bad_config_json_is_exit_2_with_one_line(tmp_path):
    path = tmp_path / "traffic.json"
    path.write_text('{"node": {}, "traffic": {}}')
    assert_one_line_error(
        cli("-m", "traffic_gen", "--config-json", str(path)), str(path), "node.run"
    )
