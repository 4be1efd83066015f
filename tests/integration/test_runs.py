"""Whole runs: `uavsim run` starts real agent processes that talk real Zenoh on loopback."""

from __future__ import annotations

import contextlib
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyModeS
import pytest

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "scenarios"
sys.path.insert(0, str(REPO / "tests" / "golden"))
from record import reference_summary  # noqa: E402

AVR_LINE = re.compile(r"^@[0-9A-F]{12}[0-9A-F]{28};$")


def uavsim(*args: str, timeout_s: float = 600.0) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "scenarios.cli", *args],
        capture_output=True,
        text=True,
        timeout=timeout_s,
        cwd=REPO,
    )


def summary_of(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())


def first_strategies(summary: dict) -> dict[str, str]:
    return {
        aircraft_id: a["resolutions"][0]["strategy"]
        for aircraft_id, a in summary["aircraft"].items()
        if a["resolutions"]
    }


@pytest.fixture(scope="module")
def head_on_run(
    tmp_path_factory: pytest.TempPathFactory,
) -> tuple[subprocess.CompletedProcess[str], Path]:
    out = tmp_path_factory.mktemp("head_on")
    return uavsim("run", str(SCENARIOS / "head_on.yaml"), "--out", str(out)), out


def test_head_on_pair_resolves_with_no_los(head_on_run):
    proc, out = head_on_run
    assert proc.returncode == 0, proc.stderr
    summary = summary_of(out)
    assert summary["los_count"] == 0
    assert summary["min_separation_m"] > 1000.0
    assert summary["faults"] == []
    for aircraft_id in ("west", "east"):
        a = summary["aircraft"][aircraft_id]
        assert a["arrived"], aircraft_id
        assert [r["strategy"] for r in a["resolutions"]][:1] == ["heading"]
        assert (
            a["conflicts"]
            and a["conflicts"][0]["intruder"]
            == summary["aircraft"]["east" if aircraft_id == "west" else "west"]["icao"]
        )
    # the agents heard each other only over ADS-B, and decoded what they heard
    assert summary["adsb"]["sent"] > 1000
    assert summary["adsb"]["decoded"] > 0.9 * summary["adsb"]["delivered"]
    assert summary["tracking"]["position_rmse_m"] < 30.0
    # the summary table is on the terminal
    assert "west" in proc.stdout and "loss of separation" in proc.stdout


def test_head_on_run_writes_every_record(head_on_run):
    _, out = head_on_run
    for name in (
        "summary.json",
        "trajectories.csv",
        "events.jsonl",
        "adsb.log",
        "trajectories.png",
        "separation.png",
    ):
        assert (out / name).stat().st_size > 0, name
    lines = (out / "adsb.log").read_text().splitlines()
    assert lines and all(AVR_LINE.match(line) for line in lines)
    # every logged frame is a CRC-valid DF17 squitter of one of the two UAVs
    icaos = {a["icao"] for a in summary_of(out)["aircraft"].values()}
    for line in lines[:: max(len(lines) // 200, 1)]:
        msg = pyModeS.decode(line[13:41])
        assert msg["df"] == 17 and msg["crc_valid"] and msg["icao"] in icaos
    kinds = {json.loads(line)["kind"] for line in (out / "events.jsonl").read_text().splitlines()}
    assert {"track_started", "conflict_detected", "resolution", "arrived"} <= kinds
    header = (out / "trajectories.csv").read_text().splitlines()[0]
    assert header.startswith("t_s,id,kind,x_m,y_m")


# The showcase and ring8 tests read the golden records (tests/golden/<platform>/<name>/): the
# distributed run of each of these scenarios gives its record byte for byte
# (tests/integration/test_golden.py), so what a record says, the run does; running
# them again here cost minutes of the suite and proved nothing more.


@pytest.mark.parametrize("strategy", ["speed", "heading", "compound"])
def test_each_showcase_selects_its_strategy(strategy):
    summary = reference_summary(f"showcase_{strategy}")
    assert first_strategies(summary) == {"uav": strategy}
    assert summary["los_count"] == 0


def test_ring8_ends_with_no_los():
    summary = reference_summary("ring8")
    assert summary["los_count"] == 0
    assert len(summary["aircraft"]) == 8
    assert all(a["resolutions"] for a in summary["aircraft"].values())


def _strip_wall(summary: dict) -> dict:
    summary = dict(summary)
    summary.pop("wall_time_s")
    return summary


@pytest.mark.slow
def test_lockstep_runs_are_identical_with_the_other_core_busy(tmp_path, head_on_run):
    _, first = head_on_run
    busy = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        second = tmp_path / "again"
        proc = uavsim("run", str(SCENARIOS / "head_on.yaml"), "--out", str(second), "--quiet")
    finally:
        busy.kill()
        busy.wait()
    assert proc.returncode == 0, proc.stderr
    for name in ("trajectories.csv", "events.jsonl", "adsb.log", "tracks.csv"):
        assert (first / name).read_bytes() == (second / name).read_bytes(), name
    assert _strip_wall(summary_of(first)) == _strip_wall(summary_of(second))


def _agent_pids(out: Path, agent_id: str) -> list[int]:
    """Pids of the agent processes of this run (found by their command lines)."""
    pids = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            argv = (entry / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if str(out / "config" / f"{agent_id}.json").encode() in argv:
            pids.append(int(entry.name))
    return pids


def test_agent_killed_mid_run_gives_exit_3_and_keeps_the_records(tmp_path):
    out = tmp_path / "killed"
    runner = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "scenarios.cli",
            "run",
            str(SCENARIOS / "head_on.yaml"),
            "--out",
            str(out),
            "--quiet",
        ],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        journal = out / "journal.jsonl"
        deadline = time.monotonic() + 120
        killed_at_s = None
        while time.monotonic() < deadline and killed_at_s is None:
            time.sleep(0.5)
            if journal.exists() and '"t_s":60.' in journal.read_text():
                pids = _agent_pids(out, "east")
                assert pids
                for pid in pids:
                    os.kill(pid, signal.SIGKILL)
                killed_at_s = time.monotonic()
        assert killed_at_s is not None, "the run never got going"
        _, stderr = runner.communicate(timeout=300)
    finally:
        if runner.poll() is None:
            runner.kill()
    assert runner.returncode == 3, stderr
    summary = summary_of(out)
    assert [(f["id"], f["kind"]) for f in summary["faults"]] == [("east", "died")]
    rows = [line.split(",") for line in (out / "trajectories.csv").read_text().splitlines()[1:]]
    east_t = [float(r[0]) for r in rows if r[1] == "east"]
    west_t = [float(r[0]) for r in rows if r[1] == "west"]
    # east's record up to the kill is kept; west flew on without it
    assert east_t and min(east_t) == 0.0 and max(east_t) >= 50.0
    assert max(west_t) > max(east_t)


def test_invalid_scenario_is_exit_2_with_one_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        (SCENARIOS / "head_on.yaml").read_text().replace("speed_mps: 40", "speed_mps: -40", 1)
    )
    proc = uavsim("run", str(bad), "--out", str(tmp_path / "out"))
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "bad.yaml" in lines[0] and "speed_mps" in lines[0]
    assert not (tmp_path / "out").exists()


def test_deaf_uavs_lose_separation_and_fail_on_los(tmp_path):
    deaf = tmp_path / "deaf.yaml"
    text = (SCENARIOS / "head_on.yaml").read_text().replace("name: head_on", "name: deaf")
    deaf.write_text(text + "adsb: {loss: 1.0}\n")
    proc = uavsim(
        "run",
        str(deaf),
        "--out",
        str(tmp_path / "out"),
        "--quiet",
        "--fail-on-los",
        "--duration-s",
        "200",
    )
    assert proc.returncode == 1, proc.stderr
    summary = summary_of(tmp_path / "out")
    assert summary["los_count"] == 1
    assert summary["adsb"]["decoded"] == 0 and summary["adsb"]["lost"] > 0


def test_realtime_clock_runs_at_the_time_scale_and_resolves(tmp_path):
    proc = uavsim(
        "run",
        str(SCENARIOS / "head_on.yaml"),
        "--out",
        str(tmp_path),
        "--quiet",
        "--clock",
        "realtime",
        "--time-scale",
        "20",
    )
    assert proc.returncode == 0, proc.stderr
    summary = summary_of(tmp_path)
    assert summary["los_count"] == 0
    assert all(a["arrived"] for a in summary["aircraft"].values())
    # ~305 simulated seconds at 20x: about 15 s of stepping, never faster than the clock
    assert summary["wall_time_s"] >= summary["sim_time_s"] / 20.0
    # how each process ran: ticks, late ticks, CPU, memory, and the frames' latency
    processes = json.loads((tmp_path / "processes.json").read_text())
    assert set(processes) == {"east", "west"}
    for node in processes.values():
        assert node["ticks"] >= summary["sim_time_s"] / 0.1
        assert 0 <= node["late_ticks"] < node["ticks"]
        assert node["cpu_s"] > 0 and node["max_rss_mb"] > 10
        delivery, update = node["latency_ms"]["delivery"], node["latency_ms"]["track_update"]
        # each hears the other's ~4 frames per simulated second
        assert delivery["count"] >= 3 * summary["sim_time_s"]
        assert 0 <= delivery["p50"] <= delivery["p99"] <= delivery["max"]
        assert update["p50"] >= delivery["p50"]


def test_agent_frozen_with_sigstop_is_reported_and_the_others_carry_on(tmp_path):
    out = tmp_path / "frozen"
    runner = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "scenarios.cli",
            "run",
            str(SCENARIOS / "head_on.yaml"),
            "--out",
            str(out),
            "--quiet",
        ],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    stopped: list[int] = []
    try:
        journal = out / "journal.jsonl"
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not stopped:
            time.sleep(0.5)
            if journal.exists() and '"t_s":60.' in journal.read_text():
                stopped = _agent_pids(out, "east")
                for pid in stopped:
                    os.kill(pid, signal.SIGSTOP)
        assert stopped, "the run never got going"
        _, stderr = runner.communicate(timeout=300)
    finally:
        if runner.poll() is None:
            runner.kill()
        for pid in stopped:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
    assert runner.returncode == 3, stderr
    faults = summary_of(out)["faults"]
    assert [(f["id"], f["kind"]) for f in faults] == [("east", "frozen")]
    # the fault is dated where east froze: after the point we stopped it at, at
    # its last recorded state (when the SIGSTOP lands depends on this machine)
    rows = (out / "trajectories.csv").read_text().splitlines()[1:]
    east_last_t_s = max(float(r.split(",")[0]) for r in rows if r.split(",")[1] == "east")
    assert faults[0]["t_s"] >= 60.0
    assert faults[0]["t_s"] == pytest.approx(east_last_t_s, abs=1.0)
    west = summary_of(out)["aircraft"]["west"]
    assert west["arrived"]


def test_in_process_driver_reproduces_the_distributed_lockstep_run(head_on_run):
    """The sweeps in bench/ drive the cores in one process; they must be the same run."""
    from scenarios.inprocess import run_in_process
    from scenarios.schema import load_scenario, scenario_to_dict

    _, out = head_on_run
    result = run_in_process(scenario_to_dict(load_scenario(SCENARIOS / "head_on.yaml")))
    rows = [line.split(",") for line in (out / "trajectories.csv").read_text().splitlines()[1:]]
    distributed = {(r[1], r[0]): (float(r[3]), float(r[4])) for r in rows}
    compared = 0
    for aircraft_id, samples in result.truth.items():
        for t_s, x_m, y_m in samples:
            key = (aircraft_id, f"{t_s:.6f}")
            if key in distributed:
                x_csv, y_csv = distributed[key]  # written to the millimetre
                assert abs(x_csv - x_m) <= 5e-4 + 1e-9 and abs(y_csv - y_m) <= 5e-4 + 1e-9, key
                compared += 1
    assert compared > 0.95 * len(rows)


ARRIVAL_YAML = """\
name: arrival
seed: 3
duration_s: 460
step_s: 0.1
on_arrival: loiter
separation: {horizontal_m: 1000, vertical_m: 100}
detection: {lookahead_s: 120}
resolution: {dv_max_mps: 8, dheading_max_deg: 45}
uavs:
  - {id: early, start_m: [0, -1500], alt_m: 120, heading_deg: 0, speed_mps: 40, goal_m: [0, 0]}
  - {id: lander, start_m: [-6000, -1500], alt_m: 120, heading_deg: 0, speed_mps: 40,
     goal_m: [-6000, 0], on_arrival: land}
  - {id: passer, start_m: [-12000, 0], alt_m: 120, heading_deg: 90, speed_mps: 40,
     goal_m: [6000, 0], on_arrival: land}
"""


def test_landing_and_loitering_agree_in_process_and_distributed(tmp_path):
    """A UAV that lands leaves the truth in both drivers; one that loiters stays, the same."""
    from scenarios.inprocess import run_in_process
    from scenarios.schema import load_scenario

    path = tmp_path / "arrival.yaml"
    path.write_text(ARRIVAL_YAML)
    out = tmp_path / "out"
    proc = uavsim("run", str(path), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    summary = summary_of(out)
    result = run_in_process(load_scenario(path))
    rows = [line.split(",") for line in (out / "trajectories.csv").read_text().splitlines()[1:]]
    distributed = {(r[1], r[0]): (float(r[3]), float(r[4])) for r in rows}
    in_process = {
        (aircraft_id, f"{t_s:.6f}"): (x_m, y_m)
        for aircraft_id, samples in result.truth.items()
        for t_s, x_m, y_m in samples
    }
    assert set(distributed) == set(in_process)  # the same aircraft on the air at every step
    for key, (x_m, y_m) in in_process.items():
        x_csv, y_csv = distributed[key]  # written to the millimetre
        assert abs(x_csv - x_m) <= 5e-4 + 1e-9 and abs(y_csv - y_m) <= 5e-4 + 1e-9, key
    lander = summary["aircraft"]["lander"]
    assert lander["arrival_action"] == "land"
    lander_last_t_s = max(float(r[0]) for r in rows if r[1] == "lander")
    assert lander_last_t_s == pytest.approx(lander["arrival_time_s"], abs=1e-6)
    assert summary["aircraft"]["early"]["arrival_action"] == "loiter"
    early_last_t_s = max(float(r[0]) for r in rows if r[1] == "early")
    assert early_last_t_s == max(float(r[0]) for r in rows)  # on the air to the end
    assert {tuple(p) for p in result.los_pairs} == {
        (p["a"], p["b"]) for p in summary["pairs"] if p["los"]
    }
