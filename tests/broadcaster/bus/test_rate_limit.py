"""The per-sender budget: a legitimate schedule always passes, a flood is cut to the rate."""

from __future__ import annotations

import pytest

from broadcaster.bus.rate_limit import (
    SENDER_BURST_FRAMES,
    SENDER_RATE_FRAMES_PER_S,
    Admission,
    SenderRateLimit,
)
from broadcaster.schedule import SquitterSchedule


def test_the_do260b_schedule_of_many_senders_is_never_limited() -> None:
    limit = SenderRateLimit()
    for icao in range(0x400000, 0x400000 + 50):
        schedule = SquitterSchedule(icao, seed=3)
        for step in range(1, 1201):  # 120 s at 0.1 s ticks, the tick's frames back to back
            t_s = step * 0.1
            for _ in schedule.due(t_s):
                assert limit.admit(f"{icao:06X}", t_s) is Admission.PASS
    assert limit.dropped == {}


def test_a_receivers_backlog_after_a_stall_of_15_s_passes_whole() -> None:
    limit = SenderRateLimit()
    schedule = SquitterSchedule(0x4840D6, seed=3)
    for step in range(1, 101):  # 10 s heard as sent
        assert all(
            limit.admit("4840D6", step * 0.1) is Admission.PASS for _ in schedule.due(step * 0.1)
        )
    backlog = schedule.due(25.0)  # 15 s of frames delivered at once when the receiver resumes
    assert len(backlog) > 60
    assert all(limit.admit("4840D6", 25.0) is Admission.PASS for _ in backlog)


def test_a_flood_on_one_address_is_cut_to_the_rate_and_counted_once_warned() -> None:
    limit = SenderRateLimit()
    flood_hz = 336.0  # 10x a fleet of 8 at 4.2 frames/s each
    results = [limit.admit("F00000", k / flood_hz) for k in range(int(10 * flood_hz))]
    passed = results.count(Admission.PASS)
    # 10 s: the burst, then the rate
    assert passed == pytest.approx(SENDER_BURST_FRAMES + 10 * SENDER_RATE_FRAMES_PER_S, abs=2)
    assert results.count(Admission.DROP_FIRST) == 1
    assert limit.dropped == {"F00000": len(results) - passed}
    # another address is not affected by the flood of the first
    assert limit.admit("4840D6", 10.0) is Admission.PASS


def test_the_table_of_addresses_stays_bounded_under_made_up_addresses() -> None:
    limit = SenderRateLimit()
    for k in range(20_000):
        limit.admit(f"{k:06X}", k * 1.0)  # one frame each, a second apart: all refill
    assert len(limit._buckets) <= 4096


def test_a_bad_budget_is_refused() -> None:
    with pytest.raises(ValueError, match="rate_frames_per_s"):
        SenderRateLimit(rate_frames_per_s=0.0)
