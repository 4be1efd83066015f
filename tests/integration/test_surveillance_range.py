"""Geographic tiles: an agent receives only the frames of senders within its range.

Two head-on pairs 60 km apart, with a 10 km surveillance range: each UAV
must hear its opponent (and resolve), and none of the other pair's frames.
In real time the other pair's frames are never delivered by Zenoh at all
(the agent subscribes to the tiles in range only); in lockstep every frame
arrives and the agent drops the out-of-range ones itself, with the same
outcome. Without a range every UAV hears all three others.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]
PARTNER = {"a1": "a2", "a2": "a1", "b1": "b2", "b2": "b1"}


def two_pairs(range_m: float | None) -> dict:
    def uav(uid: str, x: float, y: float, heading: float, goal_x: float) -> dict:
        return {
            "id": uid,
            "start_m": [x, y],
            "alt_m": 120,
            "heading_deg": heading,
            "speed_mps": 30,
            "goal_m": [goal_x, y],
        }

    scenario = {
        "name": "two_pairs",
        "description": "two head-on pairs 60 km apart",
        "seed": 3,
        "duration_s": 260,
        "separation": {"horizontal_m": 500.0, "vertical_m": 100.0},
        "detection": {"lookahead_s": 120.0},
        "uavs": [
            uav("a1", 0, 0, 90, 7000),
            uav("a2", 7000, 0, 270, 0),
            uav("b1", 0, 60_000, 90, 7000),
            uav("b2", 7000, 60_000, 270, 0),
        ],
    }
    if range_m is not None:
        scenario["adsb"] = {"surveillance_range_m": range_m}
    return scenario


def run(tmp_path: Path, name: str, scenario: dict, *extra: str) -> tuple[dict, dict]:
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(scenario))
    out = tmp_path / name
    argv = [sys.executable, "-m", "scenarios.cli", "run", str(path), "--out", str(out)]
    proc = subprocess.run(
        [*argv, "--quiet", *extra],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=REPO,
    )
    assert proc.returncode == 0, proc.stderr
    processes = json.loads((out / "processes.json").read_text())
    return json.loads((out / "summary.json").read_text()), processes


def assert_resolved(summary: dict) -> None:
    assert summary["los_count"] == 0
    for uid, a in summary["aircraft"].items():
        assert a["resolutions"], f"{uid} never manoeuvred"
        assert {c["intruder_id"] for c in a["conflicts"]} <= {PARTNER[uid]}


@pytest.mark.parametrize("clock", ["lockstep", "realtime"])
def test_an_agent_hears_only_senders_within_its_range(tmp_path, clock):
    # 10x: at 20x a run beside the overload test (20 agents on one CPU) fell behind
    extra = ["--clock", "realtime", "--time-scale", "10"] if clock == "realtime" else []
    summary, processes = run(tmp_path, "ranged", two_pairs(10_000.0), *extra)
    assert_resolved(summary)
    aircraft = summary["aircraft"]
    for uid, a in aircraft.items():
        partner = PARTNER[uid]
        # What reached its ADS-B subscription: what it heard, plus what its per-sender
        # rate limit dropped of a backlog delivered at once (a receiver held up ~2 wall s
        # at 10x on a loaded machine; broadcaster.bus.rate_limit). A sender's ticks more
        # than 0.5 s late transmit nothing (frames_not_sent_late), though the agent
        # counted them sent. On a quiet machine both are 0; lockstep has neither.
        rate_limited = processes[uid].get("rate_limited", {})
        heard = (
            a["adsb"]["delivered"]
            + a["adsb"]["lost"]
            + rate_limited.get(aircraft[partner]["icao"], 0)
        )
        partner_put = aircraft[partner]["adsb"]["sent"] - processes[partner]["frames_not_sent_late"]
        others_sent = sum(aircraft[o]["adsb"]["sent"] for o in aircraft if o not in (uid, partner))
        assert heard == pytest.approx(partner_put, rel=0.05), (uid, processes[uid])
        assert set(rate_limited) <= {aircraft[partner]["icao"]}, uid
        if clock == "lockstep":
            # every frame of the other pair reached it and was dropped, counted
            assert a["adsb"]["out_of_range"] == pytest.approx(others_sent, rel=0.02), uid
        else:
            # Zenoh never delivered them: it did not subscribe to their tiles
            assert a["adsb"]["out_of_range"] == 0, uid


def test_without_a_range_every_agent_hears_the_whole_fleet(tmp_path):
    summary, _ = run(tmp_path, "unlimited", two_pairs(None))
    assert_resolved(summary)
    aircraft = summary["aircraft"]
    for uid, a in aircraft.items():
        others_sent = sum(aircraft[o]["adsb"]["sent"] for o in aircraft if o != uid)
        assert a["adsb"]["delivered"] == pytest.approx(others_sent, rel=0.02)
        assert a["adsb"]["out_of_range"] == 0
