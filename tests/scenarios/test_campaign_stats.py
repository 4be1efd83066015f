"""The campaign statistics: Wilson and bootstrap intervals, IPR and DEP, case metrics."""

from __future__ import annotations

import json
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from scenarios.campaign.stats import (
    CaseMetrics,
    aggregate,
    bootstrap_mean_ci,
    case_metrics,
    dep,
    dep_ci,
    ipr,
    ipr_ci,
    wilson_interval,
)

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "golden"))
from record import reference_dir

# --------------------------------------------------------------------------- Wilson


@pytest.mark.parametrize(
    ("k", "n", "lo", "hi"),
    [
        # hand-computed with z = 1.959964: (p + z^2/2n +- z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)
        (0, 10, 0.0, 0.277533),
        (5, 10, 0.236593, 0.763407),
        (1000, 1000, 0.996173, 1.0),
        (1, 20, 0.008881, 0.236131),
    ],
)
def test_wilson_textbook_values(k: int, n: int, lo: float, hi: float) -> None:
    got = wilson_interval(k, n)
    assert got == pytest.approx((lo, hi), abs=2e-6)


@pytest.mark.parametrize(
    ("k", "n", "lo", "hi"),
    [
        (81, 263, 0.2553, 0.3662),
        (15, 148, 0.0624, 0.1605),
        (0, 20, 0.0, 0.1611),
        (1, 29, 0.0061, 0.1718),
    ],
)
def test_wilson_published_values(k: int, n: int, lo: float, hi: float) -> None:
    """Newcombe (1998), Statistics in Medicine 17, 857-872, table I, method 3 (4 decimals)."""
    assert wilson_interval(k, n) == pytest.approx((lo, hi), abs=5e-5)


def test_wilson_matches_scipy() -> None:
    stats = pytest.importorskip("scipy.stats")
    for k, n in [(0, 10), (5, 10), (1000, 1000), (3, 7), (17, 250), (999, 1000), (1, 1)]:
        ci = stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
        assert wilson_interval(k, n) == pytest.approx((ci.low, ci.high), abs=1e-7)


def test_wilson_edges_and_errors() -> None:
    assert wilson_interval(0, 0) == (0.0, 1.0)
    lo, hi = wilson_interval(0, 5)
    assert lo == 0.0 and 0.0 < hi < 1.0
    lo, hi = wilson_interval(5, 5)
    assert hi == 1.0 and 0.0 < lo < 1.0
    narrower = wilson_interval(5, 10, z=1.0)
    wider = wilson_interval(5, 10)
    assert wider[0] < narrower[0] < narrower[1] < wider[1]
    for k, n in [(-1, 10), (11, 10), (0, -1)]:
        with pytest.raises(ValueError, match="successes"):
            wilson_interval(k, n)
    with pytest.raises(ValueError, match="z"):
        wilson_interval(1, 2, z=0.0)


# --------------------------------------------------------------------------- bootstrap


def test_bootstrap_is_deterministic_for_a_seed() -> None:
    x = np.random.default_rng(5).normal(10.0, 2.0, 37)
    a = bootstrap_mean_ci(x, seed=3)
    assert a == bootstrap_mean_ci(list(x), seed=3)
    assert a != bootstrap_mean_ci(x, seed=4)
    mean, lo, hi = a
    assert mean == pytest.approx(float(x.mean()))
    assert lo < mean < hi


def test_bootstrap_empty_constant_and_errors() -> None:
    assert all(math.isnan(v) for v in bootstrap_mean_ci([], seed=1))
    assert bootstrap_mean_ci([0.1] * 7, seed=1) == (0.1, 0.1, 0.1)
    assert bootstrap_mean_ci([4.0], seed=1) == (4.0, 4.0, 4.0)
    with pytest.raises(ValueError, match="finite"):
        bootstrap_mean_ci([1.0, math.nan], seed=1)
    with pytest.raises(ValueError, match="n_boot"):
        bootstrap_mean_ci([1.0, 2.0], seed=1, n_boot=0)
    with pytest.raises(ValueError, match="level"):
        bootstrap_mean_ci([1.0, 2.0], seed=1, level=1.0)


def test_bootstrap_interval_narrows_with_the_level() -> None:
    x = np.random.default_rng(8).exponential(3.0, 80)
    _, lo90, hi90 = bootstrap_mean_ci(x, seed=2, level=0.90)
    _, lo99, hi99 = bootstrap_mean_ci(x, seed=2, level=0.99)
    assert lo99 < lo90 < hi90 < hi99


def test_bootstrap_coverage_of_the_true_mean() -> None:
    """200 seeded normal samples of 50: the 95 % interval holds the mean in 90-99 % of them."""
    rng = np.random.default_rng(20240611)
    true_mean = 3.0
    hits = 0
    for i in range(200):
        x = rng.normal(true_mean, 1.5, 50)
        _, lo, hi = bootstrap_mean_ci(x, seed=i)
        hits += lo <= true_mean <= hi
    assert 180 <= hits <= 198


# --------------------------------------------------------------------------- IPR and DEP


def test_ipr_values() -> None:
    assert ipr([0, 0, 0], [1, 2, 1]) == 1.0
    assert ipr([1, 2, 1], [1, 2, 1]) == 0.0
    assert ipr([1, 0, 0, 0], [2, 1, 0, 1]) == pytest.approx(0.75)
    assert ipr([3, 0], [1, 0]) == pytest.approx(-2.0)  # causes more than it prevents


def test_ipr_and_dep_are_none_without_a_baseline_event() -> None:
    assert ipr([1, 2], [0, 0]) is None
    assert ipr([], []) is None
    assert ipr_ci([1, 2], [0, 0], seed=1) is None
    assert dep([4, 1], [0, 0]) is None
    assert dep_ci([4, 1], [0, 0], seed=1) is None


def test_ipr_and_dep_must_be_paired() -> None:
    for f in (ipr, dep):
        with pytest.raises(ValueError, match="paired"):
            f([1, 2, 3], [1, 2])
    for g in (ipr_ci, dep_ci):
        with pytest.raises(ValueError, match="paired"):
            g([1], [1, 2], seed=0)
    with pytest.raises(ValueError, match=">= 0"):
        ipr([-1, 2], [1, 1])


def test_dep_values() -> None:
    assert dep([10, 5], [10, 5]) == 0.0
    assert dep([15, 0], [5, 5]) == pytest.approx(0.5)
    assert dep([0, 0], [3, 1]) == pytest.approx(-1.0)


def test_paired_bootstrap_keeps_pairs_together() -> None:
    # every case has method == baseline: each resample gives exactly 0 (IPR) and 0 (DEP)
    counts = [0, 3, 1, 0, 2, 5, 0, 1]
    assert ipr_ci(counts, counts, seed=7) == (0.0, 0.0, 0.0)
    assert dep_ci(counts, counts, seed=7) == (0.0, 0.0, 0.0)


def test_ipr_ci_brackets_the_point_and_is_deterministic() -> None:
    rng = np.random.default_rng(3)
    none = rng.poisson(1.0, 300)
    method = rng.binomial(none, 0.2)  # prevents about 80 %
    got = ipr_ci(list(method), list(none), seed=11)
    assert got is not None
    point, lo, hi = got
    assert point == ipr(list(method), list(none))
    assert lo < point < hi and lo > 0.6 and hi < 0.95
    assert ipr_ci(list(method), list(none), seed=11) == got
    d = dep_ci(list(method), list(none), seed=11)
    assert d is not None and d[1] < d[0] < d[2]


def test_ipr_ci_leaves_out_resamples_without_baseline_los() -> None:
    # one baseline LoS in 30 cases: about e^-1 of the resamples miss it and have no ratio
    none = [0] * 29 + [1]
    method = [0] * 30
    got = ipr_ci(method, none, seed=2)
    assert got == (1.0, 1.0, 1.0)


# --------------------------------------------------------------------------- one case


def _golden(name: str) -> dict:
    """A recorded summary as data (the AVX-512 machines' record, whose figures these use)."""
    path = reference_dir(name, "x86-64-v4") / "summary.json"
    return json.loads(path.read_text())


def test_case_metrics_of_a_recorded_run() -> None:
    s = _golden("converging20")
    c = case_metrics(s)
    assert c.los_pairs == s["los_count"] and c.los_pairs > 0
    assert c.los_episodes == s["los_episodes"]
    assert c.conflicts == s["conflict_count"]
    assert c.conflicts == sum(len(a["conflicts"]) for a in s["aircraft"].values())
    assert c.advisories == s["resolution_count"]
    assert c.infeasible == s["infeasible_count"]
    assert c.infeasible == sum(
        1 for a in s["aircraft"].values() for r in a["resolutions"] if r["strategy"] == "infeasible"
    )
    assert c.uavs == s["uav_count"] == 20 and c.arrived == s["arrived_count"]
    assert c.manoeuvres_per_uav == pytest.approx(c.advisories / 20)
    assert c.min_separation_m == s["min_separation_m"]
    assert c.los_severity_max == s["los_severity_max"] and 0.0 < c.los_severity_max <= 1.0
    assert c.los_duration_s == s["los_duration_s"] and c.los_duration_s > 0.0
    assert c.nmac_count == s["nmac_count"]
    assert c.well_clear_violation_count == s["well_clear_violation_count"]
    uavs = [a for a in s["aircraft"].values() if a["kind"] == "uav"]
    expected = (
        100.0 * sum(a["extra_path_m"] for a in uavs) / sum(a["nominal_path_length_m"] for a in uavs)
    )  # as scenarios/compare.py computes it
    assert c.extra_path_pct == pytest.approx(expected)


def test_case_metrics_of_a_run_without_los() -> None:
    s = _golden("head_on")
    c = case_metrics(s)
    assert c.los_pairs == 0 and c.los_severity_max == 0.0 and c.los_duration_s == 0.0
    assert c.uavs == 2 and c.advisories == 2 and c.conflicts == 2
    assert c.extra_path_pct == pytest.approx(100.0 * (205.916 + 205.571) / 24_000.0)


def test_extra_time_is_used_only_when_every_uav_has_it() -> None:
    s = _golden("head_on")
    assert case_metrics(s).extra_time_pct is not None  # the run's own flight times
    for a in s["aircraft"].values():
        del a["flight_time_s"], a["nominal_flight_time_s"]
    assert case_metrics(s).extra_time_pct is None  # a summary of an older uavsim
    for a, (flown, nominal) in zip(
        s["aircraft"].values(), [(330.0, 300.0), (300.0, 300.0)], strict=True
    ):
        a["flight_time_s"], a["nominal_flight_time_s"] = flown, nominal
    assert case_metrics(s).extra_time_pct == pytest.approx(5.0)
    next(iter(s["aircraft"].values()))["flight_time_s"] = None
    assert case_metrics(s).extra_time_pct is None


def test_case_metrics_names_a_missing_field() -> None:
    s = _golden("head_on")
    del s["nmac_count"]
    with pytest.raises(ValueError, match="nmac_count"):
        case_metrics(s)


# --------------------------------------------------------------------------- a group


def _case(**kw: object) -> CaseMetrics:
    base = CaseMetrics(
        los_pairs=0,
        los_episodes=0,
        los_severity_max=0.0,
        los_duration_s=0.0,
        min_separation_m=2_000.0,
        conflicts=2,
        advisories=4,
        infeasible=0,
        manoeuvres_per_uav=2.0,
        extra_path_pct=1.5,
        extra_time_pct=None,
        arrived=2,
        uavs=2,
        nmac_count=0,
        well_clear_violation_count=0,
    )
    return replace(base, **kw)  # type: ignore[arg-type]


def test_aggregate_rates_means_and_determinism() -> None:
    rng = np.random.default_rng(9)
    cases = []
    for i in range(40):
        los = int(i % 4 == 0)  # 10 of 40
        cases.append(
            _case(
                los_pairs=los * 2,
                los_episodes=los * 2,
                los_severity_max=0.3 if los else 0.0,
                nmac_count=int(i == 0),
                well_clear_violation_count=int(i < 5),
                extra_path_pct=float(rng.uniform(0.0, 4.0)),
                manoeuvres_per_uav=float(i % 3),
                infeasible=i % 2,
                extra_time_pct=2.0 if i < 10 else None,
            )
        )
    g = aggregate(cases, seed=5)
    assert g.n_cases == 40
    assert (g.los_rate.successes, g.los_rate.n, g.los_rate.value) == (10, 40, 0.25)
    assert (g.los_rate.lo, g.los_rate.hi) == wilson_interval(10, 40)
    assert g.nmac_rate.successes == 1 and g.well_clear_violation_rate.successes == 5
    assert g.los_pairs.mean == pytest.approx(0.5) and g.los_pairs.lo < 0.5 < g.los_pairs.hi
    assert (g.los_severity.n, g.los_severity.mean) == (10, pytest.approx(0.3))
    assert g.los_severity.lo == g.los_severity.hi == pytest.approx(0.3)
    assert g.extra_time_pct.n == 10 and g.extra_time_pct.mean == 2.0
    assert g.extra_path_pct.lo < g.extra_path_pct.mean < g.extra_path_pct.hi
    assert g.infeasible_total == 20
    assert aggregate(cases, seed=5) == g
    assert aggregate(cases, seed=6).extra_path_pct != g.extra_path_pct
    d = g.to_dict()
    text = json.dumps(d, allow_nan=False)
    assert json.loads(text) == d
    assert d["los_rate"]["value"] == 0.25 and d["infeasible_total"] == 20


def test_aggregate_of_no_case_and_of_cases_without_los() -> None:
    g = aggregate([], seed=1)
    assert g.n_cases == 0 and (g.los_rate.lo, g.los_rate.hi) == (0.0, 1.0)
    d = g.to_dict()
    json.dumps(d, allow_nan=False)
    assert d["los_rate"]["value"] is None and d["los_pairs"]["mean"] is None
    g = aggregate([_case(), _case()], seed=1)
    assert g.los_rate.value == 0.0 and g.los_rate.hi < 1.0
    assert g.los_severity.n == 0 and g.to_dict()["los_severity"]["mean"] is None
    assert g.extra_time_pct.n == 0
