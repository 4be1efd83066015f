"""An overloaded machine: far more agents in real time than the CPU can carry.

About 20 agents keep a 1x real-time clock on 2 cores (BENCHMARKS.md, real time at
scale), and 20 agents pinned to one CPU at 1x came out just under the 1 % rule on one
machine and just over it on another. This test runs 20 agents at 3x real time (30
simulated seconds in 10 wall seconds) with the whole run (runner, router and every
agent) pinned to ONE CPU: about three times what that CPU carries at 1x, so the run
falls behind on any machine, however many cores it has. (More agents at 1x instead, 40,
starved the processes of one CPU shared with other tests until their links dropped and
their final records were lost.) Real processes, real Zenoh.

What must hold:
- late ticks are reported per process (summary.json ``realtime.processes`` and
  processes.json agree), and the run says it was overloaded (``realtime.overloaded``,
  the rule stated, and a warning on the terminal);
- no process is declared dead or frozen: they were all slow, none stopped (exit 0,
  no faults, every final record in);
- nothing recorded is lost: every UAV's truth at every one of its ticks is in
  trajectories.csv, and every frame put on the air is in adsb.log (the frames an agent
  computed while more than 0.5 s late and did not send, as a radio cannot send in the
  past, are counted apart);
- a stall is reported for what it was: one shorter than the link lease is no fault, a
  longer one is a "stalled" fault with its length once the process goes on (not
  "frozen" for good).
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import json
import math
import os
import signal
import subprocess
import sys
import time
from collections import defaultdict
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]
N_UAVS = 20
TIME_SCALE = 3.0
DURATION_S = 30.0
STEP_S = 0.1


def ring(n: int) -> dict:
    """n UAVs on a 10 km circle, each flying at the opposite point at 30 m/s; every
    agent hears every other (no surveillance range), as in bench_realtime."""
    uavs = []
    for i in range(n):
        a = 2.0 * math.pi * i / n
        x, y = 10_000.0 * math.sin(a), 10_000.0 * math.cos(a)
        uavs.append(
            {
                "id": f"u{i:02d}",
                "start_m": [round(x, 1), round(y, 1)],
                "alt_m": 150,
                "heading_deg": round((math.degrees(a) + 180.0) % 360.0, 3),
                "speed_mps": 30,
                "goal_m": [round(-x, 1), round(-y, 1)],
            }
        )
    return {
        "name": "overload",
        "seed": 13,
        "duration_s": DURATION_S,
        "step_s": STEP_S,
        "clock": "realtime",
        "time_scale": TIME_SCALE,
        "separation": {"horizontal_m": 1000, "vertical_m": 100},
        "detection": {"lookahead_s": 120},
        "resolution": {"dv_max_mps": 8, "dheading_max_deg": 45},
        "uavs": uavs,
    }


@pytest.mark.slow
def test_twenty_agents_at_3x_on_one_cpu_are_reported_overloaded_and_nothing_is_lost(
    tmp_path: Path,
) -> None:
    scenario = tmp_path / "overload.yaml"
    scenario.write_text(yaml.safe_dump(ring(N_UAVS), sort_keys=False))
    out = tmp_path / "out"
    one_cpu = min(os.sched_getaffinity(0))
    proc = subprocess.run(
        [sys.executable, "-m", "scenarios.cli", "run", str(scenario), "--out", str(out), "--quiet"],
        capture_output=True,
        text=True,
        timeout=240,
        cwd=REPO,
        preexec_fn=lambda: os.sched_setaffinity(0, {one_cpu}),  # the children inherit it
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["faults"] == []  # slow is not dead: nobody was declared dead or frozen

    # the verdict, with its rule, per process, and on the terminal
    realtime = summary["realtime"]
    assert realtime["overloaded"] is True
    assert "1 %" in realtime["rule"]
    assert realtime["late_tick_fraction_max"] > 0.01
    assert realtime["late_processes"]
    assert "warning: the machine was overloaded" in proc.stderr
    assert realtime["without_record"] == []
    processes = json.loads((out / "processes.json").read_text())
    ids = [f"u{i:02d}" for i in range(N_UAVS)]
    assert sorted(realtime["processes"]) == sorted(processes) == ids
    n_ticks = round(DURATION_S / STEP_S) + 1
    for pid in ids:
        mine, node = realtime["processes"][pid], processes[pid]
        assert mine["ticks"] == node["ticks"] == n_ticks, pid
        assert mine["late_ticks"] == node["late_ticks"], pid
        assert mine["max_late_s"] == node["max_late_s"], pid
    late = [realtime["processes"][p] for p in realtime["late_processes"]]
    assert all(p["late_tick_fraction"] > 0.01 for p in late)
    # the worst process really fell behind by more than a tick (wall seconds), and said
    # by how much
    assert max(p["max_late_s"] for p in late) > STEP_S / TIME_SCALE

    # nothing recorded is lost: every UAV's truth at every tick
    times: dict[str, set[int]] = defaultdict(set)
    with (out / "trajectories.csv").open() as f:
        for row in csv.DictReader(f):
            times[row["id"]].add(round(float(row["t_s"]) / STEP_S))
    assert sorted(times) == ids
    for pid in ids:
        assert times[pid] == set(range(n_ticks)), pid
    # and every frame put on the air is in adsb.log
    not_sent = sum(p["frames_not_sent_late"] for p in realtime["processes"].values())
    logged = len((out / "adsb.log").read_text().splitlines())
    assert logged == summary["adsb"]["sent"] - not_sent
    # ~4 squitters a simulated second each were computed; at 3x on one CPU most ticks
    # start more than 0.5 s late, so many of them stayed silent, and some went out
    assert summary["adsb"]["sent"] > 0.5 * N_UAVS * DURATION_S * 4
    assert not_sent > 0 and logged > 0


def _pids_of(out: Path, proc_id: str) -> list[int]:
    """Pids of the process of this run whose configuration is <out>/config/<proc_id>.json."""
    wanted = str(out / "config" / f"{proc_id}.json").encode()
    pids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if wanted in (entry / "cmdline").read_bytes().split(b"\0"):
                    pids.append(int(entry.name))
            except OSError:
                continue
    return pids


def test_a_short_stall_is_no_fault_and_a_long_one_is_reported_as_long_as_it_was(
    tmp_path: Path,
) -> None:
    """Real time, head_on at 4x: west stopped (SIGSTOP) for 3 s, shorter than the link
    lease (5 s); east for 9 s, longer. West is no fault, catches up and loses nothing;
    east is reported "stalled" for about 9 s (not "frozen" for good: it went on), and
    its record goes on after the stall."""
    out = tmp_path / "out"
    runner = subprocess.Popen(
        [
            sys.executable, "-m", "scenarios.cli", "run", "head_on", "--out", str(out),
            "--quiet", "--clock", "realtime", "--time-scale", "4", "--duration-s", "80",
        ],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    stopped: dict[str, list[int]] = {}
    try:
        journal = out / "journal.jsonl"
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not stopped:
            time.sleep(0.2)
            if journal.exists() and '"t_s":12.' in journal.read_text():
                stopped = {pid: _pids_of(out, pid) for pid in ("west", "east")}
                for pids in stopped.values():
                    for p in pids:
                        os.kill(p, signal.SIGSTOP)
        assert stopped and all(stopped.values()), "the run never got going"
        time.sleep(3.0)
        for p in stopped["west"]:
            os.kill(p, signal.SIGCONT)
        time.sleep(6.0)
        for p in stopped["east"]:
            os.kill(p, signal.SIGCONT)
        _, stderr = runner.communicate(timeout=120)
    finally:
        if runner.poll() is None:
            runner.kill()
        for pids in stopped.values():
            for p in pids:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(p, signal.SIGCONT)
    assert runner.returncode == 3, stderr[-2000:]  # a fault: east's stall
    summary = json.loads((out / "summary.json").read_text())
    [fault] = summary["faults"]
    assert (fault["id"], fault["kind"]) == ("east", "stalled"), fault
    silent_s = float(fault["detail"].split("no progress for ")[1].split(" s")[0])
    assert 7.5 < silent_s < 11.0, fault
    timing = summary["realtime"]["processes"]
    assert 2.5 < timing["west"]["max_late_s"] < 5.0, timing
    assert 8.0 < timing["east"]["max_late_s"] < 11.0, timing
    times: dict[str, set[int]] = defaultdict(set)
    with (out / "trajectories.csv").open() as f:
        for row in csv.DictReader(f):
            times[row["id"]].add(round(float(row["t_s"]) / STEP_S))
    n_ticks = round(80 / STEP_S) + 1
    assert times["west"] == set(range(n_ticks))  # the short stall lost nothing
    # The long one: the router dropped east's link after the lease; east catches up at
    # full speed as soon as it goes on, and what it puts before its client has
    # reconnected is lost (20-45 of its 801 ticks in the runs so far): one block of
    # ticks, in the catch-up after the stall (stopped at t ~ 12 s, 9 s = 36 simulated
    # s at 4x); everything before and after it is kept.
    lost = sorted(set(range(n_ticks)) - times["east"])
    if lost:
        assert lost == list(range(lost[0], lost[-1] + 1)), lost
        assert lost[0] >= 120 and lost[-1] <= 120 + 36 / STEP_S + 20, (lost[0], lost[-1])
    assert len(lost) < 0.1 * n_ticks


@pytest.mark.slow
def test_a_recording_that_falls_behind_every_process_stops_the_run_and_keeps_its_records(
    tmp_path: Path,
) -> None:
    """Real time, head_on at 2x: the runner's recording is held up (its progress hook
    blocks once, as a runner starved of CPU would) for longer than
    RECORDING_BEHIND_LIMIT_S, while both agents keep flying. The run is stopped with one
    "overloaded" fault of the runner that says why, no agent is declared dead or frozen
    (each one's final record came in before it closed), and every tick each agent
    flew up to the stop is in trajectories.csv."""
    from scenarios.runner import RECORDING_BEHIND_LIMIT_S, RunOptions, run_scenario
    from scenarios.schema import load_scenario

    scenario = dataclasses.replace(
        load_scenario(REPO / "scenarios" / "head_on.yaml"),
        clock="realtime",
        time_scale=2.0,
        duration_s=300.0,
    )
    held: list[float] = []

    def hold_once(recorder: object) -> None:
        if not held and getattr(recorder, "sim_time_s", 0.0) > 10.0:
            held.append(time.monotonic())
            time.sleep(RECORDING_BEHIND_LIMIT_S + 2.0)

    out = tmp_path / "out"
    result = run_scenario(scenario, RunOptions(out_dir=out, progress=False, on_progress=hold_once))
    assert held, "the run never got going"
    assert result.exit_code == 3
    summary = result.summary
    [fault] = summary["faults"]
    assert (fault["id"], fault["kind"]) == ("runner", "overloaded"), fault
    assert "behind every process" in fault["detail"] and "stopped" in fault["detail"]
    # stopped right after the hold (at 2x, 32 wall s are 64 simulated s), long before the end
    hold_sim_s = 2.0 * (RECORDING_BEHIND_LIMIT_S + 2.0)
    assert 10.0 + hold_sim_s < summary["sim_time_s"] < 30.0 + hold_sim_s, summary["sim_time_s"]
    assert summary["realtime"]["without_record"] == []
    times: dict[str, set[int]] = defaultdict(set)
    with (out / "trajectories.csv").open() as f:
        for row in csv.DictReader(f):
            times[row["id"]].add(round(float(row["t_s"]) / STEP_S))
    assert scenario.step_s == STEP_S
    assert sorted(times) == ["east", "west"]
    for pid, ticks in times.items():
        assert ticks == set(range(max(ticks) + 1)), pid  # every tick up to the stop
        assert max(ticks) * STEP_S > 10.0 + hold_sim_s, pid  # it flew on through the hold
