"""The scenario library: every file loads, and each says truthfully what it produces.

The facts written in the YAML headers (closest approaches, look-ahead entry times,
which strategy the priority rule selects) are recomputed here from the files, on
straight-line flight, so a header that drifts from its file fails a test.

Strategy selection is checked twice: by a brute-force search over the (dv, dheading)
box written here (independent of the agent), and by ``uav_agent.resolution.resolve``
once that module exists.

This module also holds the seeded generator of ``scenarios/converging20.yaml``;
regenerate the file with ``python tests/scenarios/test_library.py --write-converging20``.
"""

from __future__ import annotations

import inspect
import itertools
import math
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from scenarios.families.converging import ConvergingParams, converging_case
from scenarios.generate import SUPER_SIZES, cas_to_tas_mps, super_conflict, super_header
from scenarios.schema import (
    LIBRARY_DIR,
    IntruderSpec,
    Scenario,
    UavSpec,
    library_scenarios,
    load_scenario,
    parse_scenario,
    scenario_from_dict,
    scenario_to_dict,
)

EXPECTED_LIBRARY = {
    "converging20",
    "head_on",
    "paper_compound",
    "paper_heading",
    "paper_speed",
    "ring8",
    "ring8_dense",
    "showcase_compound",
    "showcase_heading",
    "showcase_heading_pair",
    "showcase_speed",
    "super4",
    "super8",
    "super16",
    "super20",
    "super32",
    "tracking_5_1",
}

# ----------------------------------------------------------------------------- geometry


def velocity(heading_deg: float | np.ndarray, speed_mps: float | np.ndarray) -> np.ndarray:
    """(..., 2) velocity (east, north) for a heading clockwise from north."""
    h = np.radians(heading_deg)
    return np.stack([speed_mps * np.sin(h), speed_mps * np.cos(h)], axis=-1)


def entry_time_s(d_m: np.ndarray, w_mps: np.ndarray, radius_m: float) -> np.ndarray:
    """Time the range first drops below ``radius_m`` (inf if never, 0 if already inside).

    ``d_m`` (2,): intruder position relative to own; ``w_mps`` (..., 2): own velocity
    relative to the intruder. Open cone: grazing at exactly R is not an entry.
    """
    w = np.atleast_2d(w_mps)
    c = float(d_m @ d_m) - radius_m**2
    if c < 0:
        return np.zeros(w.shape[0])
    a = np.einsum("ij,ij->i", w, w)
    b = -2.0 * (w @ d_m)
    disc = b * b - 4 * a * c
    with np.errstate(invalid="ignore", divide="ignore"):
        t = (-b - np.sqrt(np.maximum(disc, 0.0))) / (2 * a)
    return np.where((disc > 0) & (a > 0) & (t >= 0), t, np.inf)


def cpa(p_own, v_own, p_int, v_int) -> tuple[float, float]:
    """(t_cpa_s, miss_m) of two straight lines (t_cpa >= 0)."""
    d = np.asarray(p_int, float) - np.asarray(p_own, float)
    w = np.asarray(v_own, float) - np.asarray(v_int, float)
    t = max(0.0, float(d @ w / (w @ w)))
    return t, float(np.linalg.norm(d - w * t))


def pair_state(s: Scenario, own_id: str, other_id: str, t_s: float):
    """Straight-line positions and initial velocities of two aircraft at time t_s."""
    a, b = s.aircraft_by_id(own_id), s.aircraft_by_id(other_id)
    va, vb = np.array(a.velocity_mps), np.array(b.velocity_mps)
    return np.array(a.start_m) + va * t_s, va, np.array(b.start_m) + vb * t_s, vb


def lookahead_entry(s: Scenario, own_id: str, other_id: str) -> tuple[float, float]:
    """(t_s, range_m): when the pair's conflict enters the look-ahead (t_in == lookahead)."""
    po, vo, pi, vi = pair_state(s, own_id, other_id, 0.0)
    t_in = float(entry_time_s(pi - po, vo - vi, s.separation.horizontal_m)[0])
    assert math.isfinite(t_in), f"{own_id} / {other_id}: no conflict at all"
    t = max(0.0, t_in - s.detection.lookahead_s)
    po, _, pi, _ = pair_state(s, own_id, other_id, t)
    return t, float(np.linalg.norm(pi - po))


def clears(d_m, heading_deg, speed_mps, v_int, radius_m, dv, dh) -> np.ndarray:
    """True where own velocity (heading + dh, speed + dv) leaves the cone (no look-ahead)."""
    w = velocity(heading_deg + np.asarray(dh, float), speed_mps + np.asarray(dv, float)) - v_int
    return ~np.isfinite(entry_time_s(np.asarray(d_m, float), w.reshape(-1, 2), radius_m))


def brute_force(d_m, heading_deg, speed_mps, v_int, radius_m, *, dv_max=28.0, dh_max=45.0, n=561):
    """The priority rule by sampling: (strategy, min |dv| or None, min |dh| or None)."""
    dvs = np.linspace(-dv_max, dv_max, n)
    dhs = np.linspace(-dh_max, dh_max, n)
    if clears(d_m, heading_deg, speed_mps, v_int, radius_m, 0.0, 0.0)[0]:
        return "none", None, None
    ok_v = clears(d_m, heading_deg, speed_mps, v_int, radius_m, dvs, np.zeros(n))
    ok_h = clears(d_m, heading_deg, speed_mps, v_int, radius_m, np.zeros(n), dhs)
    min_dv = float(np.abs(dvs[ok_v]).min()) if ok_v.any() else None
    min_dh = float(np.abs(dhs[ok_h]).min()) if ok_h.any() else None
    if min_dv is not None:
        return "speed", min_dv, min_dh
    if min_dh is not None:
        return "heading", None, min_dh
    DV, DH = np.meshgrid(dvs, dhs)
    if clears(d_m, heading_deg, speed_mps, v_int, radius_m, DV.ravel(), DH.ravel()).any():
        return "compound", None, None
    return "infeasible", None, None


def min_turn_deg(d_m, heading_deg, speed_mps, v_int, radius_m) -> float:
    """Smallest |heading change| (either side, up to 90 deg) that clears, by bisection."""
    best = math.inf
    for side in (1.0, -1.0):
        lo, hi = 0.0, 90.0
        if not clears(d_m, heading_deg, speed_mps, v_int, radius_m, 0.0, side * hi)[0]:
            continue
        for _ in range(50):
            mid = (lo + hi) / 2
            if clears(d_m, heading_deg, speed_mps, v_int, radius_m, 0.0, side * mid)[0]:
                hi = mid
            else:
                lo = mid
        best = min(best, hi)
    return best


@pytest.fixture(scope="module")
def library() -> dict[str, Scenario]:
    return {name: load_scenario(path) for name, path in library_scenarios().items()}


# ----------------------------------------------------------------------------- every file


def test_library_is_complete(library):
    assert set(library) == EXPECTED_LIBRARY


@pytest.mark.parametrize("name", sorted(EXPECTED_LIBRARY))
def test_file_loads_round_trips_and_has_an_honest_header(name):
    path = LIBRARY_DIR / f"{name}.yaml"
    s = load_scenario(path)
    assert s.name == name, "the scenario name is the file name"
    assert s.description
    assert scenario_from_dict(scenario_to_dict(s)) == s
    first = path.read_text(encoding="utf-8").splitlines()[0]
    assert first.startswith(f"# {name}: "), "each file opens with a header comment"


@pytest.mark.parametrize("name", sorted(EXPECTED_LIBRARY - {"tracking_5_1"}))
def test_duration_lets_every_uav_reach_its_goal(library, name):
    s = library[name]
    for u in s.uavs:
        straight_s = math.dist(u.start_m, u.goal_m) / u.speed_mps
        assert straight_s <= 0.93 * s.duration_s, (u.id, straight_s, s.duration_s)


def test_tracking_run_is_the_papers_and_conflict_free(library):
    s = library["tracking_5_1"]
    (target,) = s.intruders
    (observer,) = s.uavs
    assert target.start_m == (-100.0, -200.0)
    assert s.duration_s == 60
    assert target.turn_rate_dps != 0
    # the observer flies away; the closest approach is the start, far outside R
    _t, miss = cpa(observer.start_m, observer.velocity_mps, target.start_m, target.velocity_mps)
    assert miss > 20 * s.separation.horizontal_m


# ----------------------------------------------------------------------------- paper 5.2


def test_paper_geometries_are_verbatim_in_km(library):
    sp, hd, cp = library["paper_speed"], library["paper_heading"], library["paper_compound"]
    for s in (sp, hd, cp):
        assert s.separation.horizontal_m == 10000
        assert (s.uavs[0].speed_mps, s.intruders[0].speed_mps) == (194, 167)
    # angle from x (paper) -> heading clockwise from north: 90 - angle
    assert (sp.uavs[0].start_m, sp.uavs[0].heading_deg) == ((150e3, 0.0), 0.0)  # pi/2
    assert (sp.intruders[0].start_m, sp.intruders[0].heading_deg) == ((0.0, 150e3), 90.0)  # 0
    assert (hd.uavs[0].start_m, hd.uavs[0].heading_deg) == ((0.0, 0.0), 45.0)  # pi/4
    assert (hd.intruders[0].start_m, hd.intruders[0].heading_deg) == ((300e3, 300e3), 225.0)
    assert (cp.uavs[0].start_m, cp.uavs[0].heading_deg) == ((100e3, 0.0), 30.0)  # pi/3
    assert (cp.intruders[0].start_m, cp.intruders[0].heading_deg) == ((0.0, 50e3), 67.5)  # pi/8


@pytest.mark.parametrize(
    ("name", "t_cpa_s", "miss_km"),
    [
        ("paper_speed", 826.4, 15.82),
        ("paper_heading", 1175.2, 0.0),
        ("paper_compound", 774.4, 63.50),
    ],
)
def test_paper_closest_approach_as_in_header(library, name, t_cpa_s, miss_km):
    s = library[name]
    po, vo, pi, vi = pair_state(s, "uav", "intruder", 0.0)
    t, miss = cpa(po, vo, pi, vi)
    assert t == pytest.approx(t_cpa_s, abs=0.1)
    assert miss / 1000 == pytest.approx(miss_km, abs=0.01)
    conflict = miss < s.separation.horizontal_m
    assert conflict == (name == "paper_heading"), "only the head-on geometry has a conflict"


def test_paper_heading_minimal_turns_as_in_header(library):
    s = library["paper_heading"]
    R = s.separation.horizontal_m
    po, _vo, pi, vi = pair_state(s, "uav", "intruder", 0.0)
    u = s.uavs[0]
    assert min_turn_deg(pi - po, u.heading_deg, u.speed_mps, vi, R) == pytest.approx(2.51, abs=0.01)
    t, rng = lookahead_entry(s, "uav", "intruder")
    assert t == pytest.approx(847.5, abs=0.1)
    assert rng / 1000 == pytest.approx(118.3, abs=0.05)
    po, _, pi, _ = pair_state(s, "uav", "intruder", t)
    d = pi - po
    assert min_turn_deg(d, u.heading_deg, u.speed_mps, vi, R) == pytest.approx(9.02, abs=0.01)
    assert min_turn_deg(d, u.heading_deg, u.speed_mps, vi, 1.1 * R) == pytest.approx(9.93, abs=0.01)
    strategy, _, _ = brute_force(d, u.heading_deg, u.speed_mps, vi, 1.1 * R, n=281)
    assert strategy == "heading", "a speed change never resolves a head-on line"
    # the paper's 22 deg (11 pi / 90) is the minimal turn 135 s before the closest approach
    closing = u.speed_mps + s.intruders[0].speed_mps
    d135 = d / np.linalg.norm(d) * 135.0 * closing
    assert min_turn_deg(d135, u.heading_deg, u.speed_mps, vi, R) == pytest.approx(22.0, abs=0.1)


# ----------------------------------------------------------------------------- showcases

# (file, own UAV, other aircraft, intended strategy, header facts)
SHOWCASES = [
    ("showcase_speed", "uav", "crosser", "speed", {"t": 30.0, "range_km": 84.25, "dv": 17.9}),
    ("showcase_heading", "uav", "oncoming", "heading", {"t": 29.9, "range_km": 118.11, "dh": 8.15}),
    ("showcase_heading_pair", "uav_a", "uav_b", "heading", {"t": 29.9, "dh": 8.15}),
    ("showcase_heading_pair", "uav_b", "uav_a", "heading", {"t": 29.9, "dh": 9.475}),
    ("showcase_compound", "uav", "converger", "compound", {"t": 0.0, "range_km": 35.17}),
]


def showcase_geometry(s: Scenario, own_id: str, other_id: str):
    """Own UAV and relative geometry at the moment the conflict enters the look-ahead."""
    t, _ = lookahead_entry(s, own_id, other_id)
    po, vo, pi, vi = pair_state(s, own_id, other_id, t)
    own = s.aircraft_by_id(own_id)
    return t, own, po, vo, pi, vi


@pytest.mark.parametrize(("name", "own", "other", "strategy", "facts"), SHOWCASES)
def test_showcase_strategy_by_brute_force(library, name, own, other, strategy, facts):
    s = library[name]
    t, u, po, _vo, pi, vi = showcase_geometry(s, own, other)
    radius = s.separation.horizontal_m * s.resolution.margin
    assert s.resolution.margin == 1.1
    assert t == pytest.approx(facts["t"], abs=0.1)
    if "range_km" in facts:
        assert np.linalg.norm(pi - po) / 1000 == pytest.approx(facts["range_km"], abs=0.01)
    got, min_dv, min_dh = brute_force(
        pi - po,
        u.heading_deg,
        u.speed_mps,
        vi,
        radius,
        dv_max=s.resolution.dv_max_mps,
        dh_max=s.resolution.dheading_max_deg,
    )
    assert got == strategy
    if "dv" in facts:
        assert min_dv == pytest.approx(facts["dv"], abs=0.1)
    if "dh" in facts:
        assert min_dh == pytest.approx(facts["dh"], abs=0.1)


def test_showcase_speed_is_a_slowdown_and_compound_needs_both(library):
    s = library["showcase_speed"]
    _, u, po, _, pi, vi = showcase_geometry(s, "uav", "crosser")
    assert clears(pi - po, u.heading_deg, u.speed_mps, vi, 11000.0, -18.0, 0.0)[0]
    assert not clears(pi - po, u.heading_deg, u.speed_mps, vi, 11000.0, +18.0, 0.0)[0]

    s = library["showcase_compound"]
    _, u, po, _, pi, vi = showcase_geometry(s, "uav", "converger")
    d = pi - po
    assert min_turn_deg(d, u.heading_deg, u.speed_mps, vi, 11000.0) == pytest.approx(54.6, abs=0.1)
    # header: accelerate and turn right; the two cost optima clear, just outside the cone
    assert clears(d, u.heading_deg, u.speed_mps, vi, 11000.0, 10.17, 35.22)[0]
    assert clears(d, u.heading_deg, u.speed_mps, vi, 11000.0, 16.21, 21.18)[0]
    assert not clears(d, u.heading_deg, u.speed_mps, vi, 11000.0, 12.3, 45.0)[0]
    assert clears(d, u.heading_deg, u.speed_mps, vi, 11000.0, 12.5, 45.0)[0]
    dvs = np.linspace(-28.0, 28.0, 281)
    for dh in np.linspace(-45.0, 0.0, 91):  # no left turn (or none) at any dv
        assert not clears(d, u.heading_deg, u.speed_mps, vi, 11000.0, dvs, np.full(281, dh)).any()


@pytest.mark.parametrize("delay_s", [10.0, 20.0, 40.0])
def test_showcase_strategies_survive_a_late_resolution(library, delay_s):
    """The agent detects from converging tracks, not at the analytic instant."""
    for name, own, other, strategy, _ in SHOWCASES:
        s = library[name]
        t, u, *_ = showcase_geometry(s, own, other)
        po, _, pi, vi = pair_state(s, own, other, t + delay_s)
        got, _, _ = brute_force(pi - po, u.heading_deg, u.speed_mps, vi, 11000.0, n=201)
        assert got == strategy, (name, own, delay_s)


def _resolve_module():
    try:
        from uav_agent import resolution
    except ImportError:
        pytest.skip("uav_agent.resolution does not exist yet (brute force above stands alone)")
    if not hasattr(resolution, "resolve"):
        pytest.skip("uav_agent.resolution.resolve does not exist yet")
    return resolution


@pytest.mark.parametrize(("name", "own", "other", "strategy", "facts"), SHOWCASES)
def test_showcase_strategy_by_resolve(library, name, own, other, strategy, facts):
    resolution = _resolve_module()
    s = library[name]
    _, _u, po, vo, pi, vi = showcase_geometry(s, own, other)
    params = inspect.signature(resolution.resolve).parameters
    kwargs = {
        "radius_m": s.separation.horizontal_m,
        "dv_max_mps": s.resolution.dv_max_mps,
        "dheading_max_rad": s.resolution.dheading_max_rad,
        "k1": s.resolution.k1,
        "k2": s.resolution.k2,
        "cost": s.resolution.cost,
        "margin": s.resolution.margin,
        "priority": s.resolution.priority,
    }
    kwargs = {k: v for k, v in kwargs.items() if k in params}
    # the agent's guidance resolves against untruncated cones (lookahead_s = inf): with the
    # 300 s look-ahead in the resolver, a slowdown that merely pushes the entry past 300 s
    # would count as a resolution.
    advisory = resolution.resolve(po, vo, [(pi, vi)], lookahead_s=math.inf, **kwargs)
    assert advisory.strategy == strategy
    dh_deg = math.degrees(advisory.dheading_rad)
    if strategy == "speed":
        assert (advisory.dv_mps, dh_deg) == (pytest.approx(-facts["dv"], abs=0.1), 0.0)
    elif strategy == "heading":
        assert (advisory.dv_mps, dh_deg) == (0.0, pytest.approx(facts["dh"], abs=0.1))
    else:  # the header's paper-cost optimum: speed up and turn right
        assert advisory.dv_mps == pytest.approx(10.2, abs=0.1)
        assert dh_deg == pytest.approx(35.2, abs=0.1)


# ----------------------------------------------------------------------------- ring, head-on


@pytest.mark.parametrize(
    "name, radius_m, first_entry_s, last_entry_s",
    [("ring8", 3000, 83.3, 127.3), ("ring8_dense", 5000, 35.8, 109.1)],
)
def test_ring8_every_pair_conflicts_and_neighbours_first(
    library, name, radius_m, first_entry_s, last_entry_s
):
    s = library[name]
    R = s.separation.horizontal_m
    assert len(s.uavs) == 8
    entries = {}
    for a, b in itertools.combinations(s.uavs, 2):
        t, miss = cpa(a.start_m, a.velocity_mps, b.start_m, b.velocity_mps)
        assert miss < 1.0 and t == pytest.approx(454.5, abs=0.1)
        entries[a.id, b.id] = lookahead_entry(s, a.id, b.id)[0]
    assert len(entries) == 28
    assert min(entries.values()) == pytest.approx(first_entry_s, abs=0.1)  # neighbours
    assert max(entries.values()) == pytest.approx(last_entry_s, abs=0.1)  # opposite, head-on
    for u in s.uavs:  # each aimed at the opposite point
        assert u.goal_m == pytest.approx((-u.start_m[0], -u.start_m[1]), abs=1.0)
        assert math.hypot(*u.start_m) == pytest.approx(25000, abs=1.0)
    assert radius_m == R


def test_head_on_facts(library):
    s = library["head_on"]
    west, east = s.uavs
    t, miss = cpa(west.start_m, west.velocity_mps, east.start_m, east.velocity_mps)
    assert (t, miss) == (pytest.approx(150.0), pytest.approx(0.0, abs=1e-6))
    t_enter, rng = lookahead_entry(s, "west", "east")
    assert (t_enter, rng) == (pytest.approx(17.5), pytest.approx(10600.0))
    po, _vo, pi, vi = pair_state(s, "west", "east", t_enter)
    got, _, _ = brute_force(
        pi - po, west.heading_deg, west.speed_mps, vi, 1100.0, dv_max=8.0, dh_max=45.0, n=201
    )
    assert got == "heading"


# ----------------------------------------------------------------------------- converging20

CONVERGING20_SEED = 20
CONVERGING20_HEADER = """\
# converging20: twenty UAVs and three scripted intruders in seeded converging airspace.
# Not from the paper. GENERATED, do not edit by hand: the case of the `converging` family
# (scenarios/families/converging.py) for numpy default_rng(20), through
# generate_converging20() in tests/scenarios/test_library.py; regenerate with
# `python tests/scenarios/test_library.py --write-converging20`, and a test checks
# that this file equals the generator's output.
#
# Twenty small fixed-wing UAVs (25-40 m/s) start on an annulus 8-10 km around the
# origin, at least 2 km apart, and fly to goals on the far side (opposite bearing
# +-40 deg), also 8-10 km out and 2 km apart, so their paths converge on the middle.
# R = 1 km, look-ahead 120 s, |dv| <= 8 m/s, |dheading| <= 45 deg, all at 150 m.
# Three scripted intruders cross the field and never avoid: 45 m/s straight across,
# 35 m/s along waypoints, 30 m/s slowing to 20 m/s at t = 200 s.
# Every UAV starts on a straight course to its goal; the straight flights take at most
# {max_straight_s:.0f} s and the duration leaves 30 % for detours. Unresolved, on straight
# lines, {n_conflicts} of the 190 UAV pairs and {n_int_conflicts} of the 60 UAV-intruder pairs
# (intruders on their initial heading) would come closer than R. What the avoidance
# achieves is what this scenario measures; it is not asserted here.
# Measured (2026-12-15, `scenarios.inprocess.run_in_process`, which gives the
# distributed lockstep run's result): NOT resolved. 854 advisories (307
# "infeasible", 249 compound, 208 heading, 90 speed); 7 pairs lost separation
# (u02/u09, u02/x_straight, u04/u05, u04/u10, u04/u17, u06/u17, u07/u08), the
# closest at 114 m; 192 s of wall time in one process. The guidance of commit
# b8639fd gave 4 pairs (distributed run). Pairwise velocity obstacles in a crowd
# of twenty converging UAVs need a cooperative planner.
"""


def generate_converging20(seed: int = CONVERGING20_SEED) -> dict:
    """The converging20 scenario as plain data (deterministic for a seed): the converging
    family's case for ``default_rng(seed)`` with its default parameters."""
    data, _draws = converging_case(ConvergingParams(), np.random.default_rng(seed), "converging20")
    data["description"] = (
        "Twenty 25-40 m/s UAVs converging across a 20 km field with three "
        "scripted intruders; R = 1 km (seeded, generated)."
    )
    data["seed"] = seed
    return data


def _straight_conflicts(s: Scenario) -> tuple[int, int]:
    R = s.separation.horizontal_m

    def conflict(a: UavSpec | IntruderSpec, b: UavSpec | IntruderSpec) -> bool:
        return cpa(a.start_m, a.velocity_mps, b.start_m, b.velocity_mps)[1] < R

    uav_pairs = sum(conflict(a, b) for a, b in itertools.combinations(s.uavs, 2))
    int_pairs = sum(conflict(a, b) for a in s.uavs for b in s.intruders)
    return uav_pairs, int_pairs


def converging20_yaml(seed: int = CONVERGING20_SEED) -> str:
    data = generate_converging20(seed)
    s = parse_scenario(data, source="converging20")
    n_uav, n_int = _straight_conflicts(s)
    max_straight_s = max(math.dist(u.start_m, u.goal_m) / u.speed_mps for u in s.uavs)
    header = CONVERGING20_HEADER.format(
        max_straight_s=max_straight_s, n_conflicts=n_uav, n_int_conflicts=n_int
    )
    body = {k: v for k, v in data.items() if k not in ("uavs", "intruders")}
    lines = [header + yaml.safe_dump(body, sort_keys=False, width=10_000).rstrip()]
    for key in ("uavs", "intruders"):
        lines.append(f"{key}:")
        for item in data[key]:
            flow = yaml.safe_dump(item, default_flow_style=True, sort_keys=False, width=10_000)
            lines.append(f"  - {flow.strip()}")
    return "\n".join(lines) + "\n"


def test_converging20_file_is_the_generators_output():
    path = LIBRARY_DIR / "converging20.yaml"
    assert path.read_text(encoding="utf-8") == converging20_yaml(), (
        "regenerate: python tests/scenarios/test_library.py --write-converging20"
    )
    assert load_scenario(path) == parse_scenario(generate_converging20(), source="x")


def test_converging20_is_deterministic_and_seed_dependent():
    assert generate_converging20(20) == generate_converging20(20)
    assert generate_converging20(21)["uavs"] != generate_converging20(20)["uavs"]


def test_converging20_field(library):
    s = library["converging20"]
    assert (len(s.uavs), len(s.intruders)) == (20, 3)
    for a, b in itertools.combinations(s.uavs, 2):
        assert math.dist(a.start_m, b.start_m) >= 2000
        assert math.dist(a.goal_m, b.goal_m) >= 2000
    for u in s.uavs:  # aimed at the goal, within the rounding of the heading
        bearing = math.degrees(math.atan2(u.goal_m[0] - u.start_m[0], u.goal_m[1] - u.start_m[1]))
        assert abs((u.heading_deg - bearing + 180) % 360 - 180) <= 0.05
        assert 25 <= u.speed_mps <= 40
    for x in s.intruders:
        assert min(math.dist(x.start_m, u.start_m) for u in s.uavs) > 2 * s.separation.horizontal_m
    n_uav, n_int = _straight_conflicts(s)
    assert n_uav >= 10, "a converging field must have conflicts to resolve"
    text = (LIBRARY_DIR / "converging20.yaml").read_text(encoding="utf-8")
    assert f"{n_uav} of the 190 UAV" in text and f"{n_int} of the 60 UAV-intruder" in text


# ----------------------------------------------------------------------------- super<n>


@pytest.mark.parametrize("n", SUPER_SIZES)
def test_super_file_is_the_generators_output(n):
    path = LIBRARY_DIR / f"super{n}.yaml"
    assert path.read_text(encoding="utf-8").startswith(super_header(n)), (
        "regenerate: python -m scenarios.generate --library"
    )
    assert load_scenario(path) == parse_scenario(super_conflict(n), source="x")


@pytest.mark.parametrize("n", SUPER_SIZES)
def test_super_every_pair_loses_separation_on_straight_lines(library, n):
    """BlueSky's SUPER: all aimed at the centre at one speed, so every pair meets there."""
    s = library[f"super{n}"]
    assert len(s.uavs) == n
    speeds = {u.speed_mps for u in s.uavs}
    assert len(speeds) == 1
    for u in s.uavs:
        assert math.dist(u.start_m, (0.0, 0.0)) == pytest.approx(0.5 * 111319.0, abs=0.1)
        assert u.goal_m == pytest.approx((-u.start_m[0], -u.start_m[1]), abs=0.2)
        v = velocity(u.heading_deg, u.speed_mps)
        to_centre = -np.asarray(u.start_m) / np.linalg.norm(u.start_m)
        assert v / np.linalg.norm(v) == pytest.approx(to_centre, abs=1e-6)
    assert s.separation.horizontal_m == pytest.approx(9260.0)
    assert s.detection.lookahead_s == 300.0


def test_super_speed_is_200_kt_cas_at_fl200():
    # ISA: 200 kt CAS at 20,000 ft is about 270.6 kt TAS (139.2 m/s).
    assert cas_to_tas_mps(200 * 1852 / 3600, 6096.0) == pytest.approx(139.2, abs=0.05)
    # At sea level TAS is CAS, to the rounding of the ISA constants.
    assert cas_to_tas_mps(200 * 1852 / 3600, 0.0) == pytest.approx(200 * 1852 / 3600, rel=1e-6)


if __name__ == "__main__":
    if sys.argv[1:] == ["--write-converging20"]:
        out = Path(LIBRARY_DIR) / "converging20.yaml"
        out.write_text(converging20_yaml(), encoding="utf-8")
        print(f"wrote {out}")
    else:
        print("usage: python tests/scenarios/test_library.py --write-converging20")
