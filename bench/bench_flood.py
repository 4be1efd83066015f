"""A flood on the bus: does a publisher at 10x the fleet's frame rate slow the fleet?

A real-time run (1x) of N UAVs (real agent processes, real Zenoh through the runner's
router), once without and once with a flooder: one more Zenoh client on the router,
as a monitor or a compromised fleet member would be, putting valid DF17 airborne
positions of 20 ghost aircraft (60 km away) with well-formed metadata on the fleet's
ADS-B keys at `--factor` times the fleet's own rate (each UAV sends 4.2 frames/s:
positions and velocities at 2/s, identification at 0.2/s). Three modes, in turn, in
the same invocation (the machine's load then hits all of them alike):

- ``none``: no flooder: the baseline;
- ``fleet-tile``: the flood on the 5 km tile at the fleet's centre, which every UAV
  listens to (its surveillance range covers it): every agent receives every frame;
- ``far-tile``: the same flood on a tile 200 km away, which no UAV listens to: Zenoh
  routes it only to subscribers of that key, here only the runner's recorder;
- ``own-address``: the same flood on the fleet's tile, every frame on one address (a
  compromised fleet member flooding under its own address, F00000, which flies 60 km
  away): the receiving nodes' per-sender rate limit (broadcaster.bus.rate_limit) cuts
  it to its budget before decoding;
- ``own-address-nolimit``: the same, with the agents of another checkout that has no
  limit (``--nolimit-from CHECKOUT``: the agents start in it, and it goes first on their
  PYTHONPATH; the runner, recorder and flooder stay this one's): what the limit stops.

From each run's processes.json: late ticks (share of all ticks, and the worst agent),
the delivery latency of the fleet's own frames (median of the per-sender p50s, worst
per-sender p99), CPU per agent, frames each agent heard per second and dropped by the
rate limit per second, hearing gaps (a sender unheard for more than 2 s), LoS; and the CPU
the runner (router and recorder, this process) used. The baseline is ``none``: the
ratio of late ticks and latency against it says what the flood cost the fleet.

    python bench/bench_flood.py [--agents 8] [--duration-s 40] [--factor 10]
                                [--nolimit-from CHECKOUT]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

FRAMES_PER_UAV_S = 4.2  # DO-260B: 2 positions, 2 velocities, 0.2 identifications a second
GHOSTS = 20
MODES = ("none", "fleet-tile", "far-tile", "own-address", "own-address-nolimit")


# ----------------------------------------------------------------------------- flooder
def flood(endpoint: str, run: str, rate_hz: float, tile: str, ghosts: int) -> int:
    """Put frames of `ghosts` addresses on `tile` of run `run` at `rate_hz` until killed."""
    import zenoh

    from broadcaster.adsb import encode_airborne_position
    from broadcaster.bus.keys import RunKeys
    from broadcaster.bus.wire import FrameMeta
    from broadcaster.bus.zenoh_io import make_config

    keys = RunKeys(run)
    frames = []
    for i in range(ghosts):
        icao = 0xF00000 + i
        for odd in (False, True):
            frame = encode_airborne_position(icao, 52.0 + i * 0.01, 4.9, 500.0, odd=odd)
            frames.append((keys.adsb(icao, tile), frame))
    conf = make_config(mode="client", connect=[endpoint], multicast_scouting=False)
    with zenoh.open(conf) as session:
        t0 = time.monotonic()
        sent = 0
        while True:
            due = int((time.monotonic() - t0) * rate_hz)
            while sent < due:
                key, frame = frames[sent % len(frames)]
                meta = FrameMeta(0.0, sent, -1, 60_000.0, 0.0, 150.0).encode()
                session.put(key, frame, attachment=meta)
                sent += 1
            time.sleep(0.005)


# ----------------------------------------------------------------------------- runs
def scenario(n: int, duration_s: float, seed: int) -> dict:
    sys.path.insert(0, str(REPO / "bench"))
    from bench_realtime import converging

    data = converging(n, duration_s, seed, 2500.0, 10_000.0)  # every UAV hears the centre
    data["name"] = f"bench_flood_{n}"
    data["clock"] = "realtime"
    return data


def run_once(mode: str, args: argparse.Namespace, out_root: Path, index: int) -> dict:
    import resource

    from broadcaster.tiles import tile_of
    from scenarios.runner import RunOptions, run_scenario
    from scenarios.schema import parse_scenario

    data = scenario(args.agents, args.duration_s, args.seed)
    scen = parse_scenario(data, source=f"bench_flood:{mode}")
    rate_hz = args.factor * FRAMES_PER_UAV_S * args.agents
    tile = tile_of(200_000.0, 0.0) if mode == "far-tile" else tile_of(0.0, 0.0)
    flooders: list[subprocess.Popen[bytes]] = []

    def start_flooder(run_id: str, endpoint: str) -> None:
        if mode == "none":
            return
        ghosts = 1 if mode.startswith("own-address") else GHOSTS
        argv = [sys.executable, __file__, "--flooder", endpoint, run_id, str(rate_hz), tile]
        argv.append(str(ghosts))
        flooders.append(subprocess.Popen(argv, cwd=REPO))

    out = out_root / f"{index:02d}_{mode}"
    old_path, old_cwd = os.environ.get("PYTHONPATH"), Path.cwd()
    if mode == "own-address-nolimit":
        # `python -m` puts the working directory first on sys.path, then PYTHONPATH
        os.chdir(args.nolimit_from)
        os.environ["PYTHONPATH"] = os.pathsep.join(
            p for p in (str(args.nolimit_from), old_path) if p
        )
    cpu0 = resource.getrusage(resource.RUSAGE_SELF)
    t0 = time.monotonic()
    try:
        result = run_scenario(scen, RunOptions(out_dir=out, progress=False, on_ready=start_flooder))
    finally:
        for p in flooders:
            p.kill()
            p.wait()
        os.chdir(old_cwd)
        if old_path is None:
            os.environ.pop("PYTHONPATH", None)
        else:
            os.environ["PYTHONPATH"] = old_path
    wall_s = time.monotonic() - t0
    cpu1 = resource.getrusage(resource.RUSAGE_SELF)
    runner_cpu_s = (cpu1.ru_utime - cpu0.ru_utime) + (cpu1.ru_stime - cpu0.ru_stime)
    summary = result.summary
    nodes = json.loads((out / "processes.json").read_text())
    fleet_icaos = {a["icao"] for a in summary["aircraft"].values()}
    p50s, p99s, heard = [], [], []
    for node in nodes.values():
        by_sender = node["latency_ms"]["delivery_by_sender"]
        for icao, lat in by_sender.items():
            if icao in fleet_icaos and lat["count"]:
                p50s.append(lat["p50"])
                p99s.append(lat["p99"])
        heard.append(node["latency_ms"]["delivery"]["count"])
    gaps_s = [g["length_s"] for n in nodes.values() for g in n.get("hearing_gaps", [])]
    rate_limited = sum(sum(n.get("rate_limited", {}).values()) for n in nodes.values())
    ticks = sum(n["ticks"] for n in nodes.values())
    late = sum(n["late_ticks"] for n in nodes.values())
    sim_s = summary["sim_time_s"]
    return {
        "mode": mode,
        "flood_hz": 0.0 if mode == "none" else rate_hz,
        "late_share": late / max(ticks, 1),
        "late_worst": max(n["late_ticks"] / n["ticks"] for n in nodes.values()),
        "delivery_p50": statistics.median(p50s) if p50s else math.nan,
        "delivery_p99": max(p99s) if p99s else math.nan,
        "cpu_per_agent": statistics.mean(n["cpu_s_stepping"] for n in nodes.values()) / sim_s,
        "heard_per_agent_s": statistics.mean(heard) / sim_s,
        "runner_cpu": runner_cpu_s / wall_s,
        "los": summary["los_count"],
        "faults": len(summary["faults"]),
        "adsb_log_lines": len((out / "adsb.log").read_text().splitlines()),
        "rate_limited_per_agent_s": rate_limited / len(nodes) / sim_s,
        "gaps": len(gaps_s),
        "longest_gap_s": max(gaps_s, default=0.0),
        # the agents' node has the per-sender limit (its final record says what it dropped)
        "limit": all("rate_limited" in n for n in nodes.values()),
    }


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--flooder"]:
        endpoint, run, rate, tile, ghosts = argv[1:6]
        return flood(endpoint, run, float(rate), tile, int(ghosts))
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--agents", type=int, default=8)
    parser.add_argument("--duration-s", type=float, default=40.0)
    parser.add_argument("--factor", type=float, default=10.0, help="flood rate / fleet rate")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--modes", nargs="+", default=list(MODES), choices=MODES)
    parser.add_argument("--repeat", type=int, default=1, help="rounds of every mode")
    parser.add_argument(
        "--nolimit-from",
        type=Path,
        help="a checkout without the per-sender rate limit, for the own-address-nolimit mode "
        "(skipped without it)",
    )
    parser.add_argument("--out", type=Path, help="keep the runs here (default: a temporary folder)")
    args = parser.parse_args(argv)
    out_root = args.out or Path(tempfile.mkdtemp(prefix="bench_flood_"))
    out_root.mkdir(parents=True, exist_ok=True)
    modes = [m for m in args.modes if m != "own-address-nolimit" or args.nolimit_from]
    rows = []
    for round_ in range(args.repeat):
        for mode in modes:
            r = run_once(mode, args, out_root, len(rows))
            rows.append(r)
            print(f"  round {round_ + 1}, {mode}: {r['late_share']:.2%} late", flush=True)
    print(
        f"machine: {os.cpu_count()} cores; load average {os.getloadavg()[0]:.1f}; "
        f"{args.agents} UAVs at 1x for {args.duration_s:g} s; fleet "
        f"{FRAMES_PER_UAV_S * args.agents:.0f} frames/s, flood x{args.factor:g}"
    )
    print(
        "mode                 limit  flood/s  late ticks  worst agent  delivery p50/p99 ms  "
        "CPU/agent  heard/agent/s  limited/agent/s  gaps (longest s)  runner CPU  "
        "adsb.log lines  LoS  faults"
    )
    for r in rows:
        print(
            f"{r['mode']:19s}  {'yes' if r['limit'] else 'no':5s}  {r['flood_hz']:7.0f}"
            f"  {r['late_share']:10.2%}"
            f"  {r['late_worst']:11.2%}"
            f"  {r['delivery_p50']:8.1f} / {r['delivery_p99']:7.1f}  {r['cpu_per_agent']:9.3f}"
            f"  {r['heard_per_agent_s']:13.1f}  {r['rate_limited_per_agent_s']:15.1f}"
            f"  {r['gaps']:5d} ({r['longest_gap_s']:6.1f})"
            f"  {r['runner_cpu']:10.2f}  {r['adsb_log_lines']:14d}"
            f"  {r['los']:3d}  {r['faults']:6d}"
        )
    base = [r for r in rows if r["mode"] == "none"]
    if base:
        b_late = statistics.mean(r["late_share"] for r in base)
        b_p99 = statistics.mean(r["delivery_p99"] for r in base)
        for mode in modes:
            if mode == "none":
                continue
            mine = [r for r in rows if r["mode"] == mode]
            late = statistics.mean(r["late_share"] for r in mine)
            p99 = statistics.mean(r["delivery_p99"] for r in mine)
            print(
                f"{mode} vs none: late ticks {late:.2%} vs {b_late:.2%}; "
                f"delivery p99 {p99:.1f} vs {b_p99:.1f} ms ({p99 / b_p99:.2f}x)"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
