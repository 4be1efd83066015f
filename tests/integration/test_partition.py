"""A network partition between two hosts, 20 s long, then healed, in real time.

Two deployed agents (`uavsim agent --config`) on two hosts (network namespaces joined
by a veth link, peer to peer) fly head-on at 60 m/s, 7.9 km apart, time scale 1: the
closest approach would be at t = 66 s. As soon as each has the other's track (and,
with the 60 s look-ahead, has turned to avoid it), the link goes down (`ip link set
... down` on one host) for 20 s, and comes back up. What a user of the fleet would see:

- neither process dies, and each flies on: its own record has a truth line for every
  tick, the gap included;
- during the gap each coasts on the other's track (the estimate follows the other's
  true position), drops it after the track timeout (10 s; the conflict is then cleared
  and the UAV flies direct again, blind), and starts it again after the heal;
- after the heal each detects the conflict again and resolves it: the pair ends
  separated by more than R;
- each agent's final record (the last line of its own record) reports the gap: the
  other's address, the time of the last frame before it and of the first after it.

The test skips, saying why, where namespaces cannot be made (not root, no `ip`).
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import pytest
from deployed import (
    TwoHosts,
    agent_file,
    final_record,
    icao_of,
    ip_checked,
    records,
    start_agent,
    wait_all,
    wait_until_tracked,
)

R_M = 1000.0
TRACK_TIMEOUT_S = 10.0  # the tracker's default
GAP_S = 20.0
CUT_BY_S = 12.0  # the cut comes once both have the other's track, by this t at the latest
# The agents' clocks against the test's (wall) clock: a process starved of CPU runs its
# ticks late, so the times it records may trail the wall clock by a second or two.
SLACK_S = 2.0
DURATION_S = 70.0  # closest approach (without avoidance) at t = 66 s
SPEED_MPS = 60.0
START_X_M = 3960.0
GEOMETRY = {
    "west": {"start_m": [-START_X_M, 0], "heading_deg": 90, "goal_m": [12000, 0]},
    "east": {"start_m": [START_X_M, 0], "heading_deg": 270, "goal_m": [-12000, 0]},
}


def _truth_and_tracks(
    folder: Path, uav_id: str
) -> tuple[dict[float, tuple[float, float]], dict[float, list[dict[str, Any]]]]:
    """Its true position at every tick, and its track records (1 Hz), by t (0.1 s)."""
    truth: dict[float, tuple[float, float]] = {}
    tracks: dict[float, list[dict[str, Any]]] = {}
    for record in records(folder, uav_id):
        if record["kind"] == "truth":
            t = round(record["t_s"], 1)
            a = record["aircraft"][0]
            truth[t] = (a["x_m"], a["y_m"])
            if record["tracks"]:
                tracks[t] = record["tracks"]
    return truth, tracks


@pytest.mark.slow
def test_partition_of_20_s_coasts_drops_reacquires_and_resolves(two_hosts: TwoHosts, tmp_path):
    host_a, host_b = two_hosts.names
    addr_a = two_hosts.addrs[0]
    start_utc = time.time() + 5.0  # both companions agree on t = 0 (GNSS time)
    files = {
        uav_id: agent_file(
            tmp_path,
            uav_id,
            run="partition",
            start_utc=start_utc,
            time_scale=1.0,
            duration_s=DURATION_S,
            uav={"alt_m": 120, "speed_mps": SPEED_MPS, **GEOMETRY[uav_id]},
            zenoh={"mode": "peer", "multicast_scouting": False, **links},
        )
        for uav_id, links in (
            ("west", {"listen": [f"tcp/{addr_a}:7447"]}),
            ("east", {"connect": [f"tcp/{addr_a}:7447"]}),
        )
    }
    procs = [
        start_agent(files[uav_id], netns=host)
        for host, uav_id in ((host_a, "west"), (host_b, "east"))
    ]
    try:
        wait_until_tracked(tmp_path, ("west", "east"), by_wall_s=start_utc + CUT_BY_S)
        ip_checked("-n", host_a, "link", "set", two_hosts.links[0], "down")
        cut_t_s = time.time() - start_utc  # the agents' clock (time scale 1)
        time.sleep(GAP_S)
        ip_checked("-n", host_a, "link", "set", two_hosts.links[0], "up")
        heal_t_s = time.time() - start_utc
        alive_after_heal = [p.poll() is None for p in procs]
    except BaseException:
        for p in procs:
            p.kill()
        raise
    finally:
        codes = wait_all(procs, timeout_s=DURATION_S + 30.0)
    logs = [p.stdout.read() if p.stdout else "" for p in procs]
    assert alive_after_heal == [True, True], logs
    assert codes == [0, 0], logs

    truth = {}
    for uav_id, other in (("west", "east"), ("east", "west")):
        truth[uav_id], tracks = _truth_and_tracks(tmp_path, uav_id)
        # It flew on through the gap: a truth line for every tick of the run.
        assert len(truth[uav_id]) == round(DURATION_S / 0.1) + 1, uav_id
        events = [r for r in records(tmp_path, uav_id) if r["kind"] not in ("truth", "final")]
        started = [e["t_s"] for e in events if e["kind"] == "track_started"]
        dropped = [e["t_s"] for e in events if e["kind"] == "track_dropped"]
        # tracked before the cut, dropped after the timeout, started again after the heal
        assert started and started[0] < cut_t_s, events
        assert len(dropped) == 1, events
        assert cut_t_s + TRACK_TIMEOUT_S - SLACK_S < dropped[0] < heal_t_s, (dropped, events)
        assert len(started) == 2 and started[1] > heal_t_s - SLACK_S, events
        # after the heal it resolves the conflict again, on the track it started anew
        assert [e for e in events if e["kind"] == "resolution" and e["t_s"] >= started[1]], events

        # Coasting: 5 s into the gap the track is still there, predicted near where the
        # other really is (a track frozen at its last update would be 300 m off by then).
        coast_t = min(t for t in tracks if t >= cut_t_s + 5.0)
        assert coast_t < cut_t_s + TRACK_TIMEOUT_S - SLACK_S, sorted(tracks)
        other_truth = _truth_and_tracks(tmp_path, other)[0][coast_t]
        (estimate,) = tracks[coast_t]
        error_m = math.dist((estimate["x_m"], estimate["y_m"]), other_truth)
        assert error_m < 0.2 * R_M, (coast_t, estimate, other_truth)
        # no track of the other between the drop and the heal
        assert not [t for t in tracks if dropped[0] + 0.5 < t < heal_t_s], sorted(tracks)

        # The gap is reported in the agent's own final record.
        final = final_record(tmp_path, uav_id)
        other_icao = icao_of(tmp_path, other)
        gaps = final["node"]["hearing_gaps"]
        assert [g["icao"] for g in gaps] == [other_icao], gaps
        (gap,) = gaps
        assert cut_t_s - SLACK_S < gap["last_heard_t_s"] <= cut_t_s + 0.5, gap
        assert heal_t_s - SLACK_S < gap["heard_again_t_s"] <= started[1], (gap, started)
        assert gap["length_s"] > GAP_S - SLACK_S, gap

    common = sorted(set(truth["west"]) & set(truth["east"]))
    min_sep_m = min(math.dist(truth["west"][t], truth["east"][t]) for t in common)
    assert min_sep_m > R_M, min_sep_m
