"""Tests of uav_agent.detection: the Detector's one vectorised 3-D pass over all intruders."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uav_agent.detection import ConflictInfo, Detector, DetectorConfig, Intruder, IntruderSet
from uav_agent.vo import detect, vertical_conflict

CONFIG = DetectorConfig(radius_m=1000.0, vertical_sep_m=100.0, lookahead_s=120.0)
OWN_P = (0.0, 0.0)
OWN_V = (40.0, 0.0)  # east at 40 m/s


def head_on(x_m: float, alt_m: float = 100.0, vz_mps: float = 0.0, icao: int = 0xABC) -> Intruder:
    return Intruder(icao, (x_m, 0.0), (-40.0, 0.0), alt_m, vz_mps)


def run(*intruders: Intruder, radius_m: float | None = None) -> tuple[ConflictInfo, ...]:
    return Detector(CONFIG).detect(
        OWN_P, OWN_V, 100.0, 0.0, IntruderSet.of(intruders), radius_m=radius_m
    )


def test_no_intruders_no_conflicts() -> None:
    assert run() == ()


def test_head_on_is_a_conflict_with_the_horizontal_fields() -> None:
    (c,) = run(head_on(8000.0))
    assert c == ConflictInfo(0xABC, pytest.approx(100.0), pytest.approx(0.0, abs=1e-6), False)


def test_vertical_window_is_the_horizontal_conflict_window() -> None:
    # horizontal window: closing at 80 m/s from 8 km with R = 1 km, t in [87.5, 112.5] s
    assert not run(head_on(8000.0, alt_m=400.0))  # 300 m above, level: separated
    # descending at 4 m/s: within 100 m of own from t = 50 s on, inside the window
    assert run(head_on(8000.0, alt_m=400.0, vz_mps=-4.0))
    # descending at 1.5 m/s: reaches 100 m above own only at t = 133 s, after t_out
    assert not run(head_on(8000.0, alt_m=400.0, vz_mps=-1.5))
    # climbing away from 50 m above: a conflict only if still within 100 m at t_in
    assert run(head_on(8000.0, alt_m=150.0, vz_mps=0.5))  # 93.75 m above at t_in
    assert not run(head_on(8000.0, alt_m=150.0, vz_mps=1.0))  # 137.5 m above at t_in


def test_vertical_window_is_clamped_to_the_lookahead() -> None:
    # entry at t_in = 118.75 s < 120 s look-ahead, t_out = 143.75 s, t_cpa = 131.25 s
    def descending(alt_m: float) -> Intruder:
        return Intruder(0xABC, (10_500.0, 0.0), (-40.0, 0.0), alt_m, -2.0)

    # within 100 m vertically from t = 119 s on: inside the clamped window
    (c,) = run(descending(100.0 + 100.0 + 2.0 * 119.0))
    assert c.t_cpa_s == pytest.approx(131.25)
    # from t = 130 s on: inside the horizontal window, but after the look-ahead
    assert not run(descending(100.0 + 100.0 + 2.0 * 130.0))


def test_loss_of_separation_opening_is_left_alone_closing_is_reported() -> None:
    behind = Intruder(0x1, (-500.0, 0.0), (-40.0, 0.0), 100.0, 0.0)
    ahead = Intruder(0x2, (500.0, 0.0), (-40.0, 0.0), 100.0, 0.0)
    (c,) = run(behind, ahead)
    assert c.icao == 0x2 and c.los


def test_radius_override_widens_the_test() -> None:
    offset = Intruder(0xABC, (8000.0, 1050.0), (-40.0, 0.0), 100.0, 0.0)
    assert not run(offset)
    assert run(offset, radius_m=1100.0)


def _reference(
    p_own: tuple[float, float], v_own: tuple[float, float], intruders: list[Intruder]
) -> list[ConflictInfo]:
    """Per-intruder loop: cone test, LoS-opening rule, vertical window up to the look-ahead."""
    out = []
    for i in intruders:
        c = detect(
            np.array(p_own),
            np.array(v_own),
            np.array(i.p_m),
            np.array(i.v_mps),
            radius_m=CONFIG.radius_m,
            lookahead_s=CONFIG.lookahead_s,
        )
        if c is None:
            continue
        d = np.subtract(i.p_m, p_own)
        w = np.subtract(i.v_mps, v_own)
        if c.los and float(d @ w) >= 0.0:
            continue
        t_in = max(c.t_in_s, 0.0)
        window = (t_in, min(max(c.t_out_s, t_in), CONFIG.lookahead_s))
        if not vertical_conflict(
            100.0, 0.0, i.alt_m, i.vz_mps, vertical_sep_m=CONFIG.vertical_sep_m, t_window_s=window
        ):
            continue
        out.append(ConflictInfo(i.icao, c.t_cpa_s, c.miss_m, c.los))
    return out


def test_matches_the_per_intruder_loop_on_random_traffic() -> None:
    rng = np.random.default_rng(7)
    found = 0
    for _ in range(200):
        n = int(rng.integers(0, 12))
        intruders = [
            Intruder(
                k,
                (float(rng.uniform(-6000, 6000)), float(rng.uniform(-6000, 6000))),
                (float(rng.uniform(-60, 60)), float(rng.uniform(-60, 60))),
                float(rng.uniform(-100, 300)),
                float(rng.choice([0.0, rng.uniform(-5, 5)])),
            )
            for k in range(n)
        ]
        got = Detector(CONFIG).detect(OWN_P, OWN_V, 100.0, 0.0, IntruderSet.of(intruders))
        assert list(got) == _reference(OWN_P, OWN_V, intruders)
        found += len(got)
    assert found > 20


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"radius_m": 0.0}, "radius_m"),
        ({"radius_m": math.inf}, "radius_m"),
        ({"vertical_sep_m": -1.0}, "vertical_sep_m"),
        ({"lookahead_s": 0.0}, "lookahead_s"),
    ],
)
def test_bad_config_raises_naming_the_field(kwargs: dict[str, float], field: str) -> None:
    with pytest.raises(ValueError, match=field):
        DetectorConfig(**kwargs)
