"""Helpers for tests of deployed agents (`uavsim agent --config agent.yaml`), and the
`two_hosts` fixture (two network namespaces joined by a veth link)."""

from __future__ import annotations

import json
import math
import os
import shutil
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]
UAVSIM = [sys.executable, "-m", "scenarios.cli"]

# A short head-on: 9 km apart at 40 m/s, R = 1 km, 60 s look-ahead; ~225 s to the goals.
PAIR = {
    "west": {"start_m": [-4500, 0], "heading_deg": 90, "goal_m": [4500, 0]},
    "east": {"start_m": [4500, 0], "heading_deg": 270, "goal_m": [-4500, 0]},
}


def free_port() -> int:
    """A TCP port on 127.0.0.1 that is free now (bound once and released)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def agent_file(
    folder: Path,
    uav_id: str,
    *,
    run: str,
    start_utc: float,
    zenoh: dict[str, Any],
    tls: dict[str, str] | None = None,
    time_scale: float = 5.0,
    duration_s: float = 260.0,
    uav: dict[str, Any] | None = None,
) -> Path:
    """`uav`: the UAV's section without its id (default: the PAIR head-on at 40 m/s)."""
    data: dict[str, Any] = {
        "run": run,
        "start_utc": start_utc,
        "duration_s": duration_s,
        "time_scale": time_scale,
        "log_dir": str(folder / "logs"),
        "uav": {"id": uav_id, **(uav or {"alt_m": 120, "speed_mps": 40, **PAIR[uav_id]})},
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
        elif record["kind"] != "final":
            events.append(record)
    return truth, events


def records(folder: Path, uav_id: str) -> list[dict[str, Any]]:
    """The agent's own record as far as it is on disk (a line being written is left out)."""
    text = (folder / "logs" / f"{uav_id}.jsonl").read_text()
    return [json.loads(line) for line in text[: text.rfind("\n") + 1].splitlines()]


def final_record(folder: Path, uav_id: str) -> dict[str, Any]:
    """The agent's final record: the last line of its own record (kind "final")."""
    last = records(folder, uav_id)[-1]
    assert last["kind"] == "final", last
    return last


def icao_of(folder: Path, uav_id: str) -> str:
    """The address the agent broadcast under (from its own truth)."""
    return str(
        next(r for r in records(folder, uav_id) if r["kind"] == "truth")["aircraft"][0]["icao"]
    )


def wait_until_tracked(folder: Path, uav_ids: tuple[str, ...], by_wall_s: float) -> None:
    """Until every agent's own record shows a track started (records are flushed every
    second); on a loaded machine processes may take seconds to start and catch up."""
    while time.time() < by_wall_s:
        logs = [folder / "logs" / f"{uav_id}.jsonl" for uav_id in uav_ids]
        if all(p.exists() and '"track_started"' in p.read_text() for p in logs):
            return
        time.sleep(0.2)
    raise AssertionError(f"{uav_ids} did not all start a track in time")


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


def start_agent(config: Path, netns: str | None = None) -> subprocess.Popen[str]:
    """`uavsim agent --config CONFIG` as its own process (inside network namespace
    `netns` if given), its stdout and stderr together in one text pipe."""
    prefix = ["ip", "netns", "exec", netns] if netns is not None else []
    return subprocess.Popen(
        [*prefix, *UAVSIM, "agent", "--config", str(config)],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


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


@dataclass(frozen=True)
class TwoHosts:
    """Two network namespaces joined by a veth pair: each host's name, address and
    end of the link (``ip -n NAME link set LINK down`` cuts it)."""

    names: tuple[str, str]
    addrs: tuple[str, str]
    links: tuple[str, str]


def _ip(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(["ip", *args], capture_output=True, text=True)


def ip_checked(*args: str) -> None:
    result = _ip(*args)
    assert result.returncode == 0, f"ip {' '.join(args)}: {result.stderr}"


@pytest.fixture()
def two_hosts() -> Iterator[TwoHosts]:
    """Two hosts for the test (removed after it); skips, saying why, where namespaces
    cannot be made (not root, no `ip`)."""
    if os.geteuid() != 0 or shutil.which("ip") is None:
        pytest.skip("needs root and iproute2 to make network namespaces")
    suffix = f"{os.getpid() % 10000}"
    subnet = f"10.{200 + os.getpid() % 50}.{os.getpid() % 250}"
    hosts = TwoHosts(
        names=(f"uavsim-a{suffix}", f"uavsim-b{suffix}"),
        addrs=(f"{subnet}.1", f"{subnet}.2"),
        links=(f"va{suffix}", f"vb{suffix}"),
    )
    made = _ip("netns", "add", hosts.names[0])
    if made.returncode != 0:
        pytest.skip(f"cannot make network namespaces here: {made.stderr.strip()}")
    try:
        ip_checked("netns", "add", hosts.names[1])
        ip_checked("link", "add", hosts.links[0], "type", "veth", "peer", "name", hosts.links[1])
        for name, addr, link in zip(hosts.names, hosts.addrs, hosts.links, strict=True):
            ip_checked("link", "set", link, "netns", name)
            ip_checked("-n", name, "addr", "add", f"{addr}/24", "dev", link)
            ip_checked("-n", name, "link", "set", link, "up")
            ip_checked("-n", name, "link", "set", "lo", "up")
        yield hosts
    finally:
        for name in hosts.names:
            _ip("netns", "del", name)
