"""Zenoh session options, added the same way to every uavsim command.

As in zenoh-python's own examples: `--mode`, `--connect`, `--listen`,
`--config`, `--no-multicast-scouting`. This module and the process shells are
the only places that import zenoh.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import zenoh

__all__ = [
    "TlsFiles",
    "add_zenoh_args",
    "config_from_args",
    "fleet_access_control",
    "make_config",
    "zenoh_argv",
]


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
    group.add_argument(
        "--lease-s",
        type=float,
        help="link lease: a peer silent this long is dropped (zenoh default 10 s)",
    )


@dataclass(frozen=True)
class TlsFiles:
    """PEM files of a fleet member: the fleet CA, this node's certificate and key.

    With `mtls` both ends of every link show a certificate signed by the CA: a
    node without one cannot even connect. The certificate's common name is the
    node's identity for access control (see `fleet_access_control`).
    """

    ca: str
    cert: str
    key: str
    mtls: bool = True


def fleet_access_control(fleet: Sequence[str], monitors: Sequence[str] = ()) -> dict[str, Any]:
    """Zenoh access control for a router: only the fleet may publish on uavsim keys.

    `fleet` and `monitors` are certificate common names. Fleet members may do
    everything under `uavsim/**`; monitors (ground stations, feeds) may only
    subscribe; everyone else, and everything else, is denied.
    """
    everything = [
        "put",
        "delete",
        "declare_subscriber",
        "query",
        "declare_queryable",
        "reply",
        "liveliness_token",
        "declare_liveliness_subscriber",
        "liveliness_query",
    ]
    return {
        "enabled": True,
        "default_permission": "deny",
        "rules": [
            {
                "id": "fleet",
                "messages": everything,
                "flows": ["ingress", "egress"],
                "permission": "allow",
                "key_exprs": ["uavsim/**"],
            },
            {
                "id": "monitor_subscribe",
                "messages": ["declare_subscriber", "declare_liveliness_subscriber"],
                "flows": ["ingress"],
                "permission": "allow",
                "key_exprs": ["uavsim/**"],
            },
            {
                "id": "monitor_receive",
                "messages": ["put", "delete", "liveliness_token"],
                "flows": ["egress"],
                "permission": "allow",
                "key_exprs": ["uavsim/**"],
            },
        ],
        "subjects": [
            {"id": "fleet", "cert_common_names": list(fleet)},
            *([{"id": "monitors", "cert_common_names": list(monitors)}] if monitors else []),
        ],
        "policies": [
            {"rules": ["fleet"], "subjects": ["fleet"]},
            *(
                [{"rules": ["monitor_subscribe", "monitor_receive"], "subjects": ["monitors"]}]
                if monitors
                else []
            ),
        ],
    }


def make_config(
    *,
    mode: str = "peer",
    connect: Sequence[str] = (),
    listen: Sequence[str] = (),
    config_file: str | None = None,
    multicast_scouting: bool = True,
    tls: TlsFiles | None = None,
    access_control: dict[str, Any] | None = None,
    lease_s: float | None = None,
) -> zenoh.Config:
    """A zenoh.Config; `lease_s` shortens the link lease (default 10 s) so that a
    frozen process loses its links, and so its liveliness tokens, that fast."""
    conf = zenoh.Config.from_file(config_file) if config_file else zenoh.Config()
    if lease_s is not None:
        conf.insert_json5("transport/link/tx/lease", json.dumps(int(lease_s * 1000)))
        conf.insert_json5("transport/link/tx/keep_alive", "4")
    if tls is not None:
        conf.insert_json5(
            "transport/link/tls",
            json.dumps(
                {
                    "root_ca_certificate": tls.ca,
                    "listen_certificate": tls.cert,
                    "listen_private_key": tls.key,
                    "connect_certificate": tls.cert,
                    "connect_private_key": tls.key,
                    "enable_mtls": tls.mtls,
                    # Fleet nodes are addressed by IP on ad-hoc radio networks; the
                    # CA signature, not the host name, is what identifies them.
                    "verify_name_on_connect": False,
                }
            ),
        )
    if access_control is not None:
        conf.insert_json5("access_control", json.dumps(access_control))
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
        lease_s=args.lease_s,
    )


def zenoh_argv(
    *,
    mode: str,
    connect: Sequence[str] = (),
    listen: Sequence[str] = (),
    multicast_scouting: bool = True,
    lease_s: float | None = None,
) -> list[str]:
    """The command-line form of these options, for spawning a child process."""
    argv = ["--mode", mode]
    if lease_s is not None:
        argv += ["--lease-s", repr(lease_s)]
    for endpoint in connect:
        argv += ["--connect", endpoint]
    for endpoint in listen:
        argv += ["--listen", endpoint]
    if not multicast_scouting:
        argv.append("--no-multicast-scouting")
    return argv
