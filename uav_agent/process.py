"""`python -m uav_agent` / `uavsim agent`: one cooperative UAV as its own process.

A thin shell: read its typed configuration (one JSON file, built from the
scenario by `scenarios.assemble` and written by the runner), build the pure
`AgentCore` and hand it to the `broadcaster.bus.node.Node` that owns Zenoh and
the clock.
"""

from __future__ import annotations

import argparse
import logging
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from broadcaster.bus.node import Node, NodeSettings, TickOutput
from broadcaster.bus.wire import FrameMeta
from broadcaster.bus.zenoh_io import add_zenoh_args, config_from_args
from broadcaster.config import ConfigError, load_json
from uav_agent.core import AgentConfig, AgentCore

__all__ = ["AgentParticipant", "AgentProcessConfig", "build_parser", "main", "run_agent"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class AgentProcessConfig:
    """Everything one agent process is handed (the JSON file of ``--config-json``):
    its node settings (run, id, peers, clock) and its core's AgentConfig."""

    node: NodeSettings
    agent: AgentConfig


class AgentParticipant:
    """Adapts the pure AgentCore to the Node's tick protocol."""

    def __init__(self, core: AgentCore) -> None:
        self.core = core

    def hear(
        self, sender_icao: int, frame: bytes, meta: FrameMeta, t_heard_s: float | None, tile: str
    ) -> None:
        self.core.hear(
            frame,
            sender_icao,
            meta.seq,
            meta.t_sent_s,
            meta.step,
            t_heard_s,
            tile,
            meta.pos_m,
            time_resolution_s=meta.time_resolution_s,
        )

    def listening_tiles(self) -> frozenset[str] | None:
        return self.core.listening_tiles()

    def absorb(self, t_s: float) -> None:
        self.core.absorb(t_s)

    def tick(self, step: int, t_s: float) -> TickOutput:
        cfg = self.core.config
        out = self.core.step(t_s)
        truth: dict[str, Any] | None = None
        if out.truth is not None:  # None before departure and once landed: no truth
            aircraft = {"id": cfg.id, "kind": "uav", "icao": f"{cfg.icao:06X}"}
            aircraft.update(out.truth.to_wire())
            tracks = [{"observer": cfg.id, **t.to_wire()} for t in out.tracks]
            truth = {"aircraft": [aircraft], "tracks": tracks}
        return TickOutput(
            frames=[(cfg.icao, f.frame, f.t_sent_s, f.seq, f.tile, f.pos_m) for f in out.frames],
            truth=truth,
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
    parser.add_argument(
        "--config-json",
        required=True,
        type=Path,
        help="this process's configuration as JSON (written by `uavsim run` into the run folder)",
    )
    parser.add_argument("--log-level", default="WARNING", help="Python logging level")
    add_zenoh_args(parser)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        config = load_json(AgentProcessConfig, args.config_json)
    except ConfigError as exc:
        print(f"uavsim agent: --config-json: {exc}", file=sys.stderr)
        return 2
    logging.basicConfig(
        level=args.log_level.upper(),
        format=f"%(asctime)s {config.agent.id} %(name)s %(levelname)s %(message)s",
    )
    return run_agent(config, config_from_args(args))


def run_agent(config: AgentProcessConfig, zenoh_config: Any) -> int:
    """Run the UAV of `config` to the end of its run."""
    return Node(config.node, zenoh_config).run(AgentParticipant(AgentCore(config.agent)))
