"""Every message that crosses a process boundary of a run, with its byte form.

One frozen dataclass per message, each with ``encode() -> bytes`` and a
``decode(data)`` classmethod; ``decode`` raises :class:`WireError` (a
ValueError) on anything that is not that message, so a receiver counts and
drops a bad sample instead of failing on it. The key a message travels on
is in :mod:`broadcaster.bus.keys`.

======================  =====================  =====================================
message                 key                    bytes
======================  =====================  =====================================
:class:`FrameMeta`      attachment of adsb     ``<dQq``: t_sent_s, seq, step (24 B),
                                               or ``<dQqddd``: and the sender's true
                                               x_m, y_m, alt_m (48 B), or ``<dQqd``:
                                               no position, a time_resolution_s
                                               (32 B; ingested recordings)
:class:`Sync`           ``air/sync/<id>``      ``<qB``: step index, done flag (9 B)
:class:`Hello`          ``air/hello/<id>``     JSON list of the ids heard, sorted
:class:`Ctl`            ``air/ctl``            JSON ``{"cmd": ..., ...}``
:class:`TruthMessage`   ``rec/truth/<id>``     JSON ``{"t_s": ..., <truth fields>}``
:class:`EventMessage`   ``rec/event/<id>``     JSON ``{"t_s": ..., "events": [...]}``
:class:`FinalRecord`    ``rec/event/<id>``     JSON ``{"t_s": ..., "final": true,
                                               "record": {...}}``
======================  =====================  =====================================

The squitter itself (payload of an adsb key) is the raw 14-byte frame, no
wrapper. Event messages and final records share the event key:
:func:`decode_event` tells them apart. This module is pure (no zenoh).
"""

from __future__ import annotations

import enum
import json
import math
import struct
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

__all__ = [
    "MAX_TIME_RESOLUTION_S",
    "Ctl",
    "CtlCommand",
    "EventMessage",
    "FinalRecord",
    "FrameMeta",
    "Hello",
    "Sync",
    "TruthMessage",
    "WireError",
    "decode_event",
    "hello_interval_s",
]


class WireError(ValueError):
    """Bytes that are not the message they were decoded as; the message says what is wrong."""


def _json_object(what: str, data: bytes) -> dict[str, Any]:
    try:
        obj = json.loads(data)
    except (ValueError, TypeError) as exc:  # UnicodeDecodeError and JSONDecodeError included
        raise WireError(f"{what}: not JSON: {exc}") from None
    if not isinstance(obj, dict):
        raise WireError(f"{what}: a JSON {type(obj).__name__}, allowed: an object")
    return obj


def _time(what: str, obj: Mapping[str, Any]) -> float:
    value = obj.get("t_s")
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise WireError(f"{what}: t_s: {value!r}, allowed: a finite number")
    return float(value)


def _encode_json(obj: object) -> bytes:
    return json.dumps(obj).encode()


# --------------------------------------------------------------------------- air


MAX_TIME_RESOLUTION_S = 5.0
"""The coarsest time resolution a frame may declare (FrameMeta.time_resolution_s), s."""


@dataclass(frozen=True)
class FrameMeta:
    """Attachment of a squitter put: when it was sent and its sender sequence number.

    `step` is the lockstep step during which it was sent (or -1 in real time).
    `x_m, y_m, alt_m`: where the sender truly was when it sent the frame (NaN: not
    known, as for ingested and replayed frames). Like `t_sent_s` this is simulation
    metadata that a real receiver does not have: only the channel model reads it (the
    1090 MHz link budget, broadcaster.channel.rf1090), never an agent's decisions.
    `time_resolution_s`: how coarse `t_sent_s` and the frame's timing are: 0 for
    simulated senders (exact times); a recording's own resolution (1.0 for whole
    seconds) for ingested frames. The receiving agent's plausibility checks widen
    their time tolerances by it for the sender's address. A frame carries either a
    sender position or a resolution, not both (an ingested frame has no true position).

    At most MAX_TIME_RESOLUTION_S: a coarser "timestamp" would switch the checks off
    for the address that declares it.

    Byte forms, told apart by length: 24 B (no position, resolution 0), 48 B (a
    position, resolution 0), 32 B (no position, a resolution > 0); the first two are
    unchanged from before the resolution existed.
    """

    t_sent_s: float
    seq: int
    step: int
    x_m: float = math.nan
    y_m: float = math.nan
    alt_m: float = math.nan
    time_resolution_s: float = 0.0

    _FORMAT: ClassVar[struct.Struct] = struct.Struct("<dQq")
    _FORMAT_POS: ClassVar[struct.Struct] = struct.Struct("<dQqddd")
    _FORMAT_RES: ClassVar[struct.Struct] = struct.Struct("<dQqd")

    def __post_init__(self) -> None:
        r = self.time_resolution_s
        if r == 0.0:  # every simulated frame: nothing to check (made and read per frame)
            return
        if not 0.0 < r <= MAX_TIME_RESOLUTION_S:  # NaN fails this too
            raise WireError(
                f"frame metadata: time_resolution_s: {r!r}, "
                f"allowed: 0 .. {MAX_TIME_RESOLUTION_S:g} s"
            )
        if not math.isnan(self.x_m):
            raise WireError(
                "frame metadata: a sender position and a time_resolution_s, allowed: one of them"
            )

    @property
    def pos_m(self) -> tuple[float, float, float] | None:
        """The sender's true position, or None if it is not known."""
        if math.isnan(self.x_m):
            return None
        return (self.x_m, self.y_m, self.alt_m)

    def encode(self) -> bytes:
        if self.time_resolution_s:
            return self._FORMAT_RES.pack(self.t_sent_s, self.seq, self.step, self.time_resolution_s)
        if math.isnan(self.x_m):
            return self._FORMAT.pack(self.t_sent_s, self.seq, self.step)
        return self._FORMAT_POS.pack(
            self.t_sent_s, self.seq, self.step, self.x_m, self.y_m, self.alt_m
        )

    @classmethod
    def decode(cls, data: bytes) -> FrameMeta:
        try:
            if isinstance(data, bytes | bytearray) and len(data) == cls._FORMAT_POS.size:
                return cls(*cls._FORMAT_POS.unpack(data))
            if isinstance(data, bytes | bytearray) and len(data) == cls._FORMAT_RES.size:
                t_sent_s, seq, step, resolution_s = cls._FORMAT_RES.unpack(data)
                return cls(t_sent_s, seq, step, time_resolution_s=resolution_s)
            t_sent_s, seq, step = cls._FORMAT.unpack(data)
        except (struct.error, TypeError):
            size = len(data) if isinstance(data, bytes | bytearray) else type(data).__name__
            raise WireError(
                f"frame metadata: {size} bytes, allowed: {cls._FORMAT.size}, "
                f"{cls._FORMAT_RES.size} or {cls._FORMAT_POS.size}"
            ) from None
        return cls(t_sent_s, seq, step)


@dataclass(frozen=True)
class Sync:
    """End-of-step marker of one process: it finished step `step`; `done` once it is done."""

    step: int
    done: bool = False

    _FORMAT: ClassVar[struct.Struct] = struct.Struct("<qB")

    def encode(self) -> bytes:
        return self._FORMAT.pack(self.step, self.done)

    @classmethod
    def decode(cls, data: bytes) -> Sync:
        try:
            step, done = cls._FORMAT.unpack(data)
        except (struct.error, TypeError):
            size = len(data) if isinstance(data, bytes | bytearray) else type(data).__name__
            raise WireError(f"sync marker: {size} bytes, allowed: {cls._FORMAT.size}") from None
        return cls(step, bool(done))


def hello_interval_s(n_processes: int) -> float:
    """How often each of ``n_processes`` (the runner included) says hello at start-up.

    Every 50 ms up to 10 processes; beyond, 5 ms per process, so that each process
    receives about 200 hellos a second however large the fleet. At a fixed 50 ms,
    100 processes put 200,000 hellos a second through their callbacks (each hears every
    other 20 times a second), which on 2 cores starved the start-up until the 60 s
    hello timeout ran out (BENCHMARKS.md, issue 12).
    """
    return max(0.05, 0.005 * n_processes)


@dataclass(frozen=True)
class Hello:
    """Start-up hello of one process: the ids it has heard so far (sorted on the wire)."""

    heard: frozenset[str] = frozenset()

    def encode(self) -> bytes:
        return _encode_json(sorted(self.heard))

    @classmethod
    def decode(cls, data: bytes) -> Hello:
        try:
            obj = json.loads(data)
        except (ValueError, TypeError) as exc:
            raise WireError(f"hello: not JSON: {exc}") from None
        if not isinstance(obj, list) or not all(isinstance(x, str) for x in obj):
            raise WireError(f"hello: {obj!r}, allowed: a JSON list of process ids")
        return cls(frozenset(obj))


class CtlCommand(enum.Enum):
    """What the runner tells every process on `air/ctl`."""

    START = "start"  # start stepping (at wall_t0 in real time)
    PEER_GONE = "peer_gone"  # stop waiting for `peer`
    STOP = "stop"  # end the run now, cleanly
    RECORDED = "recorded"  # the runner has the final records of `peer` and the others: close


_NEEDS_PEER = frozenset({CtlCommand.PEER_GONE, CtlCommand.RECORDED})


@dataclass(frozen=True)
class Ctl:
    """A runner control message: `wall_t0` (UNIX s) with START, `peer` with PEER_GONE
    and RECORDED."""

    cmd: CtlCommand
    wall_t0: float | None = None
    peer: str | None = None

    def __post_init__(self) -> None:
        if self.cmd in _NEEDS_PEER and self.peer is None:
            raise WireError(f"ctl: {self.cmd.value} needs the id of the peer")

    def encode(self) -> bytes:
        obj: dict[str, Any] = {"cmd": self.cmd.value}
        if self.cmd is CtlCommand.START and self.wall_t0 is not None:
            obj["wall_t0"] = self.wall_t0
        if self.cmd in _NEEDS_PEER:
            obj["id"] = self.peer
        return _encode_json(obj)

    @classmethod
    def decode(cls, data: bytes) -> Ctl:
        obj = _json_object("ctl", data)
        try:
            cmd = CtlCommand(obj.get("cmd"))
        except ValueError:
            allowed = ", ".join(c.value for c in CtlCommand)
            raise WireError(f"ctl: cmd: {obj.get('cmd')!r}, allowed: {allowed}") from None
        wall_t0 = obj.get("wall_t0")
        if wall_t0 is not None and (
            isinstance(wall_t0, bool) or not isinstance(wall_t0, int | float)
        ):
            raise WireError(f"ctl: wall_t0: {wall_t0!r}, allowed: a number (UNIX s)")
        peer = obj.get("id")
        if cmd in _NEEDS_PEER and peer is None:
            raise WireError(f"ctl: {cmd.value} without an id")
        return cls(
            cmd,
            float(wall_t0) if wall_t0 is not None else None,
            str(peer) if peer is not None else None,
        )


# --------------------------------------------------------------------------- rec


@dataclass(frozen=True)
class TruthMessage:
    """One process's true state (and track estimates) at simulated time `t_s`, for the recorder.

    `body` holds the participant's truth fields (``aircraft``, optionally
    ``tracks``) as it built them; it must not contain ``t_s``.
    """

    t_s: float
    body: Mapping[str, Any] = field(default_factory=dict)

    def encode(self) -> bytes:
        return _encode_json({"t_s": self.t_s, **self.body})

    @classmethod
    def decode(cls, data: bytes) -> TruthMessage:
        obj = _json_object("truth", data)
        t_s = _time("truth", obj)
        if not isinstance(obj.get("aircraft"), list):
            raise WireError(f"truth: aircraft: {obj.get('aircraft')!r}, allowed: a JSON list")
        del obj["t_s"]
        return cls(t_s, obj)

    def as_dict(self) -> dict[str, Any]:
        """The message as one JSON-ready mapping, ``t_s`` first (as on the wire)."""
        return {"t_s": self.t_s, **self.body}


@dataclass(frozen=True)
class EventMessage:
    """The events one process raised in the tick at simulated time `t_s`."""

    t_s: float
    events: Sequence[Mapping[str, Any]] = ()

    def encode(self) -> bytes:
        return _encode_json({"t_s": self.t_s, "events": list(self.events)})

    @classmethod
    def decode(cls, data: bytes) -> EventMessage:
        msg = decode_event(data)
        if not isinstance(msg, EventMessage):
            raise WireError("event: a final record, allowed: an event message")
        return msg

    def as_dict(self) -> dict[str, Any]:
        """The message as one JSON-ready mapping (as on the wire)."""
        return {"t_s": self.t_s, "events": list(self.events)}


@dataclass(frozen=True)
class FinalRecord:
    """The last message of a process: its final record (counters, node statistics)."""

    t_s: float
    record: Mapping[str, Any] = field(default_factory=dict)

    def encode(self) -> bytes:
        return _encode_json({"t_s": self.t_s, "final": True, "record": dict(self.record)})

    @classmethod
    def decode(cls, data: bytes) -> FinalRecord:
        msg = decode_event(data)
        if not isinstance(msg, FinalRecord):
            raise WireError("final record: an event message, allowed: a final record")
        return msg


def decode_event(data: bytes) -> EventMessage | FinalRecord:
    """Decode what came on an event key: an event message or a final record."""
    obj = _json_object("event", data)
    t_s = _time("event", obj)
    if obj.get("final"):
        record = obj.get("record")
        if not isinstance(record, dict):
            raise WireError(f"final record: record: {record!r}, allowed: a JSON object")
        return FinalRecord(t_s, record)
    events = obj.get("events")
    if not isinstance(events, list) or not all(isinstance(e, dict) for e in events):
        raise WireError(f"event: events: {events!r}, allowed: a JSON list of objects")
    return EventMessage(t_s, tuple(events))
