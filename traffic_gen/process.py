"""`python -m traffic_gen`: every scripted intruder of a scenario, in one process."""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path
from typing import Any

from broadcaster.bus.node import TRAFFIC_ID, Node, TickOutput, lockstep_settings
from broadcaster.bus.wire import FrameMeta
from broadcaster.bus.zenoh_io import add_zenoh_args, config_from_args
from broadcaster.channel import ChannelModel
from broadcaster.geo import GeoOrigin
from traffic_gen.core import TrafficCore
from traffic_gen.script import script_from_dict

__all__ = ["PROCESS_ID", "TrafficParticipant", "main", "traffic_core_from_scenario"]

PROCESS_ID = TRAFFIC_ID


def traffic_core_from_scenario(scenario: dict[str, Any]) -> TrafficCore:
    origin = scenario["origin"]
    adsb = scenario["adsb"]
    return TrafficCore(
        [script_from_dict(d) for d in scenario.get("intruders", [])],
        origin=GeoOrigin(
            float(origin["lat_deg"]), float(origin["lon_deg"]), float(origin["alt_m"])
        ),
        step_s=float(scenario["step_s"]),
        channel=ChannelModel(
            loss=float(adsb["loss"]),
            latency_s=float(adsb["latency_s"]),
            latency_jitter_s=float(adsb["latency_jitter_s"]),
            position_noise_m=float(adsb["position_noise_m"]),
            seed=int(scenario["seed"]),
        ),
        seed=int(scenario["seed"]),
    )


class TrafficParticipant:
    def __init__(self, core: TrafficCore) -> None:
        self.core = core

    def hear(
        self, sender_icao: int, frame: bytes, meta: FrameMeta, t_heard_s: float | None, tile: str
    ) -> None:
        """Scripted intruders hear nothing."""

    def listening_tiles(self) -> frozenset[str] | None:
        return frozenset()  # so in real time no frame is delivered to it at all

    def tick(self, step: int, t_s: float) -> TickOutput:
        frames, truth = self.core.step(t_s)
        return TickOutput(
            frames=[(f.icao, f.frame, f.t_sent_s, f.seq, f.tile) for f in frames],
            truth={"aircraft": truth, "tracks": []},
            done=True,  # intruders never hold the run open
        )

    def final_record(self) -> dict[str, Any]:
        return {"id": PROCESS_ID, "adsb": {"sent": self.core.sent}}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m traffic_gen",
        description="Fly a scenario's scripted intruders, broadcasting ADS-B; they never avoid.",
    )
    parser.add_argument("--run", required=True, help="run id: the Zenoh key prefix of this run")
    parser.add_argument(
        "--scenario-json", required=True, type=Path, help="the resolved scenario as JSON"
    )
    parser.add_argument("--log-level", default="WARNING")
    add_zenoh_args(parser)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(
        level=args.log_level.upper(),
        format="%(asctime)s traffic %(name)s %(levelname)s %(message)s",
    )
    try:
        scenario = json.loads(args.scenario_json.read_text())
        settings = lockstep_settings(scenario, args.run, PROCESS_ID)
        core = traffic_core_from_scenario(scenario)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        print(f"traffic_gen: --scenario-json: {args.scenario_json}: {exc}", file=sys.stderr)
        return 2
    return Node(settings, config_from_args(args)).run(TrafficParticipant(core))
