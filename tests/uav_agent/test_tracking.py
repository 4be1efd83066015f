"""Tests of uav_agent.motion and uav_agent.tracking (seeded, no Zenoh, no clock)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from filterpy.kalman import KalmanFilter, MerweScaledSigmaPoints, UnscentedKalmanFilter

from uav_agent.motion import (
    CT_POSITION_INDEX,
    CT_VELOCITY_INDEX,
    CV_POSITION_INDEX,
    CV_VELOCITY_INDEX,
    ct_jacobian,
    ct_transition,
    cv_process_noise,
    cv_transition,
    cv_transition_matrix,
    selection_matrix,
)
from uav_agent.tracking import (
    FILTER_NAMES,
    Outcome,
    Track,
    TrackingConfig,
    make_tracker,
)

ICAO = 0x4840D6
TURN_RATE_RADPS = math.radians(3.0)  # a standard-rate right turn
NO_GATE = TrackingConfig(gate_probability=1.0)


def ct_state(
    p_m: tuple[float, float, float], v_mps: tuple[float, float, float], omega_radps: float
) -> np.ndarray:
    return np.array([p_m[0], p_m[1], v_mps[0], v_mps[1], omega_radps, p_m[2], v_mps[2]])


def noisy_position(rng: np.random.Generator, x: np.ndarray, cfg: TrackingConfig) -> np.ndarray:
    sigma = np.array([cfg.position_sigma_m, cfg.position_sigma_m, cfg.altitude_sigma_m])
    return x[list(CT_POSITION_INDEX)] + rng.normal(0.0, 1.0, 3) * sigma


def horizontal_rms_m(
    filter_name: str, omega_radps: float, seeds: range, cfg: TrackingConfig, n_steps: int = 60
) -> float:
    """RMS horizontal error of the filtered position, 1 s position fixes, after 10 s."""
    squared = []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        x = ct_state((-100.0, -200.0, 1000.0), (0.0, 50.0, 0.0), omega_radps)
        track = Track(0.0, noisy_position(rng, x, cfg), filter_name=filter_name, config=cfg)
        for k in range(1, n_steps):
            x = ct_transition(x, 1.0)
            track.update_position(float(k), noisy_position(rng, x, cfg))
            if k >= 10:
                d = track.predict_at(float(k)).p_m[:2] - x[[0, 1]]
                squared.append(float(d @ d))
    return math.sqrt(float(np.mean(squared)))


# ------------------------------------------------------------------------ motion


@pytest.mark.parametrize("dt_s", [0.5, 1.0, 7.0])
def test_ct_transition_tends_to_constant_velocity_as_omega_goes_to_zero(dt_s: float) -> None:
    x0 = ct_state((10.0, -20.0, 300.0), (30.0, 40.0, -2.0), 0.0)
    cv = np.array([10.0 + 30.0 * dt_s, -20.0 + 40.0 * dt_s, 30.0, 40.0, 0.0, 300 - 2 * dt_s, -2.0])
    assert np.allclose(ct_transition(x0, dt_s), cv, rtol=0, atol=1e-12)
    tiny = x0.copy()
    tiny[4] = 1e-9
    assert np.allclose(ct_transition(tiny, dt_s), cv, rtol=0, atol=1e-6)


def test_ct_transition_flies_a_right_turn_for_positive_omega() -> None:
    # Northbound at 50 m/s, omega > 0: after a quarter circle the aircraft flies east,
    # displaced by one radius north and one radius east.
    speed, omega = 50.0, 0.1
    radius = speed / omega
    quarter_s = (math.pi / 2) / omega
    x = ct_transition(ct_state((0.0, 0.0, 0.0), (0.0, speed, 0.0), omega), quarter_s)
    assert np.allclose(x[[0, 1]], [radius, radius], atol=1e-9)
    assert np.allclose(x[[2, 3]], [speed, 0.0], atol=1e-12)


def test_ct_transition_is_vectorised_over_sigma_points() -> None:
    rng = np.random.default_rng(1)
    states = rng.normal(0.0, 30.0, (15, 7))
    states[:, 4] = rng.normal(0.0, 0.1, 15)
    stacked = ct_transition(states, 2.0)
    one_by_one = np.array([ct_transition(s, 2.0) for s in states])
    assert np.allclose(stacked, one_by_one, rtol=1e-15, atol=1e-12)


@pytest.mark.parametrize("omega_radps", [0.0, 1e-5, 3e-3, 0.2, -0.5])
@pytest.mark.parametrize("dt_s", [0.5, 3.0])
def test_ct_jacobian_matches_finite_differences(omega_radps: float, dt_s: float) -> None:
    x = ct_state((10.0, -20.0, 100.0), (30.0, 40.0, 2.0), omega_radps)
    eps = 1e-6
    numeric = np.column_stack(
        [
            (ct_transition(x + eps * e, dt_s) - ct_transition(x - eps * e, dt_s)) / (2 * eps)
            for e in np.eye(7)
        ]
    )
    assert np.allclose(ct_jacobian(x, dt_s), numeric, rtol=1e-6, atol=1e-6)


# --------------------------------------------------------- filters cross-checked


def test_ukf_on_the_cv_model_matches_the_linear_kf_over_a_long_random_run() -> None:
    rng = np.random.default_rng(42)
    q = {"accel_psd_m2ps3": 0.8, "vertical_accel_psd_m2ps3": 0.3}
    H_p = selection_matrix(CV_POSITION_INDEX, 6)
    H_v = selection_matrix(CV_VELOCITY_INDEX, 6)
    x0 = np.array([100.0, -50.0, 20.0, 60.0, 900.0, 1.0])
    P0 = np.diag([100.0, 100.0, 1e4, 1e4, 25.0, 100.0])

    points = MerweScaledSigmaPoints(n=6, alpha=1e-3, beta=2.0, kappa=0.0)
    ukf = UnscentedKalmanFilter(
        dim_x=6, dim_z=3, dt=1.0, hx=lambda s: H_p @ s, fx=cv_transition, points=points
    )
    kf = KalmanFilter(dim_x=6, dim_z=3)
    for f in (ukf, kf):
        f.x, f.P = x0.copy(), P0.copy()

    for step in range(500):
        dt_s = float(rng.uniform(0.05, 3.0))
        Q = cv_process_noise(dt_s, **q)
        ukf.Q = Q
        ukf.predict(dt=dt_s)
        kf.predict(F=cv_transition_matrix(dt_s), Q=Q)
        if step % 3 == 2:
            z, R, H = rng.normal([0, 0, 0], 5.0, 3), np.diag([0.25, 0.25, 0.3]), H_v
        else:
            z, R, H = rng.normal([0, 0, 900], 20.0, 3), np.diag([100.0, 100.0, 25.0]), H_p
        ukf.update(z, R=R, hx=lambda s, H=H: H @ s)
        kf.update(z, R=R, H=H)
        assert np.allclose(ukf.x, kf.x), step
        assert np.allclose(ukf.P, kf.P), step


def _reference_ct_process_noise(dt_s: float, cfg: TrackingConfig) -> np.ndarray:
    """The process noise written out from the uav_agent.motion docstring."""
    t = dt_s

    def block(q: float) -> np.ndarray:
        return q * np.array([[t**3 / 3, t**2 / 2], [t**2 / 2, t]])

    Q = np.zeros((7, 7))
    for pos, vel in ((0, 2), (1, 3)):
        Q[np.ix_((pos, vel), (pos, vel))] = block(cfg.accel_psd_m2ps3)
    Q[np.ix_((5, 6), (5, 6))] = block(cfg.vertical_accel_psd_m2ps3)
    Q[4, 4] = cfg.turn_rate_psd_rad2ps3 * t
    return Q


def test_track_ukf_equals_a_hand_driven_filterpy_ukf_on_the_same_inputs() -> None:
    rng = np.random.default_rng(7)
    cfg = NO_GATE
    truth = ct_state((-100.0, -200.0, 1000.0), (10.0, 60.0, 1.0), 0.04)
    p0 = noisy_position(rng, truth, cfg)
    track = Track(0.0, p0, filter_name="ukf", config=cfg)

    H_p = selection_matrix(CT_POSITION_INDEX, 7)
    H_v = selection_matrix(CT_VELOCITY_INDEX, 7)
    points = MerweScaledSigmaPoints(n=7, alpha=1e-3, beta=2.0, kappa=0.0)
    ref = UnscentedKalmanFilter(
        dim_x=7, dim_z=3, dt=1.0, hx=lambda s: H_p @ s, fx=ct_transition, points=points
    )
    # Documented initialisation: position = the fix with covariance R, velocity 0 with
    # sigma 100 m/s horizontally and 10 m/s vertically, turn rate 0 with sigma 0.1 rad/s.
    ref.x = np.array([p0[0], p0[1], 0.0, 0.0, 0.0, p0[2], 0.0])
    ref.P = np.diag([100.0, 100.0, 100.0**2, 100.0**2, 0.1**2, 25.0, 10.0**2])

    t_s, t_ref = 0.0, 0.0
    for _ in range(80):
        dt_s = float(rng.choice([0.0, 0.3, 0.5, 1.1]))
        t_s += dt_s
        truth = ct_transition(truth, dt_s)
        if rng.random() < 0.5:
            z = noisy_position(rng, truth, cfg)
            R = np.diag([100.0, 100.0, 25.0])
            assert track.update_position(t_s, z)
            hx = lambda s: H_p @ s  # noqa: E731
        else:
            z = truth[list(CT_VELOCITY_INDEX)] + rng.normal(0.0, 0.5, 3)
            R = np.diag([0.25, 0.25, 0.25])
            assert track.update_velocity(t_s, z)
            hx = lambda s: H_v @ s  # noqa: E731
        ref.Q = _reference_ct_process_noise(t_s - t_ref, cfg)
        ref.predict(dt=t_s - t_ref)
        ref.update(z, R=R, hx=hx)
        t_ref = t_s
        assert np.allclose(track.x, ref.x, rtol=1e-10, atol=1e-9)
        assert np.allclose(track.P, ref.P, rtol=1e-10, atol=1e-9)
    assert track.t_s == t_s


# ----------------------------------------------------------------- track quality


def test_straight_flight_with_1s_fixes_settles_to_a_few_metres_rms() -> None:
    cfg = TrackingConfig(position_sigma_m=5.0)
    for name in FILTER_NAMES:
        assert horizontal_rms_m(name, 0.0, range(5), cfg, n_steps=90) < 5.0, name


def test_ct_ukf_tracks_the_paper_turn_better_than_the_cv_kf() -> None:
    cfg = TrackingConfig(position_sigma_m=10.0, gate_probability=1.0)
    ukf = horizontal_rms_m("ukf", TURN_RATE_RADPS, range(10), cfg)
    kf = horizontal_rms_m("kf", TURN_RATE_RADPS, range(10), cfg)
    assert ukf < 0.7 * kf, (ukf, kf)


def _track_of_a_steady_turn(filter_name: str, cfg: TrackingConfig) -> tuple[Track, np.ndarray]:
    """40 s of noise-free position and velocity fixes of a 3 deg/s turn at 60 m/s."""
    truth = ct_state((0.0, 0.0, 500.0), (0.0, 60.0, 0.0), TURN_RATE_RADPS)
    track = Track(0.0, truth[list(CT_POSITION_INDEX)], filter_name=filter_name, config=cfg)
    for k in range(1, 41):
        truth = ct_transition(truth, 1.0)
        assert track.update_position(float(k), truth[list(CT_POSITION_INDEX)])
        assert track.update_velocity(float(k), truth[list(CT_VELOCITY_INDEX)])
    return track, truth


@pytest.mark.parametrize("filter_name", ["ukf", "ekf"])
def test_predict_at_extrapolates_a_constant_turn_and_does_not_mutate(filter_name: str) -> None:
    # A quiet turn-rate model: the filter is sure the turn goes on, so coasting 20 s
    # (60 deg more of the turn) must land on the arc.
    cfg = TrackingConfig(turn_rate_psd_rad2ps3=1e-8, accel_psd_m2ps3=1e-4)
    track, truth = _track_of_a_steady_turn(filter_name, cfg)
    x_before, P_before = track.x, track.P

    estimate = track.predict_at(60.0)
    ahead = ct_transition(truth, 20.0)
    assert track.x.tolist() == x_before.tolist()
    assert track.P.tolist() == P_before.tolist()
    assert track.t_s == 40.0
    assert estimate.t_s == 60.0
    assert np.linalg.norm(estimate.p_m - ahead[list(CT_POSITION_INDEX)]) < 1.0
    assert np.linalg.norm(estimate.v_mps - ahead[list(CT_VELOCITY_INDEX)]) < 0.1
    assert estimate.gs_mps == pytest.approx(60.0, abs=0.1)
    assert estimate.track_rad == pytest.approx(math.pi, abs=math.radians(0.1))  # 60 * 3 deg
    assert estimate.turn_rate_radps == pytest.approx(TURN_RATE_RADPS, rel=1e-3)
    # A straight-line extrapolation of the same turn misses by hundreds of metres.
    straight = truth[list(CT_POSITION_INDEX)] + 20.0 * truth[list(CT_VELOCITY_INDEX)]
    assert np.linalg.norm(straight - ahead[list(CT_POSITION_INDEX)]) > 500.0
    # The covariance grows while coasting, and the estimate is read-only.
    assert np.trace(estimate.P[:3, :3]) > np.trace(track.predict_at(40.0).P[:3, :3])
    with pytest.raises(ValueError):
        estimate.p_m[0] = 0.0


def test_ukf_coasting_mean_falls_inside_the_turn_when_the_turn_rate_is_uncertain() -> None:
    # With the default turn-rate noise the UKF returns the unscented mean of all the
    # turns the aircraft might fly: it lies inside the arc and is slower than any of
    # them, whereas the EKF propagates the mean state along the arc.
    radius_m = 60.0 / TURN_RATE_RADPS
    centre = np.array([radius_m, 0.0])  # right turn from northbound at the origin
    coast = {}
    for name in ("ukf", "ekf"):
        track, truth = _track_of_a_steady_turn(name, TrackingConfig())
        coast[name] = (track.predict_at(60.0), ct_transition(truth, 20.0))
    ukf, ahead = coast["ukf"]
    ekf, _ = coast["ekf"]
    assert np.linalg.norm(ekf.p_m - ahead[list(CT_POSITION_INDEX)]) < 0.5
    assert ekf.gs_mps == pytest.approx(60.0, abs=0.1)
    assert np.linalg.norm(ukf.p_m[:2] - centre) < radius_m - 2.0
    assert ukf.gs_mps < 60.0 - 1.0
    assert np.linalg.norm(ukf.p_m - ahead[list(CT_POSITION_INDEX)]) < 30.0


# ------------------------------------------------------------------------- gating


def _settled_track(rng: np.random.Generator, cfg: TrackingConfig) -> tuple[Track, np.ndarray]:
    truth = ct_state((0.0, 0.0, 1000.0), (40.0, 40.0, 0.0), 0.0)
    track = Track(0.0, noisy_position(rng, truth, cfg), config=cfg)
    for k in range(1, 21):
        truth = ct_transition(truth, 1.0)
        track.update_position(float(k), noisy_position(rng, truth, cfg))
    return track, truth


def test_gating_rejects_a_5km_outlier_and_accepts_normal_fixes() -> None:
    rng = np.random.default_rng(3)
    cfg = TrackingConfig()
    track, truth = _settled_track(rng, cfg)
    x_before = track.x

    outlier = truth[list(CT_POSITION_INDEX)] + np.array([5000.0, 0.0, 0.0])
    assert track.update_position(21.0, outlier) is False
    assert track.last_outcome is Outcome.REJECTED_GATE
    assert track.counts["position_rejected_gate"] == 1
    assert track.x.tolist() == x_before.tolist()  # a rejected fix changes nothing
    assert track.t_s == 20.0

    accepted = 0
    for k in range(21, 41):
        truth = ct_transition(truth, 1.0)
        accepted += track.update_position(float(k), noisy_position(rng, truth, cfg))
    assert accepted >= 19  # 99.9 % gate: normal fixes pass
    assert track.counts["position_accepted"] >= 20 + 19 - 1


def test_consecutive_rejections_reinitialise_instead_of_locking_out() -> None:
    rng = np.random.default_rng(4)
    cfg = TrackingConfig(max_consecutive_rejections=3)
    track, truth = _settled_track(rng, cfg)
    jump = np.array([3000.0, -2000.0, 0.0])  # e.g. a wrong CPR zone or a new aircraft
    results = []
    for k in range(21, 24):
        truth = ct_transition(truth, 1.0)
        results.append(track.update_position(float(k), truth[list(CT_POSITION_INDEX)] + jump))
    assert results == [False, False, True]
    assert track.last_outcome is Outcome.REINITIALISED
    estimate = track.predict_at(23.0)
    assert np.allclose(estimate.p_m, truth[list(CT_POSITION_INDEX)] + jump, atol=1e-6)
    truth = ct_transition(truth, 1.0)
    assert track.update_position(24.0, truth[list(CT_POSITION_INDEX)] + jump)


def test_velocity_gating_rejects_outliers_and_recovers_from_a_real_change() -> None:
    rng = np.random.default_rng(5)
    cfg = TrackingConfig()
    track, truth = _settled_track(rng, cfg)
    v = truth[list(CT_VELOCITY_INDEX)]
    assert track.update_velocity(20.0, v)
    assert track.update_velocity(20.5, v + np.array([80.0, 0.0, 0.0])) is False
    assert track.last_outcome is Outcome.REJECTED_GATE
    new_v = np.array([-40.0, 40.0, 0.0])
    assert track.update_velocity(21.0, new_v) is False
    assert track.update_velocity(21.5, new_v) is True  # third in a row -> re-initialise
    assert track.last_outcome is Outcome.REINITIALISED
    assert np.allclose(track.predict_at(21.5).v_mps, new_v)


def test_out_of_order_measurements_are_rejected_with_a_reason() -> None:
    track = Track(10.0, [0.0, 0.0, 100.0])
    assert track.update_position(11.0, [50.0, 0.0, 100.0])
    assert track.update_position(10.5, [25.0, 0.0, 100.0]) is False
    assert track.last_outcome is Outcome.REJECTED_OUT_OF_ORDER
    assert track.update_velocity(10.9, [50.0, 0.0, 0.0]) is False
    assert track.counts["velocity_rejected_out_of_order"] == 1
    assert track.update_velocity(11.0, [50.0, 0.0, 0.0])  # same time is in order
    assert track.update_position(11.0, [np.nan, 0.0, 100.0]) is False
    assert track.last_outcome is Outcome.REJECTED_INVALID
    with pytest.raises(ValueError, match="shape"):
        track.update_position(12.0, [1.0, 2.0])


# ------------------------------------------------------------------------ tracker


def test_tracker_drops_a_track_after_the_timeout() -> None:
    tracker = make_tracker("ukf", track_timeout_s=10.0)
    tracker.update_position(ICAO, 0.0, [0.0, 0.0, 100.0])
    tracker.update_position(0x00ABCD, 0.0, [500.0, 0.0, 100.0])
    tracker.update_position(0x00ABCD, 8.0, [500.0, 400.0, 100.0])
    assert tracker.drop_stale(10.0) == []
    assert set(tracker.estimates(10.0)) == {ICAO, 0x00ABCD}
    assert tracker.drop_stale(10.5) == [ICAO]
    assert ICAO not in tracker
    assert tracker.drop_stale(18.5) == [0x00ABCD]
    assert len(tracker) == 0
    assert tracker.counters["tracks_dropped"] == 2


def test_tracker_counts_outcomes_and_uses_an_early_velocity() -> None:
    tracker = make_tracker()
    assert tracker.update_velocity(ICAO, 0.5, [0.0, 80.0, 0.0]) is False
    assert tracker.counters["velocity_no_track"] == 1
    assert tracker.update_position(ICAO, 1.0, [0.0, 0.0, 300.0])
    at_fix = tracker.estimates(1.0)[ICAO]
    assert np.allclose(at_fix.v_mps, [0.0, 80.0, 0.0])
    assert at_fix.track_rad == pytest.approx(0.0, abs=1e-9)
    # The velocity covariance is R_v inflated by the white acceleration over 0.5 s.
    assert at_fix.P[3, 3] == pytest.approx(0.5**2 + 0.5 * 1.0)
    assert tracker.estimates(2.0)[ICAO].p_m[1] == pytest.approx(80.0, abs=1.0)
    assert tracker.update_position(ICAO, 2.0, [5000.0, 0.0, 300.0]) is False
    assert tracker.tracks[ICAO].t_s == 1.0  # a rejected fix does not advance the track
    assert tracker.update_position(ICAO, 0.9, [0.0, -8.0, 300.0]) is False
    counters = tracker.counters
    assert counters["position_created"] == 1
    assert counters["position_rejected_gate"] == 1
    assert counters["position_rejected_out_of_order"] == 1
    assert counters["position_accepted"] == 0


def test_tracker_applies_a_velocity_newer_than_the_first_fix_as_an_update() -> None:
    tracker = make_tracker("ekf")
    tracker.update_velocity(ICAO, 3.0, [60.0, 0.0, 0.0])
    assert tracker.update_position(ICAO, 2.0, [0.0, 0.0, 300.0])
    track = tracker.tracks[ICAO]
    assert track.t_s == 3.0
    assert tracker.counters["velocity_accepted"] == 1
    assert tracker.estimates(3.0)[ICAO].track_rad == pytest.approx(math.pi / 2, abs=1e-6)


@pytest.mark.parametrize("name", FILTER_NAMES)
def test_filters_are_selectable_by_name(name: str) -> None:
    tracker = make_tracker(name)
    assert tracker.filter_name == name
    tracker.update_position(ICAO, 0.0, [0.0, 0.0, 100.0])
    tracker.update_velocity(ICAO, 0.0, [20.0, 0.0, 0.0])
    track = tracker.tracks[ICAO]
    assert track.filter_name == name
    assert track.x.shape == ((6,) if name == "kf" else (7,))
    estimate = tracker.estimates(1.0)[ICAO]
    assert estimate.P.shape == (6, 6)
    assert estimate.p_m[0] == pytest.approx(20.0, abs=0.1)


def test_unknown_filter_name_raises_value_error_naming_the_allowed_names() -> None:
    with pytest.raises(ValueError, match=r"'ukf', 'ekf', 'kf'"):
        make_tracker("pf")
    with pytest.raises(ValueError, match="allowed"):
        Track(0.0, [0.0, 0.0, 0.0], filter_name="UKF")


def test_bad_parameters_are_refused_with_the_valid_range() -> None:
    with pytest.raises(ValueError, match="track_timeout_s"):
        make_tracker(track_timeout_s=0.0)
    with pytest.raises(ValueError, match="0 < p <= 1"):
        TrackingConfig(gate_probability=1.5)
    with pytest.raises(ValueError, match="position_sigma_m"):
        TrackingConfig(position_sigma_m=-1.0)
    with pytest.raises(ValueError, match="0xFFFFFF"):
        make_tracker().update_position(0x1000000, 0.0, [0.0, 0.0, 0.0])


def test_gate_threshold_is_the_chi_square_quantile_for_three_dof() -> None:
    assert TrackingConfig().gate_threshold == pytest.approx(16.266, abs=1e-3)
    assert math.isinf(NO_GATE.gate_threshold)
