"""Scoring of synthetic runs whose answers are known analytically."""

from __future__ import annotations

import json
import math
import random

import numpy as np
import pytest

from scenarios.metrics import pair_stats, summarise, truth_grid
from scenarios.record import AdsbStats, Event, Fault, Record, TrackSample, TruthSample

R_M = 10_000.0
SCENARIO = {"name": "synthetic", "separation": {"horizontal_m": R_M, "vertical_m": 300.0}}


def add_straight(
    rec: Record,
    aircraft_id: str,
    kind: str,
    *,
    at_cpa_m: tuple[float, float],
    v_mps: tuple[float, float],
    t_cpa_s: float,
    times_s: np.ndarray,
    alt_m: float = 1000.0,
) -> None:
    """An aircraft in a straight line that is at ``at_cpa_m`` at ``t_cpa_s``."""
    vx, vy = v_mps
    heading = math.degrees(math.atan2(vx, vy)) % 360.0
    for t in times_s:
        x = at_cpa_m[0] + vx * (t - t_cpa_s)
        y = at_cpa_m[1] + vy * (t - t_cpa_s)
        rec.add_truth(
            TruthSample(
                float(t), aircraft_id, kind, x, y, alt_m, vx, vy, 0.0, heading, math.hypot(vx, vy)
            )
        )


def encounter(miss_m: float, *, t_cpa_s: float = 554.0166, dt_s: float = 3.6) -> Record:
    """Head-on: u1 east at 194 m/s, i1 west at 167 m/s, ``miss_m`` apart in y at CPA."""
    rec = Record()
    times = np.arange(0, 300) * dt_s
    add_straight(
        rec, "u1", "uav", at_cpa_m=(0.0, 0.0), v_mps=(194.0, 0.0), t_cpa_s=t_cpa_s, times_s=times
    )
    add_straight(
        rec,
        "i1",
        "intruder",
        at_cpa_m=(0.0, miss_m),
        v_mps=(-167.0, 0.0),
        t_cpa_s=t_cpa_s,
        times_s=times,
    )
    return rec


def score(rec: Record, scenario: dict | None = None) -> dict:
    return summarise(scenario or SCENARIO, rec, seed=1, wall_time_s=0.5, sim_time_s=1000.0)


def pair(summary: dict, a: str, b: str) -> dict:
    (found,) = [p for p in summary["pairs"] if (p["a"], p["b"]) == (a, b)]
    return found


def test_head_on_miss_distance() -> None:
    s = score(encounter(12_000.0))
    p = pair(s, "i1", "u1")
    assert p["min_separation_m"] == pytest.approx(12_000.0, abs=1e-3)
    assert p["t_min_s"] == pytest.approx(554.0166, abs=1e-3)
    assert s["min_separation_m"] == pytest.approx(12_000.0, abs=1e-3)
    assert s["min_separation_pair"] == ["i1", "u1"]
    assert s["los_count"] == 0 and not p["los"]


def test_closest_approach_between_two_steps_is_found() -> None:
    t_cpa = 153 * 3.6 + 1.8  # half way between two recorded steps
    rec = encounter(3_000.0, t_cpa_s=t_cpa)
    p = pair(score(rec), "i1", "u1")
    assert p["min_separation_m"] == pytest.approx(3_000.0, abs=1e-3)
    assert p["t_min_s"] == pytest.approx(t_cpa, abs=1e-3)
    # the closest recorded step is 650 m along track away, ~70 m further apart
    grid = truth_grid(rec.truth)
    rel = grid.pos_m[:, 0] - grid.pos_m[:, 1]
    assert np.hypot(rel[:, 0], rel[:, 1]).min() > 3_060.0


def test_random_encounters_match_analytic_cpa() -> None:
    rng = np.random.default_rng(20230417)
    for _ in range(25):
        miss = float(rng.uniform(0.0, 30_000.0))
        t_cpa = float(rng.uniform(200.0, 800.0))
        va = rng.uniform(-250.0, 250.0, 2)
        vb = rng.uniform(-250.0, 250.0, 2)
        vrel = va - vb
        normal = np.array([-vrel[1], vrel[0]]) / np.linalg.norm(vrel)
        rec = Record()
        times = np.arange(0.0, 1000.0, float(rng.uniform(0.5, 4.0)))
        add_straight(
            rec, "a", "uav", at_cpa_m=(0.0, 0.0), v_mps=tuple(va), t_cpa_s=t_cpa, times_s=times
        )
        add_straight(
            rec,
            "b",
            "uav",
            at_cpa_m=tuple(-normal * miss),
            v_mps=tuple(vb),
            t_cpa_s=t_cpa,
            times_s=times,
        )
        p = pair(score(rec), "a", "b")
        assert p["min_separation_m"] == pytest.approx(miss, abs=2e-3)
        assert p["t_min_s"] == pytest.approx(t_cpa, abs=2e-3)
        assert p["los"] is (miss < R_M)


def test_los_counted_once_with_entry_time() -> None:
    s = score(encounter(5_000.0))
    p = pair(s, "i1", "u1")
    assert p["los"] and p["los_episodes"] == 1
    assert s["los_count"] == 1 and s["los_episodes"] == 1
    closing = 194.0 + 167.0
    expected_entry = 554.0166 - math.sqrt(R_M**2 - 5_000.0**2) / closing
    assert p["los_first_s"] == pytest.approx(expected_entry, abs=1e-3)
    assert s["aircraft"]["u1"]["min_separation_m"] == pytest.approx(5_000.0, abs=1e-3)


def test_vertical_separation_prevents_los() -> None:
    rec = Record()
    times = np.arange(0, 300) * 3.6
    add_straight(
        rec,
        "u1",
        "uav",
        at_cpa_m=(0.0, 0.0),
        v_mps=(194.0, 0.0),
        t_cpa_s=554.0,
        times_s=times,
        alt_m=1000.0,
    )
    add_straight(
        rec,
        "u2",
        "uav",
        at_cpa_m=(0.0, 5_000.0),
        v_mps=(-194.0, 0.0),
        t_cpa_s=554.0,
        times_s=times,
        alt_m=1400.0,
    )
    s = score(rec)
    p = pair(s, "u1", "u2")
    assert p["min_separation_m"] == pytest.approx(5_000.0, abs=1e-3)
    assert p["vertical_at_min_m"] == pytest.approx(400.0, abs=1e-3)
    assert not p["los"] and s["los_count"] == 0
    # without a vertical criterion the same geometry is a LoS
    s2 = score(rec, {"name": "h", "separation": {"horizontal_m": R_M}})
    assert s2["los_count"] == 1


def test_intruder_intruder_los_is_listed_but_not_counted() -> None:
    rec = Record()
    times = np.arange(0.0, 200.0, 1.0)
    add_straight(
        rec, "i1", "intruder", at_cpa_m=(0.0, 0.0), v_mps=(150.0, 0.0), t_cpa_s=100.0, times_s=times
    )
    add_straight(
        rec, "i2", "intruder", at_cpa_m=(0.0, 0.0), v_mps=(0.0, 150.0), t_cpa_s=100.0, times_s=times
    )
    add_straight(
        rec,
        "u1",
        "uav",
        at_cpa_m=(0.0, 100_000.0),
        v_mps=(0.0, 100.0),
        t_cpa_s=100.0,
        times_s=times,
    )
    s = score(rec)
    ii = pair(s, "i1", "i2")
    assert ii["kind"] == "intruder-intruder" and ii["counted"] is False
    assert ii["los"] and ii["min_separation_m"] == pytest.approx(0.0, abs=1e-3)
    assert s["los_count"] == 0 and s["los_episodes"] == 0
    assert s["min_separation_m"] > 50_000.0
    assert s["min_separation_pair"][1] == "u1"
    # an intruder's own minimum is against UAVs only
    assert s["aircraft"]["i1"]["min_separation_m"] > 50_000.0
    assert pair(s, "i1", "u1")["kind"] == "uav-intruder"


def test_two_episodes_in_one_pair_count_one_pair() -> None:
    rec = Record()
    seps_km = [20, 5, 20, 20, 5, 20]
    for k, d_km in enumerate(seps_km):
        t = float(k * 10)
        rec.add_truth(TruthSample(t, "u1", "uav", 0, 0, 100, 0, 0, 0, 0, 0))
        rec.add_truth(TruthSample(t, "u2", "uav", 0, d_km * 1000.0, 100, 0, 0, 0, 0, 0))
    s = score(rec)
    p = pair(s, "u1", "u2")
    assert p["los_episodes"] == 2 and p["los"]
    assert s["los_count"] == 1 and s["los_episodes"] == 2
    assert p["los_first_s"] == pytest.approx(10.0 * (10.0 / 15.0), abs=1e-3)


def test_chunked_pair_stats_equal_unchunked() -> None:
    rng = np.random.default_rng(7)
    rec = Record()
    for k in range(500):
        for i in range(5):
            x, y = rng.normal(0.0, 8_000.0, 2)
            rec.add_truth(TruthSample(k * 0.5, f"a{i}", "uav", x, y, 0.0, 0, 0, 0, 0, 0))
    grid = truth_grid(rec.truth)
    whole = pair_stats(grid, R_M, 300.0, chunk_steps=10_000)
    for chunk in (1, 7, 64):
        part = pair_stats(grid, R_M, 300.0, chunk_steps=chunk)
        np.testing.assert_array_equal(part.los_episodes, whole.los_episodes)
        np.testing.assert_allclose(part.min_separation_m, whole.min_separation_m)
        np.testing.assert_allclose(part.t_min_s, whole.t_min_s)
        np.testing.assert_allclose(part.los_first_s, whole.los_first_s)
    assert whole.los_episodes.sum() > 10  # the data really has many episodes


def test_tracking_rmse_known_errors_and_skips() -> None:
    rec = Record()
    rec.add_aircraft("u1", icao="A00001", kind="uav")
    rec.add_aircraft("u2", icao="A00002", kind="uav")
    times = np.arange(0.0, 10.0, 1.0)
    add_straight(rec, "u1", "uav", at_cpa_m=(0, 0), v_mps=(100.0, 0.0), t_cpa_s=0.0, times_s=times)
    add_straight(
        rec, "u2", "uav", at_cpa_m=(50_000, 0), v_mps=(-100.0, 0.0), t_cpa_s=0.0, times_s=times
    )
    for k, t in enumerate(times):
        x, y = 50_000.0 - 100.0 * t, 0.0
        if k % 2 == 0:  # 5 m horizontal, 1 m/s
            e, ev = (3.0, 4.0, 0.0), (1.0, 0.0)
        else:  # 12 m vertical, 2 m/s
            e, ev = (0.0, 0.0, 12.0), (0.0, 2.0)
        # float noise in t_s must not break the match
        rec.add_track(
            TrackSample(
                t + 1e-9, "u1", "A00002", x + e[0], y + e[1], 1000.0 + e[2], -100.0 + ev[0], ev[1]
            )
        )
    rec.add_track(TrackSample(0.5, "u1", "A00002", 0, 0, 0, 0, 0))  # no truth at 0.5 s
    rec.add_track(TrackSample(1.0, "u1", "BEEF00", 0, 0, 0, 0, 0))  # unknown aircraft
    tr = score(rec)["tracking"]
    assert tr["samples"] == 10 and tr["samples_skipped"] == 2
    assert tr["position_rmse_m"] == pytest.approx(math.sqrt((25 + 144) / 2), abs=1e-3)
    assert tr["horizontal_rmse_m"] == pytest.approx(math.sqrt(25 / 2), abs=1e-3)
    assert tr["vertical_rmse_m"] == pytest.approx(math.sqrt(144 / 2), abs=1e-3)
    assert tr["velocity_rmse_mps"] == pytest.approx(math.sqrt((1 + 4) / 2), abs=1e-3)
    assert tr["max_position_error_m"] == pytest.approx(12.0, abs=1e-3)
    per_observer = score(rec)["aircraft"]["u1"]["tracking"]
    assert per_observer["samples"] == 10


def dogleg_record() -> Record:
    """u1 flies (0,0) -> (4000,3000) -> (8000,0) at 100 m/s, arrives at t=100 s, then
    drifts on (must not count); u2 flies half of its straight path and the run ends."""
    rec = Record()
    rec.add_aircraft("u1", icao="A00001", kind="uav")
    rec.add_aircraft("u2", icao="A00002", kind="uav")
    for k in range(0, 121):
        t = float(k)
        if t <= 50:
            x, y, vx, vy = 80.0 * t, 60.0 * t, 80.0, 60.0
        elif t <= 100:
            x, y, vx, vy = 4000 + 80.0 * (t - 50), 3000 - 60.0 * (t - 50), 80.0, -60.0
        else:
            x, y, vx, vy = 8000 + 50.0 * (t - 100), 0.0, 50.0, 0.0
        rec.add_truth(TruthSample(t, "u1", "uav", x, y, 500, vx, vy, 0, 0, 100))
        rec.add_truth(TruthSample(t, "u2", "uav", 0.0, 50_000.0 + 20.0 * t, 500, 0, 20, 0, 0, 20))
    rec.add_event(
        Event(
            40.0,
            "u1",
            "conflict_detected",
            {"intruder": "A00002", "t_cpa_s": 90.0, "miss_m": 1500.0},
        )
    )
    rec.add_event(
        Event(
            50.0,
            "u1",
            "resolution",
            {"strategy": "heading", "dv_mps": 0.0, "dheading_deg": -73.74, "intruders": ["A00002"]},
        )
    )
    rec.add_event(Event(100.0, "u1", "arrived", {}))
    rec.add_event(Event(110.0, "u1", "arrived", {}))  # a repeat must not move the time
    return rec


DOGLEG_SCENARIO = {
    "name": "dogleg",
    "separation": {"horizontal_m": 1000.0, "vertical_m": 100.0},
    "uavs": [
        {"id": "u1", "start_m": [0, 0], "goal_m": [8000, 0]},
        {"id": "u2", "start_m": [0, 50_000], "goal_m": [0, 54_800]},
    ],
}


def test_paths_events_and_arrival() -> None:
    s = score(dogleg_record(), DOGLEG_SCENARIO)
    u1 = s["aircraft"]["u1"]
    assert u1["arrived"] and u1["arrival_time_s"] == 100.0
    assert u1["path_length_m"] == pytest.approx(10_000.0, abs=1e-3)
    assert u1["nominal_path_length_m"] == pytest.approx(8_000.0, abs=1e-3)
    assert u1["extra_path_m"] == pytest.approx(2_000.0, abs=1e-3)
    assert u1["conflicts"] == [
        {
            "intruder": "A00002",
            "intruder_id": "u2",
            "detected_at_s": 40.0,
            "t_cpa_s": 90.0,
            "miss_m": 1500.0,
        }
    ]
    (res,) = u1["resolutions"]
    assert (res["t_s"], res["strategy"], res["dv_mps"], res["dheading_deg"]) == (
        50.0,
        "heading",
        0.0,
        -73.74,
    )
    u2 = s["aircraft"]["u2"]
    assert not u2["arrived"] and u2["arrival_time_s"] is None
    assert u2["path_length_m"] == pytest.approx(2_400.0, abs=1e-3)
    assert u2["remaining_to_goal_m"] == pytest.approx(2_400.0, abs=1e-3)
    assert u2["extra_path_m"] == pytest.approx(0.0, abs=1e-3)
    assert s["arrived_count"] == 1 and s["uav_count"] == 2
    assert s["conflict_count"] == 1 and s["resolution_count"] == 1


def test_intruder_nominal_is_flown_length() -> None:
    s = score(encounter(12_000.0))
    i1 = s["aircraft"]["i1"]
    assert i1["kind"] == "intruder"
    assert i1["nominal_path_length_m"] == pytest.approx(i1["path_length_m"])
    assert i1["path_length_m"] == pytest.approx(167.0 * 299 * 3.6, abs=1e-3)
    assert i1["extra_path_m"] == 0.0


def test_adsb_last_cumulative_report_wins_and_sums() -> None:
    rec = encounter(12_000.0)
    rec.add_adsb_stats(AdsbStats("u1", 10, 20, 1, 18, {"crc": 1}))
    rec.add_adsb_stats(AdsbStats("u1", 100, 200, 5, 190, {"crc": 3, "cpr": 2}))
    rec.add_adsb_stats(AdsbStats("i1", 50, 0, 0, 0, {}))
    rec.add_fault(Fault(12.5, "i1", "late", "0.3 s"))
    rec.add_fault(Fault(3.0, "u1", "frozen", ""))
    s = score(rec)
    assert s["adsb"] == {
        "sent": 150,
        "delivered": 200,
        "lost": 5,
        "out_of_range": 0,
        "decoded": 190,
        "rejected": 5,
        "rejected_by_reason": {"cpr": 2, "crc": 3},
        "agents": 2,
    }
    assert s["aircraft"]["u1"]["adsb"]["rejected"] == 5
    assert [f["t_s"] for f in s["faults"]] == [3.0, 12.5]
    assert s["faults"][1] == {"t_s": 12.5, "id": "i1", "kind": "late", "detail": "0.3 s"}


def test_summary_is_independent_of_insertion_order() -> None:
    rec = dogleg_record()
    rec.add_track(TrackSample(3.0, "u2", "A00001", 240, 180, 500, 80, 60))
    rec.add_track(TrackSample(3.0, "u1", "A00002", 0, 50_060, 500, 0, 20))
    rec.add_adsb_stats(AdsbStats("u2", 1, 2, 3, 4, {"x": 1}))
    for icao in ("C00001", "C00002", "C00003"):  # simultaneous conflicts with three intruders
        rec.add_event(Event(60.0, "u2", "conflict_detected", {"intruder": icao, "miss_m": 1.0}))
    shuffled = Record(
        icao_of=dict(reversed(rec.icao_of.items())),
        aircraft_kind=dict(reversed(rec.aircraft_kind.items())),
    )
    rnd = random.Random(3)
    for name in ("truth", "tracks", "events", "adsb_stats"):
        items = list(getattr(rec, name))
        rnd.shuffle(items)
        getattr(shuffled, name).extend(items)
    a = json.dumps(score(rec, DOGLEG_SCENARIO), sort_keys=True)
    for _ in range(3):
        b = json.dumps(score(shuffled, DOGLEG_SCENARIO), sort_keys=True)
        assert a == b
        rnd.shuffle(shuffled.events)
        rnd.shuffle(shuffled.tracks)


def test_required_keys_and_rounding() -> None:
    s = score(encounter(12_345.678912))
    for key in (
        "scenario",
        "seed",
        "sim_time_s",
        "wall_time_s",
        "min_separation_m",
        "los_count",
        "aircraft",
        "pairs",
        "tracking",
        "adsb",
        "faults",
    ):
        assert key in s
    for key in (
        "min_separation_m",
        "conflicts",
        "resolutions",
        "arrived",
        "arrival_time_s",
        "path_length_m",
        "nominal_path_length_m",
        "extra_path_m",
    ):
        assert key in s["aircraft"]["u1"]
    for key in ("a", "b", "min_separation_m", "t_min_s", "los"):
        assert key in s["pairs"][0]
    for key in ("position_rmse_m", "velocity_rmse_mps", "max_position_error_m", "samples"):
        assert key in s["tracking"]
    assert s["min_separation_m"] == 12_345.679  # 3 decimals
    assert s["scenario"] == "synthetic" and s["seed"] == 1
    json.dumps(s, allow_nan=False)  # no NaN or numpy values left


def test_empty_and_single_aircraft_runs() -> None:
    s = score(Record())
    assert s["min_separation_m"] is None and s["pairs"] == [] and s["steps"] == 0
    assert s["tracking"]["samples"] == 0 and s["tracking"]["position_rmse_m"] is None
    rec = Record()
    rec.add_truth(TruthSample(0.0, "u1", "uav", 0, 0, 0, 0, 0, 0, 0, 0))
    s = score(rec)
    assert s["min_separation_m"] is None and s["aircraft"]["u1"]["min_separation_m"] is None


def test_aircraft_that_died_leaves_a_gap_not_a_crash() -> None:
    rec = encounter(12_000.0)
    rec.truth = [s for s in rec.truth if not (s.id == "i1" and s.t_s > 300.0)]
    s = score(rec)
    p = pair(s, "i1", "u1")
    # i1 stops before the CPA: the minimum is at its last sample
    assert p["t_min_s"] <= 300.0 + 1e-9
    assert p["min_separation_m"] > 12_000.0


def test_missing_separation_is_a_clear_error() -> None:
    with pytest.raises(ValueError, match=r"separation\.horizontal_m"):
        summarise({"name": "x"}, Record(), seed=0, wall_time_s=0.0, sim_time_s=0.0)


def test_twenty_aircraft_long_run_matches_closed_form_for_every_pair() -> None:
    """20 aircraft x 3,000 steps: all 190 pair minima equal the closed-form CPA."""
    import time

    rng = np.random.default_rng(11)
    n_ac, n_steps, dt = 20, 3_000, 0.2
    ts = np.arange(n_steps) * dt
    rec = Record()
    p0 = rng.uniform(-30_000.0, 30_000.0, (n_ac, 2))
    v = rng.uniform(-200.0, 200.0, (n_ac, 2))
    for i in range(n_ac):
        kind = "uav" if i < 15 else "intruder"
        xs = p0[i, 0] + v[i, 0] * ts
        ys = p0[i, 1] + v[i, 1] * ts
        rec.truth.extend(
            TruthSample(float(t), f"a{i:02d}", kind, float(x), float(y), 100.0, 0, 0, 0, 0, 0)
            for t, x, y in zip(ts, xs, ys, strict=True)
        )
    start = time.perf_counter()
    s = score(rec)
    elapsed = time.perf_counter() - start
    assert len(s["pairs"]) == 190 and s["steps"] == n_steps
    for p in s["pairs"]:
        i, j = int(p["a"][1:]), int(p["b"][1:])
        r0, vr = p0[i] - p0[j], v[i] - v[j]
        t_cpa = float(np.clip(-(r0 @ vr) / (vr @ vr), 0.0, ts[-1]))
        assert p["min_separation_m"] == pytest.approx(np.linalg.norm(r0 + vr * t_cpa), abs=2e-3)
        assert p["t_min_s"] == pytest.approx(t_cpa, abs=2e-3)
    # ~0.2 s on an idle 2-core machine; the bound only catches a pathological regression
    assert elapsed < 30.0
