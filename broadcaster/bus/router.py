"""`uavsim router`: a Zenoh router for larger fleets (clients connect to it).

zenohd is not packaged here; the Python API runs the same router. With TLS
files every link is mutual TLS (a node without a certificate of the fleet CA
cannot connect), and with `--fleet` names access control lets only those
certificate common names publish under `uavsim/**`; `--monitor` names may
subscribe only.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading

import zenoh

from broadcaster.bus.zenoh_io import TlsFiles, fleet_access_control, make_config

__all__ = ["build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="uavsim router",
        description=(
            "Host a Zenoh router for a uavsim fleet. Agents connect to it in client mode "
            "(zenoh: {mode: client, connect: [tcp/HOST:7447]} in their agent file)."
        ),
    )
    parser.add_argument(
        "--listen",
        action="append",
        default=[],
        metavar="ENDPOINT",
        help="endpoint to listen on (repeatable; default tcp/127.0.0.1:7447)",
    )
    parser.add_argument(
        "--connect", action="append", default=[], metavar="ENDPOINT", help="another router"
    )
    parser.add_argument(
        "--tls-ca", help="fleet CA certificate (PEM); with --tls-cert/--tls-key: mutual TLS"
    )
    parser.add_argument("--tls-cert", help="this router's certificate (PEM)")
    parser.add_argument("--tls-key", help="this router's private key (PEM)")
    parser.add_argument(
        "--fleet",
        action="append",
        default=[],
        metavar="CN",
        help="certificate common name allowed to publish",
    )
    parser.add_argument(
        "--monitor",
        action="append",
        default=[],
        metavar="CN",
        help="certificate common name allowed to subscribe only",
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    tls_args = (args.tls_ca, args.tls_cert, args.tls_key)
    if any(tls_args) and not all(tls_args):
        print("uavsim router: --tls-ca, --tls-cert and --tls-key go together", file=sys.stderr)
        return 2
    if (args.fleet or args.monitor) and not all(tls_args):
        print(
            "uavsim router: --fleet/--monitor need TLS: identities are certificate names",
            file=sys.stderr,
        )
        return 2
    tls = TlsFiles(*tls_args) if all(tls_args) else None
    try:
        config = make_config(
            mode="router",
            listen=args.listen or ["tcp/127.0.0.1:7447"],
            connect=args.connect,
            multicast_scouting=False,
            tls=tls,
            access_control=fleet_access_control(args.fleet, args.monitor) if args.fleet else None,
        )
    except Exception as exc:
        print(f"uavsim router: {exc}", file=sys.stderr)
        return 2
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    try:
        session = zenoh.open(config)
    except Exception as exc:
        print(f"uavsim router: cannot start: {exc}", file=sys.stderr)
        return 2
    with session:
        print(
            f"uavsim router listening on {', '.join(args.listen or ['tcp/127.0.0.1:7447'])}",
            flush=True,
        )
        while not stop.wait(0.5):
            pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
