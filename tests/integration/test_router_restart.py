"""The fleet's router killed (SIGKILL) mid-run and restarted on the same endpoint.

Two deployed agents (`uavsim agent --config`) in client mode reach each other only
through one `uavsim router` on loopback, flying head-on at 60 m/s in real time (time
scale 1). Once each has the other's track, the router is killed with SIGKILL, and
started again on the same endpoint 4 s later. What a user of the fleet would see:

- neither agent dies; each reconnects by itself and flies to the end of the run
  (exit code 0);
- nothing already recorded is lost: each agent's own record has a truth line for every
  tick, the events from before the kill and its final record;
- each agent's final record reports the gap (the other's address, its last frame before
  the kill, its first after the restart);
- the tracks come back: at the end each has a track of the other, where the other
  really is, and the pair ends separated by more than R.
"""

from __future__ import annotations

import math
import subprocess
import time

import pytest
from deployed import (
    REPO,
    UAVSIM,
    agent_file,
    final_record,
    free_port,
    icao_of,
    records,
    start_agent,
    wait_all,
    wait_until_tracked,
)

R_M = 1000.0
ROUTER_DOWN_S = 4.0
KILL_BY_S = 10.0  # the kill comes once both have the other's track, by this t at the latest
SLACK_S = 2.0  # agents' recorded times may trail the wall clock on a loaded machine
DURATION_S = 50.0  # closest approach (without avoidance) at t = 40 s
STEP_S = 0.1
GEOMETRY = {
    "west": {"start_m": [-2400, 0], "heading_deg": 90, "goal_m": [12000, 0]},
    "east": {"start_m": [2400, 0], "heading_deg": 270, "goal_m": [-12000, 0]},
}


def _start_router(endpoint: str) -> subprocess.Popen[str]:
    router = subprocess.Popen(
        [*UAVSIM, "router", "--listen", endpoint],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    assert router.stdout is not None
    line = router.stdout.readline()  # it prints once it listens
    assert "listening" in line, line
    return router


@pytest.mark.slow
def test_router_killed_and_restarted_agents_reconnect_and_keep_records(tmp_path):
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    router = _start_router(endpoint)
    agents: list[subprocess.Popen[str]] = []
    try:
        start_utc = time.time() + 5.0
        for uav_id in ("west", "east"):
            config = agent_file(
                tmp_path,
                uav_id,
                run="routerrestart",
                start_utc=start_utc,
                time_scale=1.0,
                duration_s=DURATION_S,
                uav={"alt_m": 120, "speed_mps": 60, **GEOMETRY[uav_id]},
                zenoh={"mode": "client", "connect": [endpoint], "multicast_scouting": False},
            )
            agents.append(start_agent(config))
        wait_until_tracked(tmp_path, ("west", "east"), by_wall_s=start_utc + KILL_BY_S)
        router.kill()  # SIGKILL: no goodbye to anyone
        router.wait()
        kill_t_s = time.time() - start_utc  # the agents' clock (time scale 1)
        before_kill = {uav_id: records(tmp_path, uav_id) for uav_id in ("west", "east")}
        time.sleep(ROUTER_DOWN_S)
        router = _start_router(endpoint)
        restart_t_s = time.time() - start_utc
        alive_after_restart = [p.poll() is None for p in agents]
        codes = wait_all(agents, timeout_s=DURATION_S + 30.0)
    finally:
        for p in [*agents, router]:
            if p.poll() is None:
                p.kill()
            p.wait()
    logs = [p.stdout.read() if p.stdout else "" for p in agents]
    assert alive_after_restart == [True, True], logs
    assert codes == [0, 0], logs

    truth: dict[str, dict[float, tuple[float, float]]] = {}
    for uav_id in ("west", "east"):
        own = records(tmp_path, uav_id)
        # Nothing written before the kill is lost, and the record goes on to the end.
        assert own[: len(before_kill[uav_id])] == before_kill[uav_id], uav_id
        truth[uav_id] = {
            round(r["t_s"], 1): (r["aircraft"][0]["x_m"], r["aircraft"][0]["y_m"])
            for r in own
            if r["kind"] == "truth"
        }
        assert len(truth[uav_id]) == round(DURATION_S / STEP_S) + 1, uav_id
        assert any(r["kind"] == "track_started" and r["t_s"] < kill_t_s for r in own)
        assert own[-1]["kind"] == "final", own[-1]

    for uav_id, other in (("west", "east"), ("east", "west")):
        own = records(tmp_path, uav_id)
        other_icao = icao_of(tmp_path, other)
        # The gap, in its own final record: from about the kill to after the restart.
        gaps = final_record(tmp_path, uav_id)["node"]["hearing_gaps"]
        assert [g["icao"] for g in gaps] == [other_icao], gaps
        (gap,) = gaps
        assert kill_t_s - SLACK_S < gap["last_heard_t_s"] <= kill_t_s + 0.5, (gap, kill_t_s)
        assert gap["heard_again_t_s"] > restart_t_s - SLACK_S, (gap, restart_t_s)
        assert gap["length_s"] > ROUTER_DOWN_S - SLACK_S, gap
        # Tracking came back: at the end it tracks the other where the other is.
        end_t = DURATION_S  # the last tick; track estimates are recorded every second
        (end_tracks,) = [
            r["tracks"] for r in own if r["kind"] == "truth" and round(r["t_s"], 1) == end_t
        ]
        assert end_t > gap["heard_again_t_s"] + 10.0  # beyond the 10 s track timeout
        assert [t["target_icao"] for t in end_tracks] == [other_icao], end_tracks
        error_m = math.dist((end_tracks[0]["x_m"], end_tracks[0]["y_m"]), truth[other][end_t])
        assert error_m < 0.2 * R_M, (end_tracks, truth[other][end_t])

    common = sorted(set(truth["west"]) & set(truth["east"]))
    min_sep_m = min(math.dist(truth["west"][t], truth["east"][t]) for t in common)
    assert min_sep_m > R_M, min_sep_m
