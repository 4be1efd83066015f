"""Property-based: every wire message round-trips, and any bytes decode or raise WireError.

Seeded and bounded by the hypothesis profile in tests/conftest.py.
"""

from __future__ import annotations

import contextlib
import json
from typing import Any

from hypothesis import given
from hypothesis import strategies as st

from broadcaster.bus.wire import (
    MAX_TIME_RESOLUTION_S,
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
)

finite = st.floats(allow_nan=False, allow_infinity=False)
int64 = st.integers(-(2**63), 2**63 - 1)
ids = st.text(min_size=1, max_size=12)
# JSON values that survive json.dumps/loads unchanged (finite floats; str keys)
json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-(2**53), 2**53) | finite | st.text(max_size=8),
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=4)
    ),
    max_leaves=12,
)
json_objects = st.dictionaries(st.text(max_size=6), json_values, max_size=5)

messages = st.one_of(
    st.builds(FrameMeta, finite, st.integers(0, 2**64 - 1), int64),
    st.builds(FrameMeta, finite, st.integers(0, 2**64 - 1), int64, finite, finite, finite),
    st.builds(
        FrameMeta,
        finite,
        st.integers(0, 2**64 - 1),
        int64,
        time_resolution_s=st.floats(0.0, MAX_TIME_RESOLUTION_S),
    ),
    st.builds(Sync, int64, st.booleans()),
    st.builds(Hello, st.frozensets(ids, max_size=6)),
    st.builds(Ctl, st.just(CtlCommand.START), st.none() | finite),
    st.builds(Ctl, st.just(CtlCommand.STOP)),
    st.builds(lambda p: Ctl(CtlCommand.PEER_GONE, peer=p), ids),
    st.builds(lambda p: Ctl(CtlCommand.RECORDED, peer=p), ids),
    st.builds(
        TruthMessage,
        finite,
        json_objects.filter(lambda d: "t_s" not in d).map(
            lambda d: {**d, "aircraft": [{"id": "u", "x_m": 1.0}]}
        ),
    ),
    st.builds(EventMessage, finite, st.lists(json_objects, max_size=4).map(tuple)),
    st.builds(FinalRecord, finite, json_objects),
)


@given(messages)
def test_decode_of_encode_is_the_message(msg: Any) -> None:
    assert type(msg).decode(msg.encode()) == msg


DECODERS = (
    FrameMeta.decode,
    Sync.decode,
    Hello.decode,
    Ctl.decode,
    TruthMessage.decode,
    EventMessage.decode,
    FinalRecord.decode,
    decode_event,
)


def _decodes_or_wire_error(data: bytes) -> None:
    for decode in DECODERS:
        with contextlib.suppress(WireError):
            decode(data)


@given(st.binary(max_size=64))
def test_random_bytes_decode_or_raise_wire_error_only(data: bytes) -> None:
    _decodes_or_wire_error(data)


@given(json_values | json_objects)
def test_random_json_decodes_or_raises_wire_error_only(value: object) -> None:
    # Well-formed JSON of the wrong shape goes deeper than random bytes do.
    _decodes_or_wire_error(json.dumps(value).encode())


@given(
    st.fixed_dictionaries(
        {},
        optional={
            "cmd": st.sampled_from([c.value for c in CtlCommand]) | json_values,
            "wall_t0": json_values,
            "id": json_values,
            "t_s": json_values,
            "final": json_values,
            "record": json_values,
            "events": json_values,
            "aircraft": json_values,
        },
    )
)
def test_messages_with_wrong_field_types_raise_wire_error_only(obj: dict[str, Any]) -> None:
    _decodes_or_wire_error(json.dumps(obj).encode())
