"""The recorder of a run: what the processes publish, turned into a Record.

Pure (no Zenoh): it is handed every sample of the run as key, payload and attachment
(the wire messages of ``broadcaster.bus.wire``), whether they came over Zenoh (the
runner) or straight from the cores (``scenarios.inprocess``), so both give the same
record and the same ``summary.json``. It journals what it hears as it comes (one JSON
line a sample, flushed every second), so an interrupted run keeps its records. A write
to the journal that fails (a full disk, an I/O error) stops the journaling and is kept
in ``journal_error`` for the runner, which then stops the run; the record in memory
goes on, and the journal on disk holds every line up to the failure (its last line
may be cut short).
"""

from __future__ import annotations

import json
import logging
import math
import time
from typing import IO, Any

from broadcaster.bus.keys import KeyKind, RunKeys
from broadcaster.bus.wire import EventMessage, FrameMeta, Hello, Sync, TruthMessage, decode_event
from scenarios.metrics import departures_s
from scenarios.record import AdsbStats, Event, Record, TrackSample, TruthSample, rf1090_counts

__all__ = ["Recorder"]

log = logging.getLogger(__name__)


def _time_us(t_s: float) -> int:
    return round(t_s * 1_000_000)  # steps are matched to the microsecond, as in metrics


class Recorder:
    """Turns what the run publishes into a Record, journaling it as it comes.

    ``journal``: where the JSON lines go; None journals nothing (a run in process, whose
    record lives only as long as the call that makes it).
    """

    def __init__(self, scenario: dict[str, Any], keys: RunKeys, journal: IO[str] | None) -> None:
        self.keys = keys
        self.record = Record()
        self.journal = journal
        self._last_flush = time.monotonic()
        for kind, entries in (("uav", scenario["uavs"]), ("intruder", scenario["intruders"])):
            for a in entries:
                self.record.add_aircraft(a["id"], icao=a["icao"], kind=kind)
        self.radius_m = float(scenario["separation"]["horizontal_m"])
        self.vertical_m = float(scenario["separation"].get("vertical_m") or math.inf)
        self.hello: dict[str, set[str]] = {}
        self.synced: dict[str, int] = {}
        self.final: dict[str, dict[str, Any]] = {}
        self.gone: set[str] = set()
        self.conflicts = 0
        self.los_pairs: set[tuple[str, str]] = set()
        self.sim_time_s = 0.0
        self._latest: dict[str, tuple[float, float, float, float, str]] = {}
        self.landed_at_s: dict[str, float] = {}  # id -> arrival time of a UAV that landed
        # id -> time of the first step on the air of a UAV that departs late
        self.departs_at_s = departures_s(scenario)
        self.bad_samples = 0
        self.journal_error: OSError | None = None  # the first failed journal write

    def _journal(self, kind: str, data: Any) -> None:
        if self.journal is None or self.journal_error is not None:
            return
        try:
            self.journal.write(json.dumps({"kind": kind, **data}, separators=(",", ":")) + "\n")
            now = time.monotonic()
            if now - self._last_flush >= 1.0:
                self.journal.flush()
                self._last_flush = now
        except OSError as exc:
            self._journal_failed(exc)

    def _journal_failed(self, exc: OSError) -> None:
        if self.journal_error is None:
            self.journal_error = exc
            log.info("runner: the journal cannot be written: %s", exc)  # the runner says it

    def handle(self, key: str, payload: bytes, attachment: bytes | None) -> None:
        try:
            self._handle(key, payload, attachment)
        except Exception:
            self.bad_samples += 1
            log.debug("runner: dropped bad sample on %s", key, exc_info=True)

    def _handle(self, key: str, payload: bytes, attachment: bytes | None) -> None:
        parsed = self.keys.parse(key)
        if parsed is None:
            return
        kind, name = parsed.kind, parsed.name
        if kind is KeyKind.ADSB:
            meta = FrameMeta.decode(attachment or b"")
            self.record.add_adsb_frame(meta.t_sent_s, payload)
            if self.journal is not None:
                self._journal("adsb", {"t_s": meta.t_sent_s, "hex": payload.hex().upper()})
        elif kind is KeyKind.TRUTH:
            truth = TruthMessage.decode(payload)
            t_s = truth.t_s
            self.sim_time_s = max(self.sim_time_s, t_s)
            for a in truth.body["aircraft"]:
                if t_s > self.landed_at_s.get(a["id"], math.inf):
                    continue  # landed: no longer an aircraft (an agent sends none anyway)
                if _time_us(t_s) < _time_us(self.departs_at_s.get(a["id"], 0.0)):
                    continue  # not yet departed: not an aircraft yet (none is sent either)
                self.record.add_truth(
                    TruthSample(
                        t_s,
                        a["id"],
                        a["kind"],
                        a["x_m"],
                        a["y_m"],
                        a["alt_m"],
                        a["vx_mps"],
                        a["vy_mps"],
                        a["vz_mps"],
                        a["heading_deg"] % 360.0,
                        a["speed_mps"],
                    )
                )
                self._check_los(t_s, a)
            for tr in truth.body.get("tracks", []):
                self.record.add_track(
                    TrackSample(
                        t_s,
                        tr["observer"],
                        tr["target_icao"],
                        tr["x_m"],
                        tr["y_m"],
                        tr["alt_m"],
                        tr["vx_mps"],
                        tr["vy_mps"],
                    )
                )
            if self.journal is not None:
                self._journal("truth", truth.as_dict())
        elif kind is KeyKind.EVENT:
            msg = decode_event(payload)
            if not isinstance(msg, EventMessage):
                record = dict(msg.record)
                self.final[name] = record
                adsb = record.get("adsb", {})
                if "delivered" in adsb:
                    self.record.add_adsb_stats(
                        AdsbStats(
                            record["id"],
                            adsb["sent"],
                            adsb["delivered"],
                            adsb["lost"],
                            adsb["decoded"],
                            dict(adsb.get("rejected", {})),
                            int(adsb.get("out_of_range", 0)),
                            rf1090_counts(adsb.get("rf1090")),
                        )
                    )
                self._journal("final", {"id": name, "record": record})
                return
            t_s = msg.t_s
            for e in msg.events:
                data = {k: v for k, v in e.items() if k not in ("id", "kind")}
                self.record.add_event(Event(t_s, e["id"], e["kind"], data))
                if e["kind"] == "conflict_detected":
                    self.conflicts += 1
                elif e["kind"] == "arrived" and e.get("action") == "land":
                    self.landed_at_s.setdefault(e["id"], t_s)
                    self._latest.pop(e["id"], None)
            self._journal("events", msg.as_dict())
        elif kind is KeyKind.SYNC:
            step = Sync.decode(payload).step
            self.synced[name] = max(self.synced.get(name, -1), step)
        elif kind is KeyKind.HELLO:
            self.hello[name] = set(Hello.decode(payload).heard)

    def _check_los(self, t_s: float, a: dict[str, Any]) -> None:
        """Count a LoS pair for the progress bar: only between aircraft on the air at t_s.

        An aircraft is compared only with the others' truth at the same t_s, so one
        that landed (no truth after its arrival) is never in a pair.
        """
        me = a["id"]
        self._latest[me] = (t_s, a["x_m"], a["y_m"], a["alt_m"], a["kind"])
        for other, (t_o, x, y, alt, kind) in self._latest.items():
            if other == me or t_o != t_s or (kind == "intruder" and a["kind"] == "intruder"):
                continue
            if (
                math.hypot(x - a["x_m"], y - a["y_m"]) < self.radius_m
                and abs(alt - a["alt_m"]) < self.vertical_m
            ):
                pair = (min(me, other), max(me, other))
                self.los_pairs.add(pair)

    def flush(self) -> None:
        if self.journal is not None and self.journal_error is None:
            try:
                self.journal.flush()
            except OSError as exc:
                self._journal_failed(exc)
