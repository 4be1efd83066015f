"""Drive a scenario's agent cores in one process, exactly as lockstep does over Zenoh.

Every frame sent in step k is handed to every other core before step k+1, with
its sequence number and send time: the same inputs the processes get from the
lockstep node, so the same outputs (tests/integration checks that a run gives
the same trajectories both ways). Used by benchmarks as a baseline without
Zenoh and processes, and for parameter sweeps that would take too long as
full runs.

The cores' trackers come from one `TrackerPool`, and every core takes its
frames in (`AgentCore.take_in`) before any core steps: their updates are
applied in one batched filter step per round for all of them, which changes
the cost, not the results.

Scoring is the recorder's: only aircraft on the air at a step (with truth
there) are compared, so a landed UAV leaves `min_separation_m`, `los_pairs`
and `truth` from the tick after its arrival, and a UAV that departs late
enters them at its departure step.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

from broadcaster.bus.keys import RunKeys
from broadcaster.bus.node import TRAFFIC_ID, Participant
from broadcaster.bus.wire import EventMessage, FinalRecord, FrameMeta, TruthMessage
from scenarios.assemble import agent_config, traffic_config
from scenarios.metrics import summarise
from scenarios.recorder import Recorder
from scenarios.schema import Scenario, scenario_from_dict, scenario_to_dict
from traffic_gen.process import TrafficParticipant, traffic_core
from uav_agent.core import AgentCore
from uav_agent.events import Resolution
from uav_agent.process import AgentParticipant
from uav_agent.tracking import TrackerPool


@dataclass
class InProcessResult:
    sim_time_s: float
    wall_time_s: float
    steps: int
    min_separation_m: float
    los_pairs: set[tuple[str, str]]
    strategies: dict[str, list[str]]
    truth: dict[str, list[tuple[float, float, float]]]  # id -> [(t_s, x_m, y_m)]


def run_in_process(scenario: Scenario | dict[str, Any]) -> InProcessResult:
    """Fly a scenario (validated, or in its plain-dict form, which is validated here)."""
    if not isinstance(scenario, Scenario):
        scenario = scenario_from_dict(scenario)
    pool = TrackerPool()
    agents = [AgentCore(agent_config(scenario, u.id), trackers=pool) for u in scenario.uavs]
    traffic = traffic_core(traffic_config(scenario)) if scenario.intruders else None
    step_s = scenario.step_s
    radius_m = scenario.separation.horizontal_m
    vertical_m = scenario.separation.vertical_m or math.inf
    n_steps = math.floor(scenario.duration_s / step_s + 1e-9) + 1
    strategies: dict[str, list[str]] = {a.config.id: [] for a in agents}
    truth: dict[str, list[tuple[float, float, float]]] = {}
    min_sep = math.inf
    los: set[tuple[str, str]] = set()
    t0 = time.perf_counter()
    step = 0
    for step in range(n_steps):
        t_s = step * step_s
        sent: list[tuple[int, bytes, int, float, str, tuple[float, float, float]]] = []
        positions: list[tuple[str, str, float, float, float]] = []
        for agent in agents:
            agent.take_in(t_s)
        for agent in agents:
            out = agent.step(t_s)
            sent += [
                (agent.config.icao, f.frame, f.seq, f.t_sent_s, f.tile, f.pos_m) for f in out.frames
            ]
            strategies[agent.config.id] += [
                str(e.strategy) for e in out.events if isinstance(e, Resolution)
            ]
            if out.truth is not None:  # a landed UAV is no longer an aircraft
                positions.append(
                    (agent.config.id, "uav", out.truth.x_m, out.truth.y_m, out.truth.alt_m)
                )
        if traffic is not None:
            frames, intruders = traffic.step(t_s)
            sent += [(f.icao, f.frame, f.seq, f.t_sent_s, f.tile, f.pos_m) for f in frames]
            positions += [(a["id"], "intruder", a["x_m"], a["y_m"], a["alt_m"]) for a in intruders]
        for i, (id_a, kind_a, xa, ya, za) in enumerate(positions):
            truth.setdefault(id_a, []).append((t_s, xa, ya))
            for id_b, kind_b, xb, yb, zb in positions[i + 1 :]:
                if kind_a == kind_b == "intruder":
                    continue
                d = math.hypot(xa - xb, ya - yb)
                min_sep = min(min_sep, d)
                if d < radius_m and abs(za - zb) < vertical_m:
                    los.add((min(id_a, id_b), max(id_a, id_b)))
        for agent in agents:
            for icao, frame, seq, t_sent, tile, pos in sent:
                if icao != agent.config.icao:
                    agent.hear(frame, icao, seq, t_sent, step, tile=tile, sender_pos_m=pos)
        if all(a.arrived for a in agents):
            break
    return InProcessResult(
        (step + 1) * step_s, time.perf_counter() - t0, step + 1, min_sep, los, strategies, truth
    )


def summarise_in_process(scenario: Scenario) -> dict[str, Any]:
    """Fly a scenario in process and score it exactly as ``uavsim run`` does.

    The cores are driven as the lockstep node drives them (the same participants, every
    frame of step k heard before step k+1, the run ending after the step in which every
    process is done, or after the last step), and everything they publish goes, as the
    same wire messages, into the runner's own :class:`~scenarios.recorder.Recorder`;
    the result is what :func:`scenarios.metrics.summarise` makes of it: the content of
    ``summary.json`` of the distributed run, wall-clock time aside.
    """
    keys = RunKeys(f"inprocess-{scenario.name}")
    scenario_dict = scenario_to_dict(scenario)
    pool = TrackerPool()
    cores = [AgentCore(agent_config(scenario, u.id), trackers=pool) for u in scenario.uavs]
    participants: list[tuple[str, Participant]] = [
        (u.id, AgentParticipant(core)) for u, core in zip(scenario.uavs, cores, strict=True)
    ]
    if scenario.intruders:
        participants.append(
            (TRAFFIC_ID, TrafficParticipant(traffic_core(traffic_config(scenario))))
        )
    n_steps = math.floor(scenario.duration_s / scenario.step_s + 1e-9) + 1
    t0 = time.perf_counter()
    recorder = Recorder(scenario_dict, keys, None)
    step = 0
    for step in range(n_steps):
        t_s = step * scenario.step_s
        for core in cores:
            core.take_in(t_s)
        outs = [(pid, p.tick(step, t_s)) for pid, p in participants]
        for pid, out in outs:
            if out.events:
                recorder.handle(keys.event(pid), EventMessage(t_s, out.events).encode(), None)
            if out.truth is not None:
                recorder.handle(keys.truth(pid), TruthMessage(t_s, out.truth).encode(), None)
            for icao, frame, t_sent_s, seq, tile, pos_m in out.frames:
                meta = FrameMeta(t_sent_s, seq, step, *pos_m)
                recorder.handle(keys.adsb(icao, tile), frame, meta.encode())
                for other, p in participants:
                    if other != pid:
                        p.hear(icao, frame, meta, None, tile)
        if all(out.done for _, out in outs):
            break
    for pid, p in participants:
        recorder.handle(
            keys.event(pid),
            FinalRecord(step * scenario.step_s, p.final_record()).encode(),
            None,
        )
    return summarise(
        scenario_dict,
        recorder.record,
        seed=scenario.seed,
        wall_time_s=time.perf_counter() - t0,
        sim_time_s=recorder.sim_time_s,
    )
