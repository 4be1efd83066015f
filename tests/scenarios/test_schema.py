"""scenarios.schema: the scenario format, its one-line errors, derivations, round trip."""

from __future__ import annotations

import copy
import hashlib
import json
import math
import re
from pathlib import Path

import pytest

from scenarios import schema
from scenarios.schema import (
    LIBRARY_DIR,
    AdsbConfig,
    Detection,
    Origin,
    Performance,
    ResolutionConfig,
    ScenarioError,
    Separation,
    TrackerConfig,
    derive_callsign,
    derive_icao,
    find_scenario,
    load_scenario,
    parse_scenario,
    scenario_from_dict,
    scenario_to_dict,
    validate_main,
)


def uav(i: int, **over) -> dict:
    d = {
        "id": f"uav{i}",
        "start_m": [0.0, 1000.0 * i],
        "alt_m": 100,
        "heading_deg": 90,
        "speed_mps": 30,
        "goal_m": [5000.0, 1000.0 * i],
    }
    d.update(over)
    return d


def base() -> dict:
    return {
        "name": "t",
        "duration_s": 100,
        "uavs": [uav(0), uav(1), uav(2)],
        "intruders": [
            {"id": "x0", "start_m": [0, -5000], "alt_m": 100, "heading_deg": 0, "speed_mps": 40}
        ],
    }


def error_of(data: dict, source: str = "scenarios/x.yaml") -> str:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data, source=source)
    msg = str(info.value)
    assert "\n" not in msg, "errors are one line"
    assert msg.startswith(f"{source}: "), "errors name the file first"
    return msg


def write(tmp_path: Path, text: str, name: str = "s.yaml") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


# ----------------------------------------------------------------------------- valid input


def test_defaults_are_the_documented_ones():
    s = parse_scenario(base(), source="x.yaml")
    assert (s.seed, s.step_s, s.clock, s.time_scale, s.description) == (0, 0.1, "lockstep", 1.0, "")
    assert s.origin == Origin(52.0, 4.0, 0.0)
    assert s.separation == Separation(10000.0, 304.8)
    assert s.detection == Detection(300.0)
    assert s.resolution == ResolutionConfig(
        28.0, 45.0, 0.4, 0.6, "paper", 1.1, ("speed", "heading", "compound"), 10.0
    )
    assert s.resolution.dheading_max_rad == pytest.approx(math.pi / 4)
    assert s.adsb == AdsbConfig(0.0, 0.0, 0.0, 0.0)
    assert s.tracker == TrackerConfig("ukf-batched", 10.0)
    assert s.performance == Performance(3.0, 2.0)
    assert s.performance.turn_rate_max_radps == pytest.approx(math.radians(3))
    x = s.intruders[0]
    assert (x.turn_rate_dps, x.waypoints_m, x.speed_changes) == (0.0, (), ())
    assert s.source == "x.yaml"


def test_fields_are_typed_and_converted():
    d = base()
    d["uavs"][0]["icao"] = "4ca1ef"
    d["intruders"][0]["waypoints_m"] = [[100, 200], [300, 400]]
    d["intruders"][0]["speed_changes"] = [{"t_s": 5, "speed_mps": 20}]
    s = parse_scenario(d, source="x")
    u = s.uavs[0]
    assert u.icao == "4CA1EF" and u.icao_int == 0x4CA1EF
    assert u.start_m == (0.0, 0.0) and isinstance(u.start_m[0], float)
    assert u.goal_m == (5000.0, 0.0)
    assert u.velocity_mps == pytest.approx((30.0, 0.0))  # heading 90 = east
    assert u.heading_rad == pytest.approx(math.pi / 2)
    assert s.intruders[0].waypoints_m == ((100.0, 200.0), (300.0, 400.0))
    assert s.intruders[0].speed_changes[0].speed_mps == 20.0
    assert s.aircraft_ids == ("uav0", "uav1", "uav2", "x0")
    assert s.aircraft_by_id("x0").kind == "intruder" and u.kind == "uav"
    assert s.icao_by_id["uav0"] == "4CA1EF"
    assert s.n_steps == 1000
    with pytest.raises(KeyError):
        s.aircraft_by_id("nobody")


def test_scenarios_are_frozen():
    s = parse_scenario(base(), source="x")
    with pytest.raises(AttributeError):
        s.uavs[0].speed_mps = 1.0  # type: ignore[misc]


# ----------------------------------------------------------------------------- derivation


def test_derived_icao_is_a_stable_hash_of_the_id():
    # pinned: changing the rule would change every recorded run's addresses
    assert derive_icao("uav1") == "7889BF"
    assert derive_icao("uav1") == hashlib.sha256(b"uav1").hexdigest()[:6].upper()
    s1 = parse_scenario(base(), source="a")
    d = base()
    d["name"] = "other"
    d["uavs"].reverse()
    s2 = parse_scenario(d, source="b")
    assert s1.icao_by_id == s2.icao_by_id, "address depends on the id only"
    assert len(set(s1.icao_by_id.values())) == 4


def test_derived_icao_skips_invalid_addresses(monkeypatch):
    real = hashlib.sha256

    class Fake:
        def __init__(self, data: bytes) -> None:
            self.data = data

        def hexdigest(self) -> str:
            if self.data == b"zero":
                return "000000" + "0" * 58
            if self.data == b"ones":
                return "ffffff" + "0" * 58
            return real(self.data).hexdigest()

    monkeypatch.setattr(schema.hashlib, "sha256", Fake)
    assert derive_icao("zero") == real(b"zero#1").hexdigest()[:6].upper()
    assert derive_icao("ones") == real(b"ones#1").hexdigest()[:6].upper()


@pytest.mark.parametrize(
    ("aircraft_id", "callsign"),
    [("uav1", "UAV1"), ("my_uav-7", "MYUAV7"), ("averylongidentifier", "AVERYLON"), ("X", "X")],
)
def test_derived_callsign(aircraft_id, callsign):
    assert derive_callsign(aircraft_id) == callsign


def test_derived_callsign_of_an_id_without_letters_or_digits():
    cs = derive_callsign("_-_")
    assert cs == f"UAV{int(derive_icao('_-_'), 16) % 100000:05d}"
    assert len(cs) == 8 and cs == derive_callsign("_-_")


def test_explicit_callsign_is_kept_and_trailing_spaces_dropped():
    d = base()
    d["uavs"][0]["callsign"] = "KLM 12  "
    assert parse_scenario(d, source="x").uavs[0].callsign == "KLM 12"


# ----------------------------------------------------------------------------- one error per kind


def test_error_message_format_matches_the_documented_examples():
    d = base()
    d["uavs"][2]["speed_mps"] = -5
    assert error_of(d) == "scenarios/x.yaml: uavs[2].speed_mps: -5 must be a finite number > 0"
    d = base()
    d["separation"] = {"horizontal_mm": 5}
    assert error_of(d, "x.yaml") == (
        "x.yaml: separation.horizontal_mm: unknown key; allowed: horizontal_m, vertical_m"
    )


def _set(path: str, value):
    """A modifier that sets a dotted/indexed path in the base mapping."""

    def apply(d: dict) -> None:
        *parents, last = path.replace("]", "").replace("[", ".").split(".")
        node = d
        for key in parents:
            node = node[int(key)] if isinstance(node, list) else node.setdefault(key, {})
        if isinstance(node, list):
            node[int(last)] = value
        else:
            node[last] = value

    return apply


def _drop(path: str):
    def apply(d: dict) -> None:
        *parents, last = path.replace("]", "").replace("[", ".").split(".")
        node = d
        for key in parents:
            node = node[int(key)] if isinstance(node, list) else node[key]
        del node[last]

    return apply


ERRORS = [
    # kind, modifier, expected field path, expected words
    ("wrong type: string for a number", _set("duration_s", "100"), "duration_s:", "'100' must be"),
    (
        "bool is not a number",
        _set("uavs[0].alt_m", True),
        "uavs[0].alt_m:",
        "true must be a finite",
    ),
    ("bool is not a seed", _set("seed", False), "seed:", "an integer >= 0"),
    ("float is not a seed", _set("seed", 1.5), "seed:", "an integer >= 0"),
    ("wrong type: list for a mapping", _set("adsb", [1]), "adsb:", "must be a mapping"),
    ("wrong type: name", _set("name", "a b"), "name:", "A-Z a-z 0-9 _ -"),
    ("missing name", _drop("name"), "name:", "required field missing"),
    ("missing duration", _drop("duration_s"), "duration_s:", "required field missing"),
    ("missing uavs", _drop("uavs"), "uavs:", "required field missing"),
    ("missing uav field", _drop("uavs[1].goal_m"), "uavs[1].goal_m:", "required field missing"),
    ("missing intruder id", _drop("intruders[0].id"), "intruders[0].id:", "required"),
    ("empty uavs", _set("uavs", []), "uavs:", "non-empty list"),
    ("negative speed", _set("uavs[1].speed_mps", -1), "uavs[1].speed_mps:", "> 0"),
    ("zero speed", _set("intruders[0].speed_mps", 0), "intruders[0].speed_mps:", "> 0"),
    (
        "NaN speed",
        _set("uavs[0].speed_mps", math.nan),
        "uavs[0].speed_mps:",
        "nan must be a finite",
    ),
    ("inf duration", _set("duration_s", math.inf), "duration_s:", "inf must be a finite"),
    ("negative duration", _set("duration_s", -3), "duration_s:", "-3 must be a finite number > 0"),
    (
        "zero surveillance range",
        _set("adsb.surveillance_range_m", 0),
        "adsb.surveillance_range_m:",
        "0 must be a finite number > 0",
    ),
    ("negative latency", _set("adsb.latency_s", -0.1), "adsb.latency_s:", ">= 0"),
    ("step too long", _set("step_s", 2), "step_s:", "> 0 and <= 1"),
    ("step longer than run", _set("duration_s", 0.05), "step_s:", "<= duration_s"),
    ("heading 360", _set("uavs[0].heading_deg", 360), "uavs[0].heading_deg:", ">= 0 and < 360"),
    ("altitude not encodable", _set("uavs[0].alt_m", 20000), "uavs[0].alt_m:", "<= 15293"),
    ("km for m", _set("uavs[0].start_m", [0, 2e6]), "uavs[0].start_m:", "within"),
    ("point not a pair", _set("uavs[0].goal_m", [1, 2, 3]), "uavs[0].goal_m:", "a pair [x, y]"),
    ("duplicate id", _set("uavs[2].id", "uav0"), "uavs[2].id:", "already used by uavs[0]"),
    ("duplicate id uav/intruder", _set("intruders[0].id", "uav1"), "intruders[0].id:", "uavs[1]"),
    ("duplicate icao", _set("uavs[1].icao", "ABCDEF"), "", ""),  # completed below
    ("goal equals start", _set("uavs[0].goal_m", [0, 0]), "uavs[0].goal_m:", "differ from start_m"),
    ("icao 5 digits", _set("uavs[0].icao", "ABCDE"), "uavs[0].icao:", "6 hex digits"),
    ("icao not hex", _set("uavs[0].icao", "GGGGGG"), "uavs[0].icao:", "6 hex digits"),
    ("icao read as number", _set("uavs[0].icao", 123456), "uavs[0].icao:", "quoted string"),
    ("icao all zero", _set("uavs[0].icao", "000000"), "uavs[0].icao:", "not 000000"),
    ("callsign lower case", _set("uavs[0].callsign", "abc"), "uavs[0].callsign:", "ADS-B"),
    ("callsign too long", _set("uavs[0].callsign", "ABCDEFGHI"), "uavs[0].callsign:", "1-8"),
    ("callsign bad char", _set("uavs[0].callsign", "AB-1"), "uavs[0].callsign:", "A-Z, 0-9"),
    ("callsign blank", _set("uavs[0].callsign", "   "), "uavs[0].callsign:", "1-8"),
    ("enum clock", _set("clock", "fast"), "clock:", "one of lockstep, realtime"),
    ("enum cost", _set("resolution.cost", "normalized"), "resolution.cost:", "paper, normalised"),
    (
        "enum filter",
        _set("tracker.filter", "UKF"),
        "tracker.filter:",
        "one of ukf-batched, ukf, ekf, kf",
    ),
    (
        "enum priority",
        _set("resolution.priority", ["speed", "climb"]),
        "resolution.priority[1]:",
        "one of",
    ),
    (
        "priority twice",
        _set("resolution.priority", ["heading", "heading"]),
        "resolution.priority[1]:",
        "twice",
    ),
    ("priority empty", _set("resolution.priority", []), "resolution.priority:", "non-empty"),
    ("margin below 1", _set("resolution.margin", 0.9), "resolution.margin:", ">= 1"),
    ("loss above 1", _set("adsb.loss", 1.5), "adsb.loss:", ">= 0 and <= 1"),
    ("loss negative", _set("adsb.loss", -0.01), "adsb.loss:", ">= 0 and <= 1"),
    ("unknown top key", _set("duraton_s", 5), "duraton_s:", "unknown key; allowed: name,"),
    ("unknown nested key", _set("tracker.filtr", "ukf"), "tracker.filtr:", "allowed: filter,"),
    ("unknown uav key", _set("uavs[1].speed", 3), "uavs[1].speed:", "allowed: id, icao"),
    (
        "unknown intruder key",
        _set("intruders[0].goal_m", [1, 1]),
        "intruders[0].goal_m:",
        "unknown",
    ),
    (
        "unknown speed change key",
        _set("intruders[0].speed_changes", [{"t": 1, "speed_mps": 3}]),
        "intruders[0].speed_changes[0].t:",
        "allowed: t_s, speed_mps",
    ),
    (
        "speed changes out of order",
        _set(
            "intruders[0].speed_changes", [{"t_s": 5, "speed_mps": 3}, {"t_s": 5, "speed_mps": 4}]
        ),
        "intruders[0].speed_changes[1].t_s:",
        "later than",
    ),
    (
        "waypoints and a left turn limit",
        _set("intruders[0].turn_rate_dps", 2),
        "",
        "",
    ),  # completed below
    (
        "waypoint repeats start",
        _set("intruders[0].waypoints_m", [[0, -5000]]),
        "intruders[0].waypoints_m[0]:",
        "must differ from start_m",
    ),
    ("lat out of range", _set("origin.lat_deg", 91), "origin.lat_deg:", "<= 90"),
    ("bad description", _set("description", 5), "description:", "a string"),
]


@pytest.mark.parametrize(("kind", "modify", "field", "words"), ERRORS, ids=[e[0] for e in ERRORS])
def test_each_kind_of_error_names_file_field_and_what_is_allowed(kind, modify, field, words):
    d = base()
    modify(d)
    if kind == "duplicate icao":
        d["intruders"][0]["icao"] = "abcdef"
        field, words = "intruders[0].icao:", "ABCDEF (of 'x0') is also the address of 'uav1'"
    if kind == "waypoints and a left turn limit":
        d["intruders"][0]["waypoints_m"] = [[1000, 0]]
        d["intruders"][0]["turn_rate_dps"] = -2
        field, words = "intruders[0].turn_rate_dps:", "must be >= 0 when waypoints_m is given"
    msg = error_of(d)
    assert f": {field}" in msg
    assert words in msg


def test_waypoints_with_a_turn_rate_limit_are_accepted():
    d = base()
    d["intruders"][0].update(waypoints_m=[[1000, 0]], turn_rate_dps=6)
    x = parse_scenario(d, source="x").intruders[0]
    assert (x.waypoints_m, x.turn_rate_dps) == (((1000.0, 0.0),), 6.0)


def test_duplicate_icao_with_a_derived_address_names_both_ids():
    d = base()
    d["intruders"][0]["icao"] = derive_icao("uav2")
    msg = error_of(d)
    assert "intruders[0].icao" in msg and "'x0'" in msg and "'uav2'" in msg


# ----------------------------------------------------------------------------- files


GOOD = """\
name: tiny   # a comment
duration_s: 10
uavs:
  - {id: a, start_m: [0, 0], alt_m: 100, heading_deg: 0, speed_mps: 20, goal_m: [0, 1000]}
"""


def test_yaml_syntax_error_reports_file_and_line(tmp_path):
    p = write(tmp_path, GOOD + "  - {id: b, start_m: [0, 0\n")
    with pytest.raises(ScenarioError) as info:
        load_scenario(p)
    msg = str(info.value)
    # PyYAML notices at the end of the file; the line the flow sequence began is named too
    assert msg.startswith(f"{p}:6:1: YAML syntax error: while parsing a flow sequence (line 5)")
    assert "\n" not in msg


def test_yaml_duplicate_key_is_an_error_with_its_line(tmp_path):
    p = write(tmp_path, GOOD + "duration_s: 20\n")
    with pytest.raises(ScenarioError, match=r":5:1: YAML syntax error: duplicate key 'duration_s'"):
        load_scenario(p)


def test_file_not_found(tmp_path):
    missing = tmp_path / "nope.yaml"
    with pytest.raises(ScenarioError, match=r"nope\.yaml: file not found$"):
        load_scenario(missing)


def test_directory_is_not_a_file(tmp_path):
    with pytest.raises(ScenarioError, match="is a directory"):
        load_scenario(tmp_path)


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("- a\n- b\n", "the top level must be a mapping, got a list"),
        ("42\n", "the top level must be a mapping, got a number"),
        ("just text\n", "the top level must be a mapping, got a string"),
        ("", "empty file"),
        ("# only a comment\n", "empty file"),
    ],
)
def test_top_level_must_be_a_mapping(tmp_path, text, words):
    p = write(tmp_path, text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(p)
    assert str(info.value).startswith(f"{p}: ") and words in str(info.value)


def test_not_utf8(tmp_path):
    p = tmp_path / "bin.yaml"
    p.write_bytes(b"name: \xff\xfe\n")
    with pytest.raises(ScenarioError, match="not UTF-8"):
        load_scenario(p)


def test_seed_argument_overrides_the_file(tmp_path):
    p = write(tmp_path, GOOD + "seed: 5\n")
    assert load_scenario(p).seed == 5
    assert load_scenario(p, seed=7).seed == 7
    assert load_scenario(p, seed=0).seed == 0
    for bad in (-1, True):
        with pytest.raises(ScenarioError, match=r"--seed: .* must be an integer >= 0"):
            load_scenario(p, seed=bad)


def test_validate_main_exit_codes_and_output(tmp_path, capsys):
    p = write(tmp_path, GOOD)
    assert validate_main(p) == 0
    out, err = capsys.readouterr()
    assert out == "OK: tiny: 1 uavs, 0 intruders, 10 s at step 0.1 s (lockstep)\n" and err == ""
    bad = write(tmp_path, GOOD.replace("speed_mps: 20", "speed_mps: -20"), "bad.yaml")
    assert validate_main(bad) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err == f"{bad}: uavs[0].speed_mps: -20 must be a finite number > 0\n"
    assert validate_main(tmp_path / "missing.yaml") == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_find_scenario_resolves_library_names(tmp_path):
    assert find_scenario("head_on") == LIBRARY_DIR / "head_on.yaml"
    assert find_scenario("no/such.yaml") == Path("no/such.yaml")
    assert find_scenario("unknown_name") == Path("unknown_name")


# ----------------------------------------------------------------------------- plain data


def test_round_trip_through_json_keeps_everything():
    d = base()
    d["intruders"][0].update(
        turn_rate_dps=0,
        waypoints_m=[[10, 20], [30, 40]],
        speed_changes=[{"t_s": 1, "speed_mps": 2}, {"t_s": 3, "speed_mps": 4}],
    )
    d["resolution"] = {"priority": ["heading", "speed"], "cost": "normalised"}
    d["adsb"] = {"loss": 0.2, "latency_s": 0.1}
    s = parse_scenario(d, source="src.yaml")
    plain = scenario_to_dict(s)
    again = scenario_from_dict(json.loads(json.dumps(plain, allow_nan=False)))
    assert again == s
    assert again.source == "src.yaml"
    # derived values are explicit in the plain data, so a reader needs no derivation rule
    assert plain["uavs"][0]["icao"] == derive_icao("uav0")
    assert plain["uavs"][0]["callsign"] == "UAV0"
    # without the source it is a valid scenario mapping again
    assert parse_scenario(scenario_to_dict(s, include_source=False), source="y") == s


def test_parse_does_not_modify_its_input():
    d = base()
    before = copy.deepcopy(d)
    parse_scenario(d, source="x")
    assert d == before


def test_the_format_docstring_lists_every_field_of_the_schema():
    # The dataclasses are the single source; the hand-written format summary in
    # the module docstring must not fall behind them.
    doc = schema.__doc__ or ""
    for line in schema.scenario_field_docs():
        path = line.split(":")[0]
        leaf = path.rsplit(".", 1)[-1].removesuffix("[]")
        assert re.search(rf"\b{re.escape(leaf)}\b", doc), f"{path} is not in the format docstring"


def test_scenario_to_dict_is_the_generic_writer():
    from broadcaster.config import to_data

    s = schema.load_scenario(schema.LIBRARY_DIR / "paper_speed.yaml")
    assert schema.scenario_to_dict(s, include_source=False) == to_data(s)
    assert schema.scenario_from_dict(schema.scenario_to_dict(s)) == s
