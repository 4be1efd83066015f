"""`uavsim router`: a Zenoh router for larger fleets (clients connect to it).

zenohd is not packaged here; the Python API runs the same router. With TLS
files every link is mutual TLS (a node without a certificate of the fleet CA
cannot connect), and with `--fleet` names access control lets only those
certificate common names publish under `uavsim/**`; `--monitor` names may
subscribe only. A fleet name given with its ICAO address (`--fleet uav1=4840D6`)
is a member that may put only its own keys: ADS-B on that address, and its own
hello, markers, truth, events and liveliness under process id = its name
(`fleet_access_control`).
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
        metavar="CN[=ICAO]",
        help="certificate common name allowed to publish; with =ICAO (6 hex digits) only "
        "ADS-B on that address and the keys of process id CN",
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
    full, members = [], {}
    for given in args.fleet:
        name, sep, icao = given.partition("=")
        if not sep:
            full.append(name)
        elif len(icao) == 6 and all(c in "0123456789abcdefABCDEF" for c in icao):
            members[name] = int(icao, 16)
        else:
            print(
                f"uavsim router: --fleet {given}: the address after = must be 6 hex digits",
                file=sys.stderr,
            )
            return 2
    try:
        config = make_config(
            mode="router",
            listen=args.listen or ["tcp/127.0.0.1:7447"],
            connect=args.connect,
            multicast_scouting=False,
            tls=tls,
            access_control=(
                fleet_access_control(full, args.monitor, members) if args.fleet else None
            ),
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
