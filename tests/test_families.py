"""Encounter families (scenarios.families) and `uavsim generate` (scenarios.generate_cli).

Every case is a valid scenario; a case is a pure function of (family, seed, index,
params); the pairwise geometry is what was drawn (analytically on many cases, and flown
without avoidance in process on a few: the minimum separation is the drawn HMD, a
conflict loses separation and a clear miss does not); the command line writes files
that validate, rewrites one case alone byte for byte, and turns bad input into one line
and exit status 2.
"""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
from pathlib import Path

import pytest

from broadcaster.config import to_data
from scenarios import generate_cli
from scenarios.families import (
    REGISTRY,
    Case,
    Family,
    PairwiseParams,
    case_id,
    generate_case,
    params_from,
)
from scenarios.generate import super_conflict
from scenarios.inprocess import summarise_in_process
from scenarios.schema import load_scenario, scenario_from_dict, validate_main

REPO = Path(__file__).resolve().parents[1]


def _velocity(entry: dict) -> tuple[float, float]:
    h = math.radians(entry["heading_deg"])
    return entry["speed_mps"] * math.sin(h), entry["speed_mps"] * math.cos(h)


def _straight_cpa(case: Case) -> tuple[float, float]:
    """(t, distance) of the closest approach of own and partner on their initial lines."""
    own = case.scenario["uavs"][0]
    other = (case.scenario["uavs"][1:] or case.scenario.get("intruders", []))[0]
    (ax, ay), (bx, by) = own["start_m"], other["start_m"]
    (avx, avy), (bvx, bvy) = _velocity(own), _velocity(other)
    dx, dy, dvx, dvy = bx - ax, by - ay, bvx - avx, bvy - avy
    t = -(dx * dvx + dy * dvy) / (dvx * dvx + dvy * dvy)
    return t, math.hypot(dx + dvx * t, dy + dvy * t)


def _fly_unresolved(case: Case) -> dict:
    scenario = scenario_from_dict(case.scenario)
    scenario = dataclasses.replace(
        scenario, resolution=dataclasses.replace(scenario.resolution, method="none")
    )
    return summarise_in_process(scenario)


# ------------------------------------------------------------------- the registry


def test_every_family_is_registered_with_params_and_a_case_function():
    assert set(REGISTRY) == set(Family)
    for family, spec in REGISTRY.items():
        assert dataclasses.is_dataclass(spec.params) and spec.summary
        assert params_from(family) == params_from(family.value, {})


@pytest.mark.parametrize("family", list(Family))
def test_every_case_is_a_valid_scenario_named_by_its_id(family: Family):
    for index in range(5):
        case = generate_case(family, 3, index)
        scenario = scenario_from_dict(case.scenario)
        assert scenario.name == case.case_id == case_id(family, 3, index)
        assert case.case_id == f"{family.value}-s3-{index:04d}"
        assert case.params == to_data(params_from(family))


@pytest.mark.parametrize("family", list(Family))
def test_a_case_is_a_function_of_seed_and_index_only(family: Family):
    params = {"heading_jitter_deg": 2.0, "n": 4} if family == Family.SUPER else None
    forward = [generate_case(family, 9, i, params) for i in range(6)]
    backward = [generate_case(family, 9, i, params) for i in reversed(range(6))][::-1]
    assert forward == backward
    assert generate_case(family, 9, 4, params) == forward[4]
    assert forward[1].scenario != forward[2].scenario
    assert generate_case(family, 10, 1, params).scenario != forward[1].scenario


def test_typed_params_and_a_mapping_give_the_same_case():
    typed = params_from("pairwise", {"hmd_m": "0,300", "partner": "intruder"})
    assert typed.hmd_m == (0.0, 300.0)
    assert generate_case("pairwise", 1, 2, typed) == generate_case(
        "pairwise", 1, 2, {"hmd_m": [0, 300], "partner": "intruder"}
    )


# ------------------------------------------------------------------- parameters


def test_the_hmd_span_follows_the_separation_unless_given():
    assert params_from("pairwise").hmd_m == (0.0, 1500.0)
    assert params_from("pairwise", {"separation_m": "500"}).hmd_m == (0.0, 750.0)
    assert params_from("pairwise", {"hmd_m": "400"}).hmd_m == (400.0, 400.0)
    assert generate_case("pairwise", 0, 0, PairwiseParams()).params["hmd_m"] == [0.0, 1500.0]


@pytest.mark.parametrize(
    ("family", "mapping", "words"),
    [
        ("pairwise", {"hmd": "3"}, ["hmd:", "unknown key", "allowed:", "hmd_m"]),
        ("pairwise", {"hmd_m": "-1,5"}, ["hmd_m:", ">= 0"]),
        ("pairwise", {"hmd_m": "5,1"}, ["hmd_m:", "LO <= HI"]),
        ("pairwise", {"partner": "plane"}, ["partner:", "uav, intruder"]),
        ("pairwise", {"separation_m": "zero"}, ["separation_m:", "> 0"]),
        ("pairwise", {"t_cpa_s": "60,100"}, ["t_cpa_s:", "lookahead_s"]),
        ("pairwise", {"t_cpa_s": "150,290"}, ["t_cpa_s:", "duration_s"]),
        ("pairwise", {"vmd_m": "400"}, ["vmd_m:", "alt_m"]),
        ("super", {"n": "1"}, ["n:", ">= 2"]),
        ("super", {"n": "2.5"}, ["n:", "integer"]),
        ("traffik", {}, ["'traffik'", "allowed: pairwise, super"]),
    ],
)
def test_bad_params_are_one_line_naming_the_parameter_and_what_is_allowed(
    family: str, mapping: dict, words: list[str]
):
    with pytest.raises(ValueError) as info:
        params_from(family, mapping)
    message = str(info.value)
    assert "\n" not in message
    for word in words:
        assert word in message


def test_a_geometry_the_spans_cannot_give_is_a_value_error_naming_what_to_change():
    with pytest.raises(ValueError, match="min_warning_s"):
        generate_case("pairwise", 0, 0, {"angle_deg": 0, "speed_mps": 30, "partner_speed_mps": 30})


def test_fixing_one_span_leaves_every_other_draw_of_the_case_alone():
    free = generate_case("pairwise", 4, 7).draws
    fixed = generate_case("pairwise", 4, 7, {"hmd_m": "321"}).draws
    assert fixed["hmd_m"] == 321.0
    derived = ("hmd_m", "t_los_s", "conflict", "start_separation_m")  # they follow the HMD
    assert {k: v for k, v in fixed.items() if k not in derived} == {
        k: v for k, v in free.items() if k not in derived
    }


# ------------------------------------------------------------------- pairwise geometry


@pytest.mark.parametrize("partner", ["uav", "intruder"])
def test_pairwise_lines_meet_at_the_drawn_cpa_and_every_rule_holds(partner: str):
    params = params_from("pairwise", {"partner": partner})
    R, conflicts = params.separation_m, 0
    for index in range(150):
        case = generate_case("pairwise", 21, index, params)
        d = case.draws
        t, hmd = _straight_cpa(case)
        assert hmd == pytest.approx(d["hmd_m"], abs=0.05)
        assert t == pytest.approx(d["t_cpa_s"], abs=0.01)
        assert 0.0 <= d["hmd_m"] <= 1.5 * R and 120.0 <= d["t_cpa_s"] <= 200.0
        assert d["t_cpa_s"] - R / d["closing_mps"] >= params.min_warning_s
        assert d["start_separation_m"] > R
        for uav in case.scenario["uavs"]:  # the goal is on the line, reached before the end
            (x, y), (gx, gy) = uav["start_m"], uav["goal_m"]
            vx, vy = _velocity(uav)
            t_goal = math.hypot(gx - x, gy - y) / uav["speed_mps"]
            assert t_goal == pytest.approx((d["t_cpa_s"] + params.duration_s) / 2, abs=0.01)
            assert abs((gx - x) * vy - (gy - y) * vx) / uav["speed_mps"] < 0.05  # on the line
        assert len(case.scenario["uavs"]) == (2 if partner == "uav" else 1)
        assert len(case.scenario.get("intruders", [])) == (1 if partner == "intruder" else 0)
        conflicts += d["conflict"]
    assert 0.5 < conflicts / 150 < 0.8  # two thirds of HMDs below R


@pytest.mark.parametrize(
    ("partner", "hmd_m", "index"),
    [("uav", None, 2), ("uav", "400", 5), ("intruder", "1300", 1)],
)
def test_flown_without_avoidance_the_minimum_separation_is_the_drawn_hmd(
    partner: str, hmd_m: str | None, index: int
):
    # a 1 s step halves the cost; the metrics interpolate between steps, exact on lines
    mapping = {"partner": partner, "step_s": "1"} | ({"hmd_m": hmd_m} if hmd_m else {})
    case = generate_case("pairwise", 5, index, mapping)
    summary = _fly_unresolved(case)
    hmd, R = case.draws["hmd_m"], 1000.0
    assert summary["min_separation_m"] == pytest.approx(hmd, abs=3.0)
    (pair,) = summary["pairs"]
    assert pair["t_min_s"] == pytest.approx(case.draws["t_cpa_s"], abs=0.5)
    if hmd < R:
        assert summary["los_count"] >= 1
    if hmd > 1.2 * R:
        assert summary["los_count"] == 0
    assert summary["arrived_count"] == len(case.scenario["uavs"])  # they all land in time


# ------------------------------------------------------------------- super


def test_super_without_jitter_is_super_conflict_named_by_the_case():
    for index in range(3):
        case = generate_case("super", index, index, {"n": "5"})
        assert case.scenario == super_conflict(5) | {"name": case.case_id}
        assert case.draws == {}


def test_super_jitter_moves_each_uav_within_its_bounds_and_keeps_the_course_length():
    base = super_conflict(6)
    case = generate_case("super", 2, 0, {"n": 6, "heading_jitter_deg": 3, "position_jitter_m": 50})
    assert case.scenario["uavs"] != base["uavs"]
    for uav, ref, turn in zip(
        case.scenario["uavs"], base["uavs"], case.draws["turn_deg"], strict=True
    ):
        assert math.dist(uav["start_m"], ref["start_m"]) <= 50.2
        assert abs(turn) <= 3.0
        dh = (uav["heading_deg"] - ref["heading_deg"] + 180.0) % 360.0 - 180.0
        assert dh == pytest.approx(turn, abs=1e-5)
        length = math.dist(uav["start_m"], uav["goal_m"])
        assert length == pytest.approx(math.dist(ref["start_m"], ref["goal_m"]), abs=0.2)
    scenario_from_dict(case.scenario)


# ------------------------------------------------------------------- converging


def _check_converging(case: Case, **expected: object) -> None:
    """Every rule of the field holds for the parameters the case was drawn with, and those
    are the ``expected`` ones (field_radius_m and speed_mps as [lo, hi])."""
    p = case.params
    assert {k: p[k] for k in expected} == expected
    (r_lo, r_hi), (s_lo, s_hi) = p["field_radius_m"], p["speed_mps"]
    uavs = case.scenario["uavs"]
    assert [u["id"] for u in uavs] == [f"u{k:02d}" for k in range(p["n"])]
    for i, a in enumerate(uavs):
        for b in uavs[i + 1 :]:
            assert math.dist(a["start_m"], b["start_m"]) >= p["spacing_m"]
            assert math.dist(a["goal_m"], b["goal_m"]) >= p["spacing_m"]
    for u in uavs:
        for point in (u["start_m"], u["goal_m"]):  # on the annulus, within the 10 m rounding
            assert r_lo - 10.0 <= math.hypot(*point) <= r_hi + 10.0
        out = math.degrees(math.atan2(*u["start_m"]))
        back = math.degrees(math.atan2(*u["goal_m"]))
        turn = (back - out) % 360.0 - 180.0  # the goal's bearing off opposite
        assert abs(turn) <= p["goal_spread_deg"] + 0.2
        assert s_lo - 0.25 <= u["speed_mps"] <= s_hi + 0.25
        assert u["speed_mps"] * 2 == round(u["speed_mps"] * 2)
        aim = math.degrees(
            math.atan2(u["goal_m"][0] - u["start_m"][0], u["goal_m"][1] - u["start_m"][1])
        )
        assert abs((u["heading_deg"] - aim + 180.0) % 360.0 - 180.0) <= 0.05
    longest_s = max(math.dist(u["start_m"], u["goal_m"]) / u["speed_mps"] for u in uavs)
    assert 1.3 * longest_s <= case.scenario["duration_s"] < 1.3 * longest_s + 10.0


def test_converging_cases_keep_every_rule_of_the_field_at_the_defaults_and_beyond():
    defaults = {"n": 20, "field_radius_m": [8000.0, 10000.0], "goal_spread_deg": 40.0}
    defaults |= {"speed_mps": [25.0, 40.0], "spacing_m": 2000.0}
    for index in range(3):
        case = generate_case("converging", 5, index)
        _check_converging(case, **defaults)
        assert [x["id"] for x in case.scenario["intruders"]] == [
            "x_straight",
            "x_waypoints",
            "x_slowing",
        ]
    small = {
        "n": 8,
        "field_radius_m": "4000,5000",
        "goal_spread_deg": 10,
        "speed_mps": "15,20",
        "spacing_m": 1500,
        "intruders": 0,
    }
    case = generate_case("converging", 5, 0, small)
    _check_converging(
        case, **small | {"field_radius_m": [4000.0, 5000.0], "speed_mps": [15.0, 20.0]}
    )
    assert "intruders" not in case.scenario
    scenario_from_dict(case.scenario)
    # One intruder: the first of the three, its start scaled with the field (12 km at 10).
    one = generate_case("converging", 5, 0, small | {"intruders": 1})
    assert [x["id"] for x in one.scenario["intruders"]] == ["x_straight"]
    assert one.scenario["intruders"][0]["start_m"][0] == pytest.approx(-6000.0)
    assert one.scenario["uavs"] == case.scenario["uavs"]  # intruders draw the same either way


def test_a_converging_field_too_crowded_to_place_is_a_value_error_naming_what_to_change():
    with pytest.raises(ValueError, match=r"cannot place 40 UAVs 5000 m apart.*lower n"):
        generate_case("converging", 1, 0, {"n": 40, "spacing_m": 5000})


# ------------------------------------------------------------------- the command line


def _generate(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    code = generate_cli.main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_the_cli_writes_count_files_that_validate_with_a_header(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
):
    out_dir = tmp_path / "cases"
    code, out, err = _generate(
        capsys, "pairwise", "--seed", "7", "--count", "4", "--out", str(out_dir),
        "--set", "partner=intruder", "hmd_m=0,800",
    )  # fmt: skip
    assert code == 0, err
    files = sorted(out_dir.glob("*.yaml"))
    assert [f.name for f in files] == [f"pairwise-s7-{i:04d}.yaml" for i in range(4)]
    assert out.strip().splitlines()[-1].startswith("uavsim generate: wrote 4 pairwise case(s)")
    for path in files:
        assert validate_main(path) == 0
    capsys.readouterr()
    text = files[2].read_text()
    header = [line for line in text.splitlines() if line.startswith("#")]
    assert "case 2 of the pairwise family, seed 7" in header[0]
    assert any(
        line.startswith("# params: {") and '"hmd_m": [0.0, 800.0]' in line for line in header
    )
    assert any(line.startswith("# drawn: {") for line in header)
    assert any("written by: uavsim generate pairwise --seed 7 --count 4" in line for line in header)
    expected = generate_case("pairwise", 7, 2, {"partner": "intruder", "hmd_m": "0,800"})
    assert load_scenario(files[2]) == scenario_from_dict(expected.scenario, source=str(files[2]))

    # "this file alone" rewrites exactly this file, whatever --count was
    (alone,) = [line for line in header if "this file alone:" in line]
    command = alone.split("this file alone: uavsim generate ", 1)[1].split()
    files[2].unlink()
    code, _, err = _generate(capsys, *command)
    assert code == 0, err
    assert files[2].read_text().splitlines()[3:] == text.splitlines()[3:]  # past "written by"


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["plane", "--seed", "1", "--count", "2"], ["FAMILY", "'plane'", "pairwise, super"]),
        (["pairwise", "--seed", "1", "--count", "0"], ["--count", ">= 1"]),
        (["pairwise", "--seed", "-3", "--count", "2"], ["--seed", ">= 0"]),
        (["pairwise", "--seed", "1", "--count", "x"], ["--count", "integer"]),
        (["pairwise", "--seed", "1", "--count", "2", "--set", "hmd=4"], ["hmd", "allowed:"]),
        (["pairwise", "--seed", "1", "--count", "2", "--set", "hmd_m=a"], ["hmd_m", "LO,HI"]),
        (["pairwise", "--seed", "1", "--count", "2", "--set", "hmd_m"], ["--set", "NAME=VALUE"]),
        (["super", "--seed", "1", "--count", "2", "--set", "n=1"], ["super: n:", ">= 2"]),
    ],
)
def test_bad_input_is_one_line_on_stderr_and_exit_2(
    args: list[str], words: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
):
    code, _, err = _generate(capsys, *args, "--out", str(tmp_path / "x"))
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    for word in words:
        assert word in err
    assert not (tmp_path / "x").exists()


def test_the_help_lists_every_family_and_parameter_with_its_default(
    capsys: pytest.CaptureFixture[str],
):
    code, out, _ = _generate(capsys, "--help")
    assert code == 0
    for family, spec in REGISTRY.items():
        assert f"  {family.value}: {spec.summary}" in out
        for f in dataclasses.fields(spec.params):
            assert f"    {f.name}: " in out
    assert "t_cpa_s: " in out and "[[120, 200]]" in out


def test_uavsim_generate_through_the_real_command_line(tmp_path: Path):
    proc = subprocess.run(
        [sys.executable, "-m", "scenarios.cli", "generate", "super", "--seed", "0",
         "--count", "2", "--out", str(tmp_path), "--set", "n=4", "position_jitter_m=20"],
        capture_output=True, text=True, cwd=REPO, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "wrote 2 super case(s)" in proc.stdout
    files = sorted(tmp_path.glob("super-s0-*.yaml"))
    assert len(files) == 2 and all(validate_main(p) == 0 for p in files)
    assert load_scenario(files[0]).uavs != load_scenario(files[1]).uavs
