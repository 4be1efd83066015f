"""broadcaster.bus.wire: every cross-process message round-trips; garbage is a WireError."""

from __future__ import annotations

import json
import struct

import pytest

from broadcaster.bus.keys import KeyKind, ParsedKey, RunKeys
from broadcaster.bus.wire import (
    Ctl,
    CtlCommand,
    EventMessage,
    FinalRecord,
    FrameMeta,
    Hello,
    Sync,
    TruthMessage,
    WireError,
    decode_event,
    hello_interval_s,
)


def test_every_message_round_trips() -> None:
    messages = [
        FrameMeta(12.5, 7, 125),
        FrameMeta(12.5, 7, 125, 1.0, -2.0, 120.0),
        FrameMeta(1458000000.0, 3, -1, time_resolution_s=1.0),
        Sync(41, True),
        Sync(-1, False),
        Hello(frozenset({"uav1", "runner"})),
        Ctl(CtlCommand.START, wall_t0=1.7e9),
        Ctl(CtlCommand.PEER_GONE, peer="uav3"),
        Ctl(CtlCommand.STOP),
        Ctl(CtlCommand.RECORDED, peer="uav3"),
        TruthMessage(3.0, {"aircraft": [{"id": "uav1", "x_m": 1.5}], "tracks": []}),
        EventMessage(3.0, ({"id": "uav1", "kind": "resolution"},)),
        FinalRecord(60.0, {"id": "uav1", "adsb": {"sent": 3}}),
    ]
    for msg in messages:
        assert type(msg).decode(msg.encode()) == msg


def test_the_byte_forms_are_the_documented_ones() -> None:
    assert Sync(5, True).encode() == struct.pack("<qB", 5, 1)
    assert FrameMeta(1.0, 2, 3).encode() == struct.pack("<dQq", 1.0, 2, 3)
    assert FrameMeta(1.0, 2, 3, 4.0, 5.0, 6.0).encode() == struct.pack(
        "<dQqddd", 1.0, 2, 3, 4.0, 5.0, 6.0
    )
    # a resolution of 0 (every simulated sender) keeps the 24 B and 48 B forms
    assert FrameMeta(1.0, 2, 3, time_resolution_s=0.0).encode() == struct.pack("<dQq", 1.0, 2, 3)
    assert FrameMeta(1.0, 2, -1, time_resolution_s=1.0).encode() == struct.pack(
        "<dQqd", 1.0, 2, -1, 1.0
    )
    assert Hello(frozenset({"b", "a"})).encode() == b'["a", "b"]'
    assert json.loads(Ctl(CtlCommand.START, wall_t0=2.0).encode()) == {
        "cmd": "start",
        "wall_t0": 2.0,
    }
    assert json.loads(Ctl(CtlCommand.PEER_GONE, peer="x").encode()) == {
        "cmd": "peer_gone",
        "id": "x",
    }
    assert json.loads(Ctl(CtlCommand.RECORDED, peer="x").encode()) == {
        "cmd": "recorded",
        "id": "x",
    }
    assert TruthMessage(1.0, {"aircraft": []}).encode() == b'{"t_s": 1.0, "aircraft": []}'


def test_event_key_carries_events_or_the_final_record() -> None:
    assert isinstance(decode_event(EventMessage(1.0, ()).encode()), EventMessage)
    assert isinstance(decode_event(FinalRecord(1.0, {}).encode()), FinalRecord)
    with pytest.raises(WireError):
        EventMessage.decode(FinalRecord(1.0, {}).encode())
    with pytest.raises(WireError):
        FinalRecord.decode(EventMessage(1.0, ()).encode())


@pytest.mark.parametrize(
    ("cls", "data"),
    [
        (FrameMeta, b"short"),
        (Sync, b""),
        (Sync, b"\x00" * 8),
        (Hello, b"not json"),
        (Hello, b'{"a": 1}'),
        (Ctl, b'{"cmd": "explode"}'),
        (Ctl, b'{"cmd": "peer_gone"}'),
        (Ctl, b'{"cmd": "recorded"}'),
        (Ctl, b"[1]"),
        (TruthMessage, b'{"aircraft": []}'),
        (TruthMessage, b'{"t_s": "soon", "aircraft": []}'),
        (TruthMessage, b'{"t_s": 1.0}'),
        (EventMessage, b'{"t_s": 1.0, "events": [1]}'),
        (FinalRecord, b'{"t_s": 1.0, "final": true, "record": []}'),
        (EventMessage, b"\xff\xfe"),
    ],
)
def test_garbage_is_a_wire_error(cls: type, data: bytes) -> None:
    with pytest.raises(WireError) as err:
        cls.decode(data)
    assert isinstance(err.value, ValueError)


def test_frame_metadata_of_a_bad_length_or_resolution_says_what_is_allowed() -> None:
    with pytest.raises(WireError, match=r"frame metadata: 40 bytes, allowed: 24, 32 or 48"):
        FrameMeta.decode(b"\x00" * 40)
    bad = struct.pack("<dQqd", 1.0, 2, -1, -1.0)
    with pytest.raises(WireError, match=r"time_resolution_s: -1.0, allowed: 0 .. 5 s"):
        FrameMeta.decode(bad)
    # a coarser "timestamp" would switch the checks off for the address declaring it
    with pytest.raises(WireError, match=r"time_resolution_s: 1000000.0, allowed: 0 .. 5 s"):
        FrameMeta.decode(struct.pack("<dQqd", 1.0, 2, -1, 1e6))
    with pytest.raises(WireError, match="one of them"):
        FrameMeta(1.0, 2, 3, 4.0, 5.0, 6.0, time_resolution_s=1.0)


def test_keys_parse_back_with_the_tile() -> None:
    keys = RunKeys("r1")
    assert keys.parse(keys.adsb(0x4840D6, "3_-2")) == ParsedKey(KeyKind.ADSB, "4840D6", "3_-2")
    assert keys.parse(keys.alive("uav1")) == ParsedKey(KeyKind.ALIVE, "uav1")
    assert keys.parse(keys.ctl) == ParsedKey(KeyKind.CTL, "")
    assert keys.parse(keys.event("uav1")) == ParsedKey(KeyKind.EVENT, "uav1")
    assert keys.parse("uavsim/r1/rec/sync/uav1") is None
    assert keys.parse("uavsim/r2/air/ctl") is None


def test_start_up_hellos_stay_at_50_ms_in_small_fleets_and_bounded_in_large_ones() -> None:
    # Small fleets start as quickly as before; in a large one each process hears about
    # 200 hellos a second, not 20 per peer (100 processes: 2,000 a second each).
    assert [hello_interval_s(n) for n in (2, 3, 10)] == [0.05, 0.05, 0.05]
    for n in (11, 30, 101, 500):
        assert (n - 1) / hello_interval_s(n) <= 200.0
    assert hello_interval_s(101) <= 1.0  # still several hellos within the 60 s timeout
