"""Companion clocks skewed: UAVs whose own clocks are off GNSS time by up to +-0.5 s.

A UAV's ``clock_offset_s`` (scenario schema) moves its process's own clock: it starts,
ticks and stamps what it hears by that clock (broadcaster.bus.node). The runs are real
time (`--clock realtime`), real processes, real Zenoh. The offsets are in simulated
seconds (wall seconds at time scale 1), so a run at time scale k keeps the skew the
trackers see (0.5 s of flight) while the wall offset is 0.5/k s; the real-time runs are
sped up to fit a test: head_on at 20x (~17 s of wall time), ring8 at 5x and only up to
t = 600 s, past the middle where all 28 pairs meet (~125 s). At 10x, beside the suite's
other worker on 2 cores, its nine processes ran a third to a half of their ticks late,
silenced hundreds of frames each (a tick 0.5 s late transmits nothing), and one pair lost
separation: what an overloaded machine gives, not what the clocks do.

What must hold: no loss of separation, every UAV resolves (and in head_on both turn and
arrive), no process is reported as a fault; and the skew is visible in the latency
figures: the delivery latency of a sender whose clock is d ahead is about d / k shorter
(its ticks run early), per sender in ``processes.json``.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]


def uavsim(*args: str, timeout_s: float = 300.0) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "scenarios.cli", *args],
        capture_output=True,
        text=True,
        timeout=timeout_s,
        cwd=REPO,
    )


def skewed(name: str, offsets_s: dict[str, float], folder: Path) -> Path:
    """The library scenario `name` with the given UAVs' clock_offset_s."""
    data = yaml.safe_load((REPO / "scenarios" / f"{name}.yaml").read_text())
    for uav in data["uavs"]:
        if uav["id"] in offsets_s:
            uav["clock_offset_s"] = offsets_s[uav["id"]]
    path = folder / f"{name}_skewed.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def delivery_p50_ms(out: Path, receiver: str, sender_icao: str) -> float:
    node = json.loads((out / "processes.json").read_text())[receiver]
    return float(node["latency_ms"]["delivery_by_sender"][sender_icao]["p50"])


@pytest.mark.parametrize("value", ["9", "-5.5", "soon", ".nan"])
def test_a_bad_clock_offset_is_one_line_and_exit_2(tmp_path: Path, value: str) -> None:
    text = (REPO / "scenarios" / "head_on.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        text.replace("goal_m: [6000, 0]}", f"goal_m: [6000, 0], clock_offset_s: {value}}}")
    )
    proc = uavsim("run", str(bad), "--out", str(tmp_path / "out"))
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert lines[0].startswith(f"{bad}: uavs[0].clock_offset_s: ")
    assert "must be a finite number >= -5 and <= 5" in lines[0]
    assert not (tmp_path / "out").exists()


def test_head_on_with_clocks_half_a_second_apart_each_way_still_resolves(tmp_path: Path) -> None:
    scenario = skewed("head_on", {"west": 0.5, "east": -0.5}, tmp_path)
    out = tmp_path / "out"
    proc = uavsim(
        "run", str(scenario), "--out", str(out), "--quiet", "--clock", "realtime",
        "--time-scale", "20",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["faults"] == []
    assert summary["los_count"] == 0 and summary["min_separation_m"] > 1000.0
    for aircraft_id in ("west", "east"):
        a = summary["aircraft"][aircraft_id]
        assert a["arrived"], aircraft_id
        assert [r["strategy"] for r in a["resolutions"]][:1] == ["heading"], aircraft_id
    # tracks stay good: a sender 0.5 s off is 20 m off at 40 m/s (unskewed: ~4 m)
    assert summary["tracking"]["position_rmse_m"] < 80.0
    # west's clock is 1 s (50 ms of wall time at 20x) ahead of east's: east hears west's
    # frames ~50 ms "early", west hears east's ~50 ms "late", whatever the bus adds
    icao = {i: summary["aircraft"][i]["icao"] for i in ("west", "east")}
    at_east = delivery_p50_ms(out, "east", icao["west"])
    at_west = delivery_p50_ms(out, "west", icao["east"])
    assert at_east < -25.0, at_east
    assert at_west > 45.0, at_west
    assert 70.0 < at_west - at_east < 130.0, (at_west, at_east)


@pytest.mark.slow
def test_ring8_with_skewed_clocks_resolves_through_the_middle(tmp_path: Path) -> None:
    offsets_s = {"ring0": 0.5, "ring1": -0.5, "ring2": 0.25, "ring3": -0.25}
    offsets_s |= {"ring4": 0.5, "ring5": -0.5}  # ring6 and ring7 keep GNSS time
    scenario = skewed("ring8", offsets_s, tmp_path)
    out = tmp_path / "out"
    proc = uavsim(
        "run", str(scenario), "--out", str(out), "--quiet", "--clock", "realtime",
        "--time-scale", "5", "--duration-s", "600",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["faults"] == []
    assert summary["los_count"] == 0 and summary["min_separation_m"] > 3000.0
    assert all(a["resolutions"] for a in summary["aircraft"].values())
    # seen from the two receivers on GNSS time, per sender: d ahead -> d/5 s earlier
    icao = {i: a["icao"] for i, a in summary["aircraft"].items()}
    for receiver in ("ring6", "ring7"):
        p50 = {
            s: delivery_p50_ms(out, receiver, icao[s]) for s in ("ring0", "ring1", "ring2", "ring3")
        }
        assert 140.0 < p50["ring1"] - p50["ring0"] < 260.0, (receiver, p50)  # 1 s apart
        assert 50.0 < p50["ring3"] - p50["ring2"] < 150.0, (receiver, p50)  # 0.5 s apart
