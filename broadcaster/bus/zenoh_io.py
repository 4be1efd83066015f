"""Zenoh session options, added the same way to every uavsim command.

As in zenoh-python's own examples: `--mode`, `--connect`, `--listen`,
`--config`, `--no-multicast-scouting`. This module and the process shells are
the only places that import zenoh.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import zenoh

from broadcaster.bus.keys import validate_name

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


def fleet_access_control(
    fleet: Sequence[str],
    monitors: Sequence[str] = (),
    members: Mapping[str, int] | None = None,
) -> dict[str, Any]:
    """Zenoh access control for a router: only the fleet may publish on uavsim keys.

    `fleet`, `monitors` and the keys of `members` are certificate common names.
    `fleet` names may do everything under `uavsim/**` (a ground runner, the traffic
    generator). A member (`members`: name -> its ICAO address) may subscribe to and
    receive everything under `uavsim/**` but put only its own keys in any run: ADS-B
    frames on its own address (`air/adsb/<any tile>/<ICAO>`), and, as process id = its
    certificate name, its hello, markers, truth, events and liveliness token; so a
    compromised member cannot put frames under another address (it can still flood its
    own, which the receivers' per-sender rate limit cuts: broadcaster.bus.rate_limit).
    Monitors (ground stations, feeds) may only subscribe; everyone else, and
    everything else, is denied.
    """
    members = dict(members or {})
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
    rules: list[dict[str, Any]] = [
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
    ]
    subjects: list[dict[str, Any]] = []
    policies: list[dict[str, Any]] = []
    if fleet:
        subjects.append({"id": "fleet", "cert_common_names": list(fleet)})
        policies.append({"rules": ["fleet"], "subjects": ["fleet"]})
    if monitors:
        subjects.append({"id": "monitors", "cert_common_names": list(monitors)})
        policies.append(
            {"rules": ["monitor_subscribe", "monitor_receive"], "subjects": ["monitors"]}
        )
    if members:
        rules += [
            {
                "id": "member_listen",
                "messages": [
                    "declare_subscriber",
                    "declare_liveliness_subscriber",
                    "liveliness_query",
                    "query",
                ],
                "flows": ["ingress"],
                "permission": "allow",
                "key_exprs": ["uavsim/**"],
            },
            {
                "id": "member_receive",
                "messages": ["put", "delete", "liveliness_token", "reply"],
                "flows": ["egress"],
                "permission": "allow",
                "key_exprs": ["uavsim/**"],
            },
        ]
    for i, (name, icao) in enumerate(sorted(members.items())):
        if not 0 <= icao < 2**24:
            raise ValueError(f"members: {name}: {icao!r} is not a 24-bit ICAO address")
        validate_name(f"members: {name}", name)  # it is the member's process id in keys
        rules += [
            {
                "id": f"member{i}_put",
                "messages": ["put", "delete"],
                "flows": ["ingress"],
                "permission": "allow",
                "key_exprs": [
                    f"uavsim/*/air/adsb/*/{icao:06X}",
                    f"uavsim/*/air/hello/{name}",
                    f"uavsim/*/air/sync/{name}",
                    f"uavsim/*/rec/truth/{name}",
                    f"uavsim/*/rec/event/{name}",
                ],
            },
            {
                "id": f"member{i}_alive",
                "messages": ["liveliness_token"],
                "flows": ["ingress"],
                "permission": "allow",
                "key_exprs": [f"uavsim/*/alive/{name}"],
            },
        ]
        subjects.append({"id": f"member{i}", "cert_common_names": [name]})
        policies.append(
            {
                "rules": ["member_listen", "member_receive", f"member{i}_put", f"member{i}_alive"],
                "subjects": [f"member{i}"],
            }
        )
    return {
        "enabled": True,
        "default_permission": "deny",
        "rules": rules,
        "subjects": subjects,
        "policies": policies,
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
    frozen process loses its links, and so its liveliness tokens, that fast. Without
    `config_file`, Zenoh's shared-memory transport is off; a file's settings are its own."""
    if config_file:
        conf = zenoh.Config.from_file(config_file)
    else:
        conf = zenoh.Config()
        # Zenoh's shared-memory transport (on by default) gives a process a 16 MiB pool,
        # resident, once it publishes a message above 3 KiB, and every process it sends
        # to maps that pool too. The fleet's traffic is frames of 14 bytes and small
        # records, which gain nothing from it; the pools were a fifth of an agent's
        # memory (BENCHMARKS.md).
        conf.insert_json5("transport/shared_memory/enabled", "false")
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
