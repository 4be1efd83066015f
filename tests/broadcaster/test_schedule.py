import itertools

import numpy as np
import pytest

from broadcaster.schedule import FrameKind, SquitterSchedule


def _run(schedule: SquitterSchedule, t_end_s: float, step_s: float) -> list:
    frames = []
    for t in np.arange(0.0, t_end_s + 1e-9, step_s):
        frames += schedule.due(float(t))
    return frames


def test_rates_follow_do260b_intervals():
    frames = _run(SquitterSchedule(0xABCDEF, seed=3), 600.0, 0.1)
    for kinds, low, high in (
        ({FrameKind.POSITION_EVEN, FrameKind.POSITION_ODD}, 0.4, 0.6),
        ({FrameKind.VELOCITY}, 0.4, 0.6),
        ({FrameKind.IDENTIFICATION}, 4.8, 5.2),
    ):
        times = np.array([f.t_s for f in frames if f.kind in kinds])
        gaps = np.diff(times)
        assert gaps.min() >= low - 1e-9 and gaps.max() <= high + 1e-9
        # uniform draws: the mean sits in the middle of the interval
        assert abs(gaps.mean() - (low + high) / 2) < 0.1 * (high - low)


def test_positions_alternate_even_and_odd():
    frames = _run(SquitterSchedule(1, seed=0), 60.0, 0.25)
    kinds = [f.kind for f in frames if f.kind in (FrameKind.POSITION_EVEN, FrameKind.POSITION_ODD)]
    assert kinds[0] is FrameKind.POSITION_EVEN
    assert all(a is not b for a, b in itertools.pairwise(kinds))


def test_same_seed_same_instants_whatever_the_step():
    a = _run(SquitterSchedule(0x4840D6, seed=7), 30.0, 0.1)
    b = _run(SquitterSchedule(0x4840D6, seed=7), 30.0, 0.5)
    assert [(f.t_s, f.kind) for f in a] == [(f.t_s, f.kind) for f in b]
    c = _run(SquitterSchedule(0x4840D6, seed=8), 30.0, 0.1)
    assert [f.t_s for f in a] != [f.t_s for f in c]


def test_frames_are_due_in_the_window_and_in_order():
    s = SquitterSchedule(5, seed=1)
    previous = 0.0
    for t in np.arange(0.1, 20.0, 0.1):
        due = s.due(float(t))
        assert all(previous < f.t_s <= t + 1e-12 for f in due)
        assert [f.t_s for f in due] == sorted(f.t_s for f in due)
        previous = float(t)


def test_time_may_not_go_back_and_icao_is_24_bit():
    s = SquitterSchedule(5, seed=1)
    s.due(2.0)
    with pytest.raises(ValueError, match="t_s"):
        s.due(1.0)
    with pytest.raises(ValueError, match="icao"):
        SquitterSchedule(2**24, seed=1)
