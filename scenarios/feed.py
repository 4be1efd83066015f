"""`uavsim feed`: the process shell and command line of the TCP feed server.

:func:`serve_run` subscribes to the run's ``air/adsb/*/*`` on Zenoh; the
callback only decodes the FrameMeta and calls
:meth:`broadcaster.feeds.server.FeedServer.publish`; SIGINT/SIGTERM end it
cleanly. :func:`add_feed_arguments` and :func:`settings_from_args` are the
feed options shared by `uavsim feed`, `run --feed` and `replay --feed`.

Defaults: loopback only (``--bind 127.0.0.1``), the conventional dump1090
ports 30005 (Beast), 30002 (AVR) and 30003 (SBS); port 0 takes any free port.
Timestamps: the Beast and AVR ``@`` counters are 12 MHz ticks of simulated
time; SBS dates and times are ``--epoch`` (default: when the feed started)
plus simulated time.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import logging
import signal
import sys
import threading
import time
from collections.abc import Sequence
from typing import Any

from broadcaster.bus.keys import RunKeys, validate_name
from broadcaster.bus.wire import FrameMeta
from broadcaster.feeds.formats import DEFAULT_PORTS, FORMATS
from broadcaster.feeds.server import FeedServer, FeedServerError, FeedSettings, describe

__all__ = [
    "add_feed_arguments",
    "build_parser",
    "feed_argv",
    "main",
    "parse_epoch",
    "serve_run",
    "settings_from_args",
]

log = logging.getLogger(__name__)

PREFIX = "uavsim feed"
EXIT_OK = 0
EXIT_BAD_INPUT = 2


# --------------------------------------------------------------------------- command line


def add_feed_arguments(parser: argparse.ArgumentParser, *, title: str = "feed") -> None:
    """The feed options, the same for `uavsim feed`, `run --feed` and `replay --feed`."""
    group = parser.add_argument_group(title)
    group.add_argument(
        "--bind",
        default="127.0.0.1",
        metavar="ADDRESS",
        help="address the feed ports listen on (default 127.0.0.1, loopback only; "
        "0.0.0.0 serves the network)",
    )
    for fmt, what in (
        ("beast", "Beast binary"),
        ("avr", "AVR raw text"),
        ("sbs", "SBS/BaseStation"),
    ):
        group.add_argument(
            f"--{fmt}-port",
            default=str(DEFAULT_PORTS[fmt]),
            metavar="PORT",
            help=f"TCP port of the {what} feed (default {DEFAULT_PORTS[fmt]}; 0: any free port)",
        )
    group.add_argument(
        "--formats",
        default=",".join(FORMATS),
        metavar="LIST",
        help="comma-separated formats to serve, from beast, avr, sbs (default: all three)",
    )
    group.add_argument(
        "--avr-timestamps",
        action="store_true",
        help="AVR lines as @<12-hex 12 MHz counter><frame>; instead of *<frame>;",
    )
    group.add_argument(
        "--epoch",
        default="now",
        metavar="TIME",
        help="UTC date and time of simulated t=0 for SBS dates, ISO 8601 "
        "(e.g. 2024-06-01T12:00:00Z), or 'now' (default: when the feed starts)",
    )
    for fmt, what in (("avr", "AVR lines"), ("beast", "Beast")):
        group.add_argument(
            f"--push-{fmt}",
            action="append",
            default=[],
            metavar="HOST:PORT",
            help=f"also connect out to HOST:PORT and send {what} there, e.g. dump1090's "
            f"{'raw' if fmt == 'avr' else 'Beast'} input "
            f"({30001 if fmt == 'avr' else 30004}); reconnects when lost (repeatable)",
        )
    group.add_argument(
        "--client-buffer-kib",
        default="256",
        metavar="KIB",
        help="a client with more than this unsent is dropped as too slow (default 256)",
    )


def _port(option: str, text: str) -> int:
    try:
        port = int(text, 10)
    except ValueError:
        raise FeedServerError(f"{option}: {text!r} is not a port number") from None
    if not 0 <= port <= 65535:
        raise FeedServerError(f"{option}: {port} must be 0-65535")
    return port


def _host_port(option: str, text: str) -> tuple[str, int]:
    host, sep, port_text = text.rpartition(":")
    if not sep or not host or not port_text.isdigit() or not 0 < int(port_text) < 65536:
        raise FeedServerError(f"{option}: {text!r} must be HOST:PORT with PORT 1-65535")
    return host.strip("[]"), int(port_text)


def parse_epoch(text: str) -> float | None:
    """``now`` -> None; else an ISO 8601 time (UTC unless it says otherwise) -> Unix seconds."""
    if text.strip().lower() == "now":
        return None
    try:
        when = _dt.datetime.fromisoformat(text.strip().replace("Z", "+00:00"))
    except ValueError:
        raise FeedServerError(
            f"--epoch: {text!r} is not an ISO 8601 time like 2024-06-01T12:00:00Z, or 'now'"
        ) from None
    if when.tzinfo is None:
        when = when.replace(tzinfo=_dt.UTC)
    return when.timestamp()


def settings_from_args(args: argparse.Namespace) -> FeedSettings:
    """FeedSettings from the options of :func:`add_feed_arguments`; FeedServerError if bad."""
    formats = [f.strip() for f in str(args.formats).split(",") if f.strip()]
    unknown = [f for f in formats if f not in FORMATS]
    if unknown or not formats:
        raise FeedServerError(
            f"--formats: {args.formats!r}; allowed: a comma-separated list of {', '.join(FORMATS)}"
        )
    ports = {fmt: _port(f"--{fmt}-port", getattr(args, f"{fmt}_port")) for fmt in formats}
    try:
        kib = float(args.client_buffer_kib)
    except ValueError:
        kib = float("nan")
    if not kib >= 1:
        raise FeedServerError(f"--client-buffer-kib: {args.client_buffer_kib!r} must be >= 1")
    push = tuple(
        (fmt, *_host_port(f"--push-{fmt}", text))
        for fmt in ("avr", "beast")
        for text in getattr(args, f"push_{fmt}")
    )
    return FeedSettings(
        bind=str(args.bind),
        ports=ports,
        push=push,
        epoch_s=parse_epoch(str(args.epoch)),
        avr_timestamps=bool(args.avr_timestamps),
        client_buffer_bytes=int(kib * 1024),
    )


def feed_argv(args: argparse.Namespace) -> list[str]:
    """The command-line form of the feed options in ``args`` (for a child process)."""
    argv = ["--bind", str(args.bind), "--formats", str(args.formats)]
    for fmt in FORMATS:
        argv += [f"--{fmt}-port", str(getattr(args, f"{fmt}_port"))]
    argv += ["--epoch", str(args.epoch), "--client-buffer-kib", str(args.client_buffer_kib)]
    if args.avr_timestamps:
        argv.append("--avr-timestamps")
    for fmt in ("avr", "beast"):
        for text in getattr(args, f"push_{fmt}"):
            argv += [f"--push-{fmt}", str(text)]
    return argv


def build_parser(parser: argparse.ArgumentParser | None = None) -> argparse.ArgumentParser:
    from broadcaster.bus.zenoh_io import add_zenoh_args

    parser = parser or argparse.ArgumentParser(prog=PREFIX)
    parser.description = (
        "Subscribe to a run's ADS-B frames on Zenoh and serve them over TCP to ADS-B tools: "
        "Beast binary (dump1090's 30005; pyModeS `modes live --network`), AVR raw text "
        "(30002; dump1090's raw input), SBS/BaseStation CSV (30003; Virtual Radar, "
        "PlanePlotter). Connect it to the router that `uavsim run` prints "
        "(`--connect tcp/127.0.0.1:PORT`). Many clients at once; a client that does not "
        "keep up is dropped, the others and the run never wait. Stops on Ctrl-C. Prints "
        "one JSON line on stdout when it is serving (and, with --wait-clients N, once N "
        "clients are connected). Exit codes: 0 stopped, 2 bad input."
    )
    parser.add_argument("--run", required=True, help="run id (the Zenoh key prefix of the run)")
    add_feed_arguments(parser)
    parser.add_argument(
        "--wait-clients",
        default="0",
        metavar="N",
        help="print the ready line only once N clients are connected (default 0)",
    )
    parser.add_argument(
        "--wait-timeout-s",
        default="120",
        metavar="S",
        help="longest wait for --wait-clients before going on anyway (default 120)",
    )
    parser.add_argument("--log-level", default="WARNING", help="Python logging level")
    add_zenoh_args(parser, default_mode="client")
    return parser


def _fail(message: object) -> int:
    print(f"{PREFIX}: {message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def _nonneg(option: str, text: str, cast: type[float] | type[int]) -> float:
    try:
        value = cast(text)
    except ValueError:
        value = -1
    if not value >= 0:
        raise FeedServerError(f"{option}: {text!r} must be a number >= 0")
    return float(value)


def run_from_args(args: argparse.Namespace) -> int:
    """The `uavsim feed` command; returns its exit code."""
    from broadcaster.bus.zenoh_io import config_from_args

    logging.basicConfig(
        level=str(args.log_level).upper(), format="%(asctime)s feed %(levelname)s %(message)s"
    )
    try:
        validate_name("--run", args.run)
        settings = settings_from_args(args)
        wait_clients = int(_nonneg("--wait-clients", args.wait_clients, int))
        wait_timeout_s = _nonneg("--wait-timeout-s", args.wait_timeout_s, float)
        config = config_from_args(args)
    except (FeedServerError, ValueError) as exc:
        return _fail(exc)
    return serve_run(
        args.run, settings, config, wait_clients=wait_clients, wait_timeout_s=wait_timeout_s
    )


def serve_run(
    run: str,
    settings: FeedSettings,
    config: Any,
    *,
    wait_clients: int = 0,
    wait_timeout_s: float = 120.0,
    stop_after_s: float | None = None,
) -> int:
    """Serve run ``run``'s frames until SIGINT/SIGTERM (or ``stop_after_s``)."""
    import zenoh

    keys = RunKeys(run)
    stop = threading.Event()

    def request_stop(_signum: int, _frame: object) -> None:
        stop.set()

    old = {}
    if threading.current_thread() is threading.main_thread():
        old = {s: signal.signal(s, request_stop) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        server = FeedServer(settings)
        try:
            server.start()
        except FeedServerError as exc:
            return _fail(exc)
        bad = [0]

        def on_sample(sample: zenoh.Sample) -> None:
            # Enqueue only: no exception may escape a Zenoh callback.
            try:
                att = sample.attachment
                meta = FrameMeta.decode(att.to_bytes() if att is not None else b"")
                server.publish(meta.t_sent_s, sample.payload.to_bytes())
            except Exception:
                bad[0] += 1

        try:
            with zenoh.open(config) as session:
                sub = session.declare_subscriber(keys.adsb_all, on_sample)
                try:
                    print(f"{PREFIX}: run {run}: {describe(server)}", file=sys.stderr, flush=True)
                    _wait_for_clients(server, wait_clients, wait_timeout_s, stop)
                    ready = {
                        "ready": True,
                        "run": run,
                        **{f: f"{h}:{p}" for f, (h, p) in server.addresses.items()},
                    }
                    print(json.dumps(ready), flush=True)
                    stop.wait(stop_after_s)
                finally:
                    sub.undeclare()
        finally:
            server.stop()
        st = server.stats
        log.info(
            "feed: %d frames, %d bad, %d clients (%d dropped as slow)",
            st.frames,
            st.bad_frames + bad[0],
            st.clients_accepted,
            st.clients_dropped_slow,
        )
        return EXIT_OK
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def _wait_for_clients(
    server: FeedServer, count: int, timeout_s: float, stop: threading.Event
) -> None:
    if count <= 0:
        return
    deadline = time.monotonic() + timeout_s
    while server.client_count < count and not stop.is_set():
        if time.monotonic() > deadline:
            print(
                f"{PREFIX}: {server.client_count} of {count} clients after {timeout_s:g} s; "
                "going on",
                file=sys.stderr,
                flush=True,
            )
            return
        stop.wait(0.05)


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return run_from_args(args)


if __name__ == "__main__":
    sys.exit(main())
