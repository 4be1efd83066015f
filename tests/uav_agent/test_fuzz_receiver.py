"""Fuzzing the receive path: 200,000 seeded random and mutated frames.

Every frame must be counted exactly once (decoded, pending, or rejected by a
known reason), no exception may leave `Receiver.receive` or the agent core,
and the receiver's memory must stay bounded. The cost per frame is not
asserted here (wall time on a shared machine says nothing); the same
generator is timed against valid traffic by bench/bench_fuzz.py.
"""

from __future__ import annotations

import math
import random
from collections import Counter
from collections.abc import Iterator

from broadcaster.adsb import (
    encode_airborne_position,
    encode_airborne_velocity,
    encode_identification,
)
from broadcaster.crc import crc24
from broadcaster.geo import GeoOrigin, plane_to_geodetic
from uav_agent.reception import REJECT_REASONS, Receiver

ORIGIN = GeoOrigin(52.0, 4.0, 0.0)
OWN_ICAO = 0x111111
N_FRAMES = 200_000

# Latitudes where CPR is at its edges: the poles, the NL = 1 and 2 bands,
# zone transitions (NL 59 -> 58 at 10.47 deg, 36 -> 35 at 52.0 deg, NL 2 -> 1 at 87 deg).
EDGE_LATS = (-90.0, -89.999, -87.0, -86.99, 0.0, 10.4704, 52.0, 51.9985, 86.999, 87.0, 90.0)
EDGE_LONS = (-180.0, -179.9999, 0.0, 179.9999, 180.0)
CALLSIGN_CHARS = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789 "


def _with_crc(head11: int) -> bytes:
    head = head11.to_bytes(11, "big")
    return head + crc24(head).to_bytes(3, "big")


def _df17(icao: int, me: int, *, df: int = 17, ca: int = 5) -> bytes:
    return _with_crc((((df << 3) | ca) << 80) | (icao << 56) | me)


def _valid_frame(rng: random.Random, icao: int) -> bytes:
    kind = rng.random()
    if kind < 0.45:
        if rng.random() < 0.3:
            lat, lon = rng.choice(EDGE_LATS), rng.choice(EDGE_LONS)
        elif rng.random() < 0.5:  # near the origin: pairs and local decodes happen
            lat, lon = plane_to_geodetic(rng.uniform(-5e4, 5e4), rng.uniform(-5e4, 5e4), ORIGIN)
        else:
            lat, lon = rng.uniform(-90.0, 90.0), rng.uniform(-180.0, 180.0)
        return encode_airborne_position(
            icao,
            lat,
            lon,
            rng.uniform(-1000.0, 126_700.0),
            odd=rng.random() < 0.5,
            typecode=rng.randint(9, 18),
        )
    if kind < 0.9:
        limit = 4000.0 if rng.random() < 0.2 else 1000.0
        return encode_airborne_velocity(
            icao,
            east_kt=rng.uniform(-limit, limit),
            north_kt=rng.uniform(-limit, limit),
            vrate_fpm=rng.choice((None, rng.uniform(-32000.0, 32000.0))),
        )
    callsign = "".join(rng.choice(CALLSIGN_CHARS) for _ in range(rng.randint(0, 8)))
    return encode_identification(icao, callsign)


def _cpr_edge_me(rng: random.Random) -> int:
    edges = (0, 1, 2, 1 << 16, (1 << 16) - 1, (1 << 17) - 2, (1 << 17) - 1)
    lat_cpr = rng.choice(edges) if rng.random() < 0.7 else rng.getrandbits(17)
    lon_cpr = rng.choice(edges) if rng.random() < 0.7 else rng.getrandbits(17)
    alt_code = rng.choice((0, 1, 0xFFF, 0x010, rng.getrandbits(12)))
    tc = rng.randint(9, 18)
    return (
        (tc << 51)
        | (rng.getrandbits(3) << 48)
        | (alt_code << 36)
        | (rng.getrandbits(1) << 35)
        | (rng.getrandbits(1) << 34)
        | (lat_cpr << 17)
        | lon_cpr
    )


def fuzz_frames(seed: int, n: int) -> Iterator[bytes | object]:
    """n seeded frames: random bytes, valid frames, mutations, garbage with a valid CRC."""
    rng = random.Random(seed)
    pool = [rng.getrandbits(24) for _ in range(48)] + [OWN_ICAO, 0x000000, 0xFFFFFF]
    for _ in range(n):
        icao = rng.choice(pool) if rng.random() < 0.6 else rng.getrandbits(24)
        r = rng.random()
        if r < 0.12:  # random bytes of a random length (14 included)
            yield rng.randbytes(rng.choice((0, 1, 7, 13, 14, 14, 14, 15, 28, rng.randint(0, 40))))
        elif r < 0.27:  # valid frames of random states, CPR edges included
            yield _valid_frame(rng, icao)
        elif r < 0.42:  # one to four bit flips of a valid frame
            frame = bytearray(_valid_frame(rng, icao))
            for _ in range(rng.randint(1, 4)):
                bit = rng.randrange(112)
                frame[bit // 8] ^= 0x80 >> (bit % 8)
            yield bytes(frame)
        elif r < 0.47:  # truncated or over-long
            frame = _valid_frame(rng, icao)
            cut = rng.randint(0, 13)
            yield frame[:cut] if rng.random() < 0.5 else frame + rng.randbytes(rng.randint(1, 14))
        elif r < 0.55:  # another downlink format, CRC made right
            df = rng.choice([d for d in range(32) if d != 17])
            yield _with_crc((df << 83) | rng.getrandbits(83))
        elif r < 0.67:  # DF17, valid CRC, random ME bits
            yield _df17(icao, rng.getrandbits(56), ca=rng.getrandbits(3))
        elif r < 0.79:  # DF17, valid CRC, position typecodes with CPR at its edges
            yield _df17(icao, _cpr_edge_me(rng))
        elif r < 0.89:  # DF17, valid CRC, typecode 19 with random subtype and fields
            yield _df17(icao, (19 << 51) | rng.getrandbits(51))
        elif r < 0.95:  # DF17, valid CRC, typecodes we do not use (0, surface, GNSS, ops)
            tc = rng.choice((0, 5, 6, 7, 8, 20, 21, 22, 23, 24, 28, 29, 31))
            yield _df17(icao, (tc << 51) | rng.getrandbits(51))
        elif r < 0.99:  # DF17, valid CRC, identification with any 6-bit characters
            yield _df17(icao, (rng.randint(1, 4) << 51) | rng.getrandbits(51))
        else:  # not bytes at all
            yield rng.choice(("8D4840D6202CC371C32CE0576098", None, 17, bytearray(14), 3.5))


def assert_counts_add_up(rx: Receiver, n: int) -> None:
    s = rx.stats
    assert s.received == n
    assert s.received == s.decoded_total + s.pending + s.rejected_total
    assert set(s.rejected) <= set(REJECT_REASONS), set(s.rejected) - set(REJECT_REASONS)
    assert set(s.decoded) <= {"position", "velocity", "identification"}


def test_200k_fuzzed_frames_are_all_counted_and_none_raises():
    rx = Receiver(ORIGIN, own_icao=OWN_ICAO, max_aircraft=2048)
    t_s = 0.0
    for frame in fuzz_frames(1090, N_FRAMES):
        t_s += 0.0005  # 2,000 frames per simulated second: 100 s in all
        rx.receive(frame, t_s)  # type: ignore[arg-type]
    assert_counts_add_up(rx, N_FRAMES)
    s = rx.stats
    # Every path was exercised, and garbage did not pass as data wholesale.
    for reason in ("length", "df", "crc", "typecode", "own_address", "no_altitude"):
        assert s.rejected[reason] > 0, reason
    assert s.rejected["velocity_subtype"] > 0 and s.pending > 0
    assert min(s.decoded["position"], s.decoded["velocity"], s.decoded["identification"]) > 0
    assert s.rejected["crc"] > N_FRAMES // 10
    assert len(rx._aircraft) <= rx.max_aircraft  # memory stays bounded
    print(f"\nfuzz: {N_FRAMES} frames, decoded {dict(s.decoded)}, pending {s.pending}")
    print(f"fuzz: rejected {dict(sorted(s.rejected.items()))}")


def test_the_receiver_survives_odd_times():
    rx = Receiver(ORIGIN)
    frames = list(fuzz_frames(7, 2000))
    times = [math.nan, math.inf, -math.inf, -1e300, 1e300, 0.0, -0.0]
    for i, frame in enumerate(frames):
        rx.receive(frame, times[i % len(times)])  # type: ignore[arg-type]
    assert_counts_add_up(rx, len(frames))


def test_an_agent_fed_garbage_keeps_flying_and_counts_every_frame():
    from broadcaster.channel import ChannelModel
    from uav_agent.core import AgentConfig, AgentCore
    from uav_agent.guidance import GuidanceConfig
    from uav_agent.kinematics import Limits

    core = AgentCore(
        AgentConfig(
            id="own",
            icao=OWN_ICAO,
            callsign="OWN",
            start_m=(-6000.0, 0.0),
            alt_m=120.0,
            heading_rad=math.radians(90.0),
            speed_mps=40.0,
            goal_m=(6000.0, 0.0),
            origin=ORIGIN,
            step_s=0.1,
            guidance=GuidanceConfig(radius_m=1000.0, vertical_m=100.0, lookahead_s=120.0),
            limits=Limits(speed_min_mps=32.0, speed_max_mps=48.0),
            channel=ChannelModel(loss=0.1, latency_s=0.05, latency_jitter_s=0.1, seed=3),
            seed=1,
        )
    )
    frames = [f for f in fuzz_frames(2024, 20_000) if isinstance(f, bytes)]
    per_step = 50
    kinds: Counter[str] = Counter()
    k = 0
    for k in range(len(frames) // per_step + 20):
        out = core.step(k * 0.1)
        kinds.update(e.kind for e in out.events)
        for i, frame in enumerate(frames[k * per_step : (k + 1) * per_step]):
            core.hear(frame, 0xF00000 + i % 7, k * per_step + i, k * 0.1, k)
    stats = core.stats()
    assert stats["delivered"] + stats["lost"] == len(frames)
    assert core.receiver.stats.received == stats["delivered"]  # all drained by the end
    assert_counts_add_up(core.receiver, stats["delivered"])
    assert core.step_index == k + 1
    assert math.hypot(core.state.x_m + 6000.0, core.state.y_m) > 1000.0  # it flew on
    print(f"\nagent fuzz: events {dict(kinds)}, tracker {stats['tracker']}")
