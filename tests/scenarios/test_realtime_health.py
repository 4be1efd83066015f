"""The overload verdict of a real-time run (scenarios.realtime_health), on node figures."""

from __future__ import annotations

from scenarios.realtime_health import LATE_FRACTION_LIMIT, realtime_health


def node(ticks: int, late: int, not_sent: int = 0, max_late_s: float = 0.0) -> dict:
    return {
        "ticks": ticks,
        "late_ticks": late,
        "frames_not_sent_late": not_sent,
        "max_late_s": max_late_s,
    }


def test_a_run_that_kept_its_clock_is_not_overloaded() -> None:
    health = realtime_health({"a": node(1000, 10), "b": node(1000, 0)}, ("a", "b"))
    assert LATE_FRACTION_LIMIT == 0.01
    assert not health.overloaded  # 1.0 % is the limit, not over it
    assert health.message() is None
    block = health.to_summary()
    assert block["overloaded"] is False and block["late_processes"] == []
    assert block["late_tick_fraction_max"] == 0.01
    assert block["processes"]["a"]["late_ticks"] == 10


def test_one_late_process_makes_the_run_overloaded_and_is_named() -> None:
    health = realtime_health(
        {"a": node(1000, 11, 3, 0.7), "b": node(1000, 0), "c": node(1000, 400, 90, 2.5)},
        ("a", "b", "c", "d"),
    )
    assert health.overloaded
    block = health.to_summary()
    assert block["late_processes"] == ["c", "a"]  # worst first
    assert block["without_record"] == ["d"]  # it died: no figures
    assert block["processes"]["c"] == {
        "ticks": 1000,
        "late_ticks": 400,
        "late_tick_fraction": 0.4,
        "frames_not_sent_late": 90,
        "max_late_s": 2.5,
    }
    message = health.message()
    assert message is not None
    assert "2 of 3 processes" in message and "worst c: 400 of 1000, 40.0%" in message
    assert "2.5 s behind" in message
