"""A lossy, slow channel: 30 % of the frames lost and 0.5 s (+-0.1 s) latency.

Issue 5's bar: with that channel there is still no loss of separation in the
showcase encounters and in ring8, and each showcase still picks its strategy.
The runs are driven in process (scenarios/inprocess.py: the same agent cores,
channel model and frame timing as the distributed lockstep run, which
tests/integration/test_runs.py proves gives the same result), so the
channel's effect is measured in seconds, not minutes. The full curves, loss
0-50 % and latency 0-1 s, are in BENCHMARKS.md (bench/bench_channel.py).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from scenarios.inprocess import run_in_process
from scenarios.schema import load_scenario, scenario_to_dict

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def lossy(name: str, loss: float = 0.3, latency_s: float = 0.5) -> dict:
    scenario = scenario_to_dict(load_scenario(SCENARIOS / f"{name}.yaml"))
    scenario["adsb"].update(loss=loss, latency_s=latency_s, latency_jitter_s=0.1)
    return scenario


@pytest.mark.parametrize("strategy", ["speed", "heading", "compound"])
def test_showcase_resolves_by_its_strategy_through_a_lossy_slow_channel(strategy):
    result = run_in_process(lossy(f"showcase_{strategy}"))
    assert result.los_pairs == set()
    firsts = {s[0] for s in result.strategies.values() if s}
    assert firsts == {strategy}


def test_deaf_channel_is_what_the_lossy_test_would_catch():
    # The same encounter with every frame lost: no advisory, a loss of separation.
    result = run_in_process(lossy("showcase_heading", loss=1.0, latency_s=0.0))
    assert result.los_pairs
    assert not any(result.strategies.values())


@pytest.mark.slow
def test_ring8_has_no_los_through_a_lossy_slow_channel():
    result = run_in_process(lossy("ring8"))
    assert result.los_pairs == set()
    assert result.min_separation_m > 3000.0
