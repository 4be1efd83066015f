"""A flood on the bus, where the key space protects the fleet and where it does not.

A real-time run of head_on (time scale 10, to t = 60 s) with a 10 km surveillance
range, and a flooder:
one more Zenoh client on the runner's router putting valid DF17 frames of ghost
aircraft, with well-formed metadata, at 10x the fleet's frame rate. Real processes,
real Zenoh. The figures of what a flood costs are in BENCHMARKS.md (bench_flood.py);
this test holds the part that protects: a flood on a tile no UAV listens to is never
delivered to an agent (Zenoh routes a put only to matching subscribers), so the fleet
flies as without it, while the recorder, which hears everything, logs it. A flood on
the fleet's own tile does reach every agent: the control, so the test can fail (its
ghosts are 8 addresses, each under the per-sender budget). And the same flood from one
address, a compromised fleet member flooding under its own address: the agents' per-sender
rate limit (broadcaster.bus.rate_limit) drops it beyond the budget and counts it, and the
fleet still resolves.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from broadcaster.bus.rate_limit import SENDER_RATE_FRAMES_PER_S
from broadcaster.tiles import tile_of
from scenarios.runner import RunOptions, run_scenario
from scenarios.schema import load_scenario

REPO = Path(__file__).resolve().parents[2]
GHOSTS = [0xF00000 + i for i in range(8)]  # 10.5 frames/simulated s each: under budget
MEMBER = [0xF00000]  # the compromised member: the whole flood on its own address
TIME_SCALE = 10.0
FLOOD_HZ = 10 * 2 * 4.2 * TIME_SCALE  # 10x two UAVs' 4.2 frames per simulated second
DURATION_S = 60.0  # past both resolutions (t = 17 s)

FLOODER = """
import sys, time, zenoh
from broadcaster.adsb import encode_airborne_position
from broadcaster.bus.keys import RunKeys
from broadcaster.bus.wire import FrameMeta
from broadcaster.bus.zenoh_io import make_config
endpoint, run, rate_hz, tile = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4]
ghosts = [int(g, 16) for g in sys.argv[5].split(",")]
keys = RunKeys(run)
frames = [
    (keys.adsb(icao, tile), encode_airborne_position(icao, 52.5, 4.0 + k * 0.01, 400.0, odd=odd))
    for k, icao in enumerate(ghosts) for odd in (False, True)
]
conf = make_config(mode="client", connect=[endpoint], multicast_scouting=False)
with zenoh.open(conf) as session:
    t0, sent = time.monotonic(), 0
    while True:
        while sent < int((time.monotonic() - t0) * rate_hz):
            key, frame = frames[sent % len(frames)]
            session.put(key, frame, attachment=FrameMeta(0.0, sent, -1).encode())
            sent += 1
        time.sleep(0.005)
"""


def flooded_run(tmp_path: Path, tile: str, ghosts: list[int] = GHOSTS) -> tuple[dict, dict]:
    scenario = load_scenario(REPO / "scenarios" / "head_on.yaml")
    import dataclasses

    scenario = dataclasses.replace(
        scenario,
        clock="realtime",
        time_scale=TIME_SCALE,
        duration_s=DURATION_S,
        adsb=dataclasses.replace(scenario.adsb, surveillance_range_m=10_000.0),
    )
    flooders: list[subprocess.Popen[bytes]] = []

    def start_flooder(run_id: str, endpoint: str) -> None:
        addresses = ",".join(f"{g:06X}" for g in ghosts)
        argv = [sys.executable, "-c", FLOODER, endpoint, run_id, str(FLOOD_HZ), tile, addresses]
        flooders.append(subprocess.Popen(argv, cwd=REPO))

    out = tmp_path / f"{tile}_{len(ghosts)}"
    try:
        result = run_scenario(
            scenario, RunOptions(out_dir=out, progress=False, on_ready=start_flooder)
        )
    finally:
        for p in flooders:
            p.kill()
            p.wait()
    assert result.exit_code == 0, result.output_error
    return result.summary, json.loads((out / "processes.json").read_text())


def ghosts_heard(processes: dict, ghosts: list[int] = GHOSTS) -> dict[str, int]:
    names = {f"{g:06X}" for g in ghosts}
    return {
        pid: sum(
            lat["count"]
            for icao, lat in node["latency_ms"]["delivery_by_sender"].items()
            if icao in names
        )
        for pid, node in processes.items()
    }


def test_a_flood_on_a_far_tile_never_reaches_the_fleet_and_one_on_its_tile_does(
    tmp_path: Path,
) -> None:
    far = tile_of(200_000.0, 0.0)  # no UAV of head_on listens 200 km away
    summary, processes = flooded_run(tmp_path, far)
    assert ghosts_heard(processes) == {"west": 0, "east": 0}
    assert summary["los_count"] == 0 and summary["faults"] == []
    assert all(a["resolutions"] for a in summary["aircraft"].values())
    # the recorder hears everything: the flood is in the run's record (adsb counters
    # are the agents'; the log is the recorder's)
    log_lines = len((tmp_path / f"{far}_{len(GHOSTS)}" / "adsb.log").read_text().splitlines())
    assert log_lines > 5 * summary["adsb"]["sent"]

    # the control: the same flood on the tile at the middle, which both listen to
    summary, processes = flooded_run(tmp_path, tile_of(0.0, 0.0))
    heard = ghosts_heard(processes)
    assert min(heard.values()) > 0.5 * FLOOD_HZ * (DURATION_S / TIME_SCALE), heard


def test_a_member_flooding_under_its_own_address_is_rate_limited_and_the_fleet_resolves(
    tmp_path: Path,
) -> None:
    summary, processes = flooded_run(tmp_path, tile_of(0.0, 0.0), MEMBER)
    assert summary["los_count"] == 0 and summary["faults"] == []
    assert all(a["resolutions"] for a in summary["aircraft"].values())
    heard = ghosts_heard(processes, MEMBER)
    flood_per_sim_s = FLOOD_HZ / TIME_SCALE  # 84 frames/simulated s: 4.2x the budget
    for pid, node in processes.items():
        # only the flooding address is limited, never the fleet's own
        assert set(node["rate_limited"]) == {"F00000"}, (pid, node["rate_limited"])
        dropped = node["rate_limited"]["F00000"]
        # about the budget's share of the flood passes (24 %; under half even if the
        # flooder, starved on a loaded machine, keeps only half its rate), the rest is
        # dropped before decoding
        assert heard[pid] < 0.5 * (heard[pid] + dropped), (pid, heard, dropped)
        assert dropped > 0.25 * (flood_per_sim_s - SENDER_RATE_FRAMES_PER_S) * DURATION_S
