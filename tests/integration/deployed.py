"""Helpers for tests of deployed agents (`uavsim agent --config agent.yaml`)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import yaml

REPO = Path(__file__).resolve().parents[2]
UAVSIM = [sys.executable, "-m", "scenarios.cli"]

# A short head-on: 9 km apart at 40 m/s, R = 1 km, 60 s look-ahead; ~225 s to the goals.
PAIR = {
    "west": {"start_m": [-4500, 0], "heading_deg": 90, "goal_m": [4500, 0]},
    "east": {"start_m": [4500, 0], "heading_deg": 270, "goal_m": [-4500, 0]},
}


def agent_file(
    folder: Path,
    uav_id: str,
    *,
    run: str,
    start_utc: float,
    zenoh: dict[str, Any],
    tls: dict[str, str] | None = None,
    time_scale: float = 5.0,
) -> Path:
    data: dict[str, Any] = {
        "run": run,
        "start_utc": start_utc,
        "duration_s": 260,
        "time_scale": time_scale,
        "log_dir": str(folder / "logs"),
        "uav": {"id": uav_id, "alt_m": 120, "speed_mps": 40, **PAIR[uav_id]},
        "separation": {"horizontal_m": 1000, "vertical_m": 100},
        "detection": {"lookahead_s": 60},
        "resolution": {"dv_max_mps": 8},
        "zenoh": zenoh,
    }
    if tls:
        data["tls"] = tls
    path = folder / f"{uav_id}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def read_log(
    folder: Path, uav_id: str
) -> tuple[dict[float, tuple[float, float]], list[dict[str, Any]]]:
    truth: dict[float, tuple[float, float]] = {}
    events = []
    for line in (folder / "logs" / f"{uav_id}.jsonl").read_text().splitlines():
        record = json.loads(line)
        if record["kind"] == "truth":
            a = record["aircraft"][0]
            truth[round(record["t_s"], 1)] = (a["x_m"], a["y_m"])
        else:
            events.append(record)
    return truth, events


def pair_outcome(folder: Path) -> dict[str, Any]:
    west, west_events = read_log(folder, "west")
    east, east_events = read_log(folder, "east")
    common = sorted(set(west) & set(east))
    seps = [math.dist(west[t], east[t]) for t in common]
    return {
        "common_steps": len(common),
        "min_separation_m": min(seps) if seps else math.nan,
        "events": {"west": west_events, "east": east_events},
    }


def wait_all(procs: list[subprocess.Popen[str]], timeout_s: float) -> list[int]:
    deadline = time.monotonic() + timeout_s
    codes = []
    for p in procs:
        try:
            codes.append(p.wait(timeout=max(deadline - time.monotonic(), 1.0)))
        except subprocess.TimeoutExpired:
            p.kill()
            codes.append(p.wait())
    return codes


def kinds(events: list[dict[str, Any]]) -> list[str]:
    return [e["kind"] for e in events]
