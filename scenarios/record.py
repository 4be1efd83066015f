"""The in-memory record of one run and its on-disk form.

The scenario runner collects everything the agent and intruder processes
publish into a :class:`Record`; :mod:`scenarios.metrics` scores it and
:mod:`scenarios.report` writes it out. This module is pure: no Zenoh, no clock.

Record contents (SI units, unit in every field name, angles in degrees
clockwise from true north as on the ADS-B side):

- :class:`TruthSample` -- the true state of one aircraft at one simulated time,
  one per aircraft per step. Written to ``trajectories.csv``.
- :class:`TrackSample` -- one agent's track estimate of another aircraft at
  ``t_s``; compared with the target's truth at the same ``t_s``.
  Written to ``tracks.csv``.
- :class:`Event` -- what an agent decided or noticed (kinds in
  :data:`EVENT_KINDS`). Written to ``events.jsonl``.
- :class:`AdsbStats` -- cumulative ADS-B counters of one agent.
- :class:`Fault` -- a process died, froze, or was late.
- :class:`AdsbLogLine` -- one frame as it went on the air. Written to
  ``adsb.log`` as AVR text.

File formats
------------
``trajectories.csv``
    Header ``t_s,id,kind,x_m,y_m,alt_m,vx_mps,vy_mps,vz_mps,heading_deg,speed_mps``,
    one row per aircraft on the air per step (a UAV that landed has no rows
    after its arrival), rows sorted by ``(t_s, id)``, ``t_s`` with 6 decimals, every other number
    with 3 decimals (mm, mm/s, milli-degree), ``-0.000`` written as ``0.000``,
    ``\\n`` line ends. Two identical runs give byte-identical files whatever the
    order in which samples arrived.
``tracks.csv``
    Header ``t_s,observer,target_icao,x_m,y_m,alt_m,vx_mps,vy_mps``, same rules,
    sorted by ``(t_s, observer, target_icao)``.
``events.jsonl``
    One JSON object per line ``{"data": {...}, "id": ..., "kind": ..., "t_s": ...}``
    with sorted keys and compact separators, lines sorted by
    ``(t_s, id, kind, data as JSON)``. Floats are rounded to 6 decimals.
``adsb.log``
    AVR with timestamp, one frame a line: ``@TTTTTTTTTTTTFFFF...;`` where
    ``TTTTTTTTTTTT`` is a 48-bit counter of a 12 MHz clock derived from
    simulated time, ``round(t_s * 12e6) mod 2**48``, and ``FFFF...`` the frame
    (28 hex digits for a 112-bit squitter, 14 for a 56-bit reply), upper-case.
    Lines are sorted by (counter, frame): frames of the same step from
    different processes arrive in no defined order, so the file orders them.
"""

from __future__ import annotations

import csv
import json
import math
import re
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Any

from broadcaster.feeds.formats import (
    ADSB_CLOCK_HZ,
    COUNTER_MODULUS,
    FeedFormatError,
    avr_message,
    counter_of,
    parse_avr,
)

__all__ = [
    "ADSB_CLOCK_HZ",
    "AIRCRAFT_KINDS",
    "EVENT_KINDS",
    "TRACKS_HEADER",
    "TRAJECTORIES_HEADER",
    "AdsbLogLine",
    "AdsbStats",
    "Event",
    "Fault",
    "FaultKind",
    "Record",
    "RecordFormatError",
    "TrackSample",
    "TruthSample",
    "avr_line",
    "avr_timestamp",
    "jsonable",
    "load_record",
    "parse_avr_line",
    "read_adsb_log",
    "read_events_jsonl",
    "read_tracks_csv",
    "read_trajectories_csv",
    "rf1090_counts",
    "write_adsb_log",
    "write_events_jsonl",
    "write_tracks_csv",
    "write_trajectories_csv",
]

AIRCRAFT_KINDS = ("uav", "intruder")
EVENT_KINDS = (
    "conflict_detected",
    "conflict_cleared",
    "resolution",
    "resume",
    "track_started",
    "track_dropped",
    "arrived",
    "los",
)

TRAJECTORIES_HEADER = (
    "t_s",
    "id",
    "kind",
    "x_m",
    "y_m",
    "alt_m",
    "vx_mps",
    "vy_mps",
    "vz_mps",
    "heading_deg",
    "speed_mps",
)
TRACKS_HEADER = ("t_s", "observer", "target_icao", "x_m", "y_m", "alt_m", "vx_mps", "vy_mps")

_ICAO_RE = re.compile(r"^[0-9A-F]{6}$")


class RecordFormatError(ValueError):
    """A record file or value is malformed; ``value`` keeps the offending input."""

    def __init__(self, message: str, value: object = None) -> None:
        super().__init__(message)
        self.value = value


def _check_icao(icao: str) -> None:
    if not isinstance(icao, str) or not _ICAO_RE.match(icao):
        raise RecordFormatError(f"ICAO address must be 6 upper-case hex digits, got {icao!r}", icao)


@dataclass(frozen=True, slots=True)
class TruthSample:
    """True state of aircraft ``id`` at simulated time ``t_s``.

    ``heading_deg`` is the track angle clockwise from true north in [0, 360);
    ``speed_mps`` the horizontal ground speed.
    """

    t_s: float
    id: str
    kind: str
    x_m: float
    y_m: float
    alt_m: float
    vx_mps: float
    vy_mps: float
    vz_mps: float
    heading_deg: float
    speed_mps: float

    def __post_init__(self) -> None:
        if self.kind not in AIRCRAFT_KINDS:
            raise RecordFormatError(
                f"TruthSample.kind must be one of {AIRCRAFT_KINDS}, got {self.kind!r}", self.kind
            )


@dataclass(frozen=True, slots=True)
class TrackSample:
    """Observer ``observer``'s track of ``target_icao`` at simulated time ``t_s``."""

    t_s: float
    observer: str
    target_icao: str
    x_m: float
    y_m: float
    alt_m: float
    vx_mps: float
    vy_mps: float

    def __post_init__(self) -> None:
        _check_icao(self.target_icao)


@dataclass(frozen=True, slots=True)
class Event:
    """Something agent ``id`` decided or noticed at ``t_s``.

    ``kind`` is one of :data:`EVENT_KINDS`; ``data`` by kind:
    ``conflict_detected`` {intruder (icao), t_cpa_s (absolute sim time), miss_m},
    ``conflict_cleared`` {intruder}, ``resolution`` {method, strategy, dv_mps,
    dheading_deg, intruders (list of icao)}, ``resume`` {}, ``track_started`` /
    ``track_dropped`` {icao}, ``arrived`` {action: ``land`` or ``loiter``}, ``los`` {intruder}.
    Unknown kinds are kept and written, not rejected: a newer agent may emit more.
    """

    t_s: float
    id: str
    kind: str
    data: dict[str, Any] = field(default_factory=dict, hash=False, compare=True)


@dataclass(frozen=True, slots=True)
class AdsbStats:
    """Cumulative ADS-B counters of agent ``id`` (``rejected`` by reason)."""

    id: str
    sent: int
    delivered: int
    lost: int
    decoded: int
    rejected: dict[str, int] = field(default_factory=dict, hash=False, compare=True)
    out_of_range: int = 0  # frames from tiles beyond its surveillance range, not heard
    # the 1090 MHz model's losses by cause (broadcaster.channel.rf1090.Fate); None: not used
    rf1090: dict[str, int] | None = field(default=None, hash=False, compare=True)


class FaultKind(StrEnum):
    """What went wrong with a process of a run (the ``kind`` of a fault in ``summary.json``)."""

    DIED = "died"  # exited before its final record
    FROZEN = "frozen"  # lost its liveliness and made no progress
    STALLED = "stalled"  # real time: frozen for a while, then went on
    LATE = "late"  # never said hello before the start
    OVERLOADED = "overloaded"  # real time: the recording fell behind every process (runner)


@dataclass(frozen=True, slots=True)
class Fault:
    """A process fault seen by the runner at simulated time ``t_s`` (s), of process ``id``
    (``runner`` for the run itself)."""

    t_s: float
    id: str
    kind: FaultKind
    detail: str = ""


@dataclass(frozen=True, slots=True)
class AdsbLogLine:
    """One frame on the air at simulated time ``t_s`` (raw 7 or 14 bytes)."""

    t_s: float
    frame: bytes

    def __post_init__(self) -> None:
        if len(self.frame) not in (7, 14):
            raise RecordFormatError(
                f"ADS-B frame must be 7 or 14 bytes, got {len(self.frame)}", self.frame
            )


@dataclass
class Record:
    """Everything collected from one run.

    ``icao_of`` maps aircraft id to its ICAO address (6 upper hex) and
    ``aircraft_kind`` maps aircraft id to ``"uav"`` or ``"intruder"``.
    ``adsb_stats`` may hold several entries per agent (agents publish
    cumulative counters); the scorer uses the last one per id.
    """

    truth: list[TruthSample] = field(default_factory=list)
    tracks: list[TrackSample] = field(default_factory=list)
    events: list[Event] = field(default_factory=list)
    adsb_stats: list[AdsbStats] = field(default_factory=list)
    faults: list[Fault] = field(default_factory=list)
    adsb_log: list[AdsbLogLine] = field(default_factory=list)
    icao_of: dict[str, str] = field(default_factory=dict)
    aircraft_kind: dict[str, str] = field(default_factory=dict)

    def add_aircraft(self, aircraft_id: str, *, icao: str, kind: str) -> None:
        """Register an aircraft's ICAO address and kind."""
        _check_icao(icao)
        if kind not in AIRCRAFT_KINDS:
            raise RecordFormatError(f"aircraft kind must be one of {AIRCRAFT_KINDS}, got {kind!r}")
        self.icao_of[aircraft_id] = icao
        self.aircraft_kind[aircraft_id] = kind

    def add_truth(self, sample: TruthSample) -> None:
        self.truth.append(sample)

    def add_track(self, sample: TrackSample) -> None:
        self.tracks.append(sample)

    def add_event(self, event: Event) -> None:
        self.events.append(event)

    def add_adsb_stats(self, stats: AdsbStats) -> None:
        self.adsb_stats.append(stats)

    def add_fault(self, fault: Fault) -> None:
        self.faults.append(fault)

    def add_adsb_frame(self, t_s: float, frame: bytes) -> None:
        self.adsb_log.append(AdsbLogLine(t_s, bytes(frame)))

    def id_of_icao(self) -> dict[str, str]:
        """Inverse of ``icao_of``: ICAO address -> aircraft id."""
        return {icao: aircraft_id for aircraft_id, icao in self.icao_of.items()}


# --------------------------------------------------------------------------- formatting


def jsonable(value: Any, decimals: int = 3) -> Any:
    """``value`` as plain JSON types: floats rounded to ``decimals``, NaN/inf as ``None``,
    ``-0.0`` as ``0.0``, tuples as lists, bytes as upper-case hex, numpy values unwrapped."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return None
        rounded = round(value, decimals)
        return 0.0 if rounded == 0.0 else rounded
    if isinstance(value, Mapping):
        return {str(k): jsonable(v, decimals) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v, decimals) for v in value]
    if isinstance(value, bytes):
        return value.hex().upper()
    # numpy scalars and arrays, without importing numpy here
    if hasattr(value, "tolist"):
        return jsonable(value.tolist(), decimals)
    if hasattr(value, "item"):
        return jsonable(value.item(), decimals)
    raise TypeError(f"cannot write {type(value).__name__} value {value!r} as JSON")


# --------------------------------------------------------------------------- trajectories


_NEGATIVE_ZERO_RE = re.compile(r"(^|,)-(0\.0+)(?=,|$)", re.M)
_CSV_CHUNK_ROWS = 50_000
_TRUTH_ROW = "%.6f,%s,%s,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f\n"
_TRACK_ROW = "%.6f,%s,%s,%.3f,%.3f,%.3f,%.3f,%.3f\n"


def _write_csv(
    path: str | Path, header: tuple[str, ...], template: str, rows: list[tuple[Any, ...]]
) -> None:
    """Write pre-sorted value tuples with one ``%`` template per row, in chunks.

    ``-0.000`` (a small negative rounded to zero) is written as ``0.000`` so that
    the sign of a rounding residue never makes two equal runs differ.
    """
    with open(path, "w", encoding="utf-8", newline="") as f:
        f.write(",".join(header) + "\n")
        for start in range(0, len(rows), _CSV_CHUNK_ROWS):
            text = "".join(template % row for row in rows[start : start + _CSV_CHUNK_ROWS])
            f.write(_NEGATIVE_ZERO_RE.sub(r"\1\2", text))


def write_trajectories_csv(path: str | Path, truth: Iterable[TruthSample]) -> None:
    """Write truth samples to ``path`` (format in the module docstring)."""
    rows = [
        (
            s.t_s,
            s.id,
            s.kind,
            s.x_m,
            s.y_m,
            s.alt_m,
            s.vx_mps,
            s.vy_mps,
            s.vz_mps,
            s.heading_deg,
            s.speed_mps,
        )
        for s in truth
    ]
    rows.sort(key=lambda r: (round(r[0] * 1e6), r[1]))
    _write_csv(path, TRAJECTORIES_HEADER, _TRUTH_ROW, rows)


def _read_csv(path: str | Path, header: tuple[str, ...]) -> Iterator[list[str]]:
    with open(path, encoding="utf-8", newline="") as f:
        reader = csv.reader(f)
        first = next(reader, None)
        if first is None or tuple(first) != header:
            raise RecordFormatError(
                f"{path}: header must be {','.join(header)!r}, got {first!r}", first
            )
        for lineno, row in enumerate(reader, start=2):
            if len(row) != len(header):
                raise RecordFormatError(
                    f"{path}:{lineno}: expected {len(header)} fields, got {len(row)}", row
                )
            yield row


def read_trajectories_csv(path: str | Path) -> list[TruthSample]:
    """Read a ``trajectories.csv`` written by :func:`write_trajectories_csv`."""
    out: list[TruthSample] = []
    for row in _read_csv(path, TRAJECTORIES_HEADER):
        t, ident, kind, *nums = row
        x, y, alt, vx, vy, vz, hdg, spd = (float(v) for v in nums)
        out.append(TruthSample(float(t), ident, kind, x, y, alt, vx, vy, vz, hdg, spd))
    return out


# --------------------------------------------------------------------------- tracks


def write_tracks_csv(path: str | Path, tracks: Iterable[TrackSample]) -> None:
    """Write track samples to ``path`` (format in the module docstring)."""
    rows = [
        (s.t_s, s.observer, s.target_icao, s.x_m, s.y_m, s.alt_m, s.vx_mps, s.vy_mps)
        for s in tracks
    ]
    rows.sort(key=lambda r: (round(r[0] * 1e6), r[1], r[2]))
    _write_csv(path, TRACKS_HEADER, _TRACK_ROW, rows)


def read_tracks_csv(path: str | Path) -> list[TrackSample]:
    """Read a ``tracks.csv`` written by :func:`write_tracks_csv`."""
    out: list[TrackSample] = []
    for row in _read_csv(path, TRACKS_HEADER):
        t, observer, icao, *nums = row
        x, y, alt, vx, vy = (float(v) for v in nums)
        out.append(TrackSample(float(t), observer, icao, x, y, alt, vx, vy))
    return out


# --------------------------------------------------------------------------- events


def _event_json(e: Event) -> str:
    obj = {
        "t_s": jsonable(float(e.t_s), 6),
        "id": e.id,
        "kind": e.kind,
        "data": jsonable(e.data, 6),
    }
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def write_events_jsonl(path: str | Path, events: Iterable[Event]) -> None:
    """Write events as JSON lines, sorted by (t_s, id, kind, data)."""
    keyed = []
    for e in events:
        data_json = json.dumps(jsonable(e.data, 6), sort_keys=True, separators=(",", ":"))
        keyed.append(((round(e.t_s * 1e6), e.id, e.kind, data_json), _event_json(e)))
    keyed.sort(key=lambda item: item[0])
    with open(path, "w", encoding="utf-8", newline="") as f:
        for _, line in keyed:
            f.write(line + "\n")


def read_events_jsonl(path: str | Path) -> list[Event]:
    """Read an ``events.jsonl`` written by :func:`write_events_jsonl`."""
    out: list[Event] = []
    with open(path, encoding="utf-8") as f:
        for lineno, line in enumerate(f, start=1):
            if not line.strip():
                continue
            try:
                obj = json.loads(line)
                data = dict(obj.get("data") or {})
                out.append(Event(float(obj["t_s"]), str(obj["id"]), str(obj["kind"]), data))
            except (ValueError, KeyError, TypeError) as exc:
                raise RecordFormatError(f"{path}:{lineno}: bad event line: {exc}", line) from exc
    return out


# --------------------------------------------------------------------------- ADS-B log


# The AVR format and its 12 MHz counter are broadcaster.feeds.formats'; these
# are the adsb.log's view of them.


def avr_timestamp(t_s: float) -> int:
    """48-bit counter of a 12 MHz clock at simulated time ``t_s`` (s)."""
    return counter_of(t_s)


def avr_line(t_s: float, frame: bytes) -> str:
    """AVR text of ``frame`` at ``t_s``: ``@`` + 12 hex timestamp + frame hex + ``;``."""
    return avr_message(frame, counter=counter_of(t_s))


def parse_avr_line(line: str) -> AdsbLogLine:
    """Inverse of :func:`avr_line`; ``t_s`` is ``counter / 12e6`` (no wrap-around undone).

    Only the timestamped ``@...;`` form of AVR is an ``adsb.log`` line.
    """
    text = line.strip()
    try:
        msg = parse_avr(text)
    except FeedFormatError:
        msg = None
    if msg is None or msg.counter is None or not (text.startswith("@") and text.endswith(";")):
        raise RecordFormatError(f"not an AVR line with timestamp: {line!r}", line)
    return AdsbLogLine(msg.counter / ADSB_CLOCK_HZ, msg.frame)


def write_adsb_log(path: str | Path, lines: Iterable[AdsbLogLine]) -> None:
    """Write frames as timestamped AVR, one per line, in time order."""
    keyed = sorted((round(ln.t_s * ADSB_CLOCK_HZ), ln.frame) for ln in lines)
    with open(path, "w", encoding="ascii", newline="") as f:
        for ticks, frame in keyed:
            f.write(avr_message(frame, counter=ticks % COUNTER_MODULUS) + "\n")


def read_adsb_log(path: str | Path) -> list[AdsbLogLine]:
    """Read an ``adsb.log`` written by :func:`write_adsb_log` (blank lines skipped)."""
    out: list[AdsbLogLine] = []
    with open(path, encoding="ascii") as f:
        for lineno, line in enumerate(f, start=1):
            if not line.strip():
                continue
            try:
                out.append(parse_avr_line(line))
            except RecordFormatError as exc:
                raise RecordFormatError(f"{path}:{lineno}: {exc}", line) from exc
    return out


# --------------------------------------------------------------------------- whole record


def load_record(out_dir: str | Path) -> Record:
    """Rebuild a :class:`Record` from a run's output directory (for replay).

    Reads ``trajectories.csv``, ``tracks.csv``, ``events.jsonl`` and ``adsb.log``
    where present, and the aircraft table (ICAO, kind, ADS-B counters) and the
    faults from ``summary.json``. Numbers come back at file precision.
    """
    out = Path(out_dir)
    rec = Record()
    if (out / "trajectories.csv").exists():
        rec.truth = read_trajectories_csv(out / "trajectories.csv")
    if (out / "tracks.csv").exists():
        rec.tracks = read_tracks_csv(out / "tracks.csv")
    if (out / "events.jsonl").exists():
        rec.events = read_events_jsonl(out / "events.jsonl")
    if (out / "adsb.log").exists():
        rec.adsb_log = read_adsb_log(out / "adsb.log")
    for s in rec.truth:
        rec.aircraft_kind.setdefault(s.id, s.kind)
    summary_path = out / "summary.json"
    if summary_path.exists():
        summary = json.loads(summary_path.read_text(encoding="utf-8"))
        for aircraft_id, entry in sorted(summary.get("aircraft", {}).items()):
            if entry.get("icao"):
                rec.icao_of[aircraft_id] = entry["icao"]
            if entry.get("kind") in AIRCRAFT_KINDS:
                rec.aircraft_kind[aircraft_id] = entry["kind"]
            stats = entry.get("adsb")
            if stats:
                rejected = {str(k): int(v) for k, v in stats["rejected_by_reason"].items()}
                rec.adsb_stats.append(
                    AdsbStats(
                        aircraft_id,
                        int(stats["sent"]),
                        int(stats["delivered"]),
                        int(stats["lost"]),
                        int(stats["decoded"]),
                        rejected,
                        int(stats.get("out_of_range", 0)),
                        rf1090_counts(stats.get("rf1090")),
                    )
                )
        for f in summary.get("faults", []):
            detail = str(f.get("detail") or "")
            try:
                kind = FaultKind(f["kind"])
            except ValueError:
                allowed = ", ".join(k.value for k in FaultKind)
                raise RecordFormatError(
                    f"{summary_path}: faults: kind {f['kind']!r}, allowed: {allowed}", f["kind"]
                ) from None
            rec.faults.append(Fault(float(f["t_s"]), str(f["id"]), kind, detail))
    return rec


def rf1090_counts(value: object) -> dict[str, int] | None:
    """The 1090 model's counters of an agent's final record (None when not used)."""
    if not isinstance(value, dict):
        return None
    return {str(k): int(v) for k, v in sorted(value.items())}
