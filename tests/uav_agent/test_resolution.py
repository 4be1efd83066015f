"""Tests of uav_agent.resolution: the speed, heading and compound VO resolutions.

The showcase geometries use the paper's numbers (R = 10 km, own 194 m/s, intruder
167 m/s, |dv| <= 28 m/s, |dheading| <= 45 deg, k1 = 0.4, k2 = 0.6) and are checked against
closed-form solutions derived here independently of the module. The randomized test checks
every resolved velocity by brute force (numerical minimum distance) and the minimality and
the priority rule by scanning.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from typing import Any

import numpy as np
import pytest

from uav_agent.detection import ConflictInfo, Intruder, IntruderSet
from uav_agent.resolution import (
    Advisory,
    Cost,
    PaperResolver,
    ResolutionMethod,
    ResolverConfig,
    Strategy,
    make_resolver,
    resolve,
)
from uav_agent.resolution.paper import RIGHT_TURN_ALLOWANCE
from uav_agent.vo import detect

R = 10_000.0
DV_MAX = 28.0
DH_MAX = math.pi / 4


def u(heading_deg: float) -> np.ndarray:
    h = math.radians(heading_deg)
    return np.array([math.sin(h), math.cos(h)])


OWN_P = np.zeros(2)
OWN_V = 194.0 * u(0.0)  # north at 194 m/s

# The three showcase encounters (own at the origin flying north at 194 m/s).
SPEED_CASE = [(np.array([47_000.0, 43_000.0]), 167.0 * u(270.0))]  # crossing from the east
HEADING_CASE = [(np.array([0.0, 48_800.0]), 167.0 * u(180.0))]  # head-on at 48.8 km
COMPOUND_CASE = [(np.array([0.0, 23_700.0]), 167.0 * u(180.0))]  # head-on at 23.7 km


def clears(adv: Advisory, intruders: list[tuple[np.ndarray, np.ndarray]], **kw: Any) -> bool:
    r = R * kw.get("margin", 1.0)
    t = kw.get("lookahead_s", math.inf)
    return all(
        detect(OWN_P, adv.v_new_mps, p, v, radius_m=r, lookahead_s=t) is None for p, v in intruders
    )


# --- showcase geometries ------------------------------------------------------------------


def test_showcase_speed() -> None:
    adv = resolve(OWN_P, OWN_V, SPEED_CASE, radius_m=R)
    assert adv.strategy == "speed"
    assert adv.dheading_rad == 0.0
    # closed form: own (0, s'), intruder (-167, 0): v_rel = (167, s'), D = (47, 43) km;
    # on the cone edge cross(D, v_rel)^2 = R^2 |v_rel|^2, a quadratic in s'
    dx, dy = 47_000.0, 43_000.0
    # (dx s' - dy 167)^2 = R^2 (167^2 + s'^2)
    a = dx**2 - R**2
    b = -2 * dx * dy * 167
    c = (dy * 167) ** 2 - R**2 * 167**2
    roots = np.roots([a, b, c])
    dv_expected = min(roots - 194.0, key=abs)
    assert adv.dv_mps == pytest.approx(dv_expected, abs=1e-5)
    assert adv.dv_mps == pytest.approx(15.849, abs=1e-3)  # the paper reports 15.75
    assert adv.cost == pytest.approx(0.4 * adv.dv_mps)
    assert adv.conflict_indices == (0,)
    assert clears(adv, SPEED_CASE)
    assert adv.min_range_m == pytest.approx(R, rel=1e-6) and adv.min_range_m > R
    np.testing.assert_allclose(adv.v_new_mps, (194.0 + adv.dv_mps) * u(0.0))
    # the same with a 300 s look-ahead (t_in = 221.6 s)
    ahead = resolve(OWN_P, OWN_V, SPEED_CASE, radius_m=R, lookahead_s=300)
    assert ahead.strategy == "speed" and ahead.dv_mps == pytest.approx(adv.dv_mps, abs=1e-9)


def test_showcase_heading_speed_cannot_work() -> None:
    # head-on: along the track any speed keeps v_rel on the line of sight
    speed_only = resolve(OWN_P, OWN_V, HEADING_CASE, radius_m=R, priority=("speed",))
    assert speed_only.strategy == "infeasible"
    adv = resolve(OWN_P, OWN_V, HEADING_CASE, radius_m=R)
    assert adv.strategy == "heading"
    assert adv.dv_mps == 0.0
    # closed form: 194 sin(phi - beta) = 167 sin(beta), beta = asin(R / d)
    beta = math.asin(R / 48_800.0)
    phi = beta + math.asin(167.0 * math.sin(beta) / 194.0)
    assert adv.dheading_rad == pytest.approx(phi, abs=1e-7)  # right turn on the tie
    assert math.degrees(adv.dheading_rad) == pytest.approx(22.0, abs=0.05)  # paper: 11 pi / 90
    assert clears(adv, HEADING_CASE)
    np.testing.assert_allclose(adv.v_new_mps, 194.0 * u(math.degrees(phi)), atol=1e-5)
    # the paper's own frame (headings pi/4 and 5 pi/4, intruder up the diagonal) is the
    # same encounter rotated by 45 deg and gives the same turn
    rotated = resolve(OWN_P, 194.0 * u(45.0), [(48_800.0 * u(45.0), 167.0 * u(225.0))], radius_m=R)
    assert rotated.strategy == "heading"
    assert rotated.dheading_rad == pytest.approx(phi, abs=1e-7)


def test_showcase_compound_neither_alone_works() -> None:
    assert resolve(OWN_P, OWN_V, COMPOUND_CASE, radius_m=R, priority=("speed",)).strategy == (
        "infeasible"
    )
    heading_only = resolve(OWN_P, OWN_V, COMPOUND_CASE, radius_m=R, priority=("heading",))
    assert heading_only.strategy == "infeasible"
    adv = resolve(OWN_P, OWN_V, COMPOUND_CASE, radius_m=R)
    assert adv.strategy == "compound"
    # the paper cost k1 |dv| + k2 tan|dh| is cheapest with the full 45 deg turn and the
    # least speed-up that then reaches the cone edge:
    # (s') sin(45) / (s' cos(45) + 167) = tan(beta)
    beta = math.asin(R / 23_700.0)
    t = math.tan(beta)
    s_new = 167.0 * t / (math.sin(DH_MAX) - math.cos(DH_MAX) * t)
    assert adv.dheading_rad == pytest.approx(DH_MAX)
    assert adv.dv_mps == pytest.approx(s_new - 194.0, abs=1e-5)
    assert adv.dv_mps == pytest.approx(11.601, abs=1e-3)
    assert adv.cost == pytest.approx(0.4 * adv.dv_mps + 0.6 * math.tan(DH_MAX))
    assert clears(adv, COMPOUND_CASE)
    # with a margin of 1.1 (11 km) the same window of beta is met at 26.1 km
    wide_case = [(np.array([0.0, 26_100.0]), 167.0 * u(180.0))]
    wide = resolve(OWN_P, OWN_V, wide_case, radius_m=R, margin=1.1, lookahead_s=300)
    t = math.tan(math.asin(1.1 * R / 26_100.0))
    assert wide.strategy == "compound" and wide.dheading_rad == pytest.approx(DH_MAX)
    assert wide.dv_mps == pytest.approx(
        167.0 * t / (math.sin(DH_MAX) - math.cos(DH_MAX) * t) - 194.0, abs=1e-5
    )
    assert clears(wide, wide_case, margin=1.1, lookahead_s=300)


def test_paper_cost_and_normalised_cost_can_disagree() -> None:
    # a crossing from the right resolved by compound only: with k1 = 0.05 the normalised
    # cost (0.05 |dv| / 28 + 0.6 tan|dh| / tan 45) makes speed cheap and uses the full 28 m/s
    # with a smaller turn; the paper cost (0.4 |dv| + 0.6 tan|dh|) prices 1 m/s like a 22 deg
    # turn and only turns
    cross = [(np.array([30_000.0, 30_000.0]), 167.0 * u(270.0))]
    kw: dict[str, Any] = {"radius_m": R, "priority": ("compound",)}
    paper = resolve(OWN_P, OWN_V, cross, **kw)
    norm = resolve(OWN_P, OWN_V, cross, cost="normalised", k1=0.05, **kw)
    assert paper.cost_kind == "paper" and norm.cost_kind == "normalised"
    assert clears(paper, cross) and clears(norm, cross)
    heading_only = resolve(OWN_P, OWN_V, cross, radius_m=R, priority=("heading",))
    assert paper.dv_mps == 0.0 and paper.dheading_rad == heading_only.dheading_rad
    assert math.degrees(paper.dheading_rad) == pytest.approx(-15.9416, abs=1e-4)
    assert norm.dv_mps == pytest.approx(DV_MAX, abs=1e-9)
    assert math.degrees(norm.dheading_rad) == pytest.approx(-8.5974, abs=1e-4)
    assert norm.cost == pytest.approx(
        0.05 * abs(norm.dv_mps) / DV_MAX + 0.6 * math.tan(abs(norm.dheading_rad))
    )


# --- semantics ---------------------------------------------------------------------------


def test_no_conflict_and_no_intruders_give_none() -> None:
    for intruders in ([], [(np.array([50_000.0, 0.0]), 167.0 * u(0.0))]):
        adv = resolve(OWN_P, OWN_V, intruders, radius_m=R)
        assert adv.strategy == "none"
        assert adv.dv_mps == 0.0 and adv.dheading_rad == 0.0 and adv.cost == 0.0
        np.testing.assert_array_equal(adv.v_new_mps, OWN_V)
        assert adv.conflict_indices == ()
    with pytest.raises(ValueError):
        adv.v_new_mps[0] = 1.0  # read-only


def test_union_of_cones_clears_every_intruder() -> None:
    # alone, the head-on intruder is solved by a 22 deg turn (either side); two more
    # intruders block both 22 deg escapes, so the union needs a larger manoeuvre
    head_on = HEADING_CASE[0]
    right = (80_000.0 * u(20.0), 167.0 * u(200.0))
    left = (80_000.0 * u(-20.0), 167.0 * u(160.0))
    alone = resolve(OWN_P, OWN_V, [head_on], radius_m=R)
    both = [head_on, right, left]
    assert detect(OWN_P, alone.v_new_mps, *right, radius_m=R) is not None
    assert detect(OWN_P, OWN_V, *right, radius_m=R) is None
    adv = resolve(OWN_P, OWN_V, both, radius_m=R)
    assert adv.strategy == "heading"
    assert abs(adv.dheading_rad) > abs(alone.dheading_rad) + math.radians(10)
    assert clears(adv, both)
    assert adv.conflict_indices == (0,)


def test_lookahead_truncation_is_consistent_with_detect() -> None:
    # t_in = (48.8 - 10) km / 361 m/s = 107.5 s
    assert resolve(OWN_P, OWN_V, HEADING_CASE, radius_m=R, lookahead_s=100).strategy == "none"
    full = resolve(OWN_P, OWN_V, HEADING_CASE, radius_m=R)
    for lookahead in (110.0, 120.0, 135.0, 300.0):
        adv = resolve(
            OWN_P, OWN_V, HEADING_CASE, radius_m=R, lookahead_s=lookahead, priority=("heading",)
        )
        assert adv.strategy == "heading"
        assert clears(adv, HEADING_CASE, lookahead_s=lookahead)
        assert 0 < adv.dheading_rad <= full.dheading_rad + 1e-12
        if lookahead < 125.0:  # the truncated cone is narrower than the full one
            assert adv.dheading_rad < full.dheading_rad - math.radians(2)
        # minimal: a slightly smaller turn enters within the look-ahead
        smaller = 194.0 * u(math.degrees(adv.dheading_rad) * (1 - 1e-6))
        assert detect(OWN_P, smaller, *HEADING_CASE[0], radius_m=R, lookahead_s=lookahead)
    # the truncated cone can be left by slowing down: the entry is pushed to the horizon
    # (the conflict then comes back at a later tick; a known property of a finite look-ahead)
    slow = resolve(OWN_P, OWN_V, HEADING_CASE, radius_m=R, lookahead_s=110.0)
    assert slow.strategy == "speed" and slow.dv_mps < 0
    assert (48_800.0 - R) / (194.0 + slow.dv_mps + 167.0) == pytest.approx(110.0, rel=1e-8)
    assert clears(slow, HEADING_CASE, lookahead_s=110.0)


def test_margin_inflates_the_resolution_radius() -> None:
    plain = resolve(OWN_P, OWN_V, HEADING_CASE, radius_m=R)
    wide = resolve(OWN_P, OWN_V, HEADING_CASE, radius_m=R, margin=1.2)
    assert wide.dheading_rad > plain.dheading_rad
    assert clears(wide, HEADING_CASE, margin=1.2)
    assert detect(OWN_P, plain.v_new_mps, *HEADING_CASE[0], radius_m=1.2 * R) is not None


def test_loss_of_separation_stops_the_closure() -> None:
    # inside R, crossing to the east and still closing: a left turn stops the closure
    close = [(np.array([3_000.0, 5_000.0]), 167.0 * u(90.0))]
    c = detect(OWN_P, OWN_V, *close[0], radius_m=R)
    assert c is not None and c.los
    adv = resolve(OWN_P, OWN_V, close, radius_m=R)
    assert adv.strategy == "heading"  # slowing by 28 m/s is not enough
    d, v_int = close[0]
    # closed form: 3000 * 194 sin(phi) + 5000 * 194 cos(phi) = 3000 * 167 (range rate 0)
    a, b, c0 = 3_000.0 * 194.0, 5_000.0 * 194.0, 3_000.0 * 167.0
    phi = math.atan2(a, b) - math.acos(c0 / math.hypot(a, b))
    assert adv.dheading_rad == pytest.approx(phi, abs=1e-7)
    assert np.dot(d, adv.v_new_mps - v_int) < 0.0  # range now increasing, by a hair
    # inside R and diverging: nothing to do
    behind = [(np.array([2_000.0, -8_000.0]), 167.0 * u(180.0))]
    assert resolve(OWN_P, OWN_V, behind, radius_m=R).strategy == "none"
    # inside R, closing head-on: no manoeuvre of the box stops it
    head_on = [(np.array([2_000.0, 8_000.0]), 167.0 * u(180.0))]
    assert resolve(OWN_P, OWN_V, head_on, radius_m=R).strategy == "infeasible"


def test_infeasible_falls_back_to_the_maximin_range_velocity() -> None:
    close = [(np.array([0.0, 15_000.0]), 167.0 * u(180.0))]  # beta = 41.8 deg: out of reach
    adv = resolve(OWN_P, OWN_V, close, radius_m=R)
    assert adv.strategy == "infeasible"
    assert abs(adv.dv_mps) <= DV_MAX and abs(adv.dheading_rad) <= DH_MAX
    # no velocity of a fine grid of the box keeps a larger minimum range
    dvs, dhs = np.meshgrid(np.linspace(-DV_MAX, DV_MAX, 57), np.linspace(-DH_MAX, DH_MAX, 57))
    speeds = 194.0 + dvs.ravel()
    W = speeds[:, None] * np.stack([np.sin(dhs.ravel()), np.cos(dhs.ravel())], axis=1)
    n = len(W)
    grid = _golden_min_range(np.tile(close[0][0], (n, 1)), W - close[0][1], np.full(n, math.inf))
    grid_best = float(grid.max())
    assert adv.min_range_m >= grid_best - 1e-6 * R
    assert adv.min_range_m == pytest.approx(
        min_range_numeric(close[0][0], adv.v_new_mps - close[0][1], math.inf)
    )


def test_priority_order_is_followed() -> None:
    heading_first = resolve(OWN_P, OWN_V, SPEED_CASE, radius_m=R, priority=("heading", "speed"))
    assert heading_first.strategy == "heading"
    assert heading_first.dheading_rad == pytest.approx(math.radians(-3.8298), abs=1e-5)
    assert clears(heading_first, SPEED_CASE)
    comp = resolve(OWN_P, OWN_V, SPEED_CASE, radius_m=R, priority=("compound",))
    speed = resolve(OWN_P, OWN_V, SPEED_CASE, radius_m=R)
    assert comp.strategy == "compound"
    assert comp.cost <= speed.cost and comp.cost <= heading_first.cost + 1e-12
    assert resolve(
        OWN_P, OWN_V, COMPOUND_CASE, radius_m=R, priority=("heading", "speed")
    ).strategy == ("infeasible")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"radius_m": 0.0}, "radius_m"),
        ({"dv_max_mps": -1.0}, "dv_max_mps"),
        ({"dheading_max_rad": math.pi / 2}, "dheading_max_rad"),
        ({"cost": "cheap"}, "cost"),
        ({"margin": 0.0}, "margin"),
        ({"lookahead_s": -5.0}, "lookahead_s"),
        ({"priority": ("speed", "altitude")}, "priority"),
        ({"priority": ()}, "priority"),
        ({"k1": -0.1}, "k1"),
    ],
)
def test_bad_parameters_raise(kwargs: dict[str, Any], match: str) -> None:
    args: dict[str, Any] = {"radius_m": R}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        resolve(OWN_P, OWN_V, HEADING_CASE, **args)


# --- randomized encounters, checked by brute force ----------------------------------------


def min_range_numeric(d: np.ndarray, w: np.ndarray, t_max: float, iterations: int = 200) -> float:
    """Minimum of |d - w t| over [0, t_max] by golden-section search (no CPA formula)."""
    return float(_golden_min_range(d[None], w[None], np.array([t_max]), iterations)[0])


def _golden_min_range(
    D: np.ndarray, W: np.ndarray, T: np.ndarray, iterations: int = 160
) -> np.ndarray:
    """Vectorised: min over t in [0, T] of |D - W t| (convex in t) by golden section."""
    hi = np.where(np.isfinite(T), T, 1e7) * np.ones(D.shape[:-1])
    lo = np.zeros_like(hi)

    def rng_at(t: np.ndarray) -> np.ndarray:
        return np.hypot(D[..., 0] - W[..., 0] * t, D[..., 1] - W[..., 1] * t)

    g = (math.sqrt(5.0) - 1.0) / 2.0
    x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
    f1, f2 = rng_at(x1), rng_at(x2)
    for _ in range(iterations):
        left = f1 < f2
        hi = np.where(left, x2, hi)
        lo = np.where(left, lo, x1)
        nx = np.where(left, hi - g * (hi - lo), lo + g * (hi - lo))
        fn = rng_at(nx)
        x2, f2, x1, f1 = (
            np.where(left, x1, nx),
            np.where(left, f1, fn),
            np.where(left, nx, x2),
            np.where(left, fn, f2),
        )
    ends = np.minimum(
        rng_at(np.zeros_like(hi)), rng_at(np.where(np.isfinite(T), T, 1e7) * np.ones_like(hi))
    )
    return np.minimum(np.minimum(f1, f2), ends)


def _violates(
    D: np.ndarray,
    V: np.ndarray,
    los: np.ndarray,
    valid: np.ndarray,
    W: np.ndarray,
    r: np.ndarray,
    T: np.ndarray,
) -> np.ndarray:
    """(N, S) True where own velocity W (N, S, 2) loses separation with some intruder.

    Textbook closest point of approach clamped into the look-ahead (t = D.w / |w|^2 in
    [0, T], miss = |D - w t| < r), not the module's cone-edge test; an intruder already
    inside r must not be closing.
    """
    rel = W[:, :, None, :] - V[:, None, :, :]  # (N, S, n, 2)
    Dx = D[:, None, :, :]
    vv = np.sum(rel * rel, axis=-1)
    dot = np.sum(Dx * rel, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(vv > 0, dot / vv, 0.0)
    t = np.clip(t, 0.0, T[:, None, None])
    miss = np.hypot(Dx[..., 0] - rel[..., 0] * t, Dx[..., 1] - rel[..., 1] * t)
    bad = np.where(los[:, None, :], dot > 0.0, miss < r[:, None, None])
    return np.any(bad & valid[:, None, :], axis=-1)


def _encounters(n_enc: int, seed: int) -> list[dict[str, Any]]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n_enc):
        s = rng.uniform(167.0, 194.0)
        h = rng.uniform(0.0, 2.0 * math.pi)
        v_own = s * np.array([math.sin(h), math.cos(h)])
        lookahead = [math.inf, 300.0, 120.0][int(rng.integers(3))]
        margin = [1.0, 1.1][int(rng.integers(2))]
        cost = ["paper", "normalised"][int(rng.integers(2))]
        intruders = []
        for _ in range(int(rng.integers(1, 4))):
            while True:
                vh = rng.uniform(0.0, 2.0 * math.pi)
                v_int = rng.uniform(100.0, 250.0) * np.array([math.sin(vh), math.cos(vh)])
                w = v_own - v_int
                if np.linalg.norm(w) > 20.0:
                    break
            kind = rng.uniform()
            a = rng.uniform(0.0, 2.0 * math.pi)
            if kind < 0.04:  # already inside the resolution radius
                d = rng.uniform(0.2, 0.95) * R * margin * np.array([math.sin(a), math.cos(a)])
            elif kind < 0.15:  # anywhere
                d = rng.uniform(1.2 * R, 10 * R) * np.array([math.sin(a), math.cos(a)])
            else:  # closest approach t_cpa ahead with a miss below R
                normal = np.array([-w[1], w[0]]) / np.linalg.norm(w)
                while True:
                    d = (
                        w * rng.uniform(10.0, 600.0)
                        + rng.uniform(-0.95, 0.95) * R * margin * normal
                    )
                    if np.linalg.norm(d) > 1.05 * R * margin:
                        break
            intruders.append((d, v_int))
        out.append(
            {
                "v_own": v_own,
                "intruders": intruders,
                "lookahead_s": lookahead,
                "margin": margin,
                "cost": cost,
            }
        )
    return out


def _pack(encs: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    n = len(encs)
    D = np.zeros((n, 3, 2))
    V = np.zeros((n, 3, 2))
    valid = np.zeros((n, 3), bool)
    for i, e in enumerate(encs):
        for k, (d, v) in enumerate(e["intruders"]):
            D[i, k], V[i, k], valid[i, k] = d, v, True
    r = np.array([R * e["margin"] for e in encs])
    T = np.array([e["lookahead_s"] for e in encs])
    los = valid & (np.linalg.norm(D, axis=-1) < r[:, None])
    s = np.array([np.linalg.norm(e["v_own"]) for e in encs])
    h = np.array([math.atan2(e["v_own"][0], e["v_own"][1]) for e in encs])
    return {"D": D, "V": V, "valid": valid, "r": r, "T": T, "los": los, "s": s, "h": h}


def _velocities(
    pk: dict[str, np.ndarray], idx: np.ndarray, dv: np.ndarray, dh: np.ndarray
) -> np.ndarray:
    speed = pk["s"][idx, None] + dv
    heading = pk["h"][idx, None] + dh
    return np.stack([speed * np.sin(heading), speed * np.cos(heading)], axis=-1)


def _any_feasible(
    pk: dict[str, np.ndarray], idx: np.ndarray, dv: np.ndarray, dh: np.ndarray, chunk: int = 400
) -> np.ndarray:
    """(len(idx), S) feasibility (brute force) of the manoeuvres dv, dh of shape (len(idx), S)."""
    out = np.zeros(dv.shape, bool)
    for lo in range(0, len(idx), chunk):
        sl = slice(lo, lo + chunk)
        ii = idx[sl]
        W = _velocities(pk, ii, dv[sl], dh[sl])
        out[sl] = ~_violates(
            pk["D"][ii], pk["V"][ii], pk["los"][ii], pk["valid"][ii], W, pk["r"][ii], pk["T"][ii]
        )
    return out


def _cost(kind: np.ndarray, dv: np.ndarray, dh: np.ndarray) -> np.ndarray:
    paper = 0.4 * np.abs(dv) + 0.6 * np.tan(np.abs(dh))
    norm = 0.4 * np.abs(dv) / DV_MAX + 0.6 * np.tan(np.abs(dh)) / math.tan(DH_MAX)
    return np.where(kind[:, None], norm, paper)


N_ENCOUNTERS = 10_000


@pytest.mark.slow
def test_random_encounters_are_resolved_minimally_and_in_priority_order() -> None:
    encs = _encounters(N_ENCOUNTERS, seed=165)
    pk = _pack(encs)
    t0 = time.perf_counter()
    advs = [
        resolve(
            OWN_P,
            e["v_own"],
            e["intruders"],
            radius_m=R,
            margin=e["margin"],
            lookahead_s=e["lookahead_s"],
            cost=e["cost"],
        )
        for e in encs
    ]
    elapsed = time.perf_counter() - t0
    strategy = np.array([a.strategy for a in advs])
    counts = Counter(strategy.tolist())
    print(f"\n{N_ENCOUNTERS} encounters resolved in {elapsed:.1f} s: {dict(counts)}")
    for name in ("none", "speed", "heading", "compound", "infeasible"):
        assert counts[name] >= 100, counts  # every branch is exercised
    dv = np.array([a.dv_mps for a in advs])
    dh = np.array([a.dheading_rad for a in advs])
    all_idx = np.arange(N_ENCOUNTERS)

    # the box and the velocity law
    assert np.all(np.abs(dv) <= DV_MAX) and np.all(np.abs(dh) <= DH_MAX + 1e-15)
    assert np.all(pk["s"] + dv >= 0.0)
    W = np.array([a.v_new_mps for a in advs])
    np.testing.assert_allclose(
        W, _velocities(pk, all_idx, dv[:, None], dh[:, None])[:, 0], atol=1e-9
    )

    # "none" exactly when the current velocity is conflict-free (brute force)
    now_ok = _any_feasible(pk, all_idx, np.zeros((N_ENCOUNTERS, 1)), np.zeros((N_ENCOUNTERS, 1)))[
        :, 0
    ]
    np.testing.assert_array_equal(strategy == "none", now_ok)

    # every resolved velocity clears every cone: golden-section minimum range >= r, and
    # intruders already inside r are no longer closing
    solved = np.isin(strategy, ["speed", "heading", "compound"])
    si = all_idx[solved]
    rel = W[si, None, :] - pk["V"][si]
    mr = _golden_min_range(pk["D"][si], rel, pk["T"][si, None])
    closing = np.sum(pk["D"][si] * rel, axis=-1) > 0.0
    ok = np.where(pk["los"][si], ~closing, mr >= pk["r"][si, None])
    assert np.all(ok | ~pk["valid"][si])
    # ... by a hair, not by a mile: the minimal manoeuvre leaves about exactly r
    tight = np.where(pk["valid"][si] & ~pk["los"][si], mr / pk["r"][si, None], np.inf).min(axis=1)
    assert np.median(tight) < 1.0 + 1e-6
    # ... and detect() agrees
    for i in si[::7]:
        for k, (d, v) in enumerate(encs[i]["intruders"]):
            if not pk["los"][i, k]:
                assert (
                    detect(OWN_P, W[i], d, v, radius_m=pk["r"][i], lookahead_s=pk["T"][i]) is None
                )

    # minimality: no smaller manoeuvre of the chosen kind clears (both signs scanned)
    frac = np.linspace(-1.0, 1.0, 121)[None, :] * (1.0 - 1e-4)
    sp = all_idx[strategy == "speed"]
    scan = dv[sp, None] * frac
    scan = np.where(np.abs(scan) < np.abs(dv[sp, None]) - 1e-6, scan, 0.0)
    assert not _any_feasible(pk, sp, scan, np.zeros_like(scan)).any()
    hd = all_idx[strategy == "heading"]
    scan = dh[hd, None] * frac
    assert not _any_feasible(pk, hd, np.zeros_like(scan), scan).any()

    # priority: heading only when no speed change works, compound only when neither does
    full_v = np.linspace(-DV_MAX, DV_MAX, 225)[None, :]
    full_h = np.linspace(-DH_MAX, DH_MAX, 225)[None, :]
    later = all_idx[np.isin(strategy, ["heading", "compound", "infeasible"])]
    scan_v = np.maximum(full_v * np.ones((len(later), 1)), -pk["s"][later, None])
    assert not _any_feasible(pk, later, scan_v, np.zeros_like(scan_v)).any()
    last = all_idx[np.isin(strategy, ["compound", "infeasible"])]
    scan_h = full_h * np.ones((len(last), 1))
    assert not _any_feasible(pk, last, np.zeros_like(scan_h), scan_h).any()

    # compound optimality and infeasibility on a grid of the whole box plus a fine grid
    # around the solution: no feasible point is cheaper
    gv, gh = np.meshgrid(np.linspace(-DV_MAX, DV_MAX, 41), np.linspace(-DH_MAX, DH_MAX, 41))
    gv, gh = gv.ravel()[None, :], gh.ravel()[None, :]
    lv, lh = np.meshgrid(np.linspace(-1.0, 1.0, 15), np.linspace(-1.0, 1.0, 15))
    lv, lh = lv.ravel()[None, :], lh.ravel()[None, :]
    cp = all_idx[strategy == "compound"]
    grid_v = np.concatenate([gv * np.ones((len(cp), 1)), dv[cp, None] + 0.5 * lv], axis=1)
    grid_h = np.concatenate([gh * np.ones((len(cp), 1)), dh[cp, None] + 0.02 * lh], axis=1)
    grid_v = np.clip(grid_v, np.maximum(-DV_MAX, -pk["s"][cp, None]), DV_MAX)
    grid_h = np.clip(grid_h, -DH_MAX, DH_MAX)
    feas = _any_feasible(pk, cp, grid_v, grid_h)
    kinds = np.array([encs[i]["cost"] == "normalised" for i in cp])
    grid_cost = np.where(feas, _cost(kinds, grid_v, grid_h), np.inf).min(axis=1)
    ours = np.array([advs[i].cost for i in cp])
    assert np.all(ours <= grid_cost + 1e-6 * (1.0 + ours))
    inf_idx = all_idx[strategy == "infeasible"]
    box_v = np.maximum(gv * np.ones((len(inf_idx), 1)), -pk["s"][inf_idx, None])
    assert not _any_feasible(pk, inf_idx, box_v, gh * np.ones((len(inf_idx), 1))).any()


@pytest.mark.slow
def test_random_encounters_with_other_priorities() -> None:
    encs = _encounters(1000, seed=2023)
    pk = _pack(encs)
    idx = np.arange(len(encs))
    base = [
        resolve(
            OWN_P,
            e["v_own"],
            e["intruders"],
            radius_m=R,
            margin=e["margin"],
            lookahead_s=e["lookahead_s"],
        )
        for e in encs
    ]
    heading_first = [
        resolve(
            OWN_P,
            e["v_own"],
            e["intruders"],
            radius_m=R,
            margin=e["margin"],
            lookahead_s=e["lookahead_s"],
            priority=("heading", "speed", "compound"),
        )
        for e in encs
    ]
    compound_only = [
        resolve(
            OWN_P,
            e["v_own"],
            e["intruders"],
            radius_m=R,
            margin=e["margin"],
            lookahead_s=e["lookahead_s"],
            priority=("compound",),
        )
        for e in encs
    ]
    for b, hf, c in zip(base, heading_first, compound_only, strict=True):
        if b.strategy == "none":
            assert hf.strategy == "none" and c.strategy == "none"
            continue
        # heading-first picks heading whenever the default order found a heading solution,
        # and the same one; where it falls back to speed, the default order picked speed
        if b.strategy == "heading":
            assert hf.strategy == "heading" and hf.dheading_rad == pytest.approx(
                b.dheading_rad, abs=1e-12
            )
        if hf.strategy == "speed":
            assert b.strategy == "speed" and hf.dv_mps == pytest.approx(b.dv_mps, abs=1e-12)
        if b.strategy in ("compound", "infeasible"):
            assert hf.strategy == b.strategy
        # the compound optimum is never dearer than a pure change
        if c.strategy == "compound":
            assert c.cost <= b.cost + 1e-9 and c.cost <= hf.cost + 1e-9
        else:
            assert c.strategy == "infeasible" and b.strategy == "infeasible"
    strategies = Counter(hf.strategy for hf in heading_first)
    assert strategies["heading"] > 0 and strategies["speed"] > 0 and strategies["compound"] > 0
    # compound-only solutions clear every cone (brute force)
    sel = np.array([c.strategy == "compound" for c in compound_only])
    ci = idx[sel]
    W = np.array([compound_only[i].v_new_mps for i in ci])
    assert not _violates(
        pk["D"][ci],
        pk["V"][ci],
        pk["los"][ci],
        pk["valid"][ci],
        W[:, None, :],
        pk["r"][ci],
        pk["T"][ci],
    ).any()


# --- resolution methods behind the Resolver protocol ----------------------------------------


def _intruder_set(pairs: list[tuple[np.ndarray, np.ndarray]]) -> IntruderSet:
    return IntruderSet.of(
        [
            Intruder(k, (float(p[0]), float(p[1])), (float(v[0]), float(v[1])), 0.0, 0.0)
            for k, (p, v) in enumerate(pairs)
        ]
    )


def test_none_resolver_returns_the_command_unchanged() -> None:
    resolver = make_resolver(ResolutionMethod.NONE, ResolverConfig(radius_m=R))
    conflicts = [ConflictInfo(0, 100.0, 0.0, False)]
    adv = resolver.resolve(OWN_P, OWN_V, _intruder_set(HEADING_CASE), conflicts)
    assert adv.strategy is Strategy.NONE and adv.dv_mps == 0.0 and adv.dheading_rad == 0.0
    assert np.array_equal(adv.v_new_mps, OWN_V) and adv.conflict_indices == ()
    assert make_resolver("none", ResolverConfig()).resolve(
        OWN_P, OWN_V, _intruder_set(HEADING_CASE), conflicts, escalate_from=Strategy.SPEED
    ).strategy == "none"  # fmt: skip


def test_make_resolver_rejects_an_unknown_method_naming_the_allowed_ones() -> None:
    allowed = ", ".join(m.value for m in ResolutionMethod)
    with pytest.raises(ValueError, match=rf"method must be one of {allowed}, got 'bluesky'") as e:
        make_resolver("bluesky", ResolverConfig())
    assert all(name in str(e.value) for name in ("none", "paper", "mvp", "orca", "cooperative"))
    with pytest.raises(ValueError, match="cost"):
        make_resolver("paper", ResolverConfig(cost="cheap"))  # type: ignore[arg-type]
    assert isinstance(make_resolver("paper", ResolverConfig()), PaperResolver)


def test_paper_resolver_is_resolve_on_the_whole_cones() -> None:
    cfg = ResolverConfig(radius_m=R, margin=1.0, lookahead_s=300.0)
    conflicts = [ConflictInfo(0, 100.0, 0.0, False)]
    for case in (SPEED_CASE, COMPOUND_CASE):
        adv = PaperResolver(cfg).resolve(OWN_P, OWN_V, _intruder_set(case), conflicts)
        ref = resolve(OWN_P, OWN_V, case, radius_m=R, margin=1.0)
        assert (adv.strategy, adv.dv_mps, adv.dheading_rad) == (
            ref.strategy,
            ref.dv_mps,
            ref.dheading_rad,
        )


def test_paper_resolver_escalates_after_a_failed_strategy() -> None:
    resolver = PaperResolver(ResolverConfig(radius_m=R))
    assert resolver.priority(None) == ("speed", "heading", "compound")
    assert resolver.priority(Strategy.SPEED) == ("heading", "compound")
    assert resolver.priority(Strategy.COMPOUND) == ("speed", "heading", "compound")
    assert resolver.priority(Strategy.INFEASIBLE) == ("speed", "heading", "compound")
    conflicts = [ConflictInfo(0, 100.0, 0.0, False)]
    adv = resolver.resolve(
        OWN_P, OWN_V, _intruder_set(SPEED_CASE), conflicts, escalate_from=Strategy.SPEED
    )
    assert adv.strategy is not Strategy.SPEED


def _prefer_right_scalar(
    p_own: np.ndarray, v_from: np.ndarray, left: float, cfg: ResolverConfig, pairs: list
) -> float | None:
    """The first right turn of the 720-step grid that clears every whole cone, one by one."""
    speed = math.hypot(*v_from)
    heading = math.atan2(v_from[0], v_from[1])
    limit = min(RIGHT_TURN_ALLOWANCE * left + math.radians(2.0), cfg.dheading_max_rad)
    for dh in np.linspace(0.0, limit, 721)[1:]:
        v = np.array([speed * math.sin(heading + dh), speed * math.cos(heading + dh)])
        if all(
            detect(p_own, v, p, w, radius_m=cfg.radius_m * cfg.margin) is None for p, w in pairs
        ):
            return float(dh)
    return None


def test_prefer_right_finds_the_first_clear_turn_of_the_scalar_search() -> None:
    rng = np.random.default_rng(11)
    cfg = ResolverConfig(radius_m=R)
    resolver = PaperResolver(cfg)
    checked = replaced = 0
    for _ in range(60):
        n = int(rng.integers(1, 5))
        pairs = [
            (
                np.array([rng.uniform(-15_000, 15_000), rng.uniform(20_000, 60_000)]),
                167.0 * u(float(rng.uniform(120.0, 240.0))),
            )
            for _ in range(n)
        ]
        left = float(rng.uniform(0.01, 0.5))
        adv = Advisory(Strategy.HEADING, 0.0, -left, OWN_V, 0.0, Cost.PAPER, (0,), 0.0)
        P = np.array([p for p, _ in pairs])
        V = np.array([v for _, v in pairs])
        got = resolver.prefer_right(OWN_P, OWN_V, adv, P, V)
        want = _prefer_right_scalar(OWN_P, OWN_V, left, cfg, pairs)
        checked += 1
        if want is None:
            assert got is adv
        else:
            replaced += 1
            assert got.dheading_rad == want
            h = math.radians(0.0) + want
            assert tuple(got.v_new_mps) == (194.0 * math.sin(h), 194.0 * math.cos(h))
            assert got.cost == cfg.k2 * math.tan(want)
    assert checked == 60 and 0 < replaced < 60


def test_a_speed_range_keeps_speed_manoeuvres_to_it_and_nothing_else() -> None:
    """``speed_range_mps`` (the cooperative method's fallback, flown from a velocity that
    is not the cruise): a speed advisory ends inside the range; one the range does not
    touch is the same advisory to the bit; heading and compound advisories are the box's
    as before. Seeded random crossings, own at 20-60 m/s, the range +-8 m/s around a
    cruise 4-12 m/s away from the flown speed."""
    rng = np.random.default_rng(15)
    cfg = ResolverConfig(radius_m=1_000.0, margin=1.1, lookahead_s=300.0, dv_max_mps=8.0)
    paper = PaperResolver(cfg)
    moved = kept = 0
    for _ in range(1_000):
        speed = rng.uniform(20.0, 60.0)
        v_own = speed * u(rng.uniform(0.0, 360.0))
        bearing, dist = rng.uniform(0.0, 360.0), rng.uniform(2_000.0, 8_000.0)
        p_int = dist * u(bearing)
        v_int = rng.uniform(10.0, 60.0) * u(bearing + 180.0 + rng.uniform(-60.0, 60.0))
        case = _intruder_set([(p_int, v_int)])
        cruise = speed + rng.choice([-1.0, 1.0]) * rng.uniform(4.0, 12.0)
        lo, hi = max(0.0, cruise - 8.0), cruise + 8.0
        free = paper.resolve_against(OWN_P, v_own, case, case, None)
        kept_to = paper.resolve_against(OWN_P, v_own, case, case, None, speed_range_mps=(lo, hi))
        new_speed = float(np.hypot(*kept_to.v_new_mps))
        if kept_to.strategy is Strategy.SPEED:
            assert lo - 1e-9 <= new_speed <= hi + 1e-9
        free_speed = float(np.hypot(*free.v_new_mps))
        if free.strategy is not Strategy.SPEED or lo - 1e-9 <= free_speed <= hi + 1e-9:
            assert (kept_to.strategy, kept_to.dv_mps, kept_to.dheading_rad) == (
                free.strategy,
                free.dv_mps,
                free.dheading_rad,
            )
            kept += 1
        else:  # the free speed advisory is out of range: another speed, or the next strategy
            assert kept_to.strategy is not Strategy.SPEED or abs(kept_to.dv_mps) > abs(free.dv_mps)
            moved += 1
    assert moved > 20 and kept > 100  # both kinds of case were drawn
