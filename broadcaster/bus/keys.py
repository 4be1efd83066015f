"""The Zenoh key space of uavsim: the one place that spells keys.

Every key carries the run id, so concurrent runs on one network stay apart::

    uavsim/<run>/air/adsb/<tile>/<ICAO>
                                   one squitter: payload = the 14 raw bytes of the
                                   112-bit DF17 frame; attachment = wire.FrameMeta;
                                   <tile> is where the sender is (broadcaster.tiles)
    uavsim/<run>/air/sync/<id>     end-of-step marker of process <id>: wire.Sync
                                   (step index and done flag, ``<qB``, 9 bytes)
    uavsim/<run>/air/hello/<id>    start-up hello: wire.Hello (the ids <id> hears)
    uavsim/<run>/air/ctl           runner control: wire.Ctl (start, peer_gone, stop)
    uavsim/<run>/rec/truth/<id>    true state and track estimates, for the recorder:
                                   wire.TruthMessage
    uavsim/<run>/rec/event/<id>    agent events (wire.EventMessage) and, last, the
                                   process's wire.FinalRecord
    uavsim/<run>/alive/<id>        liveliness token of process <id>

Keys are built by :class:`RunKeys` and parsed back by :meth:`RunKeys.parse`
(the one place that splits a key), never by hand elsewhere.

Everything an agent must hear in order lives under `air/`, so in lockstep one
subscriber (one FIFO, one order) covers it: frames, markers, hellos and
control. In real time order does not matter, and an agent with a finite
surveillance range subscribes to the tiles in range instead of all frames. The
recorder subscribes to the whole run. Agents never subscribe to `rec/`: truth
is for the recorder only.
"""

from __future__ import annotations

import enum
import re
from dataclasses import dataclass

__all__ = [
    "KeyKind",
    "ParsedKey",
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


class KeyKind(enum.StrEnum):
    """What a key of a run carries (the value is its segment in the key)."""

    ADSB = "adsb"
    SYNC = "sync"
    HELLO = "hello"
    CTL = "ctl"
    TRUTH = "truth"
    EVENT = "event"
    ALIVE = "alive"


@dataclass(frozen=True)
class ParsedKey:
    """A key of a run taken apart: its kind, its last segment, and (adsb) the tile.

    `name` is the process id (sync, hello, truth, event, alive), the ICAO
    address in hex (adsb), or "" (ctl); `tile` is "" except for adsb.
    """

    kind: KeyKind
    name: str
    tile: str = ""


_PER_PROCESS = {
    ("air", "sync"): KeyKind.SYNC,
    ("air", "hello"): KeyKind.HELLO,
    ("rec", "truth"): KeyKind.TRUTH,
    ("rec", "event"): KeyKind.EVENT,
}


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

    def parse(self, key: str) -> ParsedKey | None:
        """Take a received key (or liveliness key) of this run apart; None for any other key."""
        root = self.root + "/"
        if not key.startswith(root):
            return None
        parts = key[len(root) :].split("/")
        if parts == ["air", "ctl"]:
            return ParsedKey(KeyKind.CTL, "")
        if len(parts) == 4 and parts[:2] == ["air", "adsb"] and parts[2] and parts[3]:
            return ParsedKey(KeyKind.ADSB, parts[3], parts[2])
        if len(parts) == 3 and (parts[0], parts[1]) in _PER_PROCESS and parts[2]:
            return ParsedKey(_PER_PROCESS[parts[0], parts[1]], parts[2])
        if len(parts) == 2 and parts[0] == "alive" and parts[1]:
            return ParsedKey(KeyKind.ALIVE, parts[1])
        return None

    def classify(self, key: str) -> tuple[str, str]:
        """Split a received key into (kind, last segment), e.g. ("adsb", "4840D6").

        kind is one of adsb, sync, hello, ctl, truth, event, alive; ("", "") for
        a key of another run or an unknown shape. See :meth:`parse`.
        """
        parsed = self.parse(key)
        return ("", "") if parsed is None else (parsed.kind.value, parsed.name)
