"""`uavsim replay RUN_DIR`: put a finished run's squitters on the air again, in time order.

Reads ``RUN_DIR/adsb.log`` (one AVR line per frame, its 12 MHz counter being
simulated time; see ``scenarios.record``) and publishes every frame, in file
order, on ``uavsim/<run>/air/adsb/wide/<ICAO>`` with ``FrameMeta(t_s, seq, -1)``
(``seq`` per address from 0), frame k at wall time ``start + (t_k - t_0) /
--speed``. With ``--feed`` the same frames also go to an ADS-B feed served by
this process (Beast, AVR, SBS, as `uavsim feed`), so a run can be watched
afterwards in pyModeS, dump1090 or any SBS viewer without Zenoh.

The run id defaults to ``<scenario name>-replay``. Before the first frame the
replay waits up to ``--wait-s`` for a Zenoh subscriber to match its keys and,
with ``--feed --wait-clients N``, for N feed clients (frames put before
anyone listens are lost, as on the real air).

Exit codes: 0 done (or Ctrl-C), 2 bad input (a missing or malformed adsb.log
names the file and line).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import signal
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from broadcaster.bus.keys import RunKeys, validate_name
from broadcaster.feeds.replay import replay_plan
from broadcaster.feeds.server import FeedServer, FeedServerError, describe
from broadcaster.tiles import WIDE
from scenarios.feed import add_feed_arguments, settings_from_args
from scenarios.record import AdsbLogLine, RecordFormatError, read_adsb_log

__all__ = ["build_parser", "load_frames", "main", "run_from_args"]

PREFIX = "uavsim replay"
EXIT_OK = 0
EXIT_BAD_INPUT = 2


class ReplayInputError(ValueError):
    """A run folder or option that cannot be used; printed as one line."""


def load_frames(run_dir: Path) -> tuple[list[AdsbLogLine], str]:
    """The frames of ``run_dir/adsb.log`` in file order, and the scenario name (or "run")."""
    log_path = run_dir / "adsb.log"
    if not log_path.is_file():
        raise ReplayInputError(f"RUN_DIR: {run_dir}: no adsb.log (is it a finished run folder?)")
    try:
        frames = read_adsb_log(log_path)
    except (RecordFormatError, UnicodeDecodeError) as exc:
        raise ReplayInputError(f"RUN_DIR: {exc}") from None
    name = "run"
    with contextlib.suppress(OSError, ValueError, KeyError, TypeError):
        name = str(json.loads((run_dir / "scenario.json").read_text())["name"])
    return frames, name


def build_parser(parser: argparse.ArgumentParser | None = None) -> argparse.ArgumentParser:
    from broadcaster.bus.zenoh_io import add_zenoh_args

    parser = parser or argparse.ArgumentParser(prog=PREFIX)
    parser.description = (
        "Publish a finished run's adsb.log again, in time order, on Zenoh (and, with --feed, "
        "as Beast/AVR/SBS TCP feeds), so the run can be watched afterwards in ADS-B tools. "
        "Exit codes: 0 done, 2 bad input."
    )
    parser.add_argument("run_dir", metavar="RUN_DIR", help="a run's output folder")
    parser.add_argument(
        "--speed", default="1", metavar="X", help="simulated seconds per wall second (default 1)"
    )
    parser.add_argument(
        "--run", metavar="RUN_ID", help="run id to publish under (default <scenario>-replay)"
    )
    parser.add_argument(
        "--wait-s",
        default="2",
        metavar="S",
        help="wait this long at most for a Zenoh subscriber before the first frame (default 2)",
    )
    parser.add_argument("--feed", action="store_true", help="also serve Beast/AVR/SBS over TCP")
    add_feed_arguments(parser, title="feed (with --feed)")
    parser.add_argument(
        "--wait-clients",
        default="0",
        metavar="N",
        help="with --feed: wait for N feed clients before the first frame (default 0)",
    )
    add_zenoh_args(parser)
    return parser


def _number(option: str, text: str, *, strict: bool) -> float:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not ((value > 0 if strict else value >= 0) and value < float("inf")):
        raise ReplayInputError(f"{option}: {text!r} must be a number {'>' if strict else '>='} 0")
    return value


def _matching(publisher: Any) -> bool:
    """Whether a Zenoh subscriber matches this publisher's key now."""
    return bool(publisher.matching_status.matching)


def _fail(message: object) -> int:
    print(f"{PREFIX}: {message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def run_from_args(args: argparse.Namespace) -> int:
    """The `uavsim replay` command; returns its exit code."""
    from broadcaster.bus.zenoh_io import config_from_args

    try:
        speed = _number("--speed", args.speed, strict=True)
        wait_s = _number("--wait-s", args.wait_s, strict=False)
        wait_clients = int(_number("--wait-clients", args.wait_clients, strict=False))
        frames, name = load_frames(Path(args.run_dir))
        run = args.run or f"{name}-replay"
        validate_name("--run", run)
        settings = settings_from_args(args) if args.feed else None
        config = config_from_args(args)
    except (ValueError, FeedServerError) as exc:
        return _fail(exc)
    server = None
    if settings is not None:
        server = FeedServer(settings)
        try:
            server.start()
        except FeedServerError as exc:
            return _fail(exc)
        print(f"{PREFIX}: {describe(server)}", file=sys.stderr, flush=True)
    try:
        return _replay(frames, RunKeys(run), speed, wait_s, wait_clients, config, server)
    finally:
        if server is not None:
            server.stop()


def _replay(
    frames: list[AdsbLogLine],
    keys: RunKeys,
    speed: float,
    wait_s: float,
    wait_clients: int,
    config: Any,
    server: FeedServer | None,
) -> int:
    import zenoh

    stop = threading.Event()

    def request_stop(_signum: int, _frame: object) -> None:
        stop.set()

    old = {}
    if threading.current_thread() is threading.main_thread():
        old = {s: signal.signal(s, request_stop) for s in (signal.SIGINT, signal.SIGTERM)}
    plan = replay_plan(((f.t_s, f.frame) for f in frames), speed)
    sent = skipped = 0
    try:
        with zenoh.open(config) as session:
            icaos = sorted({q.icao for q in plan if q.icao is not None})
            publishers = {
                icao: session.declare_publisher(
                    keys.adsb(icao, WIDE),
                    congestion_control=zenoh.CongestionControl.BLOCK,
                    priority=zenoh.Priority.DATA,
                )
                for icao in icaos
            }
            print(
                f"{PREFIX}: run {keys.run}: {len(frames)} frames of {len(icaos)} aircraft at "
                f"{speed:g}x",
                file=sys.stderr,
                flush=True,
            )
            try:
                deadline = time.monotonic() + wait_s
                while (
                    not any(_matching(p) for p in publishers.values())
                    and time.monotonic() < deadline
                    and not stop.is_set()
                ):
                    time.sleep(0.02)
                while server is not None and server.client_count < wait_clients:
                    if stop.wait(0.05):
                        break
                wall0 = time.monotonic()
                for q in plan:
                    if stop.is_set():
                        break
                    delay = wall0 + q.offset_s - time.monotonic()
                    if delay > 0 and stop.wait(delay):
                        break
                    if q.icao is None or q.meta is None:
                        skipped += 1
                        continue
                    publishers[q.icao].put(q.frame, attachment=q.meta.encode())
                    if server is not None:
                        server.publish(q.t_s, q.frame)
                    sent += 1
                time.sleep(0.2)  # let the router forward the last puts
            finally:
                for p in publishers.values():
                    p.undeclare()
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    print(f"{PREFIX}: {sent} frames replayed, {skipped} skipped", file=sys.stderr)
    return EXIT_OK


def main(argv: Sequence[str] | None = None) -> int:
    return run_from_args(build_parser().parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
