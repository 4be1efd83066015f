"""The DO-260B extended-squitter broadcast schedule, pure and seeded.

DO-260B §2.2.3.3.1 (transmission rates of an airborne ADS-B transmitter):

    airborne position  every 0.4-0.6 s (uniformly random), even/odd CPR
                       formats alternating
    airborne velocity  every 0.4-0.6 s (uniformly random)
    identification     every 4.8-5.2 s (uniformly random)

`SquitterSchedule` draws each interval from its own generator seeded by
(seed, icao), so the same aircraft with the same seed transmits at the same
instants on every run, whatever else happens in the process. The first frame
of each kind comes at a random phase within its first interval, so aircraft
started together do not transmit in lock-step.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["FrameKind", "ScheduledFrame", "SquitterSchedule"]

POSITION_INTERVAL_S = (0.4, 0.6)
VELOCITY_INTERVAL_S = (0.4, 0.6)
IDENTIFICATION_INTERVAL_S = (4.8, 5.2)


class FrameKind(enum.Enum):
    POSITION_EVEN = "position_even"
    POSITION_ODD = "position_odd"
    VELOCITY = "velocity"
    IDENTIFICATION = "identification"


@dataclass(frozen=True)
class ScheduledFrame:
    """One squitter due for transmission at `t_s` (simulated seconds)."""

    t_s: float
    kind: FrameKind


class _Stream:
    def __init__(self, rng: np.random.Generator, interval_s: tuple[float, float], t0_s: float):
        self._rng = rng
        self._interval_s = interval_s
        self.next_t_s = t0_s + float(rng.uniform(0.0, interval_s[1]))

    def advance(self) -> float:
        t_s = self.next_t_s
        self.next_t_s = t_s + float(self._rng.uniform(*self._interval_s))
        return t_s


class SquitterSchedule:
    """Which squitters one aircraft transmits, and when.

    `due(t_s)` returns, in time order, every frame scheduled in the half-open
    window (previous call's t_s, t_s]; calls must come with non-decreasing t_s.
    The schedule is independent of the aircraft's state: an airborne
    transmitter always sends all three kinds.
    """

    def __init__(self, icao: int, *, seed: int, t0_s: float = 0.0) -> None:
        if not 0 <= icao < 2**24:
            raise ValueError(f"icao: {icao!r} is outside 0 <= icao < 2**24")
        if not math.isfinite(t0_s):
            raise ValueError(f"t0_s: {t0_s!r} must be finite")
        seq = np.random.SeedSequence([seed & 0xFFFFFFFF, icao, 0x5C4ED])
        pos_rng, vel_rng, id_rng = (np.random.default_rng(s) for s in seq.spawn(3))
        self._position = _Stream(pos_rng, POSITION_INTERVAL_S, t0_s)
        self._velocity = _Stream(vel_rng, VELOCITY_INTERVAL_S, t0_s)
        self._identification = _Stream(id_rng, IDENTIFICATION_INTERVAL_S, t0_s)
        self._odd_next = False
        self._last_t_s = -math.inf

    def due(self, t_s: float) -> list[ScheduledFrame]:
        if t_s < self._last_t_s:
            raise ValueError(f"t_s: {t_s!r} is before the previous call ({self._last_t_s!r})")
        self._last_t_s = t_s
        frames: list[ScheduledFrame] = []
        while self._position.next_t_s <= t_s:
            kind = FrameKind.POSITION_ODD if self._odd_next else FrameKind.POSITION_EVEN
            self._odd_next = not self._odd_next
            frames.append(ScheduledFrame(self._position.advance(), kind))
        while self._velocity.next_t_s <= t_s:
            frames.append(ScheduledFrame(self._velocity.advance(), FrameKind.VELOCITY))
        while self._identification.next_t_s <= t_s:
            frames.append(ScheduledFrame(self._identification.advance(), FrameKind.IDENTIFICATION))
        frames.sort(key=lambda f: (f.t_s, f.kind.value))
        return frames
