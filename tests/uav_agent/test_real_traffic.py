"""Real aircraft's frames through the agent's receiver (recordings: tests/data/recordings).

The recording is pyModeS's sample of one airliner (406B90, EZY85MH) with whole-second
timestamps; the frames of other kinds are real frames quoted from pyModeS's own tests
(github.com/junzis/pyModeS, tests/test_*.py, commit a49921bb), each named with its file.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from broadcaster.adsb import encode_airborne_position
from broadcaster.crc import crc24
from broadcaster.feeds.ingest import Recording, read_recording
from broadcaster.geo import GeoOrigin
from scenarios.ingest import main as ingest_main
from scenarios.ingest_check import check_recording
from uav_agent.plausibility import PlausibilityConfig
from uav_agent.reception import PositionReport, Receiver, VelocityReport

RECORDINGS = Path(__file__).resolve().parents[1] / "data" / "recordings"
AIRLINER = RECORDINGS / "pymodes_adsb_406b90.csv"
COMMB = RECORDINGS / "pymodes_commb_df20_df21_excerpt.csv"
ICAO = 0x406B90


@pytest.fixture(scope="module")
def airliner() -> Recording:
    return read_recording(AIRLINER)


def test_clean_real_flight_is_one_aircraft_with_every_frame_accepted(airliner: Recording) -> None:
    assert airliner.format == "csv" and airliner.time_resolution_s == 1.0
    result = check_recording(airliner)
    assert list(result.aircraft) == [ICAO]
    a = result.aircraft[ICAO]
    assert a.callsign == "EZY85MH"
    assert a.kinds["position"] >= 900 and a.kinds["velocity"] >= 900
    assert a.decoded["position"] / a.kinds["position"] >= 0.99
    assert a.decoded["velocity"] / a.kinds["velocity"] >= 0.99
    assert a.spoofing_verdicts == {}


def test_without_the_time_resolution_the_same_flight_looks_spoofed(airliner: Recording) -> None:
    # What the receiver made of it before: exact-time tolerances on 1 s timestamps.
    a = check_recording(airliner, time_resolution_s=0.0).aircraft[ICAO]
    assert a.spoofing_verdicts.get("duplicate_address", 0) > 0
    assert a.decoded["position"] / a.kinds["position"] < 0.9


def _frames_at(recording: Recording) -> list[tuple[float, bytes]]:
    t0 = recording.frames[0][0] or 0.0
    return [((t or 0.0) - t0, f) for t, f in recording.frames]


def test_a_spoofer_on_the_real_aircraft_address_is_still_refused(airliner: Recording) -> None:
    # A second transmitter with 406B90's address, 20 km north of it, from t=300 s to 360 s,
    # one position a second (even/odd alternating), interleaved with the real frames.
    clean = Receiver(GeoOrigin(52.0, 4.0), plausibility=PlausibilityConfig(time_resolution_s=1.0))
    real_track = {
        round(r.t_s): r
        for t, f in _frames_at(airliner)
        if isinstance(r := clean.receive(f, t), PositionReport)
    }
    spoof: list[tuple[float, bytes]] = []
    for k, t in enumerate(range(300, 361)):
        ref = real_track.get(t) or real_track[min(real_track, key=lambda s: abs(s - t))]
        spoof.append(
            (
                t + 0.5,
                encode_airborne_position(
                    ICAO, ref.lat_deg + 0.18, ref.lon_deg, 36000, odd=bool(k % 2)
                ),
            )
        )
    merged = sorted(_frames_at(airliner) + spoof, key=lambda tf: tf[0])
    rx = Receiver(GeoOrigin(52.0, 4.0), plausibility=PlausibilityConfig(time_resolution_s=1.0))
    accepted = [r for t, f in merged if isinstance(r := rx.receive(f, t), PositionReport)]
    north_of_real = [
        r
        for r in accepted
        if r.lat_deg - real_track[min(real_track, key=lambda s: abs(s - r.t_s))].lat_deg > 0.05
    ]
    assert north_of_real == []  # no spoofed fix became the track
    spoofing = {"duplicate_address", "implausible_speed", "position_jump", "suspect"}
    assert sum(rx.stats.rejected[k] for k in spoofing) >= len(spoof)
    # and the real aircraft kept its track through the attack
    during = [r for r in accepted if 300 <= r.t_s <= 360]
    assert len(during) >= 0.9 * sum(1 for t in real_track if 300 <= t <= 360)


# ----------------------------------------------------------------------------- other kinds


def _core_hearing(airliner: Recording, time_resolution_s: float) -> Receiver:
    """A UAV's AgentCore (defaults: the global plausibility config, exact times) that
    hears the airliner's frames as an ingest publishes them: FrameMeta(t, seq, -1) with
    the declared resolution, through its bytes, to the agent process's participant (what
    the node calls with each sample), stepping at 1 s; its receiver, after the flight."""
    from broadcaster.bus.wire import FrameMeta
    from broadcaster.channel import ChannelModel
    from broadcaster.tiles import WIDE
    from uav_agent.core import AgentConfig, AgentCore
    from uav_agent.guidance import GuidanceConfig
    from uav_agent.kinematics import Limits
    from uav_agent.process import AgentParticipant

    core = AgentCore(
        AgentConfig(
            id="uav1",
            icao=0x111111,
            callsign="UAV1",
            start_m=(0.0, 0.0),
            alt_m=120.0,
            heading_rad=0.0,
            speed_mps=20.0,
            goal_m=(0.0, 50_000.0),  # not reached within the 730 s of the recording
            origin=GeoOrigin(52.0, 4.0),
            step_s=1.0,
            guidance=GuidanceConfig(radius_m=500.0, vertical_m=100.0),
            limits=Limits(speed_min_mps=15.0, speed_max_mps=25.0),
            channel=ChannelModel(seed=1),
        )
    )
    assert core.receiver.plausibility.config.time_resolution_s == 0.0
    participant = AgentParticipant(core)
    frames = _frames_at(airliner)
    k = 0
    for step in range(math.ceil(frames[-1][0]) + 2):
        t_s = float(step)
        while k < len(frames) and frames[k][0] < t_s:
            t_file, frame = frames[k]
            meta = FrameMeta(t_file, k, -1, time_resolution_s=time_resolution_s)
            participant.hear(ICAO, frame, FrameMeta.decode(meta.encode()), None, WIDE)
            k += 1
        core.step(t_s)
    assert k == len(frames)
    return core.receiver


def test_an_agent_hearing_a_declared_1s_recording_accepts_the_real_flight(
    airliner: Recording,
) -> None:
    # The resolution travels with the frames (FrameMeta.time_resolution_s), not with the
    # agent's config: the agent's global checks stay exact for every other address.
    kinds = check_recording(airliner).aircraft[ICAO].kinds
    rx = _core_hearing(airliner, time_resolution_s=1.0)
    assert rx.plausibility.config_of(ICAO).time_resolution_s == 1.0
    assert rx.plausibility.config_of(0x222222).time_resolution_s == 0.0
    assert rx.stats.decoded["position"] / kinds["position"] >= 0.99
    assert rx.stats.decoded["velocity"] / kinds["velocity"] >= 0.99
    assert rx.stats.rejected["duplicate_address"] == 0

    # the same frames declared exact (0) are judged as before: a spoofed-looking flight
    exact = _core_hearing(airliner, time_resolution_s=0.0)
    assert exact.stats.rejected["duplicate_address"] > 0
    assert exact.stats.decoded["position"] / kinds["position"] < 0.9


def test_a_declared_resolution_widens_only_its_own_address(airliner: Recording) -> None:
    # One receiver hears the real flight twice: as 406B90 declared at 1 s and, re-addressed
    # to 406B91, declared at nothing (exact). Only the declared address gets the 1 s checks.
    twin = 0x406B91
    rx = Receiver(GeoOrigin(52.0, 4.0))
    accepted: dict[int, int] = {ICAO: 0, twin: 0}
    for t, f in _frames_at(airliner):
        for icao, frame, resolution_s in ((ICAO, f, 1.0), (twin, _readdress(f, twin), 0.0)):
            if isinstance(rx.receive(frame, t, resolution_s), PositionReport):
                accepted[icao] += 1
    positions = check_recording(airliner).aircraft[ICAO].kinds["position"]
    assert accepted[ICAO] / positions >= 0.99
    assert accepted[twin] / positions < 0.9  # judged as exact times, as before
    assert rx.plausibility.config_of(twin) is rx.plausibility.config
    rx.forget(ICAO)  # the declaration goes with the address's state
    assert rx.plausibility.config_of(ICAO) is rx.plausibility.config


def _readdress(frame: bytes, icao: int = ICAO) -> bytes:
    """The same DF17 ME field from another address, with its parity recomputed."""
    head = frame[:1] + icao.to_bytes(3, "big") + frame[4:11]
    return head + crc24(head).to_bytes(3, "big")


def _with_me(frame: bytes, me: int) -> bytes:
    head = frame[:4] + me.to_bytes(7, "big")
    return head + crc24(head).to_bytes(3, "big")


AIRSPEED_SUBTYPE3 = bytes.fromhex("8DA05F219B06B6AF189400CBC33F")  # test_bds09.py (TAS)
AIRSPEED_SUBTYPE4 = _with_me(  # the same with the supersonic subtype (none is quoted)
    AIRSPEED_SUBTYPE3,
    (int.from_bytes(AIRSPEED_SUBTYPE3[4:11], "big") & ~(0x7 << 48)) | (4 << 48),
)
# (frame, the counter it must end in): real frames unless noted
OTHER_KINDS = {
    "df4_altitude_reply": (bytes.fromhex("20001718029FCD"), "length"),  # test_surv.py
    "df5_identity_reply": (bytes.fromhex("2A00516D492B80"), "length"),  # test_surv.py
    "df11_all_call": (bytes.fromhex("5D4CA2D4000000"), "length"),  # test_allcall.py (synthetic)
    "df20_commb": (bytes.fromhex("A00015B7C26E1370AA00005DD34A"), "df"),  # sample_data_commb_df20
    "df21_commb": (bytes.fromhex("A8000D9FA55A032DBFFC000D8123"), "df"),  # sample_data_commb_df21
    "df18_tisb_surface": (bytes.fromhex("903a23ff426a38565950432ebf95"), "df"),  # test_cpr.py
    "tc7_surface": (bytes.fromhex("8FE48C033A9FA184B934E744C6FD"), "surface_position"),  # test_cpr
    "tc8_surface": (bytes.fromhex("8c3944f8400002acb23cda192b95"), "surface_position"),  # bds06
    "tc19_airspeed_subtype3": (AIRSPEED_SUBTYPE3, "velocity_subtype"),
    "tc19_airspeed_subtype4": (AIRSPEED_SUBTYPE4, "velocity_subtype"),
    "tc28_aircraft_status": (bytes.fromhex("8DA2C1B6E112B600000000760759"), "typecode"),  # bds61
    "tc29_target_state": (bytes.fromhex("8DA05629EA21485CBF3F8CADAEEB"), "typecode"),  # bds62
    "tc31_operational_status": (  # test_schema.py (synthetic)
        bytes.fromhex("8D400000F8000000005A38AF6F85"),
        "typecode",
    ),
}


@pytest.mark.parametrize("kind", list(OTHER_KINDS))
def test_each_other_kind_is_counted_and_skipped(kind: str) -> None:
    frame, counter = OTHER_KINDS[kind]
    rx = Receiver(GeoOrigin(52.0, 4.0))
    assert rx.receive(frame, 0.0) is None
    assert rx.stats.rejected == {counter: 1}
    assert rx.stats.decoded_total == 0 and rx.stats.pending == 0


def test_other_kinds_in_a_real_flight_change_no_report(airliner: Recording) -> None:
    # Every DF17 kind above, re-addressed to 406B90 and heard every 5 s of the flight:
    # the reports are exactly those of the clean flight (none becomes a wrong track).
    def reports(frames: list[tuple[float, bytes]]) -> list[object]:
        rx = Receiver(GeoOrigin(52.0, 4.0), plausibility=PlausibilityConfig(time_resolution_s=1.0))
        out = [
            r
            for t, f in frames
            if isinstance(r := rx.receive(f, t), PositionReport | VelocityReport)
        ]
        return out

    frames = _frames_at(airliner)
    extra = [
        _readdress(f) if len(f) == 14 and f[0] >> 3 == 17 else f for f, _ in OTHER_KINDS.values()
    ]
    mixed = list(frames)
    for i, t in enumerate(range(0, int(frames[-1][0]), 5)):
        mixed.append((float(t), extra[i % len(extra)]))
    mixed.sort(
        key=lambda tf: tf[0]
    )  # stable: an extra frame goes after the real ones of its second
    assert reports(mixed) == reports(frames)


def test_gnss_height_positions_decode_like_barometric_ones(airliner: Recording) -> None:
    # A real even/odd pair of 406B90 (TC 11), re-sent as TC 20 with a GNSS height of 1500 m:
    # the same position, with the GNSS height as its altitude.
    positions = [f for _, f in airliner.frames if f[4] >> 3 == 11]
    first_odd = (positions[0][6] >> 2) & 1
    pair = [positions[0], next(f for f in positions if (f[6] >> 2) & 1 != first_odd)]
    gnss = []
    for f in pair:
        me = int.from_bytes(f[4:11], "big")
        me = (me & ~(0x1F << 51) & ~(0xFFF << 36)) | (20 << 51) | (1500 << 36)
        gnss.append(_with_me(f, me))
    baro_rx, gnss_rx = Receiver(GeoOrigin(52.0, 4.0)), Receiver(GeoOrigin(52.0, 4.0))
    baro = [baro_rx.receive(f, 0.5 * i) for i, f in enumerate(pair)][-1]
    got = [gnss_rx.receive(f, 0.5 * i) for i, f in enumerate(gnss)][-1]
    assert isinstance(baro, PositionReport) and isinstance(got, PositionReport)
    assert (got.lat_deg, got.lon_deg) == (baro.lat_deg, baro.lon_deg)
    assert math.isclose(got.alt_m, 1500.0, abs_tol=0.5)
    assert baro.alt_m > 10000.0


# ----------------------------------------------------------------------------- the command


def test_ingest_check_prints_the_verdict_per_aircraft(capsys: pytest.CaptureFixture[str]) -> None:
    assert ingest_main(["--file", str(AIRLINER), "--check"]) == 0
    out = capsys.readouterr().out
    assert "| 406B90 | EZY85MH  |   2000 |" in out
    assert "no spoofing verdict on any of 1 addresses" in out


def test_ingest_check_json_counts_replies_as_skipped(capsys: pytest.CaptureFixture[str]) -> None:
    import json

    assert ingest_main(["--file", str(COMMB), "--check", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["format"] == "csv" and doc["frames"] == 200
    assert doc["kinds"] == {"df20": 100, "df21": 100}
    assert doc["rejected"] == {"df": 200} and doc["aircraft"] == []


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--check", "--beast", "h:1"], "--check: needs a --file"),
        (["--file", "F", "--check", "--run", "r"], "--run: not used with --check"),
        (["--file", "F", "--run", "r", "--json"], "--json: only with --check"),
        (["--file", "F"], "--run: required"),
        (
            ["--file", str(AIRLINER), "--check", "--time-resolution-s", "-1"],
            "--time-resolution-s: '-1' must be a number >= 0 and <= 5",
        ),
        (
            ["--file", str(AIRLINER), "--check", "--time-resolution-s", "60"],
            "--time-resolution-s: '60' must be a number >= 0 and <= 5",
        ),
    ],
)
def test_ingest_check_bad_input_is_one_line_and_exit_2(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert ingest_main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_csv_and_sbs_files(tmp_path: Path) -> None:
    from broadcaster.feeds.ingest import IngestInputError

    csv = tmp_path / "ms.csv"
    csv.write_text('ts,msg\n12.250,"8D406B909945DE10000405999BE4"\nnot,a frame\n')
    rec = read_recording(csv)
    assert rec.frames == [(12.25, bytes.fromhex("8D406B909945DE10000405999BE4"))]
    assert (rec.bad, rec.time_resolution_s) == (1, 0.001)
    sbs = tmp_path / "feed.sbs"
    sbs.write_text("MSG,3,1,1,406B90,1,2016/03/14,00:00:00.000,2016/03/14,00:00:00.000\n")
    with pytest.raises(IngestInputError, match=r"SBS .* not frames"):
        read_recording(sbs)


def test_ingesting_a_coarse_recording_into_a_run_says_the_frames_declare_it(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # No run is on the air (exit 1 after --wait-s 0); the info line comes first.
    argv = ["--file", str(AIRLINER), "--run", "r1", "--wait-s", "0"]
    assert ingest_main([*argv, "--mode", "peer", "--no-multicast-scouting"]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith(f"uavsim ingest: {AIRLINER}: times to 1 s; the frames declare it")
    assert "agents widen their plausibility checks" in err[0]
    # --time-resolution-s overrides the file's own, and is checked like every number
    argv += ["--time-resolution-s", "2.5"]
    assert ingest_main([*argv, "--mode", "peer", "--no-multicast-scouting"]) == 1
    assert "times to 2.5 s" in capsys.readouterr().err.splitlines()[0]
    bad = [*argv[:-1], "-1"]
    assert ingest_main(bad) == 2
    assert capsys.readouterr().err.strip() == (
        "uavsim ingest: --time-resolution-s: '-1' must be a number >= 0 and <= 5"
    )
