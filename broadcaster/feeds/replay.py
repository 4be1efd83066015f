"""A finished run's squitters back on the air: the plan of `uavsim replay`, no session.

:func:`replay_plan` turns frames in file order into what to put on the air
and when: frame k goes out ``(t_k - t_0) / speed`` wall seconds after the
first, on the sender's ADS-B key with ``FrameMeta(t_k, seq, -1)`` (``seq``
per address from 0, ``step`` -1: not a lockstep sender). A frame that is not
a DF17/DF18 squitter with a good CRC has no sender to put it under: it is
planned with ``icao`` and ``meta`` None, to be counted as skipped when its
turn comes. The process shell (Zenoh publishers, the optional feed) and the
command line are :mod:`scenarios.replay`.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass

from broadcaster.bus.wire import FrameMeta
from broadcaster.feeds.formats import adsb_icao

__all__ = ["ReplayFrame", "replay_plan"]


@dataclass(frozen=True)
class ReplayFrame:
    """One frame of a replay: `offset_s` wall seconds after the first, from `icao`."""

    offset_s: float
    t_s: float
    frame: bytes
    icao: int | None
    meta: FrameMeta | None


def replay_plan(frames: Iterable[tuple[float, bytes]], speed: float) -> list[ReplayFrame]:
    """The frames ``(t_s, frame)`` in the given order, timed at ``speed`` x simulated time.

    Raises:
        ValueError: ``speed`` is not a finite number > 0.
    """
    if not (math.isfinite(speed) and speed > 0):
        raise ValueError(f"speed: {speed!r} must be a finite number > 0")
    seq: Counter[int] = Counter()
    plan: list[ReplayFrame] = []
    t0: float | None = None
    for t_s, frame in frames:
        if t0 is None:
            t0 = t_s
        icao = adsb_icao(frame)
        meta = None
        if icao is not None:
            meta = FrameMeta(t_s, seq[icao], -1)
            seq[icao] += 1
        plan.append(ReplayFrame((t_s - t0) / speed, t_s, frame, icao, meta))
    return plan
