"""The process shell every simulated transmitter runs: Zenoh session, hello, clock.

One `Node` per process (a UAV agent or the traffic generator). It owns the
Zenoh session and the clock and drives a `Participant` (the pure core behind
a small adapter) one tick at a time. The protocol, measured sound on these
machines (docs/ARCHITECTURE.md, "Lockstep over Zenoh"):

1. Start-up. Declare the liveliness token `alive/<id>`, one subscriber on
   `air/**` (frames, markers, hellos and control in one FIFO, so one order;
   in real time, where order does not matter, one each for hellos, markers
   and control, and one per ADS-B tile the participant listens to, followed
   as it moves: see broadcaster.tiles), and a liveliness subscriber. Then
   say hello every 50 ms (more slowly in fleets above 10 processes:
   broadcaster.bus.wire.hello_interval_s) on `hello/<id>` with the ids heard so far, until
   the runner's `start` arrives. The runner sends `start` only once every
   process has heard every other and the runner: a put made before a peer's
   subscription has reached the publisher is lost silently, the two-way
   hello rules that out.
2. Lockstep (default). Tick k at t_k = k * step_s: the participant consumes
   what it has heard, publishes its events, truth and frames, and then the
   end-of-step marker `sync/<id>` = (k, done) from the same session at the
   same priority, RELIABLE + BLOCK (a lost marker would deadlock the clock).
   Tick k+1 starts once every live peer's marker for k is in: a sender's
   frames never arrive after its marker, so nothing is missed however slow
   the machine. A peer whose liveliness token disappears (or that the runner
   reports gone) is no longer waited for.
3. Real time. Tick k runs at wall time t0 + t_k / time_scale (t0 from the
   runner's `start`, or the agent file's GNSS epoch), frames are handed over
   as they arrive and stamped with the receiver's clock, markers are still
   sent (the recorder uses them), once per simulated second and on every tick
   once done, but nobody waits for them. A tick that starts more than one
   step late is counted (`late_ticks`); one more than LATE_SILENCE_S late
   transmits nothing, as a radio cannot send in the past. A sender that is
   not heard on the bus for more than GAP_S and then heard again (a network
   partition healed, a router restarted, a sender that stalled or came back
   into range) is a `HearingGap`: logged as a warning when it closes and listed
   in the final record (`node.hearing_gaps`). ADS-B frames from one address
   beyond a transmitter's budget (broadcaster.bus.rate_limit: a token bucket per
   address, in simulated s) are dropped in the Zenoh callback, before anything
   is decoded or heard: a flood on one address (a compromised member) costs a
   receiver a dictionary look-up per frame, not a decode. Dropped frames are
   counted per address in the final record (`node.rate_limited`) and logged as a
   warning once per address. Lockstep has no limit: frames come paced by the
   simulated clock, not the wall, and its results must not depend on the machine.
4. End. After the last tick (duration reached, or every process reported
   done in the same tick) the participant's final record is published (and,
   with a log_dir, written as the last line of the process's own record,
   kind "final"), then a final marker; SIGINT or SIGTERM end the loop the
   same way, cleanly. A process started by a runner then keeps its session
   open until the runner confirms it has the final record, which it does once
   it has every process's (ctl `recorded`, at most RECORDED_WAIT_S): a closing
   session drops what is still queued on it, and its going could overtake its
   last frames on their way to a slower peer.
"""

from __future__ import annotations

import json
import logging
import math
import queue
import resource
import signal
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import zenoh

from broadcaster.bus.keys import KeyKind, RunKeys
from broadcaster.bus.rate_limit import Admission, SenderRateLimit
from broadcaster.bus.wire import (
    Ctl,
    CtlCommand,
    EventMessage,
    FinalRecord,
    FrameMeta,
    Hello,
    Sync,
    TruthMessage,
    hello_interval_s,
)

__all__ = [
    "GAP_S",
    "TRAFFIC_ID",
    "HearingGap",
    "Node",
    "NodeSettings",
    "Participant",
    "TickOutput",
]

log = logging.getLogger(__name__)

LATE_SILENCE_S = 0.5  # real time: a tick this late (wall s) transmits nothing
MARKER_INTERVAL_S = 1.0  # real time: simulated s between end-of-step markers
# At the end, a process started by a runner keeps its session open until the runner says
# it has recorded its final record (ctl `recorded`), at most this long (wall s): closing a
# session drops what is still queued on it, and a runner that fell behind (an overloaded
# machine) may take seconds to get there. A runner that is gone costs this wait once.
RECORDED_WAIT_S = 30.0
# Real time: a sender unheard this long (simulated s) and then heard again is a gap.
# A transmitter puts about four frames a second on the bus, positions and velocities
# every 0.4-0.6 s each (broadcaster.schedule), and the channel models drop frames at the
# receiver, after the bus: silence on the bus this long is the network (or the sender,
# or the range), never the schedule.
GAP_S = 2.0


@dataclass(frozen=True)
class HearingGap:
    """Real time: sender ``icao`` was not heard on the bus between ``last_heard_t_s`` and
    ``heard_again_t_s`` (the receiver's own clock, simulated s), more than GAP_S."""

    icao: int
    last_heard_t_s: float
    heard_again_t_s: float

    @property
    def length_s(self) -> float:
        return self.heard_again_t_s - self.last_heard_t_s

    def to_wire(self) -> dict[str, Any]:
        return {
            "icao": f"{self.icao:06X}",
            "last_heard_t_s": round(self.last_heard_t_s, 3),
            "heard_again_t_s": round(self.heard_again_t_s, 3),
            "length_s": round(self.length_s, 3),
        }


@dataclass
class TickOutput:
    """What a participant hands to the air and to the recorder in one tick."""

    # (icao, frame, t_sent_s, seq, tile, (x_m, y_m, alt_m)); the node adds the step
    # (lockstep) or -1 (real time); tile: where the sender is (broadcaster.tiles.tile_of);
    # the sender's true position goes into FrameMeta, for the channel model only
    frames: list[tuple[int, bytes, float, int, str, tuple[float, float, float]]] = field(
        default_factory=list
    )
    truth: dict[str, Any] | None = None
    events: list[dict[str, Any]] = field(default_factory=list)
    done: bool = False


class Participant(Protocol):
    def hear(
        self, sender_icao: int, frame: bytes, meta: FrameMeta, t_heard_s: float | None, tile: str
    ) -> None: ...

    def listening_tiles(self) -> frozenset[str] | None:
        """The tiles of the ADS-B key space it listens to now; None: all of them."""
        ...

    def absorb(self, t_s: float) -> None:
        """Real time, between ticks: take what has been heard into its state now, at its
        own clock ``t_s`` (frame by frame, not at the next tick). Never called in lockstep."""
        ...

    def tick(self, step: int, t_s: float) -> TickOutput: ...

    def final_record(self) -> dict[str, Any]: ...


@dataclass(frozen=True)
class NodeSettings:
    run: str
    proc_id: str
    peers: tuple[str, ...]  # the other lockstep processes (not the runner)
    step_s: float
    duration_s: float
    clock: str = "lockstep"
    time_scale: float = 1.0
    hello_timeout_s: float = 60.0
    peer_timeout_s: float = 120.0  # a peer silent this long in lockstep is given up
    # Deployment (no runner): start at this wall-clock epoch (UNIX s, GNSS time on a
    # companion computer) instead of waiting for the runner's start. Real time only.
    start_wall_epoch_s: float | None = None
    # Deployment: also write truth and events to <log_dir>/<id>.jsonl, flushed every
    # second, and the final record as its last line, so the UAV keeps its own record
    # whoever listens.
    log_dir: str | None = None
    # Real time: how far this process's own clock is ahead of true (GNSS) time, in
    # simulated s (wall s at time_scale 1; negative: behind). A skewed companion
    # computer: it reads the start epoch, ticks and stamps what it hears by its own
    # clock. 0 in every run unless a scenario sets a UAV's clock_offset_s.
    clock_offset_s: float = 0.0


class Node:
    def __init__(self, settings: NodeSettings, config: zenoh.Config) -> None:
        self.settings = settings
        self.config = config
        self.keys = RunKeys(settings.run)
        self._inbox: queue.SimpleQueue[tuple[str, Any]] = queue.SimpleQueue()
        self._heard: set[str] = set()
        self._live_peers: set[str] = set(settings.peers)
        self._synced: dict[str, int] = {}
        self._done_at: dict[str, int] = {}
        self._started: Ctl | None = None
        self._recorded = False  # the runner has our final record (ctl `recorded`)
        self._stop_requested = False
        self.bad_samples = 0
        self._tick_t_s = 0.0
        self._tick_wall_s = math.inf  # wall time the latest tick started (real time)
        self.late_ticks = 0  # real time: ticks that started more than one step late
        self.max_late_s = 0.0  # real time: the furthest behind the wall clock a tick ran
        self.frames_not_sent = 0
        self._log: Any = None
        self._log_flushed = 0.0
        # Real time: latency of each frame heard, wall s from the sender's tick that
        # put it on the air (as scheduled) to delivery here, and to the end of the
        # tick here that took it into the tracks.
        self._wall_t0 = 0.0
        # Real time: "wall time" is this process's own clock, the system's plus
        # NodeSettings.clock_offset_s (a companion computer whose GNSS time is off), so
        # a skewed process ticks, and stamps what it hears, early or late by its offset.
        self._clock_offset_wall_s = (
            0.0 if settings.clock == "lockstep" else settings.clock_offset_s / settings.time_scale
        )
        self._delivery_s: list[float] = []
        self._delivery_by_sender_s: dict[str, list[float]] = {}  # ICAO hex -> latencies
        self._update_s: list[float] = []
        self._pending_pub_wall: list[float] = []
        self._tile_subs: dict[str, Any] = {}  # real time: tile -> its ADS-B subscriber
        self._tiles: frozenset[str] | None = None  # the tiles those subscribers cover
        self._cpu_at_start_s = 0.0
        self._last_heard_s: dict[int, float] = {}  # real time: sender -> when last heard
        self.gaps: list[HearingGap] = []
        self.rate_limit = SenderRateLimit()  # real time: ADS-B frames per address

    # ---------------------------------------------------------------- receive
    def _on_sample(self, sample: zenoh.Sample) -> None:
        # No exception may escape a Zenoh callback: enqueue and return.
        try:
            attachment = sample.attachment
            self._inbox.put(
                (
                    str(sample.key_expr),
                    (
                        sample.payload.to_bytes(),
                        attachment.to_bytes() if attachment is not None else None,
                        self._wall(),
                    ),
                )
            )
        except Exception:
            self.bad_samples += 1

    def _on_adsb_sample(self, sample: zenoh.Sample) -> None:
        """Real time: an ADS-B frame; beyond its address's budget it is dropped here,
        before it is queued (the budget runs on the monotonic clock, in simulated s)."""
        try:
            key = str(sample.key_expr)
            address = key[key.rfind("/") + 1 :]
            admission = self.rate_limit.admit(address, time.monotonic() * self.settings.time_scale)
        except Exception:
            self.bad_samples += 1
            return
        if admission is Admission.PASS:
            self._on_sample(sample)
        elif admission is Admission.DROP_FIRST:
            log.warning(
                "%s: %s sends more than %g ADS-B frames per simulated second; dropping the excess",
                self.settings.proc_id,
                address[:16],
                self.rate_limit.rate_frames_per_s,
            )

    def _on_liveliness(self, sample: zenoh.Sample) -> None:
        try:
            parsed = self.keys.parse(str(sample.key_expr))
            if sample.kind == zenoh.SampleKind.DELETE and parsed is not None:
                self._inbox.put(("@gone", parsed.name))
        except Exception:
            self.bad_samples += 1

    def _handle(self, key: str, value: Any, participant: Participant) -> None:
        if key == "@gone":
            self._peer_gone(value)
            return
        parsed = self.keys.parse(key)
        payload, attachment, wall_arrival = value
        if parsed is None:
            return
        kind, name = parsed.kind, parsed.name
        try:
            if kind is KeyKind.ADSB:
                if attachment is None:
                    raise ValueError("frame without metadata")
                meta = FrameMeta.decode(attachment)
                now_s = self._now_s()
                participant.hear(int(name, 16), payload, meta, now_s, parsed.tile)
                if now_s is not None:  # real time
                    self._note_heard(int(name, 16), now_s)
                    # A frame due at t_sent_s goes on the air at the sender's next tick.
                    step_s = self.settings.step_s
                    t_put_s = math.ceil(meta.t_sent_s / step_s - 1e-6) * step_s
                    pub_wall = self._wall_t0 + t_put_s / self.settings.time_scale
                    self._delivery_s.append(wall_arrival - pub_wall)
                    self._delivery_by_sender_s.setdefault(name, []).append(wall_arrival - pub_wall)
                    self._pending_pub_wall.append(pub_wall)
            elif kind is KeyKind.SYNC:
                sync = Sync.decode(payload)
                self._synced[name] = max(self._synced.get(name, -1), sync.step)
                if sync.done:
                    self._done_at.setdefault(name, sync.step)
            elif kind is KeyKind.HELLO:
                self._heard.add(name)
            elif kind is KeyKind.CTL:
                ctl = Ctl.decode(payload)
                if ctl.cmd is CtlCommand.START:
                    self._started = ctl
                elif ctl.cmd is CtlCommand.PEER_GONE:
                    self._peer_gone(str(ctl.peer))
                elif ctl.cmd is CtlCommand.STOP:
                    self._stop_requested = True
                elif ctl.cmd is CtlCommand.RECORDED and ctl.peer == self.settings.proc_id:
                    self._recorded = True
        except Exception:
            # A bad sample on the air is counted and dropped; the node goes on.
            self.bad_samples += 1
            log.debug("%s: dropped bad sample on %s", self.settings.proc_id, key, exc_info=True)

    def _now_s(self) -> float | None:
        """In real time, the receiver's own clock: its latest tick's time, advanced by the
        wall time since that tick started (at most one step).

        A process that falls behind the wall clock is behind in everything, its
        hearing included; None in lockstep (arrival times are exact there).
        """
        s = self.settings
        if s.clock == "lockstep":
            return None
        since_s = max(self._wall() - self._tick_wall_s, 0.0) * s.time_scale
        return self._tick_t_s + min(since_s, s.step_s)

    def _note_heard(self, icao: int, t_s: float) -> None:
        last_s = self._last_heard_s.get(icao)
        if last_s is not None and t_s - last_s > GAP_S:
            gap = HearingGap(icao, last_s, t_s)
            self.gaps.append(gap)
            log.warning(
                "%s: heard %06X again at t=%.1f s after %.1f s of silence",
                self.settings.proc_id,
                icao,
                t_s,
                gap.length_s,
            )
        self._last_heard_s[icao] = t_s if last_s is None else max(t_s, last_s)

    def _peer_gone(self, peer: str) -> None:
        if peer in self._live_peers:
            log.info("%s: peer %s is gone", self.settings.proc_id, peer)
            self._live_peers.discard(peer)

    def _pump(self, participant: Participant, timeout_s: float) -> bool:
        """Handle queued samples; wait at most timeout_s for the first. False if none came."""
        try:
            key, value = (
                self._inbox.get(timeout=max(timeout_s, 0.0))
                if timeout_s > 0
                else self._inbox.get_nowait()
            )
        except queue.Empty:
            return False
        self._handle(key, value, participant)
        while True:
            try:
                key, value = self._inbox.get_nowait()
            except queue.Empty:
                return True
            self._handle(key, value, participant)

    # ------------------------------------------------------------------ run
    def run(self, participant: Participant) -> int:
        """Run to the end; 0 when the run completed or was stopped cleanly."""
        s = self.settings

        def request_stop(signum: int, _frame: object) -> None:
            self._stop_requested = True

        old_handlers = {
            sig: signal.signal(sig, request_stop) for sig in (signal.SIGINT, signal.SIGTERM)
        }
        if s.log_dir is not None:
            Path(s.log_dir).mkdir(parents=True, exist_ok=True)
            self._log = open(Path(s.log_dir) / f"{s.proc_id}.jsonl", "a")  # noqa: SIM115
        try:
            with zenoh.open(self.config) as session:
                token = session.liveliness().declare_token(self.keys.alive(s.proc_id))
                if s.clock == "lockstep":
                    subs = [self._subscribe(session, self.keys.air_all)]
                else:
                    subs = [
                        self._subscribe(session, k)
                        for k in (self.keys.hello_all, self.keys.sync_all, self.keys.ctl)
                    ]
                    self._follow_tiles(session, participant)
                live_sub = session.liveliness().declare_subscriber(
                    self.keys.alive_all, self._on_liveliness, history=True
                )
                try:
                    return self._run(session, participant)
                finally:
                    # zenoh's stubs leave undeclare() unannotated.
                    live_sub.undeclare()  # type: ignore[no-untyped-call]
                    for sub in [*subs, *self._tile_subs.values()]:
                        sub.undeclare()
                    token.undeclare()  # type: ignore[no-untyped-call]
        finally:
            if self._log is not None:
                self._log.close()
            for sig, handler in old_handlers.items():
                signal.signal(sig, handler)

    def _subscribe(self, session: zenoh.Session, key_expr: str) -> Any:
        return session.declare_subscriber(
            key_expr, self._on_sample, allowed_origin=zenoh.Locality.REMOTE
        )

    def _follow_tiles(self, session: zenoh.Session, participant: Participant) -> None:
        """Real time: subscribe to the ADS-B tiles the participant listens to now.

        In lockstep the one `air/**` subscriber hears every tile and the
        participant drops what is out of range itself, the same frames.
        """
        tiles = participant.listening_tiles()
        if self._tile_subs and tiles == self._tiles:
            return  # the usual tick: still in the same tiles
        self._tiles = tiles
        wanted = (
            {"*": self.keys.adsb_all}
            if tiles is None
            else {t: self.keys.adsb_tile(t) for t in tiles}
        )
        for tile in set(self._tile_subs) - set(wanted):
            self._tile_subs.pop(tile).undeclare()
        for tile in set(wanted) - set(self._tile_subs):
            self._tile_subs[tile] = session.declare_subscriber(
                wanted[tile], self._on_adsb_sample, allowed_origin=zenoh.Locality.REMOTE
            )

    def _put(
        self, session: zenoh.Session, key: str, payload: bytes, attachment: bytes | None = None
    ) -> None:
        session.put(
            key,
            payload,
            attachment=attachment,
            congestion_control=zenoh.CongestionControl.BLOCK,
            priority=zenoh.Priority.DATA,
        )

    def _run(self, session: zenoh.Session, participant: Participant) -> int:
        s = self.settings
        keys = self.keys
        deadline = time.monotonic() + s.hello_timeout_s
        next_hello = 0.0
        hello_every_s = hello_interval_s(len(s.peers) + 2)  # the peers, this one, the runner
        if s.start_wall_epoch_s is not None:
            self._started = Ctl(CtlCommand.START, wall_t0=s.start_wall_epoch_s)
        while self._started is None:
            if self._stop_requested:
                return 0
            now = time.monotonic()
            if now > deadline:
                log.error(
                    "%s: no start from the runner within %.0f s", s.proc_id, s.hello_timeout_s
                )
                return 1
            if now >= next_hello:
                self._put(session, keys.hello(s.proc_id), Hello(frozenset(self._heard)).encode())
                next_hello = now + hello_every_s
            self._pump(participant, min(0.05, max(next_hello - now, 0.001)))

        n_steps = math.floor(s.duration_s / s.step_s + 1e-9) + 1
        wall_t0 = self._started.wall_t0 if self._started.wall_t0 is not None else self._wall()
        self._wall_t0 = wall_t0
        self._cpu_at_start_s = time.process_time()
        lockstep = s.clock == "lockstep"
        # Real time: nobody waits for markers, so one per simulated second (and every
        # tick once done) is enough for the recorder and the end; every peer receives
        # every marker, so at N processes this saves (N - 1) * 9 samples per second each.
        marker_every = max(1, round(MARKER_INTERVAL_S / s.step_s))
        step = 0
        done = False
        for step in range(n_steps):
            t_s = step * s.step_s
            if not lockstep:
                self._wait_wall(participant, wall_t0 + t_s / s.time_scale)
            self._tick_t_s, self._tick_wall_s = t_s, self._wall()
            self._pump(participant, 0.0)
            out = participant.tick(step, t_s)
            done = out.done
            if not lockstep:
                tick_done = self._wall()
                self._update_s.extend(tick_done - p for p in self._pending_pub_wall)
                self._pending_pub_wall.clear()
                late_s = self._wall() - (wall_t0 + t_s / s.time_scale)
                if late_s > s.step_s / s.time_scale:
                    self.late_ticks += 1
                self.max_late_s = max(self.max_late_s, late_s)
                if late_s > LATE_SILENCE_S:
                    # A transmitter cannot send in the past: a process catching up
                    # (started late, or starved of CPU) computes its state but
                    # stays silent until it is back on the clock.
                    self.frames_not_sent += len(out.frames)
                    out.frames = []
            self._publish(session, step, t_s, out)
            if not lockstep:
                self._follow_tiles(session, participant)
            if lockstep or done or step % marker_every == 0 or step == n_steps - 1:
                self._put(session, keys.sync(s.proc_id), Sync(step, done).encode())
            if self._stop_requested:
                break
            if lockstep:
                # Also after the last step: its frames are then all heard before the
                # final record counts them (without the wait, how many of the last
                # step's frames were in depended on the machine's load).
                self._wait_peers(participant, step)
            if step == n_steps - 1:
                break
            # Every process sees the same markers for this step, so all of them
            # end after the same step when everyone is done.
            if done and self._all_peers_done(step):
                break
        self._finish(session, participant, step)
        return 0

    def _all_peers_done(self, step: int) -> bool:
        return all(p in self._done_at and self._done_at[p] <= step for p in self._live_peers)

    def _publish(self, session: zenoh.Session, step: int, t_s: float, out: TickOutput) -> None:
        s = self.settings
        if self._log is not None:
            if out.truth is not None:
                self._log.write(json.dumps({"t_s": t_s, "kind": "truth", **out.truth}) + "\n")
            for event in out.events:
                self._log.write(json.dumps({"t_s": t_s, "kind": "event", **event}) + "\n")
            if time.monotonic() - self._log_flushed >= 1.0:
                self._log.flush()
                self._log_flushed = time.monotonic()
        if out.events:
            self._put(session, self.keys.event(s.proc_id), EventMessage(t_s, out.events).encode())
        if out.truth is not None:
            self._put(session, self.keys.truth(s.proc_id), TruthMessage(t_s, out.truth).encode())
        frame_step = step if s.clock == "lockstep" else -1
        for icao, frame, t_sent_s, seq, tile, pos_m in out.frames:
            meta = FrameMeta(t_sent_s, seq, frame_step, *pos_m).encode()
            self._put(session, self.keys.adsb(icao, tile), frame, meta)

    def _finish(self, session: zenoh.Session, participant: Participant, step: int) -> None:
        s = self.settings
        record = participant.final_record()
        record["node"] = {
            "ticks": step + 1,
            "late_ticks": self.late_ticks,
            "max_late_s": round(self.max_late_s, 3),
            "frames_not_sent_late": self.frames_not_sent,
            "bad_samples": self.bad_samples,
            "cpu_s": time.process_time(),
            "cpu_s_stepping": time.process_time() - self._cpu_at_start_s,
            "max_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        }
        if s.clock != "lockstep":
            record["node"]["latency_ms"] = {
                "delivery": _percentiles_ms(self._delivery_s),
                "track_update": _percentiles_ms(self._update_s),
                # per sender: a sender whose clock is off by d (wall s) shows here as
                # delivered about d early (its ticks run early), whatever the bus does
                "delivery_by_sender": {
                    icao: _percentiles_ms(v)
                    for icao, v in sorted(self._delivery_by_sender_s.items())
                },
            }
            record["node"]["hearing_gaps"] = [gap.to_wire() for gap in self.gaps]
            # frames dropped per address beyond its budget (broadcaster.bus.rate_limit);
            # copied first (one C call): the Zenoh callbacks may still be adding to it
            dropped = self.rate_limit.dropped.copy()
            record["node"]["rate_limited"] = dict(sorted(dropped.items()))
        if self._log is not None:
            self._log.write(json.dumps({"t_s": step * s.step_s, "kind": "final", **record}) + "\n")
            self._log.flush()
        self._put(
            session, self.keys.event(s.proc_id), FinalRecord(step * s.step_s, record).encode()
        )
        if s.start_wall_epoch_s is None:  # started by a runner: wait until it has it all
            deadline = time.monotonic() + RECORDED_WAIT_S
            while not self._recorded and time.monotonic() < deadline:
                self._pump(participant, 0.05)
            if not self._recorded:
                log.warning(
                    "%s: the runner did not confirm the final record within %.0f s",
                    s.proc_id,
                    RECORDED_WAIT_S,
                )
        else:
            # Give the router a moment to forward the last puts before the session closes.
            time.sleep(0.2)

    def _wait_peers(self, participant: Participant, step: int) -> None:
        silent_since = time.monotonic()
        while not self._stop_requested:
            waiting = [p for p in self._live_peers if self._synced.get(p, -1) < step]
            if not waiting:
                return
            if self._pump(participant, 0.2):
                silent_since = time.monotonic()
            elif time.monotonic() - silent_since > self.settings.peer_timeout_s:
                log.error(
                    "%s: peers %s silent for %.0f s; giving them up",
                    self.settings.proc_id,
                    waiting,
                    self.settings.peer_timeout_s,
                )
                for p in waiting:
                    self._peer_gone(p)

    def _wait_wall(self, participant: Participant, wall_t: float) -> None:
        """Real time: wait for the wall time of the next tick; frames heard meanwhile go
        into the participant's tracks as they come (`Participant.absorb`)."""
        while not self._stop_requested:
            remaining = wall_t - self._wall()
            if remaining <= 0:
                return
            if self._pump(participant, min(remaining, 0.05)) and self._pending_pub_wall:
                now_s = self._now_s()
                assert now_s is not None
                participant.absorb(now_s)
                absorbed = self._wall()
                self._update_s.extend(absorbed - p for p in self._pending_pub_wall)
                self._pending_pub_wall.clear()

    def _wall(self) -> float:
        """This process's own wall clock (UNIX s): the system's plus the clock offset."""
        return time.time() + self._clock_offset_wall_s


TRAFFIC_ID = "traffic"


def _percentiles_ms(samples_s: list[float]) -> dict[str, float | int | None]:
    """count, p50, p99 and max of latencies in wall s, in ms (None when empty)."""
    if not samples_s:
        return {"count": 0, "p50": None, "p99": None, "max": None}
    ordered = sorted(samples_s)

    def at(q: float) -> float:
        return round(1000.0 * ordered[min(len(ordered) - 1, int(q * len(ordered)))], 3)

    return {"count": len(ordered), "p50": at(0.50), "p99": at(0.99), "max": at(1.0)}
