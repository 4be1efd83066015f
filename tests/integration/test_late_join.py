"""A deployed agent that joins late builds its tracks and takes part."""

from __future__ import annotations

import time

from deployed import agent_file, free_port, kinds, pair_outcome, start_agent, wait_all


def test_late_joining_agent_builds_its_tracks_and_resolves(tmp_path):
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    start_utc = time.time() + 5.0
    west = agent_file(
        tmp_path,
        "west",
        run="latejoin",
        start_utc=start_utc,
        zenoh={"mode": "peer", "listen": [endpoint], "multicast_scouting": False},
    )
    east = agent_file(
        tmp_path,
        "east",
        run="latejoin",
        start_utc=start_utc,
        zenoh={"mode": "peer", "connect": [endpoint], "multicast_scouting": False},
    )
    first = start_agent(west)
    time.sleep(9.0)  # west has been flying ~20 simulated seconds, alone
    second = start_agent(east)
    codes = wait_all([first, second], timeout_s=240)
    assert codes == [0, 0], [p.stdout.read() if p.stdout else "" for p in (first, second)]
    outcome = pair_outcome(tmp_path)
    west_events, east_events = outcome["events"]["west"], outcome["events"]["east"]
    first_heard_by_west = min(e["t_s"] for e in west_events if e["kind"] == "track_started")
    assert first_heard_by_west > 10.0  # nothing to hear before east joined
    for events in (west_events, east_events):
        assert "track_started" in kinds(events) and "resolution" in kinds(events), kinds(events)
    assert outcome["min_separation_m"] > 1000.0
