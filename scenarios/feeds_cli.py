"""The ADS-B tool bridges on the `uavsim` command line.

::

    uavsim feed --run RUN_ID --connect tcp/127.0.0.1:PORT   serve a run as Beast/AVR/SBS
    uavsim ingest --beast|--avr HOST:PORT | --file FILE --run RUN_ID ...
    uavsim replay RUN_DIR [--speed X] [--run RUN_ID] [--feed]
    uavsim run SCENARIO --feed [--run-id ID] [feed options]

``register(sub)`` adds the three commands; ``add_run_arguments(run)`` adds
``--run-id``, ``--feed`` and the feed options to `uavsim run`, and
:class:`RunHooks` does what they ask around :func:`scenarios.runner.run_scenario`.

`uavsim run --feed` starts the feed as a child process (`python -m
scenarios.feed`, the very command `uavsim feed` runs), connected as a
Zenoh client to the runner's router, once the router is up and before any
agent starts (RunOptions.on_ready). A child rather than a thread in the
runner: the runner is the hub every frame of the run goes through and its
recorder is Python; the feed's SBS decoding (pyModeS, per frame) and its
client sockets then cost the runner nothing, a feed that fails cannot take
the run with it, and `--feed` is tested by the same code as `uavsim feed`.
The child's stdout says when it is serving (a JSON line); the runner waits
for it, with `--feed-wait-clients N` until N viewers are connected, so a
viewer started first sees the run from t = 0.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import selectors
import signal
import socket
import subprocess
import sys
import time
from typing import Any

from broadcaster.bus.keys import validate_name
from broadcaster.feeds.server import FeedServerError
from scenarios import feed as feed_server
from scenarios import ingest, replay
from scenarios.feed import add_feed_arguments, feed_argv

__all__ = ["RunHooks", "add_run_arguments", "register"]


def register(sub: Any) -> None:
    """Add `feed`, `ingest` and `replay` to the `uavsim` subparsers ``sub``."""
    for name, module, text in (
        ("feed", feed_server, "serve a run's ADS-B frames as Beast/AVR/SBS TCP feeds"),
        ("ingest", ingest, "republish a receiver's feed or a recording into a run"),
        ("replay", replay, "publish a finished run's adsb.log again, in time order"),
    ):
        p = sub.add_parser(name, help=text)
        module.build_parser(p)  # type: ignore[attr-defined]
        p.set_defaults(func=module.run_from_args)  # type: ignore[attr-defined]


def add_run_arguments(run: argparse.ArgumentParser) -> None:
    """`uavsim run --run-id ID --feed [feed options]`."""
    run.add_argument(
        "--run-id",
        metavar="ID",
        help="the run id (Zenoh key prefix), 1-64 of A-Z a-z 0-9 _ - "
        "(default <name>-<8 hex>); printed at start with the router endpoint",
    )
    run.add_argument(
        "--feed",
        action="store_true",
        help="serve the run's ADS-B as Beast (30005), AVR (30002) and SBS (30003) TCP feeds",
    )
    add_feed_arguments(run, title="feed (with --feed)")
    run.add_argument(
        "--feed-wait-clients",
        default="0",
        metavar="N",
        help="with --feed: start the run only once N feed clients are connected "
        "(at most --feed-wait-s)",
    )
    run.add_argument(
        "--feed-wait-s",
        default="120",
        metavar="S",
        help="longest wait for --feed-wait-clients (default 120)",
    )


class RunHooks:
    """`--run-id` and `--feed` of `uavsim run`: validates at construction (ValueError,
    one line naming the option), then ``on_ready`` for RunOptions and ``close``."""

    def __init__(self, args: argparse.Namespace) -> None:
        self.args = args
        self.quiet = bool(args.quiet)
        self.run_id: str | None = (
            validate_name("--run-id", args.run_id) if args.run_id is not None else None
        )
        self.feed = bool(args.feed)
        self._child: subprocess.Popen[bytes] | None = None
        if self.feed:
            settings = feed_server.settings_from_args(args)
            for fmt, port in settings.ports.items():
                _check_port_free(f"--{fmt}-port", settings.bind, port)
            self.wait_clients = _count("--feed-wait-clients", args.feed_wait_clients)
            self.wait_s = _seconds("--feed-wait-s", args.feed_wait_s)

    def on_ready(self, run_id: str, endpoint: str) -> None:
        if not self.quiet:
            print(f"uavsim run: run id {run_id}, router {endpoint}", file=sys.stderr, flush=True)
        if self.feed:
            self._start_feed(run_id, endpoint)

    def _start_feed(self, run_id: str, endpoint: str) -> None:
        argv = [
            sys.executable,
            "-m",
            "scenarios.feed",
            "--run",
            run_id,
            *feed_argv(self.args),
            "--wait-clients",
            str(self.wait_clients),
            "--wait-timeout-s",
            str(self.wait_s),
            "--mode",
            "client",
            "--connect",
            endpoint,
            "--no-multicast-scouting",
        ]
        self._child = subprocess.Popen(argv, stdout=subprocess.PIPE, stdin=subprocess.DEVNULL)
        ready = _read_ready(self._child, self.wait_s + 30.0)
        if ready is None:
            print(
                "uavsim run: the ADS-B feed did not start (see above); running without it",
                file=sys.stderr,
                flush=True,
            )

    def close(self) -> None:
        child = self._child
        if child is None:
            return
        self._child = None
        if child.poll() is None:
            child.send_signal(signal.SIGTERM)
            try:
                child.wait(timeout=10.0)
            except subprocess.TimeoutExpired:
                child.kill()
                child.wait()
        if child.stdout is not None:
            child.stdout.close()


def _read_ready(child: subprocess.Popen[bytes], timeout_s: float) -> dict[str, Any] | None:
    """The feed child's ready line, or None if it exited or timed out first."""
    assert child.stdout is not None
    deadline = time.monotonic() + timeout_s
    buf = b""
    with selectors.DefaultSelector() as sel:
        sel.register(child.stdout, selectors.EVENT_READ)
        while time.monotonic() < deadline:
            if not sel.select(timeout=0.1):
                if child.poll() is not None:
                    return None
                continue
            chunk = child.stdout.read1(4096)  # type: ignore[attr-defined]
            if not chunk:
                return None
            buf += chunk
            if b"\n" in buf:
                line = buf.split(b"\n", 1)[0]
                with contextlib.suppress(ValueError):
                    msg = json.loads(line)
                    if isinstance(msg, dict) and msg.get("ready"):
                        return msg
                return None
    return None


def _check_port_free(option: str, bind: str, port: int) -> None:
    if port == 0:
        return
    try:
        infos = socket.getaddrinfo(bind, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except socket.gaierror as exc:
        raise FeedServerError(f"--bind: {bind!r}: {exc.strerror}") from None
    family, kind, proto, _, address = infos[0]
    with socket.socket(family, kind, proto) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind(address)
        except OSError as exc:
            raise FeedServerError(
                f"{option}: cannot listen on {bind}:{port}: {exc.strerror}"
            ) from None


def _count(option: str, text: str) -> int:
    if not text.isdigit():
        raise FeedServerError(f"{option}: {text!r} must be a whole number >= 0")
    return int(text)


def _seconds(option: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not 0 <= value < float("inf"):
        raise FeedServerError(f"{option}: {text!r} must be a number >= 0")
    return value
