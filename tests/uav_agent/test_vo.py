"""Tests of uav_agent.vo: the velocity-obstacle cone test, its conventions and the vertical test."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from uav_agent import vo
from uav_agent.vo import Conflict, detect, detect_3d, detect_many, vertical_conflict

R = 10_000.0  # the paper's protected radius, m


def u(heading_deg: float) -> np.ndarray:
    """Unit vector of a track, clockwise from north."""
    h = math.radians(heading_deg)
    return np.array([math.sin(h), math.cos(h)])


# --- geometries -------------------------------------------------------------------------


def test_head_on_is_a_conflict_with_textbook_times() -> None:
    c = detect([0, 0], [0, 194], [0, 50_000], [0, -167], radius_m=R)
    assert isinstance(c, Conflict)
    assert not c.los
    closing = 194 + 167
    assert c.t_cpa_s == pytest.approx(50_000 / closing)
    assert c.miss_m == pytest.approx(0.0, abs=1e-9)
    assert c.eps_rad == pytest.approx(0.0, abs=1e-12)
    assert c.beta_rad == pytest.approx(math.asin(0.2))
    assert c.t_in_s == pytest.approx(40_000 / closing)
    assert c.t_out_s == pytest.approx(60_000 / closing)
    assert c.range_m == pytest.approx(50_000)


def test_head_on_with_lateral_offset_beyond_radius_is_clear() -> None:
    assert detect([0, 0], [0, 194], [10_500, 50_000], [0, -167], radius_m=R) is None
    c = detect([0, 0], [0, 194], [9_500, 50_000], [0, -167], radius_m=R)
    assert c is not None and c.miss_m == pytest.approx(9_500)


def test_crossing_collision_course_and_crossing_behind() -> None:
    # both would reach (0, 194 * 200) at t = 200 s
    p_int = [167 * 200.0, 194 * 200.0]
    c = detect([0, 0], 194 * u(0), p_int, 167 * u(270), radius_m=R)
    assert c is not None
    assert c.t_cpa_s == pytest.approx(200.0)
    assert c.miss_m == pytest.approx(0.0, abs=1e-6)
    # the intruder 100 km further east crosses far behind: no conflict
    assert detect([0, 0], 194 * u(0), [133_400, 38_800], 167 * u(270), radius_m=R) is None


def test_overtaking() -> None:
    c = detect([0, 0], [0, 194], [0, 30_000], [0, 167], radius_m=R)
    assert c is not None
    assert c.t_cpa_s == pytest.approx(30_000 / 27)
    assert c.t_in_s == pytest.approx(20_000 / 27)
    # the same overtake with 12 km of lateral offset never comes within 10 km
    assert detect([0, 0], [0, 194], [12_000, 30_000], [0, 167], radius_m=R) is None


def test_diverging_is_clear_and_reports_the_current_range_as_miss() -> None:
    assert detect([0, 0], [0, 194], [0, -30_000], [0, -167], radius_m=R) is None
    det = detect_many([0, 0], [0, 194], [[0, -30_000]], [[0, -167]], radius_m=R)
    assert det.t_cpa_s[0] == 0.0
    assert det.miss_m[0] == pytest.approx(30_000)
    assert det.eps_rad[0] == pytest.approx(math.pi)


def test_parallel_same_velocity_is_clear_outside_and_los_inside() -> None:
    assert detect([0, 0], [0, 194], [15_000, 0], [0, 194], radius_m=R) is None
    c = detect([0, 0], [0, 194], [5_000, 0], [0, 194], radius_m=R)
    assert c is not None and c.los
    assert c.t_out_s == math.inf
    assert math.isnan(c.eps_rad)


def test_zero_relative_velocity_is_no_conflict_unless_los() -> None:
    assert detect([0, 0], [100, 50], [0, 20_000], [100, 50], radius_m=R) is None
    assert detect([0, 0], [0, 0], [0, 20_000], [0, 0], radius_m=R) is None
    c = detect([0, 0], [0, 0], [0, 2_000], [0, 0], radius_m=R)
    assert c is not None and c.los and c.t_cpa_s == 0.0 and c.miss_m == pytest.approx(2_000)


def test_loss_of_separation_closing_and_diverging() -> None:
    closing = detect([0, 0], [0, 194], [3_000, 4_000], [0, 0], radius_m=R, lookahead_s=1.0)
    assert closing is not None and closing.los
    assert closing.t_in_s == 0.0
    assert closing.t_cpa_s == pytest.approx(4_000 / 194)
    assert closing.miss_m == pytest.approx(3_000)
    # back to R when |(3000, 4000 - 194 t)| = 10 km
    assert closing.t_out_s == pytest.approx((4_000 + math.sqrt(R**2 - 3_000**2)) / 194)
    diverging = detect([0, 0], [0, -194], [3_000, 4_000], [0, 0], radius_m=R)
    assert diverging is not None and diverging.los
    assert diverging.t_cpa_s == 0.0 and diverging.miss_m == pytest.approx(5_000)


@pytest.mark.parametrize("scale", [1.0, 2.0**11, 2.0**-3])
def test_cone_boundary_is_not_a_conflict(scale: float) -> None:
    # d = 5, R = 3: the edges are at asin(3/5); v_rel = (3, 4) lies exactly on the right
    # edge (all numbers exact in binary, so the test is exact, not approximate)
    d = [0.0, 5.0 * scale]
    r = 3.0 * scale
    assert detect([0, 0], [3, 4], d, [0, 0], radius_m=r) is None
    assert detect([0, 0], [-3, 4], d, [0, 0], radius_m=r) is None
    assert detect([0, 0], [3, 4 + 1e-9], d, [0, 0], radius_m=r) is not None
    assert detect([0, 0], [3, 4 - 1e-9], d, [0, 0], radius_m=r) is None
    # the same boundary reached through the intruder's velocity (v_rel = v_own - v_int)
    assert detect([0, 0], [0, 0], d, [-3, -4], radius_m=r) is None


def test_exactly_at_the_radius_is_not_los_and_conflicts_only_when_closing() -> None:
    assert detect([0, 0], [0, 10], [0, 3], [0, 0], radius_m=3) == Conflict(
        t_cpa_s=0.3, miss_m=0.0, eps_rad=0.0, beta_rad=math.pi / 2, los=False,
        t_in_s=0.0, t_out_s=0.6, range_m=3.0,
    )  # fmt: skip
    assert detect([0, 0], [0, -10], [0, 3], [0, 0], radius_m=3) is None
    assert detect([0, 0], [10, 0], [0, 3], [0, 0], radius_m=3) is None


def test_lookahead_truncates_on_the_entry_time() -> None:
    # closing at 361 m/s from 50 km: t_in = 110.80 s, t_cpa = 138.50 s
    args = ([0, 0], [0, 194], [0, 50_000], [0, -167])
    assert detect(*args, radius_m=R, lookahead_s=110.0) is None
    c = detect(*args, radius_m=R, lookahead_s=111.0)
    assert c is not None and c.t_in_s < 111.0 < c.t_cpa_s
    # exact case: D = 5, v_rel = 1, R = 3: entry at exactly t = 2 s is not a conflict
    assert detect([0, 0], [0, 1], [0, 5], [0, 0], radius_m=3, lookahead_s=2.0) is None
    assert detect([0, 0], [0, 1], [0, 5], [0, 0], radius_m=3, lookahead_s=2.0 + 1e-9) is not None
    # loss of separation ignores the look-ahead
    assert detect([0, 0], [0, -1], [0, 1], [0, 0], radius_m=3, lookahead_s=1e-3) is not None


# --- agreement with the closed-form closest-approach test --------------------------------


def _closed_form(
    p_own: np.ndarray, v_own: np.ndarray, p_int: np.ndarray, v_int: np.ndarray, r: float, T: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """tcpa = -r.v/|v|^2 in relative coordinates (own w.r.t. intruder), dcpa, t_in, margin."""
    rel_p = p_own - p_int
    rel_v = v_own - v_int
    vv = np.sum(rel_v**2, axis=1)
    tcpa = -np.sum(rel_p * rel_v, axis=1) / vv
    dcpa = np.linalg.norm(rel_p + rel_v * tcpa[:, None], axis=1)
    half = np.sqrt(np.maximum(r**2 - dcpa**2, 0.0) / vv)
    t_in = tcpa - half
    d = np.linalg.norm(rel_p, axis=1)
    expected = (d < r) | ((tcpa > 0) & (dcpa < r) & (t_in < T))
    # distance of each case from a decision boundary (relative), to skip rounding ties
    near = (
        (np.abs(dcpa - r) < 1e-7 * r)
        | (np.abs(d - r) < 1e-7 * r)
        | (np.abs(t_in - T) < 1e-7 * max(T, 1.0))
        | (np.abs(tcpa) < 1e-7)
    )
    return expected, tcpa, dcpa, t_in, near


@pytest.mark.parametrize("lookahead_s", [math.inf, 300.0, 60.0])
def test_detect_agrees_with_closed_form_cpa_on_random_cases(lookahead_s: float) -> None:
    rng = np.random.default_rng(20230406)
    n = 4000
    p_own = rng.uniform(-50_000, 50_000, (n, 2))
    p_int = p_own + rng.uniform(-60_000, 60_000, (n, 2))
    v_own = rng.uniform(-250, 250, (n, 2))
    # half the intruders aimed near own, so that both outcomes are frequent
    v_int = rng.uniform(-250, 250, (n, 2))
    aim = rng.uniform(size=n) < 0.5
    # v_rel = D / t_hit + noise: a closest approach some 20-400 s ahead
    t_hit = rng.uniform(20, 400, (n, 1))
    aimed = v_own - (p_int - p_own) / t_hit + rng.normal(0, 20, (n, 2))
    v_int[aim] = aimed[aim]
    expected, tcpa, dcpa, t_in, near = _closed_form(p_own, v_own, p_int, v_int, R, lookahead_s)
    det = detect_many(p_own, v_own, p_int, v_int, radius_m=R, lookahead_s=lookahead_s)
    keep = ~near
    assert keep.sum() > 0.99 * n
    assert 0.1 < expected[keep].mean() < 0.9  # both outcomes well represented
    np.testing.assert_array_equal(det.conflict[keep], expected[keep])
    future = keep & (tcpa > 0)
    np.testing.assert_allclose(det.t_cpa_s[future], tcpa[future], rtol=1e-9)
    np.testing.assert_allclose(det.miss_m[future], dcpa[future], rtol=1e-7, atol=1e-6)
    inside = keep & (tcpa > 0) & (dcpa < R) & ~det.los
    np.testing.assert_allclose(det.t_in_s[inside], t_in[inside], rtol=1e-7, atol=1e-7)
    # the cone test read the paper's way: eps (arccos of the normalised dot) < beta
    cos_eps = np.sum((p_int - p_own) * (v_own - v_int), axis=1) / (
        np.linalg.norm(p_int - p_own, axis=1) * np.linalg.norm(v_own - v_int, axis=1)
    )
    eps = np.arccos(np.clip(cos_eps, -1, 1))
    np.testing.assert_allclose(det.eps_rad[keep], eps[keep], atol=1e-6)
    out = keep & ~det.los
    beta = np.arcsin(np.minimum(R / np.linalg.norm(p_int - p_own, axis=1), 1.0))
    cone = eps < beta
    if math.isinf(lookahead_s):
        np.testing.assert_array_equal(det.conflict[out], cone[out])
    else:
        assert not np.any(det.conflict[out] & ~cone[out])  # truncation only removes
    # scalar detect agrees with the vectorised one
    for i in range(0, n, 97):
        c = detect(p_own[i], v_own[i], p_int[i], v_int[i], radius_m=R, lookahead_s=lookahead_s)
        assert (c is not None) == bool(det.conflict[i])
        if c is not None:
            assert c == det.at(i)


def test_detect_many_broadcasts_candidates_against_intruders() -> None:
    rng = np.random.default_rng(7)
    P = rng.uniform(-40_000, 40_000, (5, 2))
    V = rng.uniform(-200, 200, (5, 2))
    W = rng.uniform(-200, 200, (7, 2))
    det = detect_many([0, 0], W[:, None, :], P, V, radius_m=R, lookahead_s=300)
    assert det.conflict.shape == (7, 5)
    mask = vo.conflict_mask([0, 0], W[:, None, :], P, V, radius_m=R, lookahead_s=300)
    np.testing.assert_array_equal(mask, det.conflict)
    for m in range(7):
        for k in range(5):
            c = detect([0, 0], W[m], P[k], V[k], radius_m=R, lookahead_s=300)
            assert (c is not None) == bool(det.conflict[m, k])


def test_min_range_within_lookahead() -> None:
    r = vo.min_range_m([0, 0], [0, 194], [[3_000, 50_000]], [[0, -167]])
    assert r[0] == pytest.approx(3_000)
    # within 10 s the pair closes by only 3610 m
    r = vo.min_range_m([0, 0], [0, 194], [[0, 50_000]], [[0, -167]], lookahead_s=10.0)
    assert r[0] == pytest.approx(50_000 - 3_610)


def test_bad_input_raises_value_error_naming_the_range() -> None:
    with pytest.raises(ValueError, match="radius_m"):
        detect([0, 0], [0, 1], [0, 5], [0, 0], radius_m=0.0)
    with pytest.raises(ValueError, match="lookahead_s"):
        detect([0, 0], [0, 1], [0, 5], [0, 0], radius_m=1.0, lookahead_s=0.0)
    with pytest.raises(ValueError, match="2-vector"):
        detect([0, 0, 0], [0, 1], [0, 5], [0, 0], radius_m=1.0)
    with pytest.raises(ValueError, match="last axis"):
        detect_many([0, 0], [0, 1], [[0, 5, 1]], [[0, 0, 1]], radius_m=1.0)


# --- vertical and 3-D ------------------------------------------------------------------


def test_vertical_conflict_cases() -> None:
    def vc(dz0: float, vz_rel: float, window: tuple[float, float]) -> bool:
        return vertical_conflict(0.0, 0.0, dz0, vz_rel, vertical_sep_m=300.0, t_window_s=window)

    assert vc(0.0, 0.0, (0.0, 100.0))  # co-altitude
    assert not vc(500.0, 0.0, (0.0, 100.0))  # level, separated
    assert not vc(300.0, 0.0, (0.0, 100.0))  # exactly the separation: separated
    assert vc(500.0, -5.0, (50.0, 100.0))  # descends into the band at t = 40 s
    assert not vc(500.0, -5.0, (0.0, 39.0))  # ... but not before 40 s
    assert vc(1_000.0, -20.0, (60.0, 70.0))  # crosses at 50 s, still within 300 m by 65 s
    assert not vc(1_000.0, -20.0, (70.0, 80.0))  # gone through the band before the window
    assert vc(-2_000.0, 1.0, (0.0, math.inf))  # open window
    assert not vc(-2_000.0, -1.0, (0.0, math.inf))  # diverging
    assert vertical_conflict(1_000.0, -10.0, 1_200.0, 0.0, vertical_sep_m=300, t_window_s=(0, 1))
    with pytest.raises(ValueError, match="t0 <= t1"):
        vc(0.0, 0.0, (5.0, 1.0))
    with pytest.raises(ValueError, match="vertical_sep_m"):
        vertical_conflict(0, 0, 0, 0, vertical_sep_m=0.0, t_window_s=(0, 1))


def test_detect_3d_combines_the_horizontal_window_with_the_vertical_test() -> None:
    own_p, own_v = [0, 0, 3_000], [0, 194, 0]
    # horizontal head-on, window [110.8, 166.2] s
    level_sep = detect_3d(
        own_p, own_v, [0, 50_000, 3_500], [0, -167, 0], radius_m=R, vertical_sep_m=300
    )
    assert level_sep is None
    co_alt = detect_3d(
        own_p, own_v, [0, 50_000, 3_100], [0, -167, 0], radius_m=R, vertical_sep_m=300
    )
    assert co_alt is not None and not co_alt.los
    # descending through own altitude after the horizontal window: no conflict
    late = detect_3d(
        own_p, own_v, [0, 50_000, 5_000], [0, -167, -5], radius_m=R, vertical_sep_m=300
    )
    assert late is None
    # descending into the band (t = 340 s) before the window ends: conflict
    early = detect_3d(
        own_p, own_v, [0, 50_000, 3_400], [0, -167, -1.5], radius_m=R, vertical_sep_m=300
    )
    assert early is not None
    # horizontal LoS, vertically separated now but climbing into the band: a conflict, not LoS
    climbing = detect_3d(
        own_p, own_v, [0, 5_000, 3_500], [0, 194, -10], radius_m=R, vertical_sep_m=300
    )
    assert climbing is not None and not climbing.los
    inside = detect_3d(own_p, own_v, [0, 5_000, 3_100], [0, 194, 0], radius_m=R, vertical_sep_m=300)
    assert inside is not None and inside.los
    # the look-ahead ends the window: the band is reached only at t = 200 s
    assert (
        detect_3d(
            own_p, own_v, [0, 5_000, 3_500], [0, 194, -1], radius_m=R, vertical_sep_m=300,
            lookahead_s=100,
        )
        is None
    )  # fmt: skip


def test_core_modules_do_not_import_zenoh() -> None:
    root = Path(vo.__file__).parent
    paths = [root / "vo.py", root / "detection.py", *sorted((root / "resolution").glob("*.py"))]
    assert len(paths) > 3
    for path in paths:
        name = str(path.relative_to(root))
        tree = ast.parse(path.read_text())
        imported = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                imported |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module:
                imported.add(node.module.split(".")[0])
        assert "zenoh" not in imported, name
        assert imported <= {
            "__future__",
            "math",
            "dataclasses",
            "collections",
            "enum",  # StrEnum names of the resolution package
            "typing",  # the Resolver protocol
            "numpy",
            "uav_agent",
        }
