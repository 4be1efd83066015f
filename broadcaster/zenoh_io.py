"""Zenoh session options, added the same way to every uavsim command.

As in zenoh-python's own examples: `--mode`, `--connect`, `--listen`,
`--config`, `--no-multicast-scouting`. This module and the process shells are
the only places that import zenoh.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence

import zenoh

__all__ = ["add_zenoh_args", "config_from_args", "make_config", "zenoh_argv"]


def add_zenoh_args(parser: argparse.ArgumentParser, *, default_mode: str = "peer") -> None:
    group = parser.add_argument_group("zenoh")
    group.add_argument(
        "--mode",
        choices=("peer", "client", "router"),
        default=default_mode,
        help=f"zenoh session mode (default: {default_mode})",
    )
    group.add_argument(
        "--connect",
        action="append",
        default=[],
        metavar="ENDPOINT",
        help="endpoint to connect to, e.g. tcp/192.168.1.10:7447 (repeatable)",
    )
    group.add_argument(
        "--listen",
        action="append",
        default=[],
        metavar="ENDPOINT",
        help="endpoint to listen on, e.g. tcp/0.0.0.0:7447 (repeatable)",
    )
    group.add_argument("--config", metavar="FILE", help="a zenoh JSON5 configuration file")
    group.add_argument(
        "--no-multicast-scouting",
        action="store_true",
        help="disable multicast scouting (use explicit --connect endpoints)",
    )


def make_config(
    *,
    mode: str = "peer",
    connect: Sequence[str] = (),
    listen: Sequence[str] = (),
    config_file: str | None = None,
    multicast_scouting: bool = True,
) -> zenoh.Config:
    conf = zenoh.Config.from_file(config_file) if config_file else zenoh.Config()
    conf.insert_json5("mode", json.dumps(mode))
    if connect:
        conf.insert_json5("connect/endpoints", json.dumps(list(connect)))
    if listen:
        conf.insert_json5("listen/endpoints", json.dumps(list(listen)))
    if not multicast_scouting:
        conf.insert_json5("scouting/multicast/enabled", "false")
    return conf


def config_from_args(args: argparse.Namespace) -> zenoh.Config:
    return make_config(
        mode=args.mode,
        connect=args.connect,
        listen=args.listen,
        config_file=args.config,
        multicast_scouting=not args.no_multicast_scouting,
    )


def zenoh_argv(
    *,
    mode: str,
    connect: Sequence[str] = (),
    listen: Sequence[str] = (),
    multicast_scouting: bool = True,
) -> list[str]:
    """The command-line form of these options, for spawning a child process."""
    argv = ["--mode", mode]
    for endpoint in connect:
        argv += ["--connect", endpoint]
    for endpoint in listen:
        argv += ["--listen", endpoint]
    if not multicast_scouting:
        argv.append("--no-multicast-scouting")
    return argv
