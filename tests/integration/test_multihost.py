"""Two companion computers: agents in separate network namespaces joined by a veth link.

The test makes its own hosts (network namespaces) and link, and removes them.
It skips, saying why, where namespaces cannot be made (not root, no `ip`).
"""

from __future__ import annotations

import time

from deployed import TwoHosts, agent_file, kinds, pair_outcome, start_agent, wait_all


def test_head_on_across_two_hosts_resolves_with_no_los(two_hosts: TwoHosts, tmp_path):
    host_a, host_b = two_hosts.names
    addr_a = two_hosts.addrs[0]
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
    procs = [start_agent(cfg, netns=host) for host, cfg in ((host_a, west), (host_b, east))]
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
