"""Real time at scale: how many agent processes keep a 1x clock on this machine.

For each fleet size N it writes a converging scenario at constant density
(N UAVs seeded in a square with one UAV per 2.5 km x 2.5 km, each flying through
the middle to the far side, R = 1 km, look-ahead 120 s) and runs it with
`uavsim run --clock realtime --time-scale 1` for `--duration-s` simulated
seconds: real processes, real Zenoh through the runner's router. From each
run's `processes.json` (what every agent's node measured of itself):

- late ticks: ticks that started more than one step (0.1 s) behind the wall
  clock, as a share of all ticks (target under 1 %);
- CPU per agent: CPU seconds per wall second of the run, mean over agents
  (imports and start-up included); the baseline is the smallest fleet of the
  same invocation, so the ratio says how an agent's cost grows with the fleet;
- resident memory per agent: the largest peak RSS of any agent (target 60 MB);
- latency (wall ms, worst agent's p50 and p99): from the sender's tick (its
  scheduled publication) to delivery in the receiver's process, and to the end
  of the receiver's tick that took the frame into its tracks (target p99 under
  20 ms).

    python bench/bench_realtime.py [--agents 10 20 30 40 50] [--duration-s 60]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

REPO = Path(__file__).resolve().parents[1]
SPACING_M = 2500.0  # default: one UAV per SPACING_M**2, the same density for every N
LATE_TARGET = 0.01
RSS_TARGET_MB = 60.0
P99_TARGET_MS = 20.0


def converging(
    n: int, duration_s: float, seed: int, spacing_m: float, range_m: float | None
) -> dict:
    """n UAVs in a square of side spacing_m * sqrt(n), all flying through the middle."""
    rng = np.random.default_rng(seed + n)
    half_m = spacing_m * math.sqrt(n) / 2.0
    uavs = []
    starts: list[tuple[float, float]] = []
    while len(starts) < n:
        p = (float(rng.uniform(-half_m, half_m)), float(rng.uniform(-half_m, half_m)))
        if all(math.hypot(p[0] - q[0], p[1] - q[1]) >= 0.5 * spacing_m for q in starts):
            starts.append(p)
    for i, (x, y) in enumerate(starts):
        angle = math.atan2(-y, -x) + float(rng.uniform(-0.3, 0.3))
        goal = (x + 2 * half_m * math.cos(angle), y + 2 * half_m * math.sin(angle))
        uavs.append(
            {
                "id": f"u{i:03d}",
                "start_m": [round(x, 1), round(y, 1)],
                "alt_m": 150,
                "heading_deg": round(math.degrees(math.atan2(goal[0] - x, goal[1] - y)) % 360, 2),
                "speed_mps": round(float(rng.uniform(25, 40)), 1),
                "goal_m": [round(goal[0], 1), round(goal[1], 1)],
            }
        )
    return {
        "name": f"bench_realtime_{n}",
        "description": f"{n} UAVs converging, one per {spacing_m / 1000:.1f} km squared",
        "seed": seed,
        "duration_s": duration_s,
        "separation": {"horizontal_m": 1000.0, "vertical_m": 100.0},
        "detection": {"lookahead_s": 120.0},
        "resolution": {"dv_max_mps": 8.0, "dheading_max_deg": 45.0},
        "adsb": {"surveillance_range_m": range_m},
        "uavs": uavs,
    }


def run(n: int, args: argparse.Namespace, range_m: float | None, out_root: Path) -> dict:
    name = f"n{n}_{'unlimited' if range_m is None else f'{range_m:.0f}m'}"
    path = out_root / f"{name}.yaml"
    scenario = converging(n, args.duration_s, args.seed, args.spacing_m, range_m)
    path.write_text(yaml.safe_dump(scenario, sort_keys=False))
    out = out_root / name
    t0 = time.perf_counter()
    argv = [sys.executable, "-m", "scenarios.cli", "run", str(path), "--out", str(out)]
    proc = subprocess.run(
        [*argv, "--quiet", "--clock", "realtime", "--time-scale", str(args.time_scale)],
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    wall_total_s = time.perf_counter() - t0
    if proc.returncode not in (0, 1):
        raise SystemExit(f"run of {n} agents failed ({proc.returncode}): {proc.stderr[-2000:]}")
    summary = json.loads((out / "summary.json").read_text())
    nodes = json.loads((out / "processes.json").read_text()).values()
    ticks = sum(p["ticks"] for p in nodes)
    lat = [p["latency_ms"] for p in nodes if p["latency_ms"]["delivery"]["count"]]
    sim_s = summary["sim_time_s"]
    heard = [a["adsb"]["delivered"] for a in summary["aircraft"].values() if a.get("adsb")]

    def worst(kind: str, q: str) -> float:
        return max(x[kind][q] for x in lat) if lat else float("nan")

    return {
        "agents": n,
        "range": "unlimited" if range_m is None else f"{range_m / 1000:g} km",
        "late_share": sum(p["late_ticks"] for p in nodes) / max(ticks, 1),
        # CPU seconds per simulated second while stepping (imports and start-up excluded)
        "cpu_per_agent": float(np.mean([p["cpu_s_stepping"] for p in nodes])) / sim_s,
        "heard_per_s": float(np.mean(heard)) / sim_s if heard else 0.0,
        "rss_mb": max(p["max_rss_mb"] for p in nodes),
        "delivery_p50": worst("delivery", "p50"),
        "delivery_p99": worst("delivery", "p99"),
        "update_p50": worst("track_update", "p50"),
        "update_p99": worst("track_update", "p99"),
        "los": summary["los_count"],
        "wall_total_s": wall_total_s,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--agents", nargs="+", type=int, default=[10, 20, 30, 40, 50])
    parser.add_argument("--duration-s", type=float, default=60.0)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument(
        "--spacing-m", type=float, default=SPACING_M, help="one UAV per this squared"
    )
    parser.add_argument(
        "--range-m", type=float, help="surveillance range of every UAV (default: unlimited)"
    )
    parser.add_argument(
        "--compare-unlimited",
        action="store_true",
        help="with --range-m, also run every fleet with an unlimited range: the baseline",
    )
    parser.add_argument("--time-scale", type=float, default=1.0)
    parser.add_argument("--out", type=Path, help="keep the runs here (default: a temporary folder)")
    parser.add_argument("--json", type=Path, help="also write the key figures here (uavsim bench)")
    args = parser.parse_args(argv)
    out_root = args.out or Path(tempfile.mkdtemp(prefix="bench_realtime_"))
    out_root.mkdir(parents=True, exist_ok=True)
    ranges: list[float | None] = [args.range_m]
    if args.compare_unlimited and args.range_m is not None:
        ranges.append(None)
    rows = []
    for n in sorted(args.agents):
        for range_m in ranges:
            r = run(n, args, range_m, out_root)
            rows.append(r)
            print(
                f"  {n} agents, range {r['range']}: {r['late_share']:.2%} late, "
                f"run {r['wall_total_s']:.0f} s wall",
                flush=True,
            )
    print(
        f"machine: {os.cpu_count()} cores; load average {os.getloadavg()[0]:.1f}; "
        f"one UAV per ({args.spacing_m / 1000:g} km)^2; time scale {args.time_scale:g}"
    )
    print(
        "agents  range      late ticks  CPU/agent  heard/s  max RSS MB  "
        "delivery p50/p99 ms  track update p50/p99 ms  LoS"
    )
    for r in rows:
        print(
            f"{r['agents']:6d}  {r['range']:9s}  {r['late_share']:9.2%}  {r['cpu_per_agent']:9.4f}"
            f"  {r['heard_per_s']:7.1f}  {r['rss_mb']:10.1f}"
            f"  {r['delivery_p50']:8.1f} / {r['delivery_p99']:7.1f}"
            f"  {r['update_p50']:12.1f} / {r['update_p99']:7.1f}  {r['los']:4d}"
        )
    main_rows = [r for r in rows if r["range"] == rows[0]["range"]]
    keeping_up = [r["agents"] for r in main_rows if r["late_share"] < LATE_TARGET]
    first, last = main_rows[0], main_rows[-1]
    growth = last["cpu_per_agent"] / first["cpu_per_agent"]
    print(
        f"CPU per agent, {last['agents']} vs {first['agents']} agents (range {first['range']}): "
        f"{growth:.2f}x"
    )
    if args.json:
        fleet = max(keeping_up) if keeping_up else 0
        figures = [
            {
                "figure": "agents at 1x, < 1 % late ticks",
                "value": fleet,
                "baseline": f"tried {', '.join(str(r['agents']) for r in main_rows)}",
                "ratio": None,
                "target": ">= 50",
                # not judged when every fleet tried kept up but none was as large as 50
                "met": (
                    None
                    if fleet == main_rows[-1]["agents"] < 50
                    else fleet >= 50 and args.time_scale >= 1.0
                ),
            },
            {
                "figure": f"peak RSS per agent MB, {first['agents']} agents",
                "value": first["rss_mb"],
                "baseline": "-",
                "ratio": None,
                "target": f"<= {RSS_TARGET_MB:.0f}",
                "met": first["rss_mb"] <= RSS_TARGET_MB,
            },
            {
                "figure": f"delivery p99 ms, {first['agents']} agents",
                "value": first["delivery_p99"],
                "baseline": f"p50 {first['delivery_p50']:.1f} ms",
                "ratio": None,
                "target": f"< {P99_TARGET_MS:.0f}",
                "met": first["delivery_p99"] < P99_TARGET_MS,
            },
            {
                "figure": f"track update p99 ms, {first['agents']} agents",
                "value": first["update_p99"],
                "baseline": f"p50 {first['update_p50']:.1f} ms",
                "ratio": None,
                "target": f"< {P99_TARGET_MS:.0f}",
                "met": first["update_p99"] < P99_TARGET_MS,
            },
            {
                "figure": f"CPU per agent, {last['agents']} agents, range {first['range']}",
                "value": last["cpu_per_agent"],
                "baseline": f"{first['agents']} agents {first['cpu_per_agent']:.4f}",
                "ratio": growth,
                "target": "ratio ~1 (flat with the fleet)",
                "met": growth <= 1.2,
            },
        ]
        args.json.write_text(json.dumps(figures))
    print(
        f"largest fleet under {LATE_TARGET:.0%} late ticks: {max(keeping_up) if keeping_up else 0}"
        f" (targets: >= 50 agents, RSS <= {RSS_TARGET_MB:.0f} MB, p99 < {P99_TARGET_MS:.0f} ms)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
