"""Two companion computers: agents in separate network namespaces joined by a veth link.

The test makes its own hosts (network namespaces) and link, and removes them.
It skips, saying why, where namespaces cannot be made (not root, no `ip`).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import time

import pytest
from deployed import REPO, UAVSIM, agent_file, kinds, pair_outcome, wait_all

SUFFIX = f"{os.getpid() % 10000}"
HOSTS = (f"uavsim-a{SUFFIX}", f"uavsim-b{SUFFIX}")
SUBNET = f"10.{200 + os.getpid() % 50}.{os.getpid() % 250}"


def _ip(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(["ip", *args], capture_output=True, text=True)


@pytest.fixture()
def two_hosts():
    if os.geteuid() != 0 or shutil.which("ip") is None:
        pytest.skip("needs root and iproute2 to make network namespaces")
    made = _ip("netns", "add", HOSTS[0])
    if made.returncode != 0:
        pytest.skip(f"cannot make network namespaces here: {made.stderr.strip()}")
    try:
        steps = [
            ("netns", "add", HOSTS[1]),
            ("link", "add", f"va{SUFFIX}", "type", "veth", "peer", "name", f"vb{SUFFIX}"),
            ("link", "set", f"va{SUFFIX}", "netns", HOSTS[0]),
            ("link", "set", f"vb{SUFFIX}", "netns", HOSTS[1]),
            ("-n", HOSTS[0], "addr", "add", f"{SUBNET}.1/24", "dev", f"va{SUFFIX}"),
            ("-n", HOSTS[1], "addr", "add", f"{SUBNET}.2/24", "dev", f"vb{SUFFIX}"),
            ("-n", HOSTS[0], "link", "set", f"va{SUFFIX}", "up"),
            ("-n", HOSTS[1], "link", "set", f"vb{SUFFIX}", "up"),
            ("-n", HOSTS[0], "link", "set", "lo", "up"),
            ("-n", HOSTS[1], "link", "set", "lo", "up"),
        ]
        for step in steps:
            result = _ip(*step)
            assert result.returncode == 0, f"ip {' '.join(step)}: {result.stderr}"
        yield HOSTS, (f"{SUBNET}.1", f"{SUBNET}.2")
    finally:
        for host in HOSTS:
            _ip("netns", "del", host)


def test_head_on_across_two_hosts_resolves_with_no_los(two_hosts, tmp_path):
    (host_a, host_b), (addr_a, _addr_b) = two_hosts
    start_utc = time.time() + 8.0  # both companions agree on t = 0 (GNSS time)
    west = agent_file(
        tmp_path,
        "west",
        run="multihost",
        start_utc=start_utc,
        zenoh={"mode": "peer", "listen": [f"tcp/{addr_a}:7447"], "multicast_scouting": False},
    )
    east = agent_file(
        tmp_path,
        "east",
        run="multihost",
        start_utc=start_utc,
        zenoh={"mode": "peer", "connect": [f"tcp/{addr_a}:7447"], "multicast_scouting": False},
    )
    procs = [
        subprocess.Popen(
            ["ip", "netns", "exec", host, *UAVSIM, "agent", "--config", str(cfg)],
            cwd=REPO,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        for host, cfg in ((host_a, west), (host_b, east))
    ]
    codes = wait_all(procs, timeout_s=240)
    logs = [p.stdout.read() if p.stdout else "" for p in procs]
    assert codes == [0, 0], logs
    outcome = pair_outcome(tmp_path)
    assert outcome["common_steps"] > 1000
    assert outcome["min_separation_m"] > 1000.0, outcome["min_separation_m"]
    for uav_id in ("west", "east"):
        events = kinds(outcome["events"][uav_id])
        # it heard the other host over the link, resolved, and got home
        assert "track_started" in events and "resolution" in events and "arrived" in events, events
