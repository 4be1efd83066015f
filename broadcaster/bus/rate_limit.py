"""A per-sender budget for ADS-B frames on the bus: one token bucket per address.

A real 1090ES transmitter sends a few squitters a second. DO-260B §2.2.3.3.1 gives the
fastest airborne rates of one address: airborne position and airborne velocity each
every 0.4 s at the shortest (2.5/s each), target state and status every 1.2 s (0.83/s),
aircraft operational status every 2.4 s (0.42/s), identification every 4.8 s (0.21/s):
at most about 6.5 frames a second. uavsim's own transmitters send positions, velocities
and identification only (broadcaster.schedule), at most 5.2 a second, 4.2 on average.

A receiving node (broadcaster.bus.node, real time) admits at most
SENDER_RATE_FRAMES_PER_S frames per simulated second from one address, with bursts of
SENDER_BURST_FRAMES: three times DO-260B's fastest rate, and about 19 simulated seconds
of a sender's frames at once (5.2 a second): what a receiver gets in one go when the
network or the receiver itself was held up that long (a stalled process, a starved
machine: the backlog is delivered when it resumes). A legitimate sender never comes near
it (a receiver held up longer loses part of each sender's stale backlog, not what comes
after); a flood on one address (a compromised fleet
member, a monitor replaying) is cut to this budget before the receiver decodes
anything. A flood spread over many addresses is not stopped here: every address stays
under its own budget (that is for the router's access control).

Pure: time comes in as an argument (simulated s); no clock, no I/O, no zenoh.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

__all__ = [
    "SENDER_BURST_FRAMES",
    "SENDER_RATE_FRAMES_PER_S",
    "Admission",
    "SenderRateLimit",
]

SENDER_RATE_FRAMES_PER_S = 20.0  # 3x DO-260B's ~6.5 squitters/s of one address, rounded up
SENDER_BURST_FRAMES = 100.0  # 5 s at that rate, ~19 s of a sender at 5.2 frames/s
# Past this many addresses in the table, buckets that have refilled (the same as absent)
# are forgotten, so a flood of made-up addresses cannot grow the table without bound.
MAX_TRACKED_ADDRESSES = 4096


class Admission(enum.Enum):
    """What `SenderRateLimit.admit` decided about one frame."""

    PASS = "pass"  # within the address's budget
    DROP = "drop"  # beyond it
    DROP_FIRST = "drop_first"  # beyond it, the address's first frame dropped (warn once)


@dataclass
class _Bucket:
    tokens: float
    t_s: float


@dataclass
class SenderRateLimit:
    """Token buckets per address (a string: the key's last segment, ICAO hex).

    `admit(address, t_s)` passes a frame within the address's budget (and spends a
    token) and drops one beyond it (counted in `dropped`, address -> frames); the first
    drop of an address says so (`Admission.DROP_FIRST`), so the caller can warn once.
    `t_s` is simulated s; an earlier `t_s` than the address's last refills nothing.
    """

    rate_frames_per_s: float = SENDER_RATE_FRAMES_PER_S
    burst_frames: float = SENDER_BURST_FRAMES
    dropped: dict[str, int] = field(default_factory=dict)
    _buckets: dict[str, _Bucket] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.rate_frames_per_s > 0:
            raise ValueError(f"rate_frames_per_s: {self.rate_frames_per_s!r} must be > 0")
        if not self.burst_frames >= 1:
            raise ValueError(f"burst_frames: {self.burst_frames!r} must be >= 1")

    def admit(self, address: str, t_s: float) -> Admission:
        bucket = self._buckets.get(address)
        if bucket is None:
            if len(self._buckets) >= MAX_TRACKED_ADDRESSES:
                self._forget_full(t_s)
            self._buckets[address] = _Bucket(self.burst_frames - 1.0, t_s)
            return Admission.PASS
        if t_s > bucket.t_s:
            refill = (t_s - bucket.t_s) * self.rate_frames_per_s
            bucket.tokens = min(self.burst_frames, bucket.tokens + refill)
            bucket.t_s = t_s
        if bucket.tokens >= 1.0:
            bucket.tokens -= 1.0
            return Admission.PASS
        count = self.dropped.get(address, 0)
        self.dropped[address] = count + 1
        return Admission.DROP_FIRST if count == 0 else Admission.DROP

    def _forget_full(self, t_s: float) -> None:
        full = [
            a
            for a, b in self._buckets.items()
            if b.tokens + (t_s - b.t_s) * self.rate_frames_per_s >= self.burst_frames
        ]
        for a in full:
            del self._buckets[a]
