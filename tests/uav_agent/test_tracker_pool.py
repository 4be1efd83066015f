"""A TrackerPool's trackers give each agent the results it has with a tracker of its own.

The in-process driver builds every agent's tracker from one pool, so that the agents'
updates go through one batched filter step per round; a campaign's figures are only
worth having if that changes the cost and nothing else.
"""

from __future__ import annotations

import numpy as np
import pytest

from uav_agent.tracking import FilterName, Outcome, TrackerPool, make_tracker


def _streams(seed: int, n_agents: int, n_aircraft: int, n_ticks: int) -> list[list[list[tuple]]]:
    """Per tick, per agent, the measurements it hears: (icao, kind, t_s, z), seeded.

    Straight flights with noise, occasional jumps (gate rejections, re-initialisations),
    frames out of order, and aircraft that fall silent (their tracks time out).
    """
    rng = np.random.default_rng(seed)
    p0 = rng.uniform(-20_000, 20_000, (n_aircraft, 3)) * [1, 1, 0.02]
    v = rng.uniform(-60, 60, (n_aircraft, 3)) * [1, 1, 0.05]
    silent_after = rng.uniform(0.3, 1.5, n_aircraft) * n_ticks * 0.5
    ticks = []
    for k in range(n_ticks):
        per_agent = []
        for _agent in range(n_agents):
            heard = []
            for a in range(n_aircraft):
                if k * 0.5 > silent_after[a] and rng.random() < 0.9:
                    continue
                for kind in ("position", "velocity"):
                    if rng.random() < 0.2:
                        continue  # lost
                    t = k * 0.5 - rng.uniform(0, 0.5)
                    if rng.random() < 0.03:
                        t -= 2.0  # late: out of order
                    z = p0[a] + v[a] * t if kind == "position" else v[a].copy()
                    z = z + rng.normal(0, 10 if kind == "position" else 1, 3)
                    if rng.random() < 0.04:
                        z = z + rng.normal(0, 3_000 if kind == "position" else 200, 3)
                    heard.append((0x100000 + a, kind, t, z))
            per_agent.append(heard)
        ticks.append(per_agent)
    return ticks


def _fly(ticks: list[list[list[tuple]]], pool: TrackerPool | None) -> list[tuple]:
    n_agents = len(ticks[0])
    build = make_tracker if pool is None else pool.make_tracker
    trackers = [build(FilterName.UKF_BATCHED, 3.0, owner=f"agent{i}") for i in range(n_agents)]
    seen: list[tuple] = []
    for k, per_agent in enumerate(ticks):
        t_s = k * 0.5
        for tracker, heard in zip(trackers, per_agent, strict=True):  # every agent takes in
            for icao, kind, t, z in heard:
                if kind == "position":
                    tracker.update_position(icao, t, z)
                else:
                    tracker.update_velocity(icao, t, z)
        for i, tracker in enumerate(trackers):  # then every agent reads
            dropped = tracker.drop_stale(t_s)
            states = tracker.straight_states(t_s)
            seen.append((k, i, tuple(dropped)))
            for icao, (p, v) in sorted(states.items()):
                seen.append((k, i, icao, tuple(p), tuple(v)))  # floats: exact
    for i, tracker in enumerate(trackers):
        seen.append((i, tuple(sorted(tracker.counters.items()))))
        for icao, view in sorted(tracker.tracks.items()):
            seen.append((i, icao, view.last_outcome, view.x.tobytes(), view.P.tobytes()))
    return seen


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_pooled_trackers_give_every_agent_its_own_results_to_the_bit(seed: int) -> None:
    ticks = _streams(seed, n_agents=4, n_aircraft=5, n_ticks=120)
    alone, pooled = _fly(ticks, None), _fly(ticks, TrackerPool())
    assert pooled == alone
    # the streams did exercise the gate, re-initialisation, order and timeouts
    totals: dict[str, int] = {}
    for entry in alone:
        if len(entry) == 2:  # (agent, counters)
            for key, n in entry[1]:
                totals[key] = totals.get(key, 0) + n
    for key in ("position_rejected_gate", "position_reinitialised", "tracks_dropped"):
        assert totals[key] > 0, key
    assert totals["position_rejected_out_of_order"] + totals["velocity_rejected_out_of_order"] > 0


def test_a_read_of_one_pooled_tracker_applies_the_queue_of_all() -> None:
    pool = TrackerPool()
    a, b = (pool.make_tracker(FilterName.UKF_BATCHED, owner=o) for o in ("a", "b"))
    for tracker in (a, b):
        tracker.update_position(0xABC001, 0.0, (0.0, 0.0, 100.0))
        tracker.update_position(0xABC001, 1.0, (50.0, 0.0, 100.0))
    assert (a.pending, b.pending) == (1, 1)
    a.straight_states(1.0)
    assert (a.pending, b.pending) == (0, 0)
    assert b.tracks[0xABC001].last_outcome is Outcome.ACCEPTED


def test_the_pool_builds_filterpy_trackers_of_their_own() -> None:
    pool = TrackerPool()
    a, b = (pool.make_tracker(FilterName.UKF) for _ in range(2))
    assert a.bank is not b.bank and not a.buffered
    c, d = (pool.make_tracker(FilterName.UKF_BATCHED) for _ in range(2))
    assert c.bank is d.bank
