"""`python -m uav_agent` / `uavsim agent`: one cooperative UAV as its own process.

A thin shell: parse arguments, build the pure `AgentCore` from the scenario,
and hand it to the `broadcaster.node.Node` that owns Zenoh and the clock.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import sys
from pathlib import Path
from typing import Any

from broadcaster.channel import ChannelModel
from broadcaster.geo import GeoOrigin
from broadcaster.keys import FrameMeta
from broadcaster.node import Node, NodeSettings, TickOutput, lockstep_settings
from broadcaster.zenoh_io import add_zenoh_args, config_from_args
from uav_agent.core import AgentConfig, AgentCore
from uav_agent.guidance import GuidanceConfig
from uav_agent.kinematics import Limits
from uav_agent.resolution import Cost, Strategy

__all__ = ["AgentParticipant", "agent_config_from_scenario", "build_parser", "main", "run_agent"]

log = logging.getLogger(__name__)


def agent_config_from_scenario(scenario: dict[str, Any], uav_id: str) -> AgentConfig:
    """The AgentConfig of UAV `uav_id` from a scenario in its plain-dict form."""
    matches = [u for u in scenario["uavs"] if u["id"] == uav_id]
    if not matches:
        known = ", ".join(u["id"] for u in scenario["uavs"])
        raise ValueError(f"id: {uav_id!r} is not a UAV of scenario {scenario['name']!r} ({known})")
    uav = matches[0]
    sep, det, res = scenario["separation"], scenario["detection"], scenario["resolution"]
    adsb, trk, perf = scenario["adsb"], scenario["tracker"], scenario["performance"]
    origin = scenario["origin"]
    dv_max = float(res["dv_max_mps"])
    return AgentConfig(
        id=uav["id"],
        icao=int(uav["icao"], 16),
        callsign=uav["callsign"],
        start_m=(float(uav["start_m"][0]), float(uav["start_m"][1])),
        alt_m=float(uav["alt_m"]),
        heading_rad=math.radians(float(uav["heading_deg"])),
        speed_mps=float(uav["speed_mps"]),
        goal_m=(float(uav["goal_m"][0]), float(uav["goal_m"][1])),
        origin=GeoOrigin(
            float(origin["lat_deg"]), float(origin["lon_deg"]), float(origin["alt_m"])
        ),
        step_s=float(scenario["step_s"]),
        guidance=GuidanceConfig(
            radius_m=float(sep["horizontal_m"]),
            vertical_m=float(sep["vertical_m"]),
            lookahead_s=float(det["lookahead_s"]),
            dv_max_mps=dv_max,
            dheading_max_rad=math.radians(float(res["dheading_max_deg"])),
            k1=float(res["k1"]),
            k2=float(res["k2"]),
            cost=Cost(str(res["cost"])),
            margin=float(res["margin"]),
            priority=tuple(Strategy(p) for p in res["priority"]),
            hold_s=float(res["hold_s"]),
        ),
        limits=Limits(
            turn_rate_max_radps=math.radians(float(perf["turn_rate_max_dps"])),
            accel_mps2=float(perf["accel_mps2"]),
            speed_min_mps=max(0.0, float(uav["speed_mps"]) - dv_max),
            speed_max_mps=float(uav["speed_mps"]) + dv_max,
        ),
        channel=ChannelModel(
            loss=float(adsb["loss"]),
            latency_s=float(adsb["latency_s"]),
            latency_jitter_s=float(adsb["latency_jitter_s"]),
            position_noise_m=float(adsb["position_noise_m"]),
            seed=int(scenario["seed"]),
        ),
        seed=int(scenario["seed"]),
        filter_name=str(trk["filter"]),
        track_timeout_s=float(trk["track_timeout_s"]),
        surveillance_range_m=(
            None
            if adsb.get("surveillance_range_m") is None
            else float(adsb["surveillance_range_m"])
        ),
    )


class AgentParticipant:
    """Adapts the pure AgentCore to the Node's tick protocol."""

    def __init__(self, core: AgentCore) -> None:
        self.core = core

    def hear(
        self, sender_icao: int, frame: bytes, meta: FrameMeta, t_heard_s: float | None, tile: str
    ) -> None:
        self.core.hear(frame, sender_icao, meta.seq, meta.t_sent_s, meta.step, t_heard_s, tile)

    def listening_tiles(self) -> frozenset[str] | None:
        return self.core.listening_tiles()

    def tick(self, step: int, t_s: float) -> TickOutput:
        cfg = self.core.config
        out = self.core.step(t_s)
        aircraft = {"id": cfg.id, "kind": "uav", "icao": f"{cfg.icao:06X}", **out.truth.to_wire()}
        tracks = [{"observer": cfg.id, **t.to_wire()} for t in out.tracks]
        return TickOutput(
            frames=[(cfg.icao, f.frame, f.t_sent_s, f.seq, f.tile) for f in out.frames],
            truth={"aircraft": [aircraft], "tracks": tracks},
            events=[{"id": cfg.id, **e.to_wire()} for e in out.events],
            done=self.core.arrived,
        )

    def final_record(self) -> dict[str, Any]:
        return {"id": self.core.config.id, "adsb": self.core.stats()}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="uavsim agent",
        description=(
            "Run one cooperative UAV: it flies to its goal, broadcasts ADS-B 1090ES "
            "squitters on Zenoh, tracks what it hears with a UKF and resolves "
            "velocity-obstacle conflicts. Normally started by `uavsim run`."
        ),
    )
    parser.add_argument("--run", required=True, help="run id: the Zenoh key prefix of this run")
    parser.add_argument("--id", required=True, help="this UAV's id in the scenario")
    parser.add_argument(
        "--scenario-json",
        required=True,
        type=Path,
        help="the resolved scenario as JSON (written by `uavsim run` into the run folder)",
    )
    parser.add_argument("--log-level", default="WARNING", help="Python logging level")
    add_zenoh_args(parser)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(
        level=args.log_level.upper(),
        format=f"%(asctime)s {args.id} %(name)s %(levelname)s %(message)s",
    )
    try:
        scenario = json.loads(args.scenario_json.read_text())
        settings = lockstep_settings(scenario, args.run, args.id)
    except (OSError, ValueError) as exc:
        print(f"uavsim agent: --scenario-json: {args.scenario_json}: {exc}", file=sys.stderr)
        return 2
    return run_agent(scenario, args.id, settings, config_from_args(args))


def run_agent(
    scenario: dict[str, Any], uav_id: str, settings: NodeSettings, zenoh_config: Any
) -> int:
    """Build UAV `uav_id` of a (validated, plain-dict) scenario and run it to the end."""
    try:
        config = agent_config_from_scenario(scenario, uav_id)
    except (ValueError, KeyError, TypeError) as exc:
        print(f"uavsim agent: {exc}", file=sys.stderr)
        return 2
    return Node(settings, zenoh_config).run(AgentParticipant(AgentCore(config)))
