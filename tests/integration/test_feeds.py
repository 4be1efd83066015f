"""ADS-B tools on real runs: pyModeS and dump1090 read our feeds, ingest and replay.

Every test starts real processes on loopback (the runner, its agents, the feed,
the tools) and stops them. The clients are programs this project did not
write: pyModeS's `modes live` and dump1090-mutability (Debian package; the
test skips, saying so, where the binary is missing; `.ci/run` installs it).
"""

from __future__ import annotations

import bisect
import json
import math
import re
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import zenoh
from deployed import free_port

from broadcaster.bus.wire import FrameMeta
from broadcaster.feeds.formats import BeastParser, adsb_icao
from broadcaster.geo import GeoOrigin, geodetic_to_plane
from scenarios.cli import main as uavsim_main
from scenarios.record import read_adsb_log, read_events_jsonl, read_trajectories_csv

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "scenarios"
MODES = Path(sys.executable).with_name("modes")
DUMP1090 = shutil.which("dump1090-mutability")
# CPR airborne resolution is ~5 m (half a step ~2.6 m); the frame reports the
# position at its own time, truth is interpolated to it: 10 m leaves margin.
POSITION_TOLERANCE_M = 10.0


def uavsim(*args: str) -> list[str]:
    return [sys.executable, "-m", "scenarios.cli", *args]


def short_head_on(tmp: Path, duration_s: float = 40.0) -> Path:
    text = (SCENARIOS / "head_on.yaml").read_text()
    text = text.replace("name: head_on", "name: feedtest").replace(
        "duration_s: 340", f"duration_s: {duration_s:g}"
    )
    path = tmp / "feedtest.yaml"
    path.write_text(text)
    return path


class RunTruth:
    """A finished run's truth, by ICAO, and the simulated time of every frame."""

    def __init__(self, out: Path) -> None:
        self.scenario = json.loads((out / "scenario.json").read_text())
        o = self.scenario["origin"]
        self.origin = GeoOrigin(o["lat_deg"], o["lon_deg"], o["alt_m"])
        aircraft = self.scenario["uavs"] + self.scenario["intruders"]
        self.id_of = {a["icao"]: a["id"] for a in aircraft}
        self.callsign_of = {a["icao"]: a["callsign"] for a in aircraft}
        self.frames = read_adsb_log(out / "adsb.log")
        self.t_of: dict[str, list[float]] = {}
        for line in self.frames:
            self.t_of.setdefault(line.frame.hex().upper(), []).append(line.t_s)
        self.truth: dict[str, list] = {}
        for s in read_trajectories_csv(out / "trajectories.csv"):
            self.truth.setdefault(s.id, []).append(s)

    def sorted_hex(self) -> list[str]:
        return sorted(line.frame.hex().upper() for line in self.frames)

    def position(self, icao: str, t_s: float) -> tuple[float, float]:
        """Truth of aircraft ``icao`` at ``t_s``, interpolated between samples."""
        samples = self.truth[self.id_of[icao]]
        times = [s.t_s for s in samples]
        i = max(bisect.bisect_right(times, t_s) - 1, 0)
        a, b = samples[i], samples[min(i + 1, len(samples) - 1)]
        f = 0.0 if b.t_s == a.t_s else (t_s - a.t_s) / (b.t_s - a.t_s)
        return a.x_m + f * (b.x_m - a.x_m), a.y_m + f * (b.y_m - a.y_m)

    def error_m(self, icao: str, t_s: float, lat_deg: float, lon_deg: float) -> float:
        x, y = geodetic_to_plane(lat_deg, lon_deg, self.origin)
        tx, ty = self.position(icao, t_s)
        return math.hypot(x - tx, y - ty)

    def nearest_frame_error_m(
        self, icao: str, lat_deg: float, lon_deg: float, *, around_s: float | None = None
    ) -> float:
        """Distance from a reported position to the truth at the nearest frame time of
        ``icao`` (within 1 s of ``around_s`` if given), for tools that do not say
        which frame a position came from."""
        code = int(icao, 16)
        times = [
            ln.t_s
            for ln in self.frames
            if adsb_icao(ln.frame) == code and (around_s is None or abs(ln.t_s - around_s) <= 1)
        ]
        return min(self.error_m(icao, t, lat_deg, lon_deg) for t in times)


# --------------------------------------------------------------------------- pyModeS


def test_pymodes_modes_live_decodes_every_frame_of_a_run_at_the_true_positions(tmp_path):
    scenario = short_head_on(tmp_path)
    out = tmp_path / "out"
    port = free_port()
    run = subprocess.Popen(
        uavsim("run", str(scenario), "--out", str(out), "--quiet", "--feed",
               "--beast-port", str(port), "--avr-port", "0", "--sbs-port", "0",
               "--feed-wait-clients", "1"),
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    # pyModeS's own network client: JSON lines on stdout, no TUI; it retries until
    # the feed is up, and the run starts once it is connected.
    # (--dump-to a file, not a pipe that nobody reads during the run: a client that
    # cannot write its output stops reading, and the feed would drop it as too slow)
    dump = tmp_path / "modes.jsonl"
    modes = subprocess.Popen(
        [str(MODES), "live", "--network", f"127.0.0.1:{port}", "--quiet", "--dump-to", str(dump)],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        _, run_err = run.communicate(timeout=240)
    finally:
        time.sleep(0.5)
        modes.send_signal(signal.SIGTERM)
        _, modes_err = modes.communicate(timeout=30)
    modes_out = dump.read_text()
    assert run.returncode == 0, run_err
    truth = RunTruth(out)
    decoded = [json.loads(line) for line in modes_out.splitlines() if line.startswith("{")]
    # every frame of the run reached pyModeS, and it decoded every one
    assert sorted(d["raw_msg"] for d in decoded) == truth.sorted_hex(), modes_err
    assert all(d.get("crc_valid") for d in decoded)
    assert {d["icao"] for d in decoded} == set(truth.id_of)
    callsigns = {d["icao"]: d["callsign"] for d in decoded if d.get("callsign")}
    assert callsigns == truth.callsign_of
    positions = [d for d in decoded if d.get("latitude") is not None]
    assert {d["icao"] for d in positions} == set(truth.id_of)
    errors = [
        truth.error_m(d["icao"], truth.t_of[d["raw_msg"]][0], d["latitude"], d["longitude"])
        for d in positions
    ]
    # pyModeS stamps frames with wall time, a burst of them with one time: it may
    # then take the partner frame of a CPR pair as the newer one and report that
    # frame's position (a lockstep run on a loaded machine comes in bursts). So
    # every position must be the truth at its own frame or at a frame of the same
    # aircraft within 1 s, and nearly all at their own frame.
    near = [
        truth.nearest_frame_error_m(
            d["icao"], d["latitude"], d["longitude"], around_s=truth.t_of[d["raw_msg"]][0]
        )
        for d in positions
    ]
    own_ok = sum(e < POSITION_TOLERANCE_M for e in errors) / len(errors)
    print(
        f"pyModeS: {len(decoded)} frames, {len(positions)} positions, error at the own "
        f"frame max {max(errors):.2f} m, mean {sum(errors) / len(errors):.2f} m "
        f"({100 * own_ok:.1f} % within {POSITION_TOLERANCE_M:g} m); at the nearest "
        f"frame max {max(near):.2f} m"
    )
    assert len(positions) > 100
    assert max(near) < POSITION_TOLERANCE_M
    assert own_ok >= 0.95


# --------------------------------------------------------------------------- dump1090


class LineReader(threading.Thread):
    """Reads a TCP stream into memory until closed (SBS text or Beast bytes)."""

    def __init__(self, port: int) -> None:
        super().__init__(daemon=True)
        deadline = time.monotonic() + 20.0
        while True:
            try:
                self.sock = socket.create_connection(("127.0.0.1", port), timeout=5.0)
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.1)
        self.data = bytearray()

    def run(self) -> None:
        self.sock.settimeout(None)
        try:
            while chunk := self.sock.recv(65536):
                self.data += chunk
        except OSError:
            pass

    def close(self) -> bytes:
        self.sock.close()
        self.join(5.0)
        return bytes(self.data)


@pytest.mark.skipif(
    DUMP1090 is None,
    reason="dump1090-mutability is not installed (apt-get install dump1090-mutability; "
    ".ci/run installs it)",
)
def test_dump1090_lists_the_run_s_aircraft_at_the_true_positions(tmp_path):
    scenario = short_head_on(tmp_path)
    out = tmp_path / "out"
    json_dir = tmp_path / "json"
    json_dir.mkdir()
    raw_in, sbs_out, beast_out = free_port(), free_port(), free_port()
    dump1090 = subprocess.Popen(
        [str(DUMP1090), "--net-only", "--net-bind-address", "127.0.0.1",
         "--net-ri-port", str(raw_in), "--net-sbs-port", str(sbs_out),
         "--net-bo-port", str(beast_out), "--net-ro-port", "0", "--net-bi-port", "0",
         "--net-heartbeat", "0", "--write-json", str(json_dir), "--write-json-every", "1",
         "--quiet"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        sbs = LineReader(sbs_out)
        beast = LineReader(beast_out)
        sbs.start()
        beast.start()
        # our AVR stream into dump1090's raw input: the feed dials it; the run
        # starts once that connection is up
        run = subprocess.run(
            uavsim("run", str(scenario), "--out", str(out), "--quiet", "--feed",
                   "--formats", "avr", "--avr-port", "0",
                   "--push-avr", f"127.0.0.1:{raw_in}", "--feed-wait-clients", "1"),
            capture_output=True, text=True, timeout=240,
        )  # fmt: skip
        assert run.returncode == 0, run.stderr
        time.sleep(2.5)  # aircraft.json is written every second
        aircraft_json = json.loads((json_dir / "aircraft.json").read_text())
        sbs_text = sbs.close().decode("ascii", "replace")
        beast_bytes = beast.close()
    finally:
        dump1090.terminate()
        dump1090.wait(timeout=10)
    truth = RunTruth(out)

    # aircraft.json: the same aircraft, callsigns, and a last position on the track
    listed = {a["hex"].upper(): a for a in aircraft_json["aircraft"]}
    assert set(listed) == set(truth.id_of)
    for icao, a in listed.items():
        assert a["flight"].strip() == truth.callsign_of[icao]
        assert truth.nearest_frame_error_m(icao, a["lat"], a["lon"]) < POSITION_TOLERANCE_M

    # SBS (30003-style) positions, each checked against the truth at its frame
    positions = []
    for line in sbs_text.splitlines():
        f = line.split(",")
        if len(f) == 22 and f[0] == "MSG" and f[1] == "3" and f[14] and f[15]:
            positions.append((f[4], float(f[14]), float(f[15])))
    assert {p[0] for p in positions} == set(truth.id_of)
    errors = [truth.nearest_frame_error_m(*p) for p in positions]
    print(
        f"dump1090: {len(positions)} SBS positions, error max {max(errors):.2f} m, "
        f"mean {sum(errors) / len(errors):.2f} m"
    )
    assert len(positions) > 100
    assert max(errors) < POSITION_TOLERANCE_M

    # dump1090's Beast output, read by our parser: every frame of the run, intact
    forwarded = [m.frame for m in BeastParser().feed(beast_bytes) if len(m.frame) == 14]
    assert sorted(f.hex().upper() for f in forwarded) == truth.sorted_hex()


# --------------------------------------------------------------------------- ingest and replay

# One UAV flying east and a scripted intruder ("ghost") flying exactly head-on
# at it, 8 km apart at 40 m/s each: unresolved they collide at t = 100 s; with a
# 60 s look-ahead the conflict is found at about t = 40 s, which leaves the ingest
# (joining a real-time run at 5x) several wall seconds to be there.
ENCOUNTER = """\
name: {name}
seed: 3
duration_s: 130
step_s: 0.1
separation: {{horizontal_m: 500, vertical_m: 100}}
detection: {{lookahead_s: 60}}
resolution: {{dv_max_mps: 8, dheading_max_deg: 45}}
uavs:
  - {{id: own, start_m: [-4000, 0], alt_m: 120, heading_deg: 90, speed_mps: 40,
     goal_m: [4000, 0]}}
"""
GHOST = """\
intruders:
  - {id: ghost, start_m: [4000, 0], alt_m: 120, heading_deg: 270, speed_mps: 40}
"""


@pytest.fixture(scope="module")
def recorded_ghost(tmp_path_factory) -> tuple[Path, Path, str]:
    """A lockstep run of the encounter with the ghost scripted; returns the run folder,
    a recording of the ghost's frames only (from its adsb.log) and the ghost's ICAO."""
    tmp = tmp_path_factory.mktemp("ghost")
    scenario = tmp / "with_ghost.yaml"
    scenario.write_text(ENCOUNTER.format(name="with_ghost") + GHOST)
    out = tmp / "out"
    proc = subprocess.run(
        uavsim("run", str(scenario), "--out", str(out), "--quiet"),
        capture_output=True, text=True, timeout=240,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    sc = json.loads((out / "scenario.json").read_text())
    ghost_icao = sc["intruders"][0]["icao"]
    lines = [ln for ln in (out / "adsb.log").read_text().splitlines() if ln[15:21] == ghost_icao]
    assert len(lines) > 300
    recording = tmp / "ghost.avr"
    recording.write_text("\n".join(lines) + "\n")
    return out, recording, ghost_icao


def test_an_ingested_recording_is_an_intruder_the_uav_tracks_and_avoids(tmp_path, recorded_ghost):
    with_ghost, recording, ghost = recorded_ghost
    scenario = tmp_path / "alone.yaml"
    scenario.write_text(ENCOUNTER.format(name="alone"))  # no intruder in the scenario
    out = tmp_path / "out"
    run_id = f"alone-{time.time_ns() % 10**8:08d}"
    run = subprocess.Popen(
        uavsim("run", str(scenario), "--out", str(out), "--run-id", run_id,
               "--clock", "realtime", "--time-scale", "5"),
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    assert run.stderr is not None
    line = run.stderr.readline()
    m = re.match(rf"uavsim run: run id {run_id}, router (tcp/\S+)", line)
    assert m, line
    ingest = subprocess.run(
        uavsim("ingest", "--file", str(recording), "--run", run_id, "--start-s", "0",
               "--time-scale", "5", "--mode", "client",
               "--connect", m.group(1), "--no-multicast-scouting"),
        capture_output=True, text=True, timeout=240,
    )  # fmt: skip
    _, run_err = run.communicate(timeout=120)
    assert run.returncode == 0, run_err
    assert ingest.returncode == 0, ingest.stderr
    assert re.search(r"\d+ frames published \(1 addresses\), 0 bad", ingest.stderr)

    events = read_events_jsonl(out / "events.jsonl")
    kinds = {(e.kind, e.data.get("icao") or e.data.get("intruder")) for e in events}
    assert ("track_started", ghost) in kinds
    assert ("conflict_detected", ghost) in kinds
    resolutions = [e for e in events if e.kind == "resolution"]
    assert resolutions and ghost in resolutions[0].data["intruders"]
    # the ghost flew as recorded: separation from its recorded truth, step by step
    own = {round(s.t_s, 1): s for s in read_trajectories_csv(out / "trajectories.csv")}
    ghost_truth = {
        round(s.t_s, 1): s
        for s in read_trajectories_csv(with_ghost / "trajectories.csv")
        if s.id == "ghost"
    }
    common = sorted(set(own) & set(ghost_truth))
    assert common and common[-1] > 120.0
    separation = min(
        math.hypot(own[t].x_m - ghost_truth[t].x_m, own[t].y_m - ghost_truth[t].y_m) for t in common
    )
    print(f"ingest: min separation from the recorded intruder {separation:.0f} m (R = 500 m); "
          f"{ingest.stderr.strip()}")  # fmt: skip
    assert separation > 450.0  # unresolved it would be 0 (exactly head-on)


def test_replay_sends_every_frame_in_order_to_zenoh_and_to_the_feed(recorded_ghost):
    run_dir, _, _ = recorded_ghost
    frames = read_adsb_log(run_dir / "adsb.log")
    zport, bport = free_port(), free_port()
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("listen/endpoints", json.dumps([f"tcp/127.0.0.1:{zport}"]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    got: list[tuple[str, bytes, FrameMeta]] = []
    with zenoh.open(conf) as session:
        sub = session.declare_subscriber(
            "uavsim/replayed/air/adsb/*/*",
            lambda s: got.append(
                (str(s.key_expr), s.payload.to_bytes(), FrameMeta.decode(s.attachment.to_bytes()))
            ),
        )
        replay = subprocess.Popen(
            uavsim("replay", str(run_dir), "--speed", "50", "--run", "replayed",
                   "--wait-s", "20", "--feed", "--formats", "beast", "--beast-port", str(bport),
                   "--wait-clients", "1", "--mode", "peer",
                   "--connect", f"tcp/127.0.0.1:{zport}", "--no-multicast-scouting"),
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        beast = LineReader(bport)
        beast.start()
        _, err = replay.communicate(timeout=120)
        time.sleep(0.5)
        sub.undeclare()
    assert replay.returncode == 0, err
    beast.join(10.0)
    assert f"{len(frames)} frames replayed" in err
    # Zenoh: every frame, in the log's order, on its aircraft's key, at its time
    assert [g[1] for g in got] == [f.frame for f in frames]
    assert [g[2].t_sent_s for g in got] == [f.t_s for f in frames]
    assert all(k.endswith(f"/{adsb_icao(p):06X}") for k, p, _ in got)
    assert all(g[2].step == -1 for g in got)
    # the feed: the same frames in the same order, on the 12 MHz clock of the log
    msgs = BeastParser().feed(bytes(beast.data))
    assert [m.frame for m in msgs] == [f.frame for f in frames]
    assert [m.counter for m in msgs] == [round(f.t_s * 12e6) for f in frames]


def test_ingest_republishes_a_live_beast_feed_stamped_with_the_run_s_clock():
    """A "receiver" (our feed server on a free port) and a stand-in run that transmits
    a frame every 20 ms with a simulated clock at 1x; the ingest reads the receiver."""
    from broadcaster.adsb import encode_identification
    from broadcaster.feeds.server import FeedServer, FeedSettings

    zport = free_port()
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("listen/endpoints", json.dumps([f"tcp/127.0.0.1:{zport}"]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    real = encode_identification(0x4840D6, "KLM1023")
    broken = real[:-1] + bytes([real[-1] ^ 0x10])
    short = bytes.fromhex("5D4840D6EA1F30")  # DF11: valid Mode S, not ADS-B
    run_frame = encode_identification(0xAAAAAA, "RUN")
    got: list[tuple[float, FrameMeta]] = []
    t0 = time.monotonic()
    with (
        FeedServer(FeedSettings(ports={"beast": 0}, epoch_s=0.0)) as receiver,
        zenoh.open(conf) as session,
    ):
        sub = session.declare_subscriber(
            "uavsim/live/air/adsb/wide/4840D6",
            lambda s: got.append(
                (time.monotonic() - t0, FrameMeta.decode(s.attachment.to_bytes()))
            ),
        )
        stop = threading.Event()

        def transmit() -> None:
            i = 0
            while not stop.wait(0.02):
                meta = FrameMeta(time.monotonic() - t0, i, -1)
                session.put("uavsim/live/air/adsb/0_0/AAAAAA", run_frame, attachment=meta.encode())
                i += 1

        clock = threading.Thread(target=transmit, daemon=True)
        clock.start()
        host, port = receiver.addresses["beast"]
        ingest = subprocess.Popen(
            uavsim("ingest", "--beast", f"{host}:{port}", "--run", "live", "--idle-exit-s", "1",
                   "--mode", "peer", "--connect", f"tcp/127.0.0.1:{zport}",
                   "--no-multicast-scouting"),
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        deadline = time.monotonic() + 30
        while receiver.client_count < 1 and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.5)  # its Zenoh session has had time to hear the run
        for i in range(50):
            receiver.publish(float(i), real)
            if i == 10:
                receiver.publish(10.5, broken)
                receiver.publish(10.6, short)
            time.sleep(0.02)
        while len(got) < 50 and time.monotonic() < deadline:
            time.sleep(0.05)
        stop.set()  # the run goes silent: the ingest stops by itself
        _, err = ingest.communicate(timeout=30)
        sub.undeclare()
    assert ingest.returncode == 0, err
    assert "50 frames published (1 addresses), 1 bad, 1 skipped (not ADS-B)" in err
    assert [m.seq for _, m in got] == list(range(50))
    # stamped with the run's clock when heard (1x here), not with the receiver's counter
    assert all(abs(m.t_sent_s - heard_s) < 0.5 for heard_s, m in got)
    assert all(m.step == -1 for _, m in got)


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    ("argv", "field"),
    [
        (["feed", "--run", "bad id!"], "--run"),
        (["feed", "--run", "r1", "--beast-port", "70000"], "--beast-port"),
        (["feed", "--run", "r1", "--formats", "beast,gdl90"], "--formats"),
        (["feed", "--run", "r1", "--epoch", "yesterday"], "--epoch"),
        (["ingest", "--file", "/nonexistent.avr", "--run", "r1"], "--file"),
        (["ingest", "--beast", "nohostport", "--run", "r1"], "--beast"),
        (["ingest", "--avr", "h:1", "--run", "r1", "--icao", "XYZ"], "--icao"),
        (["ingest", "--avr", "h:1", "--run", "r1", "--time-scale", "0"], "--time-scale"),
        (["replay", "/nonexistent-run"], "RUN_DIR"),
        (["replay", ".", "--speed", "-1"], "--speed"),
        (["run", "head_on", "--feed", "--sbs-port", "x"], "--sbs-port"),
        (["run", "head_on", "--run-id", "a/b"], "--run-id"),
    ],
    ids=lambda v: v if isinstance(v, str) else " ".join(v[:2]),
)
def test_bad_input_is_one_line_naming_the_field_and_exit_2(argv, field, capsys, tmp_path):
    if argv[0] == "run":
        argv = [*argv, "--out", str(tmp_path / "out")]
    assert uavsim_main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and field in err[0] and "Traceback" not in err[0], err
    assert not (tmp_path / "out").exists()


def test_replay_names_the_bad_line_of_a_broken_adsb_log(tmp_path, capsys):
    (tmp_path / "adsb.log").write_text("@000000000000" + "8D" * 14 + ";\nnot avr\n")
    assert uavsim_main(["replay", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "adsb.log:2" in err and len(err.splitlines()) == 1
