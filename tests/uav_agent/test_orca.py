"""ORCA (uav_agent.resolution.orca): half-planes, the LPs, the velocity on 10,000 seeded cases."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import linprog

from uav_agent.resolution.orca import (
    HalfPlanes,
    OrcaInputError,
    heading_half_planes,
    linear_program_1,
    linear_program_2,
    linear_program_3,
    orca_half_planes,
    orca_velocity,
)

N_CASES = 10_000


def random_case(rng: np.random.Generator, crowded: bool):
    """Own at a random place with 1-8 neighbours (crowded: 5-10 close around, slow max)."""
    R = float(rng.uniform(10.0, 200.0))
    tau = float(rng.uniform(2.0, 60.0))
    po = rng.uniform(-1e4, 1e4, 2)
    smax = float(rng.uniform(5.0, 40.0))
    vo = rng.uniform(-1.0, 1.0, 2) * smax
    n = int(rng.integers(5, 11)) if crowded else int(rng.integers(1, 9))
    ang = rng.uniform(0.0, 2 * math.pi, n)
    rng_d = rng.uniform(0.6, 2.5, n) * R if crowded else rng.uniform(0.5, 12.0, n) * R
    P = po + np.column_stack([np.cos(ang), np.sin(ang)]) * rng_d[:, None]
    V = rng.uniform(-1.0, 1.0, (n, 2)) * smax
    if crowded:  # neighbours heading at own
        V = (po - P) / rng_d[:, None] * rng.uniform(0.2, 1.0, (n, 1)) * smax
    pref = rng.uniform(-1.2, 1.2, 2) * smax
    return po, vo, pref, P, V, R, tau, smax


def max_violation(planes: HalfPlanes, v, first: int = 0) -> float:
    viol = planes.violation(v)[first:]
    return float(np.max(viol)) if viol.size else -math.inf


def lp3_bounds(
    planes: HalfPlanes, n_fixed: int, radius: float, k: int = 720
) -> tuple[float, float]:
    """min over |v| <= radius, hard lines, of the max soft violation, bracketed by polygons.

    The circle is replaced by the circumscribed (lower bound) and the inscribed (upper
    bound) regular k-gon; each is an ordinary LP in (vx, vy, t) for scipy.
    """
    out = []
    theta = np.arange(k) * 2 * math.pi / k
    for r_poly in (radius / math.cos(math.pi / k), radius):
        rows, rhs = [], []
        for i in range(len(planes)):
            (px, py), (dx, dy) = planes.point[i], planes.direction[i]
            rows.append([dy, -dx, 0.0 if i < n_fixed else -1.0])
            rhs.append(dy * px - dx * py)
        for th in theta:
            rows.append([math.cos(th), math.sin(th), 0.0])
            rhs.append(r_poly * math.cos(math.pi / k))
        res = linprog(
            [0.0, 0.0, 1.0],
            A_ub=np.array(rows),
            b_ub=np.array(rhs),
            bounds=[(None, None), (None, None), (None, None)],
            method="highs",
        )
        assert res.status == 0, res.message
        out.append(float(res.x[2]))
    return out[0], out[1]


def test_orca_velocity_meets_every_half_plane_or_is_the_lp3_optimum() -> None:
    rng = np.random.default_rng(20260522)
    n_feasible = n_infeasible = n_checked_lp = n_floor = 0
    for case in range(N_CASES):
        crowded = case % 3 == 0
        po, vo, pref, P, V, R, tau, smax = random_case(rng, crowded)
        boxed = case % 4 == 1
        kw = {"dv_max_mps": 8.0, "dheading_max_rad": math.radians(40.0)} if boxed else {}
        res = orca_velocity(po, vo, pref, P, V, radius_m=R, tau_s=tau, speed_max_mps=smax, **kw)
        s = math.hypot(*vo)
        radius = min(smax, s + 8.0) if boxed else smax
        scale = smax + float(np.max(np.hypot(V[:, 0], V[:, 1]))) + R / min(tau, 0.5)
        v = res.v_lp_mps
        if res.speed_floor_applied:
            n_floor += 1
            assert boxed and math.hypot(*res.v_new_mps) == pytest.approx(s - 8.0)
            assert math.hypot(*v) < s - 8.0
        else:
            assert np.array_equal(res.v_new_mps, v)
        assert math.hypot(*v) <= radius + 1e-9 * scale
        if res.n_fixed:
            assert np.all(res.half_planes.violation(v)[: res.n_fixed] <= 1e-9 * scale)
        if res.lp2_feasible:
            n_feasible += 1
            assert max_violation(res.half_planes, v) <= 1e-9 * scale, case
        else:
            n_infeasible += 1
            if n_checked_lp < 300:
                lo, hi = lp3_bounds(res.half_planes, res.n_fixed, radius)
                got = max_violation(res.half_planes, v, res.n_fixed)
                assert lo - 1e-9 * scale <= got <= hi + 1e-9 * scale, (case, lo, got, hi)
                assert got > 0.0
                n_checked_lp += 1
    assert n_feasible > 0.5 * N_CASES
    assert n_infeasible > 300 and n_checked_lp == 300
    assert n_floor > 0


def test_lp2_optimum_is_the_projection_on_a_random_sample() -> None:
    # the LP-2 result is the nearest permitted point to v_pref iff the KKT condition holds:
    # v_pref - v is a non-negative combination of the outward normals of the active
    # constraints (lines and speed circle); scipy's linprog finds such a combination
    rng = np.random.default_rng(5)
    checked = 0
    for _ in range(500):
        po, vo, pref, P, V, R, tau, smax = random_case(rng, False)
        res = orca_velocity(po, vo, pref, P, V, radius_m=R, tau_s=tau, speed_max_mps=smax)
        if not res.lp2_feasible:
            continue
        v = res.v_new_mps
        g = pref - v
        if np.linalg.norm(g) < 1e-9:
            continue
        viol = res.half_planes.violation(v)
        active = np.abs(viol) <= 1e-7 * smax
        normals = [np.array([d[1], -d[0]]) for d in res.half_planes.direction[active]]  # outward
        if abs(math.hypot(*v) - smax) <= 1e-9 * smax:
            normals.append(v / smax)
        assert normals, "v differs from v_pref but no constraint is active"
        A = np.array(normals).T
        coef, *_ = np.linalg.lstsq(A, g, rcond=None)
        nnls = linprog(
            np.zeros(A.shape[1]),
            A_eq=A,
            b_eq=g,
            bounds=[(0, None)] * A.shape[1],
            method="highs",
        )
        assert nnls.status == 0, (coef, g)
        checked += 1
    assert checked > 100


def test_two_agents_head_on_each_take_half() -> None:
    kw = {"radius_m": 50.0, "tau_s": 30.0, "speed_max_mps": 20.0}
    a = orca_velocity([0.0, 0.0], [0.0, 10.0], [0.0, 10.0], [[0.0, 200.0]], [[0.0, -10.0]], **kw)
    b = orca_velocity([0.0, 200.0], [0.0, -10.0], [0.0, -10.0], [[0.0, 0.0]], [[0.0, 10.0]], **kw)
    assert a.lp2_feasible and b.lp2_feasible
    assert a.v_new_mps == pytest.approx(-b.v_new_mps, abs=1e-12)
    assert a.v_new_mps[0] > 0.0 and b.v_new_mps[0] < 0.0  # both turn right
    # the new relative velocity is exactly on the boundary of the truncated cone: each
    # changed by half of u; the full u would be the sum of both changes
    dv_a = a.v_new_mps - np.array([0.0, 10.0])
    dv_b = b.v_new_mps - np.array([0.0, -10.0])
    u = dv_a - dv_b
    w_new = np.array([0.0, 20.0]) + u  # own relative to the other, after both manoeuvres
    d = np.array([0.0, 200.0])
    miss = abs(d[0] * w_new[1] - d[1] * w_new[0]) / np.linalg.norm(w_new)
    assert miss == pytest.approx(50.0, rel=1e-12)
    # with share=1 (the other does not avoid) own alone takes all of u
    full = orca_velocity(
        [0.0, 0.0], [0.0, 10.0], [0.0, 10.0], [[0.0, 200.0]], [[0.0, -10.0]], share=1.0, **kw
    )
    assert full.v_new_mps - np.array([0.0, 10.0]) == pytest.approx(u, abs=1e-12)


def test_half_plane_cases_cut_off_circle_legs_and_collision() -> None:
    # cut-off circle: closing at 19 m/s on an intruder 100 m ahead, tau 5 s: collision
    # before tau, the nearest boundary point is on the cut-off circle (centre d / tau =
    # (0, 20), radius R / tau = 2): own must slow to 18 m/s (share 1)
    hp = orca_half_planes([0, 0], [0, 19], [[0, 100]], [[0, 0]], radius_m=10, tau_s=5, share=1.0)
    assert hp.point[0] == pytest.approx([0.0, 18.0])
    assert np.linalg.norm(hp.point[0] - np.array([0.0, 20.0])) == pytest.approx(2.0)
    assert hp.violation([0.0, 19.0])[0] > 0.0  # the current velocity is forbidden
    assert hp.violation([5.0, 18.0])[0] == pytest.approx(0.0, abs=1e-12)
    assert hp.violation([0.0, 17.0])[0] < 0.0
    # outside the obstacle (collision only after tau) the current velocity stays permitted
    hp = orca_half_planes([0, 0], [0, 1], [[0, 100]], [[0, 0]], radius_m=10, tau_s=5)
    assert hp.violation([0.0, 1.0])[0] < 0.0
    # legs: closing fast from far away; the line passes through v_own + u on the leg
    hp = orca_half_planes(
        [0, 0], [1, 20], [[0, 1000]], [[0, 0]], radius_m=100, tau_s=100, share=1.0
    )
    p = hp.point[0]
    miss = abs(1000.0 * p[0]) / np.linalg.norm(p)  # d = (0, 1000): |cross(d, p)| / |p|
    assert miss == pytest.approx(100.0)
    assert hp.violation([1.0, 20.0])[0] > 0.0
    # collision (inside R): separate within one time step
    hp = orca_half_planes(
        [0, 0], [0, 0], [[0, 5]], [[0, 0]], radius_m=10, tau_s=10, time_step_s=0.5
    )
    assert hp.violation([0.0, -5.0])[0] <= 0.0 and hp.violation([0.0, 0.0])[0] > 0.0
    # degenerate: same position, zero velocities: finite line
    hp = orca_half_planes([0, 0], [0, 0], [[0, 0]], [[0, 0]], radius_m=10, tau_s=10)
    assert np.all(np.isfinite(hp.point)) and np.all(np.isfinite(hp.direction))


def _planes(points, directions) -> HalfPlanes:
    d = np.asarray(directions, dtype=float)
    d = d / np.linalg.norm(d, axis=1)[:, None]
    return HalfPlanes(np.asarray(points, dtype=float), d)


def test_linear_program_1_and_2() -> None:
    # permitted is the left side: y >= 1 (direction +x through (0, 1)), x >= 2 (direction
    # -y through (2, 0))
    planes = _planes([[0.0, 1.0], [2.0, 0.0]], [[1.0, 0.0], [0.0, -1.0]])
    v, fail = linear_program_2(planes, 10.0, np.array([0.0, 0.0]))
    assert fail == 2 and v == pytest.approx([2.0, 1.0])
    v, fail = linear_program_2(planes, 10.0, np.array([5.0, 5.0]))  # already permitted
    assert fail == 2 and v == pytest.approx([5.0, 5.0])
    v, fail = linear_program_2(planes, 10.0, np.array([20.0, 0.0]))  # circle and y >= 1
    assert fail == 2 and v == pytest.approx([math.sqrt(99.0), 1.0])
    # infeasible with the circle: y >= 11
    bad = _planes([[0.0, 1.0], [0.0, 11.0]], [[1.0, 0.0], [1.0, 0.0]])
    v, fail = linear_program_2(bad, 10.0, np.array([0.0, 0.0]))
    assert fail == 1 and v == pytest.approx([0.0, 1.0])
    # LP-1 on line 1 (x >= 2) within line 0 (y >= 1), nearest (0, -5): (2, 1)
    r = linear_program_1(planes, 1, 10.0, np.array([0.0, -5.0]), False)
    assert r is not None and r == pytest.approx([2.0, 1.0])
    # direction optimisation along +y on line 1: top of the circle, (2, sqrt(96))
    r = linear_program_1(planes, 1, 10.0, np.array([0.0, 1.0]), True)
    assert r is not None and r == pytest.approx([2.0, math.sqrt(96.0)])
    # parallel, opposite, disjoint: y >= 1 and y <= 0
    par = _planes([[0.0, 1.0], [0.0, 0.0]], [[1.0, 0.0], [-1.0, 0.0]])
    assert linear_program_1(par, 1, 10.0, np.array([0.0, 0.0]), False) is None


def test_linear_program_3_minimises_the_largest_violation() -> None:
    # y >= 1 and y <= -1: the best is y = 0, violation 1 for both
    planes = _planes([[0.0, 1.0], [0.0, -1.0]], [[1.0, 0.0], [-1.0, 0.0]])
    v, fail = linear_program_2(planes, 10.0, np.array([3.0, 0.5]))
    assert fail == 1
    v = linear_program_3(planes, 0, fail, 10.0, v)
    assert v[1] == pytest.approx(0.0, abs=1e-12)
    assert max_violation(planes, v) == pytest.approx(1.0)
    # three lines forming an empty triangle (x >= 1, y >= 1, x + y <= 1): optimum is at the
    # centre of the inverted triangle, violation 1/(2 + sqrt 2) ... check against linprog
    tri = _planes([[1.0, 0.0], [0.0, 1.0], [1.0, 0.0]], [[0.0, -1.0], [1.0, 0.0], [-1.0, 1.0]])
    v, fail = linear_program_2(tri, 10.0, np.array([0.0, 0.0]))
    assert fail < 3
    v = linear_program_3(tri, 0, fail, 10.0, v)
    lo, hi = lp3_bounds(tri, 0, 10.0)
    assert lo - 1e-12 <= max_violation(tri, v) <= hi + 1e-12
    # hard lines stay met: x <= -5 hard, y >= 1 and y <= -1 soft
    hard = _planes([[-5.0, 0.0], [0.0, 1.0], [0.0, -1.0]], [[0.0, 1.0], [1.0, 0.0], [-1.0, 0.0]])
    v, fail = linear_program_2(hard, 10.0, np.array([0.0, 0.0]))
    v = linear_program_3(hard, 1, fail, 10.0, v)
    assert v[0] <= -5.0 + 1e-12 and v[1] == pytest.approx(0.0, abs=1e-12)


def test_box_heading_limits_and_speed_floor() -> None:
    hp = heading_half_planes(0.0, math.radians(30.0))  # north +- 30 deg
    assert np.all(hp.violation([0.0, 10.0]) <= 0.0)
    assert np.all(hp.violation([10.0 * math.sin(0.5), 10.0 * math.cos(0.5)]) <= 0.0)
    assert hp.violation([10.0, 10.0])[0] > 0.0  # 45 deg right: beyond h + 30
    assert hp.violation([-10.0, 10.0])[1] > 0.0  # 45 deg left
    # a preferred velocity due east is clipped to heading 30 deg
    res = orca_velocity(
        [0, 0], [0, 10], [10, 0], np.zeros((0, 2)), np.zeros((0, 2)),
        radius_m=10, tau_s=10, speed_max_mps=20, dheading_max_rad=math.radians(30.0),
    )  # fmt: skip
    assert math.degrees(math.atan2(*res.v_new_mps)) == pytest.approx(30.0)
    # a stop is not allowed with dv_max 4 around s = 10: scaled up to 6 m/s along itself
    res = orca_velocity(
        [0, 0], [0, 10], [0, 1], np.zeros((0, 2)), np.zeros((0, 2)),
        radius_m=10, tau_s=10, speed_max_mps=20, dv_max_mps=4.0,
    )  # fmt: skip
    assert res.speed_floor_applied and res.v_new_mps == pytest.approx([0.0, 6.0])
    # the upper bound is the circle min(speed_max, s + dv_max)
    res = orca_velocity(
        [0, 0], [0, 10], [0, 30], np.zeros((0, 2)), np.zeros((0, 2)),
        radius_m=10, tau_s=10, speed_max_mps=20, dv_max_mps=4.0,
    )  # fmt: skip
    assert res.v_new_mps == pytest.approx([0.0, 14.0])


def test_bad_input_is_a_named_value_error() -> None:
    with pytest.raises(OrcaInputError, match="tau_s"):
        orca_half_planes([0, 0], [0, 1], [[1, 1]], [[0, 0]], radius_m=1.0, tau_s=0.0)
    with pytest.raises(ValueError, match="share"):
        orca_half_planes([0, 0], [0, 1], [[1, 1]], [[0, 0]], radius_m=1.0, tau_s=1.0, share=0.0)
    with pytest.raises(OrcaInputError, match="speed_max_mps"):
        orca_velocity(
            [0, 0], [0, 1], [0, 1], [[1, 1]], [[0, 0]], radius_m=1, tau_s=1, speed_max_mps=-1
        )
    with pytest.raises(OrcaInputError, match="p_int"):
        orca_half_planes([0, 0], [0, 1], [[1, 1, 1, 1]], [[0, 0, 0, 0]], radius_m=1.0, tau_s=1.0)


def test_matches_rvo2_python_bindings_on_random_cases() -> None:
    """Against RVO2 itself (pyrvo, float32), when it is installed: same new velocity."""
    pyrvo = pytest.importorskip(
        "pyrvo",
        reason="pyrvo (RVO2's Python bindings) is not installed; "
        "pip install pyrvo==0.4.3 into a separate venv to run this comparison",
    )
    rng = np.random.default_rng(99)
    worst = 0.0
    compared = n_lp3 = 0
    for case in range(500):
        po, vo, pref, P, V, R, tau, smax = random_case(rng, case % 3 == 0)
        dt = 0.5
        sim = pyrvo.RVOSimulator()
        sim.set_time_step(dt)
        n = len(P)
        # RVO2 sees positions relative to own (float32), radius R/2 each: combined R
        origin = po
        sim.add_agent(
            tuple(po - origin), 1e7, n + 1, tau, tau, R / 2, smax, tuple(vo)
        )  # fmt: skip
        for j in range(n):
            sim.add_agent(tuple(P[j] - origin), 1e7, n + 1, tau, tau, R / 2, 1e6, tuple(V[j]))
            sim.set_agent_pref_velocity(j + 1, tuple(V[j]))
        sim.set_agent_pref_velocity(0, tuple(pref))
        sim.do_step()
        theirs = np.array(sim.get_agent_velocity(0).to_tuple())
        ours = orca_velocity(
            po, vo, pref, P, V, radius_m=R, tau_s=tau, speed_max_mps=smax, time_step_s=dt
        )
        if ours.lp2_feasible:
            # the LP-2 optimum is unique: the same point up to RVO2's float32 rounding
            err = float(np.linalg.norm(theirs - ours.v_new_mps)) / smax
            worst = max(worst, err)
            assert err <= 1e-3, (case, theirs, ours.v_new_mps)
        else:
            # LP-3: the same least maximum violation (RVO2's float32 point can stray off the
            # speed circle by its rounding when the lines are far out)
            mine = max_violation(ours.half_planes, ours.v_new_mps)
            rvo = max_violation(ours.half_planes, theirs)
            assert abs(mine - rvo) <= 1e-3 * (1.0 + abs(rvo)), (case, mine, rvo)
            n_lp3 += 1
        compared += 1
    assert compared == 500 and n_lp3 > 10
