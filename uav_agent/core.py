"""One cooperative UAV, as a pure state machine driven one tick at a time.

`AgentCore.step(t_s)` is the whole data flow of a tick (docs/ARCHITECTURE.md)::

    heard frames due by t_s -> Receiver (CRC, pyModeS, CPR, plausibility)
      -> Tracker (UKF by default) -> drop stale tracks
      -> Guidance (VO test per track, resolve, hold, resume) -> kinematics
      -> squitters due in this tick, encoded from the own state (plus the
         channel's position noise) -> returned for the shell to put on the air

The shell (uav_agent.process) owns Zenoh and the clock; the core never reads
a clock, sleeps or does I/O, so the same inputs give the same outputs.

Timing contract (what makes lockstep deterministic): a frame sent during
step k carries `step = k` and its scheduled time t_f in (t_{k-1}, t_k]. A
receiver hands it to `hear()` whenever it arrives; the core releases it at the
first step j > k with t_j >= t_f + channel latency, in the order
(arrival time, sender, sequence number). So a frame is never used in the
step it was sent, and the order of arrival over the network does not matter.

Arrival (`AgentConfig.on_arrival`): the UAV has arrived once it ends a tick
within the arrival radius of its goal; that tick raises `Arrived(action)` and
the UAV is `arrived` (done, for the end of the run) from then on. `land`: it
leaves the airspace, and from the next tick on it transmits nothing, hears
nothing and has no truth. `loiter`: the course to fly becomes a clockwise hold
around the goal (`kinematics.loiter_track`) at cruise speed, flown through the
guidance like the direct course, so it goes on broadcasting, detecting and
resolving.

Departure (`AgentConfig.depart_s`): the UAV enters the air at tick
`departure_step` = the first k with k * step_s >= depart_s (to 1e-9 of a step),
at its configured start, altitude, heading and speed, as a UAV with depart_s = 0
does at tick 0; its transponder is switched on then (the squitter schedule
starts there). Before that it is not on the air, the mirror of landing: no
frames, no events, no tracks, no truth. Its receiver is off too, except that a
frame sent in the departure step or later is kept (it can come in before the
departure tick, from a faster peer in lockstep): so what it hears is exactly the
frames sent while it is on the air, whatever the order of arrival, in lockstep
as in the in-process driver. The departure is decided by the tick number, so
the filter of `hear()` and `step()` agree without comparing floats.
"""

from __future__ import annotations

import heapq
import logging
import math
from dataclasses import dataclass, field, replace
from typing import Any, NamedTuple

from broadcaster.channel import ChannelModel
from broadcaster.channel.rf1090 import Rf1090Model, Rf1090Receiver
from broadcaster.frames import TransmittedState
from broadcaster.geo import GeoOrigin
from broadcaster.tiles import WIDE, tiles_within
from broadcaster.transponder import Transponder
from uav_agent.detection import ConflictInfo
from uav_agent.events import (
    ArrivalAction,
    Arrived,
    ConflictCleared,
    ConflictDetected,
    Event,
    OwnTruth,
    Resolution,
    Resume,
    TrackDropped,
    TrackRecord,
    TrackStarted,
)
from uav_agent.guidance import Guidance, GuidanceConfig, Intruder, Mode
from uav_agent.kinematics import (
    Limits,
    UavState,
    heading_of,
    loiter_radius_m,
    loiter_track,
    step_toward,
    velocity_of,
)
from uav_agent.reception import OwnShip, PositionReport, Receiver, VelocityReport
from uav_agent.resolution import UAV_EMITTER, ResolutionMethod, cooperating
from uav_agent.tracking import TrackerPool, make_tracker

__all__ = [
    "AgentConfig",
    "AgentCore",
    "ArrivalAction",
    "OutFrame",
    "StepOutput",
    "departure_step",
]

log = logging.getLogger(__name__)


def departure_step(depart_s: float, step_s: float) -> int:
    """The first tick k on the air of a UAV departing at `depart_s`: the first k with
    k * step_s >= depart_s, to 1e-9 of a step (0 for depart_s <= 0)."""
    return math.ceil(depart_s / step_s - 1e-9) if depart_s > 0.0 else 0


@dataclass(frozen=True)
class AgentConfig:
    id: str
    icao: int
    callsign: str
    start_m: tuple[float, float]
    alt_m: float
    heading_rad: float
    speed_mps: float
    goal_m: tuple[float, float]
    origin: GeoOrigin
    step_s: float
    guidance: GuidanceConfig
    limits: Limits
    channel: ChannelModel
    seed: int = 0
    filter_name: str = "ukf-batched"
    track_timeout_s: float = 10.0
    arrival_radius_m: float = 0.0  # 0: derived from speed and step
    track_record_interval_s: float = 1.0
    # How far its receiver hears (m); None: unlimited, the paper's perfect surveillance.
    # Applied per tile of the key space (broadcaster.tiles): what it hears is every
    # sender in a tile that comes within this range.
    surveillance_range_m: float | None = None
    # At the goal: land (leave the airspace) or loiter (a hold around the goal).
    on_arrival: ArrivalAction = ArrivalAction.LAND
    # When it enters the air (s); not on the air before (see the module docstring).
    depart_s: float = 0.0
    # The 1090 MHz channel model (broadcaster.channel.rf1090) on top of `channel`; None:
    # `channel` alone (the loss model).
    rf1090: Rf1090Model | None = None


@dataclass(frozen=True)
class OutFrame:
    frame: bytes
    t_sent_s: float
    seq: int
    tile: str  # where the sender is: its key in the ADS-B key space
    pos_m: tuple[float, float, float] = (0.0, 0.0, 0.0)  # true, for the channel model only


@dataclass
class StepOutput:
    """What one tick produced: frames to send, the own truth, events, track records.

    A landed UAV (ArrivalAction.LAND, from the tick after its arrival) produces
    nothing: no frames, no events, no tracks and no truth, so it takes no part in
    anyone's scoring from then on; nor does a UAV before its departure.
    """

    t_s: float
    frames: list[OutFrame]
    truth: OwnTruth | None  # None before departure and once landed: not an aircraft
    events: list[Event]
    tracks: list[TrackRecord] = field(default_factory=list)


class _Heard(NamedTuple):
    """A frame in the inbox; the heap orders by (arrival, sender, sequence): a tuple's order,
    compared in C (a sender never repeats a sequence number, so the frame is never compared)."""

    arrival_s: float
    sender: int
    seq: int
    step_sent: int
    frame: bytes
    time_resolution_s: float = 0.0  # how coarse the sender's times are (FrameMeta)


class AgentCore:
    """One UAV (module docstring).

    Args:
        config: everything it is.
        trackers: where its tracker comes from when many cores are stepped in one
            process (the in-process driver): a pool whose trackers apply their updates
            together (see `TrackerPool` and `take_in`); its own tracker by default.
    """

    def __init__(self, config: AgentConfig, *, trackers: TrackerPool | None = None) -> None:
        self.config = config
        self.state = UavState(
            t_s=0.0,
            x_m=config.start_m[0],
            y_m=config.start_m[1],
            alt_m=config.alt_m,
            speed_mps=config.speed_mps,
            track_rad=config.heading_rad,
        )
        self.receiver = Receiver(config.origin, own_icao=config.icao)
        self.tracker = (make_tracker if trackers is None else trackers.make_tracker)(
            config.filter_name, config.track_timeout_s, owner=config.id
        )
        self.guidance = Guidance(config.guidance, cruise_speed_mps=config.speed_mps)
        self.transponder = self._transponder(0.0)
        # The first tick on the air (module docstring): 0 unless it departs late.
        self.departure_step = departure_step(config.depart_s, config.step_s)
        self.departed = self.departure_step == 0  # it has entered the air
        self.arrived = False  # reached the goal (then landed or loitering): done for the run
        # False before departure and once landed: no frames, no truth, nothing heard
        self.on_air = self.departed
        self.step_index = 0
        self.sent = 0
        self.delivered = 0
        self.lost = 0
        self.out_of_range = 0
        self._listening = tiles_within(*config.start_m, config.surveillance_range_m)
        self._inbox: list[_Heard] = []
        # what taking frames in raised (absorb between ticks, take_in), for the next tick
        self._intake_events: list[Event] = []
        self._taken_in_step = -1  # the tick whose frames take_in has taken in already
        self._known: set[int] = set()
        self._in_conflict: dict[int, ConflictDetected] = {}
        self._next_track_record_s = 0.0
        self._arrival_radius_m = config.arrival_radius_m or max(
            50.0, 2.0 * config.speed_mps * config.step_s
        )
        self._loiter_radius_m = loiter_radius_m(config.speed_mps, config.limits)
        self._rf = (
            None
            if config.rf1090 is None
            else Rf1090Receiver(config.rf1090, config.icao, config.step_s, config.alt_m)
        )

    # ------------------------------------------------------------------ input
    def hear(
        self,
        frame: bytes,
        sender_icao: int,
        seq: int,
        t_sent_s: float,
        step_sent: int,
        t_heard_s: float | None = None,
        tile: str = WIDE,
        sender_pos_m: tuple[float, float, float] | None = None,
        *,
        time_resolution_s: float = 0.0,
    ) -> None:
        """A frame from the air (any order, any time); the channel model decides its fate.

        `tile` is where its sender is; a tile out of the surveillance range is not
        heard (counted as out_of_range): see listening_tiles.

        `t_heard_s` is the receiver's own simulated time at reception, given in
        real time: like a real receiver, the agent timestamps a frame when it
        hears it, so a sender whose clock lags (a slow or late process) looks
        stale instead of from the past. In lockstep it is None and the arrival
        time is the sender's time plus the channel latency, exactly.

        `sender_pos_m`: the sender's true position (FrameMeta), read by the 1090 MHz
        model only: with it, a frame's fate is decided at the start of a later tick
        (`_settle_rf`); a frame without it (ingest, replay) takes the `channel` alone.

        `time_resolution_s`: how coarse the sender's times are (FrameMeta: 0 for a
        simulated sender, e.g. 1.0 for an ingested recording in whole seconds); kept
        with the frame and given to the receiver, whose plausibility checks of that
        address widen their time tolerances by it.
        """
        if not self.on_air and (self.departed or step_sent < self.departure_step):
            return  # landed, or sent before it enters the air: the receiver is off
        if self._listening is not None and tile not in self._listening:
            self.out_of_range += 1
            return
        if self._rf is not None and sender_pos_m is not None:
            self._rf.offer(sender_icao, seq, t_sent_s, step_sent, frame, sender_pos_m)
            return
        arrival = self.config.channel.arrival_s(sender_icao, self.config.icao, seq, t_sent_s)
        if arrival is None:
            self.lost += 1
            return
        if t_heard_s is not None:
            arrival = max(arrival, t_heard_s)
        self.delivered += 1
        heapq.heappush(
            self._inbox, _Heard(arrival, sender_icao, seq, step_sent, frame, time_resolution_s)
        )

    def absorb(self, t_s: float) -> None:
        """Real time, between ticks: the frames heard by `t_s` into the tracks now.

        A frame then updates its track when it arrives, not at the next tick; the
        events this makes (a track started) go out with the next tick's. Lockstep never
        calls it (every frame is taken in at the tick, so results do not depend on when
        frames arrive).
        """
        if not self.on_air:
            return
        self._ingest(t_s, self._intake_events)
        self.tracker.flush()

    # ------------------------------------------------------------------ tick
    def take_in(self, t_s: float) -> None:
        """The start of tick `self.step_index`: depart if due, the frames due by t_s into
        the tracker's queue. `step` does it itself when it has not been done.

        For a driver that steps many cores in one process with a `TrackerPool`: it calls
        `take_in` on every core, then `step` on every core, so the first read of a
        tracker applies the queued updates of all of them at once. The results are
        those of `step` alone (the order of a tick's work is unchanged).
        """
        if self._taken_in_step == self.step_index:
            return
        self._taken_in_step = self.step_index
        if not self.departed and self.step_index >= self.departure_step:
            self._depart(t_s)
        if not self.on_air:
            return
        self._settle_rf(t_s)
        self._ingest(t_s, self._intake_events)

    def step(self, t_s: float) -> StepOutput:
        """Run tick `self.step_index` at simulated time t_s; the own state moves on one step."""
        self.take_in(t_s)
        if not self.on_air:  # not yet departed, or landed: not an aircraft
            self.step_index += 1
            return StepOutput(t_s, [], None, [])
        events, self._intake_events = self._intake_events, []
        for icao in self.tracker.drop_stale(t_s):
            self.receiver.forget(icao)
            self._known.discard(icao)
            if self._in_conflict.pop(icao, None) is not None:
                events.append(ConflictCleared(icao))
            events.append(TrackDropped(icao))

        states = self.tracker.straight_states(t_s)
        tracks_out: list[TrackRecord] = []
        if t_s >= self._next_track_record_s - 1e-9:
            self._next_track_record_s = t_s + self.config.track_record_interval_s
            for icao, (p, v) in sorted(states.items()):
                tracks_out.append(TrackRecord(icao, p[0], p[1], p[2], v[0], v[1]))

        state = self.state
        v_pref: tuple[float, float] | None = None
        if self.arrived:  # loitering: the hold around the goal is the course to fly
            track = loiter_track(state.x_m, state.y_m, self.config.goal_m, self._loiter_radius_m)
            v_pref = velocity_of(self.config.speed_mps, track)
        intruders = [
            Intruder(icao, (p[0], p[1]), (v[0], v[1]), p[2], v[2])
            for icao, (p, v) in sorted(states.items())
        ]
        decision = self.guidance.decide(
            t_s,
            (state.x_m, state.y_m),
            (state.vx_mps, state.vy_mps),
            state.alt_m,
            state.vz_mps,
            self.config.goal_m,
            intruders,
            v_pref_mps=v_pref,
            cooperative=cooperating({i.icao: self.receiver.emitter(i.icao) for i in intruders}),
        )
        self._conflict_events(t_s, decision.conflicts, events)
        if decision.advisory is not None:
            adv = decision.advisory
            events.append(
                Resolution(
                    adv.strategy,
                    adv.dv_mps,
                    adv.dheading_rad,
                    tuple(c.icao for c in decision.conflicts),
                    self.config.guidance.method,
                )
            )
        if decision.resumed:
            events.append(Resume())
        frames = self._transmit(t_s)
        vx, vy = decision.v_cmd_mps
        self.state = step_toward(
            state,
            math.hypot(vx, vy),
            heading_of(vx, vy),
            self.config.step_s,
            self.config.limits,
        )
        gx, gy = self.config.goal_m
        if (
            not self.arrived
            and math.hypot(self.state.x_m - gx, self.state.y_m - gy) <= self._arrival_radius_m
        ):
            self.arrived = True
            events.append(Arrived(self.config.on_arrival))
            if self.config.on_arrival == ArrivalAction.LAND:
                self.on_air = False
                # Frames a faster peer sent in this very step may or may not have come in
                # yet (lockstep only guarantees the earlier steps'): they are not counted,
                # so the count does not depend on the machine's timing.
                self.delivered -= sum(1 for h in self._inbox if h.step_sent >= self.step_index)
                self._inbox.clear()

        truth = OwnTruth(
            x_m=state.x_m,
            y_m=state.y_m,
            alt_m=state.alt_m,
            vx_mps=state.vx_mps,
            vy_mps=state.vy_mps,
            vz_mps=state.vz_mps,
            heading_deg=math.degrees(state.track_rad),
            speed_mps=state.speed_mps,
            mode=self.guidance.mode,
            arrived=self.arrived,
        )
        self.step_index += 1
        self._listening = (
            tiles_within(self.state.x_m, self.state.y_m, self.config.surveillance_range_m)
            if self.on_air
            else frozenset()
        )
        return StepOutput(t_s, frames, truth, events, tracks_out)

    def listening_tiles(self) -> frozenset[str] | None:
        """The ADS-B tiles within the surveillance range of where it is now; None: all."""
        return self._listening

    def stats(self) -> dict[str, Any]:
        rx = self.receiver.stats
        return {
            "sent": self.sent,
            "delivered": self.delivered,
            "lost": self.lost,
            "out_of_range": self.out_of_range,
            "decoded": rx.decoded_total,
            "pending": rx.pending,
            "rejected": dict(sorted(rx.rejected.items())),
            "tracker": dict(sorted(self.tracker.counters.items())),
            **({"rf1090": dict(sorted(self._rf.counts.items()))} if self._rf else {}),
        }

    # ---------------------------------------------------------------- helpers
    def _transponder(self, t0_s: float) -> Transponder:
        config = self.config
        return Transponder(
            config.icao,
            config.callsign,
            origin=config.origin,
            channel=config.channel,
            seed=config.seed,
            # the cooperative method says so in its identification (ADS-B category B6)
            emitter=UAV_EMITTER
            if config.guidance.method == ResolutionMethod.COOPERATIVE
            else (4, 0),
            t0_s=t0_s,
        )

    def _settle_rf(self, t_s: float) -> None:
        """The 1090 MHz model's hook (broadcaster.channel.rf1090): the frames whose fate
        can be decided at this tick go to the inbox, then through `channel` (latency,
        any extra loss) as in `hear`; the others are counted by cause. No-op without it."""
        if self._rf is None:
            return
        s, ch = self.state, self.config.channel
        draws = ch.loss > 0.0 or ch.latency_jitter_s > 0.0
        decided = self._rf.settle(
            self.step_index, t_s, (s.x_m, s.y_m, s.alt_m), (s.vx_mps, s.vy_mps, s.vz_mps)
        )
        for arrival_s, sender, seq, step_sent, frame in decided:
            t = ch.arrival_s(sender, self.config.icao, seq, arrival_s) if draws else None
            if draws and t is None:
                self.lost += 1
                continue
            self.delivered += 1
            t = arrival_s + ch.latency_s if t is None else t
            heapq.heappush(self._inbox, _Heard(t, sender, seq, step_sent, frame))

    def _depart(self, t_s: float) -> None:
        """Enter the air at t_s: as configured, the transponder switched on now."""
        self.departed = True
        self.on_air = True
        self.state = replace(self.state, t_s=t_s)
        self.transponder = self._transponder(t_s)
        self._next_track_record_s = t_s

    def _ingest(self, t_s: float, events: list[Event]) -> None:
        # Where the own ship is and its protected zone: the receiver's ghost test.
        self.receiver.set_own_ship(
            OwnShip(
                t_s,
                self.state.x_m,
                self.state.y_m,
                self.state.alt_m,
                self.config.guidance.radius_m,
                self.config.guidance.vertical_m,
            )
        )
        held: list[_Heard] = []
        while self._inbox and self._inbox[0].arrival_s <= t_s + 1e-9:
            heard = heapq.heappop(self._inbox)
            if heard.step_sent >= self.step_index:
                held.append(heard)  # sent in this very step by a faster peer: next step
                continue
            report = self.receiver.receive(heard.frame, heard.arrival_s, heard.time_resolution_s)
            if isinstance(report, PositionReport):
                self.tracker.update_position(
                    report.icao, report.t_s, (report.x_m, report.y_m, report.alt_m)
                )
                if report.icao not in self._known and report.icao in self.tracker:
                    self._known.add(report.icao)
                    events.append(TrackStarted(report.icao))
            elif isinstance(report, VelocityReport):
                self.tracker.update_velocity(
                    report.icao, report.t_s, (report.vx_mps, report.vy_mps, report.vz_mps)
                )
        for heard in held:
            heapq.heappush(self._inbox, heard)

    def _conflict_events(
        self, t_s: float, conflicts: tuple[ConflictInfo, ...], events: list[Event]
    ) -> None:
        now = {c.icao: c for c in conflicts}
        for icao, c in sorted(now.items()):
            if icao not in self._in_conflict:
                info = ConflictDetected(icao, t_s + c.t_cpa_s, c.miss_m, bool(c.los))
                self._in_conflict[icao] = info
                events.append(info)
        # A conflict is cleared when the UAV is back on its direct course with
        # no conflict (during a resolution the own command is conflict-free by
        # construction, which does not mean the intruder is gone).
        if self.guidance.mode == Mode.DIRECT:
            for icao in sorted(set(self._in_conflict) - set(now)):
                del self._in_conflict[icao]
                events.append(ConflictCleared(icao))

    def _transmit(self, t_s: float) -> list[OutFrame]:
        state = self.state
        now = TransmittedState(
            state.x_m, state.y_m, state.alt_m, state.vx_mps, state.vy_mps, state.vz_mps
        )
        squitters = self.transponder.transmit(t_s, now)
        self.sent = self.transponder.sent
        return [OutFrame(q.frame, q.t_sent_s, q.seq, q.tile, q.pos_m) for q in squitters]
