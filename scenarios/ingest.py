"""`uavsim ingest`: real or recorded ADS-B into a run, as intruders the agents hear.

Sources (exactly one)::

    --beast HOST:PORT   a receiver's Beast binary output (dump1090/readsb, port 30005)
    --avr HOST:PORT     a receiver's AVR raw text output (port 30002)
    --file FILE         a recording: AVR lines (``*...;``, ``@...;`` or ``<...;``),
                        e.g. a run's ``adsb.log``, raw Beast bytes (a file
                        whose first byte is 0x1A), or timestamped hex CSV
                        (``timestamp,hex[,...]``, as pyModeS's and OpenSky's tools
                        write them)

``--file FILE --check [--json]`` needs no run: it puts the recording through an
agent's own receive path and prints what it decoded and rejected, by reason and
by aircraft (:mod:`scenarios.ingest_check`); the plausibility's time tolerance
is the recording's time resolution (``--time-resolution-s`` overrides it).

Every DF17/DF18 extended squitter with a good CRC is republished on the run's
key ``uavsim/<run>/air/adsb/wide/<ICAO>`` (14 raw bytes; the tile ``wide``,
which every surveillance range hears), so agents hear it like any other
transmitter: it becomes an intruder that they track and avoid.
Other downlink formats (surveillance replies, Mode A/C) are valid but carry
no ADS-B state: they are counted as ``skipped``. Malformed lines, cut Beast
messages and bad CRCs are counted as ``bad`` and dropped. ``--icao`` keeps
only the given addresses (e.g. one aircraft of a recording).

Simulated time (``FrameMeta.t_sent_s``):

- the run's clock is the newest ``t_sent_s`` heard on the run's own
  ``air/adsb/*/*`` frames (its UAVs and traffic), extrapolated at
  ``--time-scale`` by at most 1 s between frames. The ingest waits (at most
  ``--wait-s``) for the run to start transmitting, and stops when the run's
  processes are gone (their liveliness tokens) or it has been silent for
  ``--idle-exit-s``;
- live sources: each frame is stamped with the run's clock when it arrives;
- files with timestamps: ``t_sim = t_file - t_first + start``, with ``start``
  = ``--start-s`` if given, else the run's clock when the first frame goes
  out. A recording made by this simulator (``adsb.log``, whose counters are
  simulated time) replayed with ``--start-s 0`` puts every frame at the time
  it was recorded. Frames go out when the run's clock reaches ``t_sim -
  --lead-s`` (agents hold a frame until its time has come); frames more than
  ``--late-s`` in the run's past are dropped (``late``): a receiver does not
  hear the past, and a burst of old positions would look like a jumping,
  spoofed track to the agents' plausibility checks;
- untimed lines in a file are stamped with the run's clock as they are read
  (a file of them goes out at once).

``FrameMeta.seq`` counts per address from 0; ``step`` is -1 (not a lockstep
sender). ``FrameMeta.time_resolution_s`` is how coarse the frame's time is:
``--time-resolution-s`` if given, else a timed file's own resolution (1 s for a
CSV in whole seconds, the 12 MHz counter for Beast and AVR ``@``/``<``), and 0
for frames stamped with the run's clock (live sources, untimed lines). The
agents' plausibility checks widen their time tolerances by it for the frame's
address, so a real aircraft recorded at 1 s is not taken for a spoofer. The
lockstep processes do not wait for the ingest, so a lockstep run may step past
frames before they arrive: run the scenario with
``--clock realtime`` when it has ingested traffic.

Exit codes: 0 done (end of file, the run ended, or Ctrl-C); 1 the run never
transmitted within ``--wait-s``; 2 bad input (one line naming the option).
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import math
import signal
import socket
import sys
import threading
import time
from collections import Counter
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from broadcaster.bus.keys import RunKeys, validate_name
from broadcaster.bus.wire import MAX_TIME_RESOLUTION_S, FrameMeta
from broadcaster.feeds.ingest import (
    IngestCounts,
    IngestInputError,
    Recording,
    RunClock,
    classify_frame,
    read_recording,
    stream_parser,
)
from broadcaster.tiles import WIDE

__all__ = ["build_parser", "main", "parse_host_port", "run_from_args"]

log = logging.getLogger(__name__)

PREFIX = "uavsim ingest"
EXIT_OK = 0
EXIT_NO_RUN = 1
EXIT_BAD_INPUT = 2


def parse_host_port(option: str, text: str) -> tuple[str, int]:
    host, sep, port_text = text.rpartition(":")
    if not sep or not host or not port_text.isdigit() or not 0 < int(port_text) < 65536:
        raise IngestInputError(f"{option}: {text!r} must be HOST:PORT with PORT 1-65535")
    return host.strip("[]"), int(port_text)


# --------------------------------------------------------------------------- shell


def build_parser(parser: argparse.ArgumentParser | None = None) -> argparse.ArgumentParser:
    from broadcaster.bus.zenoh_io import add_zenoh_args

    parser = parser or argparse.ArgumentParser(prog=PREFIX)
    parser.description = (
        "Republish a real receiver's ADS-B feed (Beast or AVR, as dump1090 and readsb serve "
        "them) or a recording (AVR lines, raw Beast bytes, e.g. a run's adsb.log, or "
        "timestamp,hex CSV as pyModeS and OpenSky write them) on a "
        "run's Zenoh ADS-B keys, so that the traffic in it becomes intruders the agents "
        "track and avoid. Connect it to the router `uavsim run` prints. File timestamps "
        "are mapped onto simulated time (see --start-s); live frames get the run's current "
        "simulated time. Use --clock realtime for the run: lockstep processes do not wait "
        "for the ingest. With --check, no run: the recording goes through an agent's "
        "receiver and the decoded and rejected frames are printed, by reason and by "
        "aircraft. Exit codes: 0 done, 1 the run never transmitted, 2 bad input."
    )
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--beast", metavar="HOST:PORT", help="a Beast binary TCP feed")
    source.add_argument("--avr", metavar="HOST:PORT", help="an AVR raw text TCP feed")
    source.add_argument(
        "--file", metavar="FILE", help="an AVR text, raw Beast or timestamp,hex CSV recording"
    )
    parser.add_argument(
        "--run", help="run id (the Zenoh key prefix of the run); required unless --check"
    )
    parser.add_argument(
        "--check",
        action="store_true",
        help="no run: put the --file through an agent's receiver and print what it decoded "
        "and rejected, by reason and by aircraft",
    )
    parser.add_argument(
        "--json", action="store_true", help="with --check: print the result as JSON"
    )
    parser.add_argument(
        "--time-resolution-s",
        metavar="S",
        help="how coarse the recording's times are, for --check and for the agents' checks "
        "of the published frames (default: the source's own, e.g. 1 for a CSV in whole "
        "seconds, 1/12 MHz for Beast; 0 for frames stamped with the run's clock)",
    )
    parser.add_argument(
        "--icao",
        action="append",
        default=[],
        metavar="HEX",
        help="republish only this 24-bit address, 6 hex digits (repeatable)",
    )
    parser.add_argument(
        "--start-s",
        metavar="S",
        help="simulated time of a recording's first frame (default: the run's time when "
        "it goes out; 0 replays a uavsim adsb.log at its recorded times)",
    )
    parser.add_argument(
        "--time-scale",
        default="1",
        metavar="X",
        help="the run's simulated seconds per wall second, to extrapolate its clock "
        "between frames (default 1; give the run's --time-scale)",
    )
    parser.add_argument(
        "--lead-s",
        default="2",
        metavar="S",
        help="publish a recorded frame up to this much (simulated s) before its time; "
        "agents hold it until then (default 2)",
    )
    parser.add_argument(
        "--late-s",
        default="0",
        metavar="S",
        help="drop a recorded frame whose time is this much (simulated s) in the run's "
        "past, e.g. the start of a recording mapped before the ingest joined (default 0)",
    )
    parser.add_argument(
        "--wait-s",
        default="120",
        metavar="S",
        help="longest wait for the run to start transmitting (default 120)",
    )
    parser.add_argument(
        "--idle-exit-s",
        default="10",
        metavar="S",
        help="stop once the run has been silent this long, wall seconds (default 10)",
    )
    parser.add_argument("--log-level", default="WARNING", help="Python logging level")
    add_zenoh_args(parser, default_mode="client")
    return parser


def _number(
    option: str, text: str, *, low: float, strict: bool = False, high: float = math.inf
) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        value = float("nan")
    ok = value > low if strict else value >= low
    if not (ok and value < float("inf") and value <= high):
        relation = ">" if strict else ">="
        upper = f" and <= {high:g}" if math.isfinite(high) else ""
        raise IngestInputError(f"{option}: {text!r} must be a number {relation} {low:g}{upper}")
    return value


def _icao(text: str) -> int:
    t = text.strip()
    if len(t) != 6 or any(c not in "0123456789abcdefABCDEF" for c in t):
        raise IngestInputError(f"--icao: {text!r} must be 6 hex digits")
    return int(t, 16)


@dataclass(frozen=True)
class _Options:
    run: str
    source: str
    target: Any  # (host, port) or Path
    icaos: frozenset[int]
    start_s: float | None
    time_scale: float
    lead_s: float
    late_s: float
    wait_s: float
    idle_exit_s: float
    time_resolution_s: float | None  # None: the recording's own


def _options(args: argparse.Namespace) -> _Options:
    if args.run is None:
        raise IngestInputError("--run: required (the run id to publish into), unless --check")
    if args.json:
        raise IngestInputError("--json: only with --check")
    validate_name("--run", args.run)
    target: Path | tuple[str, int]
    if args.file is not None:
        source, target = "file", Path(args.file)
    elif args.beast is not None:
        source, target = "beast", parse_host_port("--beast", args.beast)
    else:
        source, target = "avr", parse_host_port("--avr", args.avr)
    start_s = None
    if args.start_s is not None:
        start_s = _number("--start-s", args.start_s, low=0.0)
        if source != "file":
            raise IngestInputError("--start-s: only a --file has times to map")
    return _Options(
        run=args.run,
        source=source,
        target=target,
        icaos=frozenset(_icao(t) for t in args.icao),
        start_s=start_s,
        time_scale=_number("--time-scale", args.time_scale, low=0.0, strict=True),
        lead_s=_number("--lead-s", args.lead_s, low=0.0),
        late_s=_number("--late-s", args.late_s, low=0.0),
        wait_s=_number("--wait-s", args.wait_s, low=0.0),
        idle_exit_s=_number("--idle-exit-s", args.idle_exit_s, low=0.0, strict=True),
        time_resolution_s=(
            None
            if args.time_resolution_s is None
            else _number(
                "--time-resolution-s", args.time_resolution_s, low=0.0, high=MAX_TIME_RESOLUTION_S
            )
        ),
    )


def _fail(message: object) -> int:
    print(f"{PREFIX}: {message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def _check(args: argparse.Namespace) -> int:
    import json

    from scenarios.ingest_check import check_recording, format_check

    try:
        if args.file is None:
            raise IngestInputError("--check: needs a --file to check")
        for option in ("run", "start_s", "icao"):
            if getattr(args, option):
                name = "--" + option.replace("_", "-")
                raise IngestInputError(f"{name}: not used with --check (no run)")
        resolution_s = None
        if args.time_resolution_s is not None:
            resolution_s = _number(
                "--time-resolution-s", args.time_resolution_s, low=0.0, high=MAX_TIME_RESOLUTION_S
            )
        recording = read_recording(Path(args.file))
    except ValueError as exc:
        return _fail(exc)
    result = check_recording(recording, source=args.file, time_resolution_s=resolution_s)
    print(json.dumps(result.as_dict(), indent=1) if args.json else format_check(result))
    return EXIT_OK


def run_from_args(args: argparse.Namespace) -> int:
    """The `uavsim ingest` command; returns its exit code."""
    from broadcaster.bus.zenoh_io import config_from_args

    if args.check:
        return _check(args)

    logging.basicConfig(
        level=str(args.log_level).upper(), format="%(asctime)s ingest %(levelname)s %(message)s"
    )
    try:
        opts = _options(args)
        recording = read_recording(opts.target) if opts.source == "file" else None
        config = config_from_args(args)
    except ValueError as exc:
        return _fail(exc)
    resolution_s = _declared_resolution_s(opts, recording)
    if resolution_s >= 0.05:
        print(
            f"{PREFIX}: {opts.target}: times to {resolution_s:g} s; the frames declare it "
            "(FrameMeta.time_resolution_s) and the agents widen their plausibility checks "
            "of these addresses by it",
            file=sys.stderr,
        )
    return _Ingest(opts, config).run(recording)


def _declared_resolution_s(opts: _Options, recording: Recording | None) -> float:
    """The time resolution the frames with a time of their own declare (a file's
    times); frames stamped with the run's clock declare 0 unless overridden."""
    if opts.time_resolution_s is not None:
        return opts.time_resolution_s
    if recording is None:
        return 0.0
    return recording.time_resolution_s or 0.0


class _Ingest:
    def __init__(self, opts: _Options, config: Any) -> None:
        self.opts = opts
        self.config = config
        self.keys = RunKeys(opts.run)
        self.clock = RunClock(opts.time_scale)
        self.counts = IngestCounts()
        self.stop = threading.Event()
        self._seq: Counter[int] = Counter()
        self._alive: set[str] = set()
        self._seen_alive = False
        self._resolution_s = 0.0  # of the frames with a time of their own (set by run)

    def run(self, recording: Recording | None) -> int:
        import zenoh

        def request_stop(_signum: int, _frame: object) -> None:
            self.stop.set()

        old = {}
        if threading.current_thread() is threading.main_thread():
            old = {s: signal.signal(s, request_stop) for s in (signal.SIGINT, signal.SIGTERM)}
        clock = self.clock
        self._resolution_s = _declared_resolution_s(self.opts, recording)

        def on_frame(sample: zenoh.Sample) -> None:
            # Only the run's clock is read here; no exception may escape.
            with contextlib.suppress(Exception):
                att = sample.attachment
                if att is not None:
                    clock.observe(FrameMeta.decode(att.to_bytes()).t_sent_s, time.monotonic())

        try:
            with zenoh.open(self.config) as session:
                sub = session.declare_subscriber(
                    self.keys.adsb_all, on_frame, allowed_origin=zenoh.Locality.REMOTE
                )
                live = session.liveliness().declare_subscriber(
                    self.keys.alive_all, self._on_alive, history=True
                )
                try:
                    code = self._run(session, recording)
                finally:
                    time.sleep(0.2)  # let the router forward the last puts
                    live.undeclare()
                    sub.undeclare()
        finally:
            for s, h in old.items():
                signal.signal(s, h)
        if recording is not None:
            self.counts.bad += recording.bad
        print(f"{PREFIX}: {self.counts.line()}", file=sys.stderr)
        return code

    def _run(self, session: Any, recording: Recording | None) -> int:
        deadline = time.monotonic() + self.opts.wait_s
        while self.clock.now(time.monotonic()) is None:
            if self.stop.is_set():
                return EXIT_OK
            if time.monotonic() > deadline:
                print(
                    f"{PREFIX}: run {self.opts.run}: no frame on the air within "
                    f"{self.opts.wait_s:g} s (is it running, and is --connect its router?)",
                    file=sys.stderr,
                )
                return EXIT_NO_RUN
            time.sleep(0.02)
        log.info("run %s is on the air at t=%.1f s", self.opts.run, self._now())
        if recording is not None:
            self._play(session, recording)
        else:
            self._live(session)
        return EXIT_OK

    def _now(self) -> float:
        return self.clock.now(time.monotonic()) or 0.0

    def _on_alive(self, sample: Any) -> None:
        # The run's processes hold liveliness tokens: when the last one goes, it is over.
        import zenoh

        with contextlib.suppress(Exception):
            parsed = self.keys.parse(str(sample.key_expr))
            if parsed is None:
                return
            name = parsed.name
            if sample.kind == zenoh.SampleKind.PUT:
                self._alive.add(name)
                self._seen_alive = True
            else:
                self._alive.discard(name)

    def _run_over(self) -> bool:
        if self.stop.is_set():
            return True
        if self._seen_alive and not self._alive:
            log.info("run %s: every process has gone", self.opts.run)
            return True
        return self.clock.silent_for_s(time.monotonic()) > self.opts.idle_exit_s

    def _publish(
        self, session: Any, frame: bytes, t_s: float, time_resolution_s: float = 0.0
    ) -> None:
        """Put one frame on the run's air at simulated time t_s; `time_resolution_s`:
        how coarse t_s is (FrameMeta: the agents widen their checks by it)."""
        import zenoh

        kind, icao = classify_frame(frame)
        if kind != "adsb" or icao is None:
            setattr(self.counts, kind, getattr(self.counts, kind) + 1)
            return
        if self.opts.icaos and icao not in self.opts.icaos:
            self.counts.filtered += 1
            return
        meta = FrameMeta(t_s, self._seq[icao], -1, time_resolution_s=time_resolution_s)
        self._seq[icao] += 1
        session.put(
            self.keys.adsb(icao, WIDE),
            frame,
            attachment=meta.encode(),
            congestion_control=zenoh.CongestionControl.BLOCK,
            priority=zenoh.Priority.DATA,
        )
        self.counts.published += 1
        self.counts.addresses[icao] += 1

    def _play(self, session: Any, recording: Recording) -> None:
        timed = [t for t, _ in recording.frames if t is not None]
        first = timed[0] if timed else 0.0
        start = self.opts.start_s if self.opts.start_s is not None else self._now()
        offset = start - first
        for t_file, frame in recording.frames:
            if t_file is None:
                override_s = self.opts.time_resolution_s
                self._publish(session, frame, self._now(), override_s or 0.0)
                continue
            t_sim = t_file + offset
            if t_sim < self._now() - self.opts.late_s:
                # A receiver does not hear the past: a burst of stale positions
                # would look like a jumping (spoofed) track to the agents.
                self.counts.late += 1
                continue
            while self._now() < t_sim - self.opts.lead_s:
                if self._run_over():
                    return
                time.sleep(0.01)
            self._publish(session, frame, t_sim, self._resolution_s)
            if self.stop.is_set():
                return

    def _live(self, session: Any) -> None:
        host, port = self.opts.target
        backoff_s = 0.5
        while not self._run_over():
            try:
                with socket.create_connection((host, port), timeout=5.0) as sock:
                    sock.settimeout(0.2)
                    backoff_s = 0.5
                    log.info("connected to %s:%d (%s)", host, port, self.opts.source)
                    for frame in self._frames(sock):
                        t_s = self.clock.now(time.monotonic())
                        if t_s is None:
                            self.counts.early += 1
                            continue
                        self._publish(session, frame, t_s, self._resolution_s)
            except OSError as exc:
                log.warning("%s:%d: %s; retrying in %.1f s", host, port, exc, backoff_s)
                if self.stop.wait(backoff_s):
                    return
                backoff_s = min(backoff_s * 2, 10.0)

    def _frames(self, sock: socket.socket) -> Iterator[bytes]:
        parse = stream_parser(self.opts.source, self.counts)
        while not self._run_over():
            try:
                chunk = sock.recv(65536)
            except TimeoutError:
                continue
            if not chunk:
                raise ConnectionError("the feed closed the connection")
            yield from parse(chunk)


def main(argv: Sequence[str] | None = None) -> int:
    return run_from_args(build_parser().parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
