"""Did a real-time run keep its clock? The overload verdict of `uavsim run --clock realtime`.

Every process's node counts its late ticks (ticks that started more than one step
behind the wall clock) and reports them in its final record. A run is **overloaded**
when any process had more than `LATE_FRACTION_LIMIT` (1 %) of its ticks late: the
machine could not carry the fleet in real time, so the run's latencies and any
avoidance it scored are those of a machine that fell behind, not of the fleet. The
verdict goes into ``summary.json`` under ``realtime`` (real-time runs only: a lockstep
run waits for its slowest process and cannot be late) and on the terminal.

``realtime_health(nodes)`` reads the ``node`` part of the final records (the
``processes.json`` of a run); a process with no final record (it died) is listed
in ``without_record`` and judged by the others.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

__all__ = ["LATE_FRACTION_LIMIT", "ProcessTiming", "RealtimeHealth", "realtime_health"]

LATE_FRACTION_LIMIT = 0.01
RULE = (
    "overloaded when any process started more than 1 % of its ticks more than one "
    "step behind the wall clock"
)


@dataclass(frozen=True)
class ProcessTiming:
    """How one process kept the real-time clock (its node's own counts)."""

    proc_id: str
    ticks: int
    late_ticks: int
    frames_not_sent_late: int  # frames it stayed silent on, over 0.5 s behind
    max_late_s: float = 0.0  # wall s: the furthest behind the clock any tick ran

    @property
    def late_fraction(self) -> float:
        return self.late_ticks / self.ticks if self.ticks > 0 else 0.0


@dataclass(frozen=True)
class RealtimeHealth:
    """The overload verdict of one real-time run."""

    processes: tuple[ProcessTiming, ...]
    without_record: tuple[str, ...] = ()
    limit: float = LATE_FRACTION_LIMIT

    @property
    def late(self) -> tuple[ProcessTiming, ...]:
        """The processes over the limit, worst first."""
        over = [p for p in self.processes if p.late_fraction > self.limit]
        return tuple(sorted(over, key=lambda p: (-p.late_fraction, p.proc_id)))

    @property
    def overloaded(self) -> bool:
        return bool(self.late)

    def worst(self) -> ProcessTiming | None:
        return max(self.processes, key=lambda p: (p.late_fraction, p.proc_id), default=None)

    def to_summary(self) -> dict[str, Any]:
        """The ``realtime`` block of summary.json."""
        worst = self.worst()
        return {
            "overloaded": self.overloaded,
            "rule": RULE,
            "late_tick_fraction_limit": self.limit,
            "late_tick_fraction_max": round(worst.late_fraction, 6) if worst else None,
            "late_processes": [p.proc_id for p in self.late],
            "processes": {
                p.proc_id: {
                    "ticks": p.ticks,
                    "late_ticks": p.late_ticks,
                    "late_tick_fraction": round(p.late_fraction, 6),
                    "frames_not_sent_late": p.frames_not_sent_late,
                    "max_late_s": p.max_late_s,
                }
                for p in sorted(self.processes, key=lambda p: p.proc_id)
            },
            "without_record": list(self.without_record),
        }

    def message(self) -> str | None:
        """One line for the terminal when the run was overloaded, else None."""
        late = self.late
        if not late:
            return None
        worst = late[0]
        return (
            f"the machine was overloaded: {len(late)} of {len(self.processes)} processes "
            f"had more than {self.limit:.0%} of their ticks late (worst {worst.proc_id}: "
            f"{worst.late_ticks} of {worst.ticks}, {worst.late_fraction:.1%}, up to "
            f"{worst.max_late_s:.1f} s behind); "
            "real-time figures of this run are those of a machine that fell behind"
        )


def realtime_health(
    nodes: Mapping[str, Mapping[str, Any]], expected: tuple[str, ...] = ()
) -> RealtimeHealth:
    """The verdict from each process's node figures (``final record["node"]``).

    ``expected``: every process of the run; those without figures are listed as
    ``without_record``.
    """
    timings = tuple(
        ProcessTiming(
            pid,
            int(node.get("ticks", 0)),
            int(node.get("late_ticks", 0)),
            int(node.get("frames_not_sent_late", 0)),
            float(node.get("max_late_s", 0.0)),
        )
        for pid, node in sorted(nodes.items())
        if node
    )
    have = {t.proc_id for t in timings}
    return RealtimeHealth(timings, tuple(p for p in expected if p not in have))
