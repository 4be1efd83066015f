"""MVP (uav_agent.resolution.mvp) against a scalar transcription of BlueSky's equations.

The reference below is written from BlueSky's statebased.py / mvp.py equations with plain
Python floats and one loop per intruder, sharing no code with the module under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from uav_agent.resolution.mvp import (
    HEAD_ON_GUARD_M,
    MvpInputError,
    MvpMode,
    detect_state_based,
    mvp_pair_velocity_changes,
    mvp_resolve,
    mvp_velocity_change,
    past_cpa_resume,
)

N_CASES = 10_000


# --- the scalar reference -------------------------------------------------------------


def ref_detect(po, vo, pi, vi, R, T, H):
    """BlueSky StateBased for one pair: (dist, tcpa, dcpa, tin, tout, conflict)."""
    dx, dy = pi[0] - po[0], pi[1] - po[1]
    du, dv = vi[0] - vo[0], vi[1] - vo[1]
    dist = math.sqrt(dx * dx + dy * dy)
    dv2 = du * du + dv * dv
    if abs(dv2) < 1e-6:
        dv2 = 1e-6
    vrel = math.sqrt(dv2)
    tcpa = -(du * dx + dv * dy) / dv2
    dcpa2 = abs(dist * dist - tcpa * tcpa * dv2)
    hor = dcpa2 < R * R
    if hor:
        dtin = math.sqrt(max(0.0, R * R - dcpa2)) / vrel
        tin, tout = tcpa - dtin, tcpa + dtin
    else:
        tin, tout = 1e8, -1e8
    if len(po) == 3:
        dalt = pi[2] - po[2]
        dvs = vi[2] - vo[2]
        if dvs != 0.0:
            hi = (dalt + H) / -dvs
            lo = (dalt - H) / -dvs
            tinv, toutv = min(hi, lo), max(hi, lo)
        elif abs(dalt) < H:
            tinv, toutv = -math.inf, math.inf
        else:
            tinv, toutv = math.inf, -math.inf
        tin, tout = max(tinv, tin), min(toutv, tout)
    conflict = hor and tin <= tout and tout > 0.0 and tin < T
    return dist, tcpa, math.sqrt(dcpa2), tin, tout, conflict


def ref_mvp_pair(po, vo, pi, vi, dist, tcpa, tlos, rpz, hpz, T):
    """BlueSky MVP.MVP for one conflict pair: the relative-velocity change (list)."""
    drel = [pi[k] - po[k] for k in range(len(po))]
    vrel = [vi[k] - vo[k] for k in range(len(po))]
    dcpa = [drel[k] + vrel[k] * tcpa for k in range(len(po))]
    dabsH = math.sqrt(dcpa[0] * dcpa[0] + dcpa[1] * dcpa[1])
    iH = rpz - dabsH
    if dabsH <= 10.0:
        dabsH = 10.0
        dcpa[0] = drel[1] / dist * dabsH
        dcpa[1] = -drel[0] / dist * dabsH
    if rpz < dist and dabsH < dist:
        erratum = math.cos(math.asin(rpz / dist) - math.asin(dabsH / dist))
        dv1 = ((rpz / erratum - dabsH) * dcpa[0]) / (abs(tcpa) * dabsH)
        dv2 = ((rpz / erratum - dabsH) * dcpa[1]) / (abs(tcpa) * dabsH)
    else:
        dv1 = (iH * dcpa[0]) / (abs(tcpa) * dabsH)
        dv2 = (iH * dcpa[1]) / (abs(tcpa) * dabsH)
    if len(po) == 2:
        return [dv1, dv2]
    iV = hpz if abs(vrel[2]) > 0.0 else hpz - abs(drel[2])
    tsolV = abs(drel[2] / vrel[2]) if abs(vrel[2]) > 0.0 else tlos
    if tsolV > T:
        tsolV = tlos
        iV = hpz
    dv3 = (iV / tsolV) * (-vrel[2] / abs(vrel[2])) if abs(vrel[2]) > 0.0 else iV / tsolV
    return [dv1, dv2, dv3]


def ref_own_dv(po, vo, P, V, R, T, H, margin, margin_v):
    """BlueSky MVP.resolve's dv of the own aircraft: -sum(dv_mvp), vertical halved."""
    dim = len(po)
    total = [0.0] * dim
    for pi, vi in zip(P, V, strict=True):
        dist, tcpa, _, tin, _, conflict = ref_detect(po, vo, pi, vi, R, T, H)
        if not conflict:
            continue
        dvm = ref_mvp_pair(po, vo, pi, vi, dist, tcpa, tin, R * margin, H * margin_v, T)
        if dim == 3:
            dvm[2] = 0.5 * dvm[2]
        for k in range(dim):
            total[k] -= dvm[k]
    return total


# --- geometry generator ---------------------------------------------------------------


def random_case(rng: np.random.Generator, kind: str):
    """Own plus 1-5 intruders, most of them in conflict; kind: plain, headon, los, 3d."""
    dim = 3 if kind == "3d" else 2
    R = float(rng.uniform(30.0, 500.0))
    T = float(rng.uniform(30.0, 300.0))
    H = float(rng.uniform(10.0, 100.0))
    po = rng.uniform(-1e4, 1e4, dim)
    s = float(rng.uniform(0.0, 60.0))
    h = float(rng.uniform(-math.pi, math.pi))
    vo = np.zeros(dim)
    vo[0], vo[1] = s * math.sin(h), s * math.cos(h)
    if dim == 3:
        vo[2] = rng.uniform(-5.0, 5.0) if rng.random() < 0.7 else 0.0
    n = int(rng.integers(1, 6))
    P, V = [], []
    for j in range(n):
        vi = np.zeros(dim)
        si, hi = float(rng.uniform(0.0, 60.0)), float(rng.uniform(-math.pi, math.pi))
        vi[0], vi[1] = si * math.sin(hi), si * math.cos(hi)
        w = vi[:2] - vo[:2]
        wn = math.hypot(*w)
        if wn < 1.0:
            w = np.array([1.0, 0.0]) * 5.0
            vi[:2] = vo[:2] + w
            wn = 5.0
        perp = np.array([w[1], -w[0]]) / wn
        if kind == "los" and j == 0:
            d = (
                rng.uniform(0.05, 0.95)
                * R
                * np.array([math.cos(a := rng.uniform(0, 6.3)), math.sin(a)])
            )
        else:
            miss = 0.0 if (kind == "headon" and j == 0) else float(rng.uniform(0.0, 1.4 * R))
            tcpa = float(rng.uniform(-20.0, 1.2 * T)) if j else float(rng.uniform(5.0, T))
            d = miss * perp * (1 if rng.random() < 0.5 else -1) - w * tcpa
        pi = np.zeros(dim)
        pi[:2] = po[:2] + d
        if dim == 3:
            pi[2] = po[2] + rng.uniform(-2.0, 2.0) * H
            vi[2] = rng.uniform(-5.0, 5.0) if rng.random() < 0.7 else vo[2]
        P.append(pi)
        V.append(vi)
    return po, vo, np.array(P), np.array(V), R, T, H


KINDS = ("plain", "headon", "los", "3d")


def test_mvp_matches_scalar_reference_on_10000_seeded_cases() -> None:
    rng = np.random.default_rng(20260521)
    counts = dict.fromkeys(KINDS, 0)
    n_conf = n_headon = n_los = 0
    for case in range(N_CASES):
        kind = KINDS[case % len(KINDS)]
        po, vo, P, V, R, T, H = random_case(rng, kind)
        margin = float(rng.choice([1.0, 1.05, 1.2]))
        margin_v = float(rng.choice([1.0, 1.01]))
        ref = ref_own_dv(
            list(map(float, po)),
            list(map(float, vo)),
            [list(map(float, p)) for p in P],
            [list(map(float, v)) for v in V],
            R,
            T,
            H,
            margin,
            margin_v,
        )
        got, det = mvp_velocity_change(
            po, vo, P, V, radius_m=R, lookahead_s=T, vertical_m=H, margin=margin, margin_v=margin_v
        )
        ref_arr = np.array(ref)
        assert np.all(np.abs(got - ref_arr) <= 1e-9 * (1.0 + np.abs(ref_arr))), (
            case,
            kind,
            got,
            ref,
        )
        for j in range(len(P)):
            r = ref_detect(list(po), list(vo), list(P[j]), list(V[j]), R, T, H)
            assert bool(det.in_conflict[j]) == r[5]
            assert abs(det.t_cpa_s[j] - r[1]) <= 1e-12 * (1.0 + abs(r[1]))
            # d_cpa^2 is a difference of squares: compare it on the scale of dist^2
            assert abs(det.d_cpa_m[j] ** 2 - r[2] ** 2) <= 1e-12 * (r[0] ** 2 + 1.0)
        counts[kind] += 1
        n_conf += int(det.in_conflict.any())
        n_los += int(det.in_los.any() and det.in_conflict.any())
        n_headon += int((det.in_conflict & (det.d_cpa_m <= HEAD_ON_GUARD_M)).any())
    # the generator really produced the cases it claims to
    assert n_conf > 0.8 * N_CASES
    assert n_headon > 0.15 * N_CASES
    assert n_los > 0.15 * N_CASES


def test_head_on_guard_goes_perpendicular_to_the_line_of_sight() -> None:
    # exact head-on: miss 0, MVP must not divide by zero and must push sideways
    dv_pair, det = mvp_pair_velocity_changes(
        [0.0, 0.0], [0.0, 20.0], [[0.0, 2000.0]], [[0.0, -20.0]], radius_m=100.0, lookahead_s=300.0
    )
    assert det.in_conflict[0] and det.d_cpa_m[0] == 0.0
    t_cpa = 50.0
    # intruder outside the zone: erratum with |m| = 10 m, m = 10 * (d_y, -d_x) / |d| = (10, 0)
    erratum = math.cos(math.asin(100.0 / 2000.0) - math.asin(10.0 / 2000.0))
    expected = (100.0 / erratum - 10.0) / t_cpa
    assert dv_pair[0] == pytest.approx([expected, 0.0], abs=1e-12)
    assert np.all(np.isfinite(dv_pair))
    own, _ = mvp_velocity_change(
        [0.0, 0.0], [0.0, 20.0], [[0.0, 2000.0]], [[0.0, -20.0]], radius_m=100.0, lookahead_s=300.0
    )
    assert own[0] < 0.0 and own[1] == 0.0  # own goes left (west), the intruder's share right


def test_pair_exactly_at_cpa_keeps_the_velocity() -> None:
    # same position: t_cpa = 0 and BlueSky's change divides by zero; mvp_resolve holds
    args = ([0.0, 0.0], [0.0, 20.0], [[0.0, 0.0]], [[20.0, 0.0]])
    dv, det = mvp_velocity_change(*args, radius_m=100.0, lookahead_s=60.0)
    assert det.in_los[0] and det.in_conflict[0] and not np.all(np.isfinite(dv))
    res = mvp_resolve(*args, radius_m=100.0, lookahead_s=60.0, dv_max_mps=5.0)
    assert list(res.v_new_mps) == [0.0, 20.0] and res.conflict_indices == (0,)


def test_loss_of_separation_uses_the_plain_intrusion_and_abs_tcpa() -> None:
    # intruder 40 m east, closing slowly past; R = 100: LoS, rpz >= dist -> else branch
    po, vo = np.array([0.0, 0.0]), np.array([0.0, 10.0])
    pi, vi = np.array([[40.0, 30.0]]), np.array([[0.0, -10.0]])
    dv_pair, det = mvp_pair_velocity_changes(po, vo, pi, vi, radius_m=100.0, lookahead_s=60.0)
    assert det.in_los[0] and det.in_conflict[0]
    t_cpa = 1.5  # d_y 30 m at 20 m/s closing
    miss = 40.0
    assert det.t_cpa_s[0] == pytest.approx(t_cpa)
    assert dv_pair[0] == pytest.approx([(100.0 - miss) / t_cpa, 0.0])
    # past CPA (negative t_cpa) the change still pushes outward, by |t_cpa|
    dv_past, det = mvp_pair_velocity_changes(
        po, vo, np.array([[40.0, -30.0]]), vi, radius_m=100.0, lookahead_s=60.0
    )
    assert det.t_cpa_s[0] == pytest.approx(-1.5) and det.in_conflict[0]
    assert dv_past[0] == pytest.approx([(100.0 - miss) / 1.5, 0.0])


def _miss_after(po, v_new, pi, vi) -> float:
    d = pi[:2] - po[:2]
    w = vi[:2] - v_new[:2]
    t = -float(d @ w) / float(w @ w)
    return float(np.linalg.norm(d + w * t))


def test_unclamped_resolution_clears_a_single_intruder_at_r() -> None:
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(3000):
        po, vo, P, V, R, T, _ = random_case(rng, "plain")
        P, V = P[:1], V[:1]
        det = detect_state_based(po, vo, P, V, radius_m=R, lookahead_s=T)
        if not det.in_conflict[0] or det.in_los[0] or det.d_cpa_m[0] <= HEAD_ON_GUARD_M:
            continue
        if det.t_cpa_s[0] <= 0.0:
            continue
        res = mvp_resolve(po, vo, P, V, radius_m=R, lookahead_s=T, mode=MvpMode.COMBINED)
        assert not res.clamped
        assert res.v_new_mps == pytest.approx(vo + res.dv_mvp_mps, abs=1e-9)
        assert _miss_after(po, res.v_new_mps, P[0], V[0]) >= R * (1.0 - 1e-9)
        # and with a margin, at R * margin (when the intruder is outside R * margin: inside
        # it BlueSky has no erratum term and the path is not made tangent)
        res = mvp_resolve(po, vo, P, V, radius_m=R, lookahead_s=T, margin=1.1)
        if det.dist_m[0] > 1.1 * R:
            assert _miss_after(po, res.v_new_mps, P[0], V[0]) >= 1.1 * R * (1.0 - 1e-9)
        checked += 1
    assert checked > 1000


@pytest.mark.parametrize("mode", list(MvpMode))
def test_each_variant_respects_the_manoeuvre_box(mode: MvpMode) -> None:
    rng = np.random.default_rng(11)
    dv_max, dh_max = 5.0, math.radians(30.0)
    hit = 0
    for case in range(2000):
        po, vo, P, V, R, T, _ = random_case(rng, KINDS[case % 3])
        res = mvp_resolve(
            po,
            vo,
            P,
            V,
            radius_m=R,
            lookahead_s=T,
            mode=mode,
            dv_max_mps=dv_max,
            dheading_max_rad=dh_max,
        )
        s = math.hypot(vo[0], vo[1])
        h = math.atan2(vo[0], vo[1]) if s > 0 else 0.0
        assert -dv_max <= res.dv_mps <= dv_max and s + res.dv_mps >= 0.0
        assert abs(res.dheading_rad) <= dh_max
        if mode is MvpMode.SPEED:
            assert res.dheading_rad == 0.0
        if mode is MvpMode.HEADING:
            assert res.dv_mps == 0.0
        gs = math.hypot(*res.v_new_mps)
        assert gs == pytest.approx(s + res.dv_mps, abs=1e-9)
        if gs > 1e-9:
            trk_change = (math.atan2(res.v_new_mps[0], res.v_new_mps[1]) - h + math.pi) % (
                2 * math.pi
            ) - math.pi
            assert trk_change == pytest.approx(res.dheading_rad, abs=1e-9)
        hit += int(res.clamped)
    assert hit > 100  # the box really bit


def test_no_conflict_keeps_the_velocity() -> None:
    res = mvp_resolve(
        [0.0, 0.0], [0.0, 20.0], [[5000.0, 0.0]], [[0.0, 20.0]], radius_m=100.0, lookahead_s=60.0
    )
    assert res.conflict_indices == () and res.dv_mps == 0.0 and res.dheading_rad == 0.0
    assert list(res.v_new_mps) == [0.0, 20.0]
    res = mvp_resolve(
        [0.0, 0.0],
        [0.0, 20.0],
        np.zeros((0, 2)),
        np.zeros((0, 2)),
        radius_m=100.0,
        lookahead_s=60.0,
    )
    assert res.conflict_indices == ()


def test_lookahead_and_vertical_window() -> None:
    # head-on 2 km apart closing at 40 m/s: t_in = (2000 - 100) / 40 = 47.5 s
    args = ([0.0, 0.0], [0.0, 20.0], [[0.0, 2000.0]], [[0.0, -20.0]])
    assert detect_state_based(*args, radius_m=100.0, lookahead_s=48.0).in_conflict[0]
    assert not detect_state_based(*args, radius_m=100.0, lookahead_s=47.5).in_conflict[0]
    # 3-D: 300 m above, level: no conflict; climbing through: conflict with that window
    p3, v3 = [0.0, 0.0, 0.0], [0.0, 20.0, 0.0]
    det = detect_state_based(
        p3,
        v3,
        [[0.0, 2000.0, 300.0]],
        [[0.0, -20.0, 0.0]],
        radius_m=100.0,
        lookahead_s=300.0,
        vertical_m=50.0,
    )
    assert not det.in_conflict[0]
    # closing at 20 m/s from 2 km: horizontal window [95, 105] s; the intruder descends
    # through +-10 m at 3 m/s from 300 m: vertical window [290/3, 310/3] s, inside it
    det = detect_state_based(
        p3,
        [0.0, 10.0, 0.0],
        [[0.0, 2000.0, 300.0]],
        [[0.0, -10.0, -3.0]],
        radius_m=100.0,
        lookahead_s=300.0,
        vertical_m=10.0,
    )
    assert det.in_conflict[0]
    assert det.t_in_s[0] == pytest.approx(290.0 / 3.0) and det.t_out_s[0] == pytest.approx(
        310.0 / 3.0
    )
    # a look-ahead before the vertical entry: no conflict
    det = detect_state_based(
        p3,
        [0.0, 10.0, 0.0],
        [[0.0, 2000.0, 300.0]],
        [[0.0, -10.0, -3.0]],
        radius_m=100.0,
        lookahead_s=96.0,
        vertical_m=10.0,
    )
    assert not det.in_conflict[0]


def test_past_cpa_resume_rule() -> None:
    kw = {"radius_m": 100.0, "margin": 1.2}
    # closing: hold
    assert not past_cpa_resume([0, 0], [0, 20], [[500, 1000]], [[0, -20]], **kw)[0]
    # past CPA and clear: resume
    assert past_cpa_resume([0, 0], [0, 20], [[500, -1000]], [[0, -20]], **kw)[0]
    # past CPA but inside R: hold
    assert not past_cpa_resume([0, 0], [0, 20], [[50, -10]], [[0, -20]], **kw)[0]
    # past CPA, outside R, but bouncing (parallel tracks, within R * margin): hold
    assert not past_cpa_resume([0, 0], [0, 20], [[110, 0]], [[1, 21]], **kw)[0]
    # same, further than R * margin: resume
    assert past_cpa_resume([0, 0], [0, 20], [[130, 0]], [[1, 21]], **kw)[0]


def test_bad_input_is_a_named_value_error() -> None:
    with pytest.raises(MvpInputError, match="radius_m"):
        detect_state_based([0, 0], [0, 1], [[1, 1]], [[0, 0]], radius_m=0.0, lookahead_s=10.0)
    with pytest.raises(ValueError, match="p_int"):
        detect_state_based([0, 0], [0, 1], [[1, 1, 1]], [[0, 0, 0]], radius_m=1.0, lookahead_s=10.0)
    with pytest.raises(MvpInputError, match="vertical_m"):
        mvp_velocity_change(
            [0, 0, 0], [0, 1, 0], [[1, 1, 1]], [[0, 0, 0]], radius_m=1.0, lookahead_s=10.0
        )
    with pytest.raises(MvpInputError, match="dheading_max_rad"):
        mvp_resolve(
            [0, 0], [0, 1], [[1, 1]], [[0, 0]], radius_m=1.0, lookahead_s=10.0, dheading_max_rad=4.0
        )
    with pytest.raises(MvpInputError, match="mode"):
        mvp_resolve(
            [0, 0], [0, 1], [[1, 1]], [[0, 0]], radius_m=1.0, lookahead_s=10.0, mode="speed"
        )  # type: ignore[arg-type]
