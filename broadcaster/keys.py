"""The Zenoh key space of uavsim: the one place that spells keys.

Every key carries the run id, so concurrent runs on one network stay apart::

    uavsim/<run>/air/adsb/<tile>/<ICAO>
                                   one squitter: payload = the 14 raw bytes of the
                                   112-bit DF17 frame; attachment = FrameMeta; <tile>
                                   is where the sender is (broadcaster.tiles)
    uavsim/<run>/air/sync/<id>     lockstep end-of-step marker of process <id>
                                   (payload: step index, 8 bytes little-endian)
    uavsim/<run>/air/hello/<id>    start-up hello: JSON list of the ids <id> hears
    uavsim/<run>/air/ctl           runner control (JSON: start, peer_gone, stop)
    uavsim/<run>/rec/truth/<id>    true state and track estimates, for the recorder
    uavsim/<run>/rec/event/<id>    agent events (conflict, resolution, tracks, stats)
    uavsim/<run>/alive/<id>        liveliness token of process <id>

Everything an agent must hear in order lives under `air/`, so in lockstep one
subscriber (one FIFO, one order) covers it: frames, markers, hellos and
control. In real time order does not matter, and an agent with a finite
surveillance range subscribes to the tiles in range instead of all frames. The
recorder subscribes to the whole run. Agents never subscribe to `rec/`: truth
is for the recorder only.
"""

from __future__ import annotations

import re
import struct
from dataclasses import dataclass

__all__ = [
    "FrameMeta",
    "RunKeys",
    "validate_name",
]

PREFIX = "uavsim"
_NAME_RE = re.compile(r"^[A-Za-z0-9_-]{1,64}$")


def validate_name(field: str, value: str) -> str:
    """A run id or process id: 1-64 of A-Z a-z 0-9 _ - (no key-expression metacharacters)."""
    if not isinstance(value, str) or not _NAME_RE.match(value):
        raise ValueError(f"{field}: {value!r} must be 1-64 characters of A-Z a-z 0-9 _ -")
    return value


@dataclass(frozen=True)
class FrameMeta:
    """Attachment of a squitter put: when it was sent and its sender sequence number.

    `step` is the lockstep step during which it was sent (or -1 in real time).
    """

    t_sent_s: float
    seq: int
    step: int

    _FORMAT = struct.Struct("<dQq")

    def pack(self) -> bytes:
        return self._FORMAT.pack(self.t_sent_s, self.seq, self.step)

    @classmethod
    def unpack(cls, data: bytes) -> FrameMeta:
        t_sent_s, seq, step = cls._FORMAT.unpack(data)
        return cls(t_sent_s, seq, step)


@dataclass(frozen=True)
class RunKeys:
    """The keys of one run."""

    run: str

    def __post_init__(self) -> None:
        validate_name("run", self.run)

    @property
    def root(self) -> str:
        return f"{PREFIX}/{self.run}"

    # --- air: what agents hear -------------------------------------------
    @property
    def air_all(self) -> str:
        return f"{self.root}/air/**"

    def adsb(self, icao: int, tile: str) -> str:
        return f"{self.root}/air/adsb/{tile}/{icao:06X}"

    def adsb_tile(self, tile: str) -> str:
        return f"{self.root}/air/adsb/{tile}/*"

    @property
    def adsb_all(self) -> str:
        return f"{self.root}/air/adsb/*/*"

    @property
    def sync_all(self) -> str:
        return f"{self.root}/air/sync/*"

    @property
    def hello_all(self) -> str:
        return f"{self.root}/air/hello/*"

    def sync(self, proc_id: str) -> str:
        return f"{self.root}/air/sync/{proc_id}"

    def hello(self, proc_id: str) -> str:
        return f"{self.root}/air/hello/{proc_id}"

    @property
    def ctl(self) -> str:
        return f"{self.root}/air/ctl"

    # --- rec: for the recorder only ----------------------------------------
    def truth(self, proc_id: str) -> str:
        return f"{self.root}/rec/truth/{proc_id}"

    def event(self, proc_id: str) -> str:
        return f"{self.root}/rec/event/{proc_id}"

    @property
    def everything(self) -> str:
        return f"{self.root}/**"

    # --- liveliness ------------------------------------------------------------
    def alive(self, proc_id: str) -> str:
        return f"{self.root}/alive/{proc_id}"

    @property
    def alive_all(self) -> str:
        return f"{self.root}/alive/*"

    def classify(self, key: str) -> tuple[str, str]:
        """Split a received key into (kind, last segment), e.g. ("adsb", "4840D6").

        The tile of an adsb key is its second-to-last segment.

        kind is one of adsb, sync, hello, ctl, truth, event, alive; ("", "") for
        a key of another run or an unknown shape.
        """
        root = self.root + "/"
        if not key.startswith(root):
            return "", ""
        parts = key[len(root) :].split("/")
        if parts == ["air", "ctl"]:
            return "ctl", ""
        if len(parts) == 4 and parts[:2] == ["air", "adsb"]:
            return "adsb", parts[3]
        if len(parts) == 3 and parts[0] in ("air", "rec") and parts[1] != "adsb":
            return parts[1], parts[2]
        if len(parts) == 2 and parts[0] == "alive":
            return "alive", parts[1]
        return "", ""
