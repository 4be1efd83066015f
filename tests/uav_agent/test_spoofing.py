"""Spoofed and impossible ADS-B traffic, fed to a real AgentCore frame by frame.

Own ship: from (-6000, 0) m east at 40 m/s to (6000, 0), protected zone 1 km /
100 m, look-ahead 120 s. Every attack is built so that the agent would
manoeuvre for it if nothing but the tracker's gate stood in the way: each test
runs the same frames a second time through a receiver with the plausibility
checks switched off and asserts that this one does resolve. Then the test
could fail; and with the checks on it must not.

Frames are real DF17 squitters (broadcaster.frames.encode_frame, geodetic
positions through broadcaster.geo), heard through `AgentCore.hear` in lockstep
as the node delivers them: a frame sent during step k is used in step k + 1.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import pytest

from broadcaster.channel import ChannelModel
from broadcaster.frames import TransmittedState, encode_frame
from broadcaster.geo import GeoOrigin
from broadcaster.schedule import FrameKind, SquitterSchedule
from uav_agent.core import AgentConfig, AgentCore
from uav_agent.guidance import GuidanceConfig
from uav_agent.kinematics import Limits
from uav_agent.plausibility import REASONS, PlausibilityConfig
from uav_agent.reception import Receiver

ORIGIN = GeoOrigin(52.0, 4.0, 0.0)
OWN_ICAO = 0x111111
ALT_M = 120.0
STEP_S = 0.1

State = tuple[float, float, float, float, float, float]  # x, y, alt, vx, vy, vz
Trajectory = Callable[[float], State]


def make_core(*, checks: bool = True) -> AgentCore:
    core = AgentCore(
        AgentConfig(
            id="own",
            icao=OWN_ICAO,
            callsign="OWN",
            start_m=(-6000.0, 0.0),
            alt_m=ALT_M,
            heading_rad=math.radians(90.0),
            speed_mps=40.0,
            goal_m=(6000.0, 0.0),
            origin=ORIGIN,
            step_s=STEP_S,
            guidance=GuidanceConfig(
                radius_m=1000.0, vertical_m=100.0, lookahead_s=120.0, dv_max_mps=8.0
            ),
            limits=Limits(speed_min_mps=32.0, speed_max_mps=48.0),
            channel=ChannelModel(seed=1),
            seed=1,
        )
    )
    if not checks:
        core.receiver = Receiver(
            ORIGIN, own_icao=OWN_ICAO, plausibility=PlausibilityConfig(enabled=False)
        )
    return core


def straight(x0: float, y0: float, heading_deg: float, speed_mps: float, t0: float = 0.0):
    """A straight flight through (x0, y0) at time t0."""
    vx = speed_mps * math.sin(math.radians(heading_deg))
    vy = speed_mps * math.cos(math.radians(heading_deg))

    def at(t: float) -> State:
        return (x0 + vx * (t - t0), y0 + vy * (t - t0), ALT_M, vx, vy, 0.0)

    return at


def switch(before: Trajectory, after: Trajectory, t_switch: float) -> Trajectory:
    return lambda t: before(t) if t < t_switch else after(t)


def own_x(t: float) -> float:
    """The own ship's x while it flies direct (before any manoeuvre)."""
    return -6000.0 + 40.0 * t


@dataclass
class Transmitter:
    """One transmitter on the air: an address, a trajectory, a squitter schedule.

    rate > 1 is a flooding transmitter: a position (even and odd in turn) and
    a velocity every 0.5 / rate s instead of the DO-260B schedule.
    """

    icao: int
    trajectory: Trajectory
    t_start_s: float = 0.0
    t_end_s: float = math.inf
    rate: int = 1
    kinds: frozenset[str] = frozenset({"position", "velocity", "identification"})
    sender: int = 0  # the channel's sender id (a spoofer is its own sender)
    seed: int = 7
    _schedule: SquitterSchedule | None = field(default=None, init=False)
    _next_flood_s: float = field(default=-math.inf, init=False)
    _odd: bool = field(default=False, init=False)

    def __post_init__(self) -> None:
        self.sender = self.sender or self.icao
        if self.rate == 1:
            self._schedule = SquitterSchedule(self.icao, seed=self.seed, t0_s=self.t_start_s)
        self._next_flood_s = self.t_start_s

    def _due(self, t1: float) -> list[tuple[float, FrameKind]]:
        if self._schedule is not None:
            return [(d.t_s, d.kind) for d in self._schedule.due(t1)]
        out = []
        period = 0.5 / self.rate
        while self._next_flood_s <= t1:
            t = self._next_flood_s
            out.append((t, FrameKind.POSITION_ODD if self._odd else FrameKind.POSITION_EVEN))
            out.append((t + period / 2, FrameKind.VELOCITY))
            self._odd = not self._odd
            self._next_flood_s += period
        return out  # a velocity may fall just after t1: sent with this step, a hair early

    def frames(self, t0: float, t1: float) -> Iterator[tuple[float, bytes]]:
        for t_f, kind in self._due(t1):
            if not (self.t_start_s <= t_f < self.t_end_s):
                continue
            name = "position" if kind.value.startswith("position") else kind.value
            if name not in self.kinds:
                continue
            x, y, alt, vx, vy, vz = self.trajectory(t_f)
            tx = TransmittedState(x, y, alt, vx, vy, vz)
            yield t_f, encode_frame(kind, self.icao, "SPOOF", tx, ORIGIN)


@dataclass
class Replayer:
    """Records another transmitter's frames in [t_from, t_to) and sends each one
    `copies` times again, `delay_s` later."""

    source: Transmitter
    t_from_s: float
    t_to_s: float
    delay_s: float
    copies: int = 4
    sender: int = 0xEE0000
    _recording: list[tuple[float, bytes]] = field(default_factory=list, init=False)
    _sent: int = field(default=0, init=False)

    def frames(self, t0: float, t1: float) -> Iterator[tuple[float, bytes]]:
        while self._sent < len(self._recording):
            t_f, frame = self._recording[self._sent]
            if t_f + self.delay_s > t1:
                break
            self._sent += 1
            for _ in range(self.copies):
                yield t_f + self.delay_s, frame

    def record(self, t_f: float, frame: bytes) -> None:
        if self.t_from_s <= t_f < self.t_to_s:
            self._recording.append((t_f, frame))


def fly(
    core: AgentCore, transmitters: list[Any], duration_s: float
) -> list[tuple[float, dict[str, Any]]]:
    """Lockstep: step the core, then hear what everyone sent during that step."""
    events: list[tuple[float, dict[str, Any]]] = []
    seqs: dict[int, int] = {}
    replayers = [t for t in transmitters if isinstance(t, Replayer)]
    for k in range(round(duration_s / STEP_S) + 1):
        t = k * STEP_S
        out = core.step(t)
        events += [(t, e.to_wire()) for e in out.events]
        for tx in transmitters:
            for t_f, frame in tx.frames(t - STEP_S, t):
                for r in replayers:
                    if r.source is tx:
                        r.record(t_f, frame)
                seq = seqs.get(tx.sender, 0)
                seqs[tx.sender] = seq + 1
                core.hear(frame, tx.sender, seq, t_f, k)
    return events


def resolutions(events: list[tuple[float, dict[str, Any]]], icao: int | None = None) -> list:
    return [
        (t, e)
        for t, e in events
        if e["kind"] == "resolution" and (icao is None or f"{icao:06X}" in e["intruders"])
    ]


def plausibility_rejections(core: AgentCore) -> dict[str, int]:
    return {r: n for r, n in core.stats()["rejected"].items() if r in REASONS}


def track_error_m(core: AgentCore, icao: int, truth: Trajectory, t: float) -> float:
    (x, y, _), _ = core.tracker.straight_states(t)[icao]
    tx, ty, *_ = truth(t)
    return math.hypot(x - tx, y - ty)


def check_attack(
    build: Callable[[], list[Any]], duration_s: float, icao: int
) -> tuple[AgentCore, list[tuple[float, dict[str, Any]]]]:
    """The attack fools a gate-only receiver, and not the real one."""
    unprotected = make_core(checks=False)
    events_off = fly(unprotected, build(), duration_s)
    assert resolutions(events_off, icao), "control: without the checks the agent manoeuvres"
    core = make_core()
    events = fly(core, build(), duration_s)
    assert not resolutions(events), [e for _, e in resolutions(events)]
    assert not [e for _, e in events if e.get("intruder") == f"{icao:06X}"]  # no conflict at all
    stats = core.stats()
    assert core.receiver.stats.received == stats["decoded"] + stats["pending"] + sum(
        stats["rejected"].values()
    )  # every frame heard is counted once
    return core, events


# ----------------------------------------------------------------------------- the attacks

GHOST = 0x6A0001


def test_ghost_popping_up_inside_the_protected_zone_is_never_tracked():
    # Heard for the first time at t = 40 s, 800 m ahead, head-on: nobody saw it come.
    def build():
        ghost = straight(own_x(40.0) + 800.0, 0.0, 270.0, 40.0, t0=40.0)
        return [Transmitter(GHOST, ghost, t_start_s=40.0)]

    core, events = check_attack(build, 70.0, GHOST)
    rejected = core.stats()["rejected"]
    assert rejected["ghost"] > 20
    assert GHOST not in core.tracker
    assert not [e for _, e in events if e.get("icao") == f"{GHOST:06X}"]  # no track_started
    assert set(plausibility_rejections(core)) == {"ghost"}


JUMPER = 0x6A0002


def test_position_jump_onto_a_collision_course_does_not_move_the_track():
    # Flies parallel 4 km north; at t = 30 s its reports jump 3 km ahead of the
    # own ship onto a head-on course (one transmitter, one address).
    parallel = straight(-2000.0, 4000.0, 90.0, 40.0)
    head_on = straight(own_x(30.0) + 3000.0, 0.0, 270.0, 40.0, t0=30.0)

    def build():
        return [Transmitter(JUMPER, switch(parallel, head_on, 30.0))]

    core, events = check_attack(build, 110.0, JUMPER)
    rejected = plausibility_rejections(core)
    assert rejected.get("implausible_speed", 0) + rejected.get("position_jump", 0) > 0
    assert rejected.get("suspect", 0) > 0  # then held down: the track coasts out
    dropped = [t for t, e in events if e == {"kind": "track_dropped", "icao": f"{JUMPER:06X}"}]
    assert dropped and 30.0 < dropped[0] < 50.0


SPEEDER = 0x6A0003


def test_an_800_mps_aircraft_is_not_tracked():
    # Head-on from 30 km at 800 m/s (Mach 2.4 at 120 m): positions and velocity agree.
    def build():
        return [Transmitter(SPEEDER, straight(24_000.0, 0.0, 270.0, 800.0))]

    core, _ = check_attack(build, 60.0, SPEEDER)
    rejected = plausibility_rejections(core)
    assert rejected["implausible_speed"] > 0
    assert core.stats()["tracker"]["position_created"] == 0


TURNER = 0x6A0004


def test_a_snap_turn_of_117_degrees_is_not_followed():
    # Parallel, 3 km north, east at 60 m/s; at t = 30 s it "turns" within one
    # report to 207 deg, straight at the point where the own ship will be at
    # t = 86 s: a 20 g turn. Positions and velocities both follow the snap.
    parallel = straight(-2800.0, 3000.0, 90.0, 60.0)
    intercept = straight(-1000.0, 3000.0, 207.3, 60.0, t0=30.0)

    def build():
        return [Transmitter(TURNER, switch(parallel, intercept, 30.0))]

    core, _ = check_attack(build, 110.0, TURNER)
    rejected = plausibility_rejections(core)
    assert rejected["implausible_turn"] > 0
    assert rejected.get("position_jump", 0) > 0


REAL = 0x6A0005


def test_a_second_transmitter_with_a_real_address_is_counted_and_ignored():
    # The real aircraft flies parallel, 4 km north. From t = 20 s a spoofer uses
    # its address, head-on on the own ship's path, four times as often.
    real = straight(-2000.0, 4000.0, 90.0, 40.0)
    spoof = straight(own_x(20.0) + 4200.0, 0.0, 270.0, 40.0, t0=20.0)

    def build():
        return [
            Transmitter(REAL, real),
            Transmitter(REAL, spoof, t_start_s=20.0, rate=4, sender=0xBAD000),
        ]

    core, _ = check_attack(build, 100.0, REAL)
    rejected = plausibility_rejections(core)
    assert rejected["duplicate_address"] > 300  # ~8 positions/s for 80 s, a few by other names
    assert REAL in core.tracker
    assert track_error_m(core, REAL, real, 100.0) < 100.0  # still on the real one
    assert core.stats()["tracker"]["position_reinitialised"] == 0


CROSSER = 0x6A0006


def test_replayed_frames_are_recognised_and_do_not_drag_the_track():
    # A crosser flies north along x = 2000 m, far ahead of the own ship at
    # first. Its frames of t = 0-20 s (near y = -800..0, on the own path) are
    # re-sent, four copies each, from t = 150 s, when the own ship is 2 km away.
    crosser = straight(2000.0, -800.0, 0.0, 40.0)

    def build():
        source = Transmitter(CROSSER, crosser)
        return [source, Replayer(source, 0.0, 20.0, delay_s=150.0)]

    core, _ = check_attack(build, 180.0, CROSSER)
    rejected = plausibility_rejections(core)
    assert rejected["replayed"] > 100
    assert track_error_m(core, CROSSER, crosser, 180.0) < 100.0


PARALLEL = 0x6A0007


def test_velocity_reports_that_contradict_the_positions_are_rejected():
    # The aircraft flies parallel, 3 km north, east at 40 m/s; from t = 20 s a
    # spoofer adds velocity frames with its address (four times as often),
    # claiming 60 m/s toward the own ship's path.
    real = straight(-1000.0, 3000.0, 90.0, 40.0)
    claim = straight(0.0, 0.0, 207.3, 60.0)

    def build():
        return [
            Transmitter(PARALLEL, real),
            Transmitter(
                PARALLEL,
                claim,
                t_start_s=20.0,
                rate=4,
                kinds=frozenset({"velocity"}),
                sender=0xBAD001,
            ),
        ]

    core, _ = check_attack(build, 100.0, PARALLEL)
    rejected = plausibility_rejections(core)
    assert rejected.get("velocity_mismatch", 0) + rejected.get("implausible_turn", 0) > 500
    assert "suspect" not in rejected  # velocity frames never silence a real aircraft
    assert track_error_m(core, PARALLEL, real, 100.0) < 100.0
    (_, v) = core.tracker.straight_states(100.0)[PARALLEL]
    assert math.hypot(v[0] - 40.0, v[1]) < 3.0


# ----------------------------------------------------------------------------- legitimate traffic

MANOEUVRING = 0x6A0008
ORBITING = 0x6A0009


def manoeuvre(
    start: tuple[float, float],
    heading_deg: float,
    speed_mps: float,
    phases: list[tuple[float, float, float]],
) -> Trajectory:
    """Integrated flight: phases of (until_s, turn_rate_dps, accel_mps2)."""
    dt = 0.01
    samples: list[State] = []
    x, y = start
    trk, v = math.radians(heading_deg), speed_mps
    t = 0.0
    end = phases[-1][0]
    while t <= end + 1.0:
        rate, accel = next(((r, a) for until, r, a in phases if t < until), (0.0, 0.0))
        samples.append((x, y, ALT_M, v * math.sin(trk), v * math.cos(trk), 0.0))
        x += v * math.sin(trk) * dt
        y += v * math.cos(trk) * dt
        trk += math.radians(rate) * dt
        v += accel * dt
        t += dt
    last_t = (len(samples) - 1) * dt

    def at(t: float) -> State:
        if t >= last_t:
            sx, sy, alt, vx, vy, vz = samples[-1]
            return (sx + vx * (t - last_t), sy + vy * (t - last_t), alt, vx, vy, vz)
        return samples[max(0, round(t / dt))]

    return at


def test_a_legitimately_manoeuvring_aircraft_is_tracked_and_avoided():
    # Starts 10 km ahead, south of the path, heading north at 30 m/s; turns left
    # at 3 deg/s for 30 s (onto west, the own ship's reciprocal) while it
    # accelerates at 2 m/s^2 to 50 m/s: a head-on conflict built by manoeuvring.
    # Far away another aircraft orbits at 3 deg/s for the whole run, speeding
    # up and slowing down at 2 m/s^2 (a circling track revisits its positions
    # every 120 s: that is not a replay).
    turner = manoeuvre((4000.0, -700.0), 0.0, 30.0, [(10.0, -3.0, 2.0), (30.0, -3.0, 0.0)])
    orbit_phases = [(20.0 * (i + 1), 3.0, 2.0 if i % 2 == 0 else -2.0) for i in range(12)]
    orbiter = manoeuvre((0.0, 20_000.0), 90.0, 60.0, orbit_phases)
    core = make_core()
    events = fly(core, [Transmitter(MANOEUVRING, turner), Transmitter(ORBITING, orbiter)], 200.0)
    assert plausibility_rejections(core) == {}
    assert core.stats()["tracker"]["position_rejected_gate"] <= 5
    resolved = resolutions(events, MANOEUVRING)
    assert resolved and 20.0 < resolved[0][0] < 60.0
    assert not resolutions(events, ORBITING)
    assert track_error_m(core, ORBITING, orbiter, 200.0) < 50.0


def _library_run(name: str, duration_s: float) -> list[AgentCore]:
    """A library scenario flown in one process: its UAV cores and its intruders."""
    from scenarios.assemble import agent_config, traffic_config
    from scenarios.schema import LIBRARY_DIR, load_scenario
    from traffic_gen.process import traffic_core

    scenario = load_scenario(LIBRARY_DIR / f"{name}.yaml")
    cores = [AgentCore(agent_config(scenario, u.id)) for u in scenario.uavs]
    traffic = traffic_core(traffic_config(scenario))
    step_s = scenario.step_s
    for k in range(round(duration_s / step_s) + 1):
        t = k * step_s
        outputs = [c.step(t) for c in cores]
        frames, _ = traffic.step(t)
        for sender, out in zip(cores, outputs, strict=True):
            for receiver in cores:
                if receiver is not sender:
                    for f in out.frames:
                        receiver.hear(f.frame, sender.config.icao, f.seq, f.t_sent_s, k)
        for receiver in cores:
            for f in frames:
                receiver.hear(f.frame, f.icao, f.seq, f.t_sent_s, k)
    return cores


@pytest.mark.parametrize(
    ("name", "duration_s"),
    [
        ("tracking_5_1", 60.0),  # a 3 deg/s turn through 25 m of position noise
        ("head_on", 200.0),  # two UAVs turning out of each other's way
        ("showcase_heading", 300.0),  # 194 and 167 m/s, a heading resolution
    ],
)
def test_library_traffic_passes_every_check(name, duration_s):
    for core in _library_run(name, duration_s):
        stats = core.stats()
        assert stats["decoded"] > 0
        assert plausibility_rejections(core) == {}, (core.config.id, stats["rejected"])
