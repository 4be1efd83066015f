"""uav_agent.tracking.batched against filterpy (the reference), on the same seeded inputs.

Criterion: ``np.allclose`` on x and P after every step, plus a scale-relative bound of
1e-9 (on this machine the two paths agree to the last bit; the bound leaves room for
BLAS builds that sum in another order).
"""

from __future__ import annotations

import math
import subprocess
import sys
from typing import Any

import numpy as np
import pytest
from filterpy.kalman import MerweScaledSigmaPoints, UnscentedKalmanFilter

from uav_agent.motion import CT_POSITION_INDEX, CT_VELOCITY_INDEX, ct_transition
from uav_agent.tracking import (
    BATCHED_FILTER_NAME,
    Kind,
    Outcome,
    Tracker,
    TrackingConfig,
    make_tracker,
)
from uav_agent.tracking.batched import (
    WC,
    WM,
    BatchedUkf,
    chi2_3dof_quantile,
    ct_process_noise_per_track,
    ct_transition_per_track,
    sigma_points,
)
from uav_agent.tracking.per_track import (
    TrackBank,
    ct_position_hx,
    ct_process_noise_of,
    ct_velocity_hx,
)

POS, VEL = list(CT_POSITION_INDEX), list(CT_VELOCITY_INDEX)


def assert_same(a: np.ndarray, b: np.ndarray, what: str) -> None:
    assert np.allclose(a, b), f"{what}: max |diff| {np.max(np.abs(a - b))}"
    scale = max(float(np.max(np.abs(a))), 1e-300)
    assert float(np.max(np.abs(a - b))) <= 1e-9 * scale, what


def random_covariances(rng: np.random.Generator, m: int) -> np.ndarray:
    scale = np.sqrt([100.0, 100.0, 10.0, 10.0, 1e-4, 30.0, 1.0])
    A = rng.normal(size=(m, 7, 7)) * scale[:, np.newaxis]
    return A @ np.swapaxes(A, 1, 2) + np.diag([100.0, 100.0, 10.0, 10.0, 1e-4, 25.0, 1.0])


# ------------------------------------------------------------------ the maths


def test_weights_sigma_points_transition_and_noise_are_filterpy_and_motion() -> None:
    rng = np.random.default_rng(7)
    points = MerweScaledSigmaPoints(n=7, alpha=1e-3, beta=2.0, kappa=0.0)
    np.testing.assert_array_equal(WM, points.Wm)
    np.testing.assert_array_equal(WC, points.Wc)
    m = 40
    P = random_covariances(rng, m)
    P[:, 0, 3] += 1e-9  # not exactly symmetric: both read the upper triangle
    x = rng.normal(size=(m, 7)) * [1e3, 1e3, 50.0, 50.0, 0.02, 300.0, 3.0]
    x[0, 4] = 0.0  # straight flight: the sin(a)/a guard
    sigmas = sigma_points(x, P)
    dt = rng.uniform(-1.0, 3.0, m)
    moved = ct_transition_per_track(sigmas, dt)
    stacked = ct_transition_per_track(sigmas, dt, formula="stack")
    cfg = TrackingConfig()
    Q = ct_process_noise_per_track(dt, cfg)
    for i in range(m):
        assert_same(sigmas[i], points.sigma_points(x[i], P[i]), "sigma points")
        reference = np.array([ct_transition(s, float(dt[i])) for s in sigmas[i]])
        assert_same(moved[i], reference, "CT transition")
        assert_same(stacked[i], ct_transition(sigmas[i], float(dt[i])), "CT transition, stack")
        assert_same(Q[i], ct_process_noise_of(cfg, float(dt[i])), "Q")


@pytest.mark.parametrize("p", [1e-6, 0.01, 0.5, 0.9, 0.99, 0.999, 0.9999, 1.0 - 1e-9])
def test_gate_threshold_is_scipys_chi2_quantile(p: float) -> None:
    from scipy.stats import chi2

    assert chi2_3dof_quantile(p) == pytest.approx(float(chi2.ppf(p, df=3)), rel=1e-14)


def test_default_gate_threshold_is_the_reference_threshold_exactly() -> None:
    cfg = TrackingConfig()
    assert BatchedUkf(cfg).gate_threshold == cfg.gate_threshold
    assert BatchedUkf(TrackingConfig(gate_probability=1.0)).gate_threshold == math.inf


def _filterpy_ukf(x: np.ndarray, P: np.ndarray) -> UnscentedKalmanFilter:
    points = MerweScaledSigmaPoints(n=7, alpha=1e-3, beta=2.0, kappa=0.0)
    ukf = UnscentedKalmanFilter(
        dim_x=7, dim_z=3, dt=1.0, hx=ct_position_hx, fx=ct_transition, points=points
    )
    ukf.x, ukf.P = x.copy(), P.copy()
    return ukf


def test_predict_and_update_equal_filterpy_ukf_over_200_steps_of_60_tracks() -> None:
    rng = np.random.default_rng(2023)
    cfg = TrackingConfig()
    bank = BatchedUkf(cfg, capacity=4)  # grows while tracks come
    reference: dict[int, UnscentedKalmanFilter] = {}
    truth: dict[int, np.ndarray] = {}

    def start(t_s: float) -> None:
        x = np.array(
            [*rng.uniform(-2e4, 2e4, 2), *rng.normal(0.0, 80.0, 2), rng.normal(0, 0.03), 1e3, 0.0]
        )
        P = np.diag([100.0, 100.0, 1e4, 1e4, 0.01, 25.0, 100.0])
        slot = bank.add(x, P, t_s)
        reference[slot] = _filterpy_ukf(x, P)
        truth[slot] = x.copy()

    for _ in range(60):
        start(0.0)
    t_s = 0.0
    n_updates = 0
    for step in range(200):
        t_s += 0.5
        live = sorted(reference)
        chosen = [s for s in live if rng.random() < 0.25]
        for kind in (Kind.POSITION, Kind.VELOCITY):
            slots = [s for s in chosen if (rng.random() < 0.5) == (kind is Kind.POSITION)]
            if not slots:
                continue
            times = t_s + rng.uniform(-0.2, 0.2, len(slots))  # a dt per track
            sel, hx = (POS, ct_position_hx) if kind is Kind.POSITION else (VEL, ct_velocity_hx)
            sigma = np.array([10.0, 10.0, 5.0]) if kind is Kind.POSITION else np.full(3, 0.5)
            z = np.array(
                [
                    ct_transition(truth[s], float(t) - float(bank.t_s[s]))[sel]
                    + rng.normal(0, 1, 3) * sigma
                    for s, t in zip(slots, times, strict=True)
                ]
            )
            R = np.array([np.diag(sigma**2 * rng.uniform(0.5, 2.0, 3)) for _ in slots])
            for s, t in zip(slots, times, strict=True):
                truth[s] = ct_transition(truth[s], float(t) - float(bank.t_s[s]))
            dts = times - bank.t_s[slots]
            bank.predict_to(slots, times)
            bank.update(slots, z, R, kind)
            for j, s in enumerate(slots):
                ukf = reference[s]
                ukf.Q = ct_process_noise_of(cfg, float(dts[j]))
                ukf.predict(dt=float(dts[j]))
                ukf.update(z[j], R=R[j], hx=hx)
                n_updates += 1
        for s in reference if step % 25 == 0 else chosen:
            assert_same(bank.x[s], reference[s].x, f"x of slot {s} at step {step}")
            assert_same(bank.P[s], reference[s].P, f"P of slot {s} at step {step}")
        if step % 25 == 24:  # some tracks end, others begin (slots are reused)
            gone = [s for s in live if rng.random() < 0.15]
            bank.remove(gone)
            for s in gone:
                del reference[s], truth[s]
            for _ in range(len(gone) + 1):
                start(t_s)
    assert n_updates > 2500
    assert len(bank) == len(reference) > 60


# ----------------------------------------------------------------- the tracker


def random_encounter(seed: int, n_aircraft: int, n_ticks: int) -> list[list[tuple[Any, ...]]]:
    """Per tick, the ADS-B measurements (method, icao, t_s, value, R) in arrival order.

    Aircraft fly CT arcs; each comes and goes (tracks are created, time out and come
    back), sends positions and velocities at random times (a dt per track), with
    outliers (gate rejections, and runs of them: re-initialisation), stale and
    non-finite values, explicit R now and then, and velocity before position.
    """
    rng = np.random.default_rng(seed)
    icaos = [int(i) for i in rng.choice(0xFFFFFF, n_aircraft, replace=False)]
    truth = {}
    for icao in icaos:
        heading, speed = rng.uniform(0, 2 * math.pi), rng.uniform(20.0, 200.0)
        truth[icao] = np.array(
            [
                *rng.uniform(-2e4, 2e4, 2),
                speed * math.sin(heading),
                speed * math.cos(heading),
                rng.choice([0.0, 1.0]) * rng.normal(0.0, 0.03),
                rng.uniform(100.0, 3000.0),
                rng.normal(0.0, 3.0),
            ]
        )
    life = {
        i: (int(rng.integers(0, n_ticks // 3)), int(rng.integers(n_ticks // 2, n_ticks + 40)))
        for i in icaos
    }
    gap = {i: (int(rng.integers(0, n_ticks)), int(rng.integers(0, 30))) for i in icaos}
    jump_run = {i: int(rng.integers(0, n_ticks)) for i in icaos}
    tick_s = 0.5
    ticks = []
    for k in range(n_ticks):
        t0 = k * tick_s
        events = []
        for icao in icaos:
            truth[icao] = ct_transition(truth[icao], tick_s)
            (a, b), (g0, gl) = life[icao], gap[icao]
            if not (a <= k < b) or g0 <= k < g0 + gl:
                continue
            for kind in ("position", "velocity"):
                if rng.random() > 0.6:
                    continue
                t = t0 + rng.uniform(0.0, tick_s)
                x = ct_transition(truth[icao], t - t0)
                if kind == "position":
                    z = x[POS] + rng.normal(0.0, 1.0, 3) * [10.0, 10.0, 5.0]
                    if rng.random() < 0.03 or jump_run[icao] <= k < jump_run[icao] + 4:
                        z = z + rng.normal(0.0, 3000.0, 3)
                else:
                    z = x[VEL] + rng.normal(0.0, 0.5, 3)
                    if rng.random() < 0.03 or jump_run[icao] <= k < jump_run[icao] + 4:
                        z = z + rng.normal(0.0, 60.0, 3)
                if rng.random() < 0.02:
                    t -= 2.0
                if rng.random() < 0.005:
                    z[1] = math.nan
                R = None
                if rng.random() < 0.2:
                    R = np.diag(rng.uniform(0.5, 3.0, 3)) * (100.0 if kind == "position" else 0.25)
                events.append((t + rng.uniform(0.0, 0.2), f"update_{kind}", icao, t, z, R))
        events.sort(key=lambda e: e[0])  # arrival order: not quite time order
        ticks.append([e[1:] for e in events])
    return ticks


def assert_same_trackers(ref: Tracker, bat: Tracker, t_s: float, full: bool) -> None:
    assert ref.counters == bat.counters
    assert list(ref.tracks) == list(bat.tracks)
    assert len(ref) == len(bat)
    for icao, track in ref.tracks.items():
        view = bat.tracks[icao]
        assert (track.t_s, track.last_data_t_s) == (view.t_s, view.last_data_t_s)
        assert track.last_outcome == view.last_outcome
        assert_same(view.x, track.x, f"x of {icao:06X}")
        assert_same(view.P, track.P, f"P of {icao:06X}")
    straight_ref, straight_bat = ref.straight_states(t_s), bat.straight_states(t_s)
    assert list(straight_ref) == list(straight_bat)
    for icao, (p, v) in straight_ref.items():
        assert_same(np.array([p, v]), np.array(straight_bat[icao]), "straight state")
    if full:
        est_ref, est_bat = ref.estimates(t_s + 1.5), bat.estimates(t_s + 1.5)
        assert list(est_ref) == list(est_bat)
        for icao, e in est_ref.items():
            f = est_bat[icao]
            assert_same(np.concatenate([e.p_m, e.v_mps]), np.concatenate([f.p_m, f.v_mps]), "est")
            assert_same(e.P, f.P, "estimate P")
            assert (e.track_rad, e.gs_mps, e.turn_rate_radps) == pytest.approx(
                (f.track_rad, f.gs_mps, f.turn_rate_radps), rel=1e-9, abs=1e-12
            )


_NOT_QUEUED = {Outcome.CREATED, Outcome.REJECTED_INVALID, Outcome.NO_TRACK}


def test_buffered_tracker_equals_filterpy_tracker_over_a_long_encounter_of_50_aircraft() -> None:
    ref = make_tracker("ukf")
    bat = make_tracker(BATCHED_FILTER_NAME)
    assert isinstance(bat.bank, BatchedUkf) and bat.buffered
    n_measurements = 0
    for k, events in enumerate(random_encounter(seed=5, n_aircraft=50, n_ticks=200)):
        expected: list[Outcome] = []  # what each measurement did to its track, in order
        for method, icao, t, z, R in events:
            before = ref.counters
            used = getattr(ref, method)(icao, t, z, R)
            after = ref.counters
            outcomes = [Outcome(key.split("_", 1)[1]) for key in after if after[key] != before[key]]
            queued = [o for o in outcomes if o not in _NOT_QUEUED]
            assert getattr(bat, method)(icao, t, z, R) == (used or bool(queued))
            assert (icao in ref) == (icao in bat)  # without a flush
            expected += queued
        n_measurements += len(events)
        assert bat.pending == len(expected)
        assert bat.flush() == expected  # gate decisions, re-initialisations: the same
        t_s = (k + 1) * 0.5
        assert ref.drop_stale(t_s) == bat.drop_stale(t_s)
        assert_same_trackers(ref, bat, t_s, full=k % 10 == 0)
    counters = ref.counters
    assert n_measurements > 7000
    for key in (
        "position_rejected_gate",
        "velocity_rejected_gate",
        "position_reinitialised",
        "velocity_reinitialised",
        "position_rejected_out_of_order",
        "velocity_rejected_out_of_order",
        "position_rejected_invalid",
        "velocity_no_track",
        "tracks_dropped",
    ):
        assert counters[key] > 0, key  # the run exercised every rule


def test_unbuffered_tracker_returns_what_the_filterpy_tracker_returns() -> None:
    ref = make_tracker("ukf", track_timeout_s=5.0, owner="uav1")
    bat = make_tracker(BATCHED_FILTER_NAME, track_timeout_s=5.0, owner="uav1", buffered=False)
    for k, events in enumerate(random_encounter(seed=11, n_aircraft=15, n_ticks=120)):
        for method, icao, t, z, R in events:
            assert getattr(ref, method)(icao, t, z, R) == getattr(bat, method)(icao, t, z, R)
            assert bat.pending == 0
        t_s = (k + 1) * 0.5
        assert ref.drop_stale(t_s) == bat.drop_stale(t_s)
    assert_same_trackers(ref, bat, 60.0, full=True)


def test_gate_rejections_then_reinitialisation_happen_at_the_same_fixes() -> None:
    cfg = TrackingConfig(max_consecutive_rejections=3)
    ref, bat = make_tracker("ukf", config=cfg), make_tracker(BATCHED_FILTER_NAME, config=cfg)
    icao = 0x4840D6
    script: list[tuple[str, float, list[float]]] = [("update_position", 0.0, [0, 0, 1000])]
    for k in range(1, 7):  # north at 60 m/s
        script.append(("update_velocity", 0.5 * k, [0, 60, 0]))
        script.append(("update_position", 0.5 * k + 0.1, [0, 60 * (0.5 * k + 0.1), 1000]))
    script += [("update_velocity", 3.5 + 0.5 * k, [-60, 0, 0]) for k in range(4)]  # west now
    script += [("update_position", 5.5 + 0.5 * k, [5000, 200, 1000]) for k in range(3)]  # a jump
    script.append(("update_position", 7.0, [4970, 200, 1000]))
    outcomes: dict[str, list[Outcome]] = {"ref": [], "bat": []}
    for method, t, value in script:
        getattr(ref, method)(icao, t, value)
        getattr(bat, method)(icao, t, value)
        bat.flush()
        outcomes["ref"].append(ref.tracks[icao].last_outcome)
        outcomes["bat"].append(bat.tracks[icao].last_outcome)
        assert_same_trackers(ref, bat, t, full=True)
    assert outcomes["bat"] == outcomes["ref"]
    gate, reinit, accepted = Outcome.REJECTED_GATE, Outcome.REINITIALISED, Outcome.ACCEPTED
    assert outcomes["ref"][-8:] == [gate, gate, reinit, accepted, gate, gate, reinit, accepted]
    assert bat.tracks[icao].x[0] == pytest.approx(4970.0, abs=20.0)


def test_a_tick_is_queued_and_applied_at_the_first_read() -> None:
    bat = make_tracker(BATCHED_FILTER_NAME)
    assert bat.update_position(1, 0.0, [0.0, 0.0, 100.0]) is True  # starts the track now
    assert bat.update_velocity(2, 0.0, [1.0, 0.0, 0.0]) is False  # no track: kept as hint
    assert bat.update_position(1, 1.0, [50.0, 0.0, 100.0]) is True
    assert bat.update_velocity(1, 1.0, [50.0, 0.0, 0.0]) is True
    assert bat.update_position(1, 0.5, [1.0, 0.0, 100.0]) is True  # stale: refused at flush
    assert bat.update_position(1, 2.0, [math.nan, 0.0, 100.0]) is False  # at once
    assert 1 in bat and 2 not in bat and len(bat) == 1
    assert bat.pending == 3
    counters = bat.counters  # a read: flushes
    assert bat.pending == 0
    assert counters["position_accepted"] == 1 and counters["velocity_accepted"] == 1
    assert counters["position_rejected_out_of_order"] == 1
    assert counters["position_rejected_invalid"] == 1
    assert counters["velocity_no_track"] == 1
    assert bat.tracks[1].t_s == 1.0
    with pytest.raises(ValueError, match="shape"):
        bat.update_position(1, 3.0, [1.0, 2.0])
    assert bat.drop_stale(11.5) == [1]
    assert 1 not in bat and list(bat.tracks) == []
    with pytest.raises(KeyError):
        bat.tracks[1]


def test_the_batched_tracker_is_selected_by_name_and_filterpy_stays_the_default() -> None:
    assert isinstance(make_tracker().bank, TrackBank) and make_tracker().filter_name == "ukf"
    bat = make_tracker("ukf-batched", 5.0, owner="uav7")
    assert isinstance(bat.bank, BatchedUkf) and isinstance(bat, Tracker)
    assert (bat.filter_name, bat.track_timeout_s, bat.owner) == ("ukf-batched", 5.0, "uav7")
    assert isinstance(make_tracker(filter_name="ukf-batched", buffered=False).bank, BatchedUkf)
    with pytest.raises(ValueError, match="'ukf', 'ekf', 'kf', 'ukf-batched'"):
        make_tracker("pf")
    with pytest.raises(ValueError, match=r"allowed: 'ukf', 'ekf', 'kf'$"):
        TrackBank("ukf-batched")  # the per-track bank refuses the batched name
    with pytest.raises(ValueError, match="track_timeout_s"):
        make_tracker("ukf-batched", 0.0)


def test_importing_and_running_the_batched_tracker_loads_neither_filterpy_nor_scipy() -> None:
    code = (
        "import sys\n"
        "import uav_agent.tracking.batched\n"
        "from uav_agent.tracking import make_tracker\n"
        "t = make_tracker('ukf-batched')\n"
        "t.update_position(1, 0.0, [0.0, 0.0, 100.0])\n"
        "t.update_position(1, 1.0, [9.0, 0.0, 100.0])\n"
        "t.update_velocity(1, 1.0, [9.0, 0.0, 0.0])\n"
        "t.estimates(2.0)\n"
        "assert t.counters['position_accepted'] == 1\n"
        "heavy = ('filterpy', 'scipy', 'matplotlib')\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in heavy))\n"
        "make_tracker('ukf').update_position(1, 0.0, [0.0, 0.0, 100.0])\n"
        "print('filterpy.kalman' in sys.modules)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    ).stdout.split("\n")
    assert out[0] == "[]"
    assert out[1] == "True"  # the filterpy path still imports it, lazily


def _agent(filter_name: str, uav_id: str, icao: int, start_x_m: float, heading_deg: float) -> Any:
    from broadcaster.channel import ChannelModel
    from broadcaster.geo import GeoOrigin
    from uav_agent.core import AgentConfig, AgentCore
    from uav_agent.guidance import GuidanceConfig
    from uav_agent.kinematics import Limits

    return AgentCore(
        AgentConfig(
            id=uav_id,
            icao=icao,
            callsign=uav_id.upper(),
            start_m=(start_x_m, 0.0),
            alt_m=120.0,
            heading_rad=math.radians(heading_deg),
            speed_mps=40.0,
            goal_m=(-start_x_m, 0.0),
            origin=GeoOrigin(52.0, 4.0, 0.0),
            step_s=0.1,
            guidance=GuidanceConfig(
                radius_m=1000.0, vertical_m=100.0, lookahead_s=120.0, dv_max_mps=8.0
            ),
            limits=Limits(speed_min_mps=32.0, speed_max_mps=48.0),
            channel=ChannelModel(loss=0.2, seed=3),
            seed=1,
            filter_name=filter_name,
        )
    )


def test_an_agent_configured_with_ukf_batched_flies_as_with_ukf() -> None:
    runs = {}
    for name in ("ukf", "ukf-batched"):
        west = _agent(name, "west", 0x111111, -6000.0, 90.0)
        east = _agent(name, "east", 0x222222, 6000.0, 270.0)
        assert isinstance(west.tracker.bank, BatchedUkf) == (name == "ukf-batched")
        log = []
        for k in range(601):  # 60 s: tracks start, the conflict is found and resolved
            outputs = [west.step(k * 0.1), east.step(k * 0.1)]
            for sender, receiver, out in ((west, east, outputs[0]), (east, west, outputs[1])):
                for f in out.frames:
                    receiver.hear(f.frame, sender.config.icao, f.seq, f.t_sent_s, k)
                log.append((out.events, out.tracks, out.truth))
        runs[name] = (log, west.stats(), east.stats())
    kinds = [e.kind for events, _, _ in runs["ukf"][0] for e in events]
    assert {"track_started", "conflict_detected", "resolution"} <= set(kinds)
    assert runs["ukf-batched"] == runs["ukf"]
