"""The Zenoh sessions uavsim opens: no shared-memory pool per process.

Zenoh's shared-memory transport is on by default and gives a process a resident 16 MiB
pool once it publishes a message above 3 KiB, which every process it sends to maps too:
a fifth of an agent's memory in a fleet (BENCHMARKS.md). uavsim's sessions switch it off
unless the user brings a Zenoh config file.
"""

from __future__ import annotations

import time
from pathlib import Path

import zenoh
from deployed import free_port

from broadcaster.bus.zenoh_io import make_config

STATUS = Path("/proc/self/status")


def _rss_shmem_kb() -> int:
    for line in STATUS.read_text().splitlines():
        if line.startswith("RssShmem:"):
            return int(line.split()[1])
    raise AssertionError("no RssShmem in /proc/self/status")


def test_the_config_switches_shared_memory_off_unless_a_file_is_given(tmp_path: Path) -> None:
    assert make_config(mode="client").get_json("transport/shared_memory/enabled") == "false"
    assert zenoh.Config().get_json("transport/shared_memory/enabled") == "true"  # Zenoh's
    own = tmp_path / "zenoh.json5"
    own.write_text("{ transport: { shared_memory: { enabled: true } } }")
    from_file = make_config(config_file=str(own))
    assert from_file.get_json("transport/shared_memory/enabled") == "true"


def test_large_messages_through_a_router_allocate_no_shared_memory() -> None:
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    before_kb = _rss_shmem_kb()
    got: list[int] = []
    router = zenoh.open(make_config(mode="router", listen=[endpoint], multicast_scouting=False))
    try:
        sub_session = zenoh.open(
            make_config(mode="client", connect=[endpoint], multicast_scouting=False)
        )
        pub_session = zenoh.open(
            make_config(mode="client", connect=[endpoint], multicast_scouting=False)
        )
        try:
            sub_session.declare_subscriber("uavsim-test/**", lambda s: got.append(len(s.payload)))
            time.sleep(0.5)
            pub = pub_session.declare_publisher("uavsim-test/big")
            for _ in range(50):
                pub.put(b"x" * 8192)  # above Zenoh's 3 KiB threshold for its pool
            deadline = time.monotonic() + 10.0
            while len(got) < 50 and time.monotonic() < deadline:
                time.sleep(0.05)
        finally:
            pub_session.close()
            sub_session.close()
    finally:
        router.close()
    assert len(got) == 50 and set(got) == {8192}
    assert _rss_shmem_kb() - before_kb < 1024  # Zenoh's default pool: 16 MiB
