"""Encode throughput of broadcaster.adsb against pyModeS decode throughput, same frames.

    python bench/bench_codec.py [--frames-per-kind 20000] [--repeat 5] [--seed 1090]

For each message kind, a seeded set of random aircraft states is encoded
(``bytes`` out), then pyModeS 3 decodes exactly those frames (hex ``str`` in,
its input type). Each timing is the best of ``--repeat`` runs, one process,
one core. Exit status 1 if encoding is slower than decoding overall.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import random
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import pyModeS

from broadcaster.adsb import (
    encode_airborne_position,
    encode_airborne_velocity,
    encode_identification,
)

Job = Callable[[], object]


def _states(seed: int, count: int) -> list[dict[str, float | int | str]]:
    rng = random.Random(seed)
    letters = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
    states: list[dict[str, float | int | str]] = []
    for _ in range(count):
        speed, track = rng.uniform(0, 600), math.radians(rng.uniform(0, 360))
        states.append(
            {
                "icao": rng.getrandbits(24),
                "callsign": "".join(rng.choices(letters, k=rng.randint(3, 8))),
                "lat": rng.uniform(-87, 87),
                "lon": rng.uniform(-180, 180),
                "alt": rng.uniform(-1000, 60000),
                "east": speed * math.sin(track),
                "north": speed * math.cos(track),
                "vrate": rng.uniform(-6000, 6000),
            }
        )
    return states


def _encoders(states: list[dict[str, float | int | str]]) -> dict[str, Callable[[], list[bytes]]]:
    def identification() -> list[bytes]:
        return [encode_identification(s["icao"], s["callsign"]) for s in states]  # type: ignore[arg-type]

    def position(odd: bool) -> Callable[[], list[bytes]]:
        def run() -> list[bytes]:
            return [
                encode_airborne_position(s["icao"], s["lat"], s["lon"], s["alt"], odd=odd)  # type: ignore[arg-type]
                for s in states
            ]

        return run

    def velocity() -> list[bytes]:
        return [
            encode_airborne_velocity(
                s["icao"],  # type: ignore[arg-type]
                east_kt=s["east"],  # type: ignore[arg-type]
                north_kt=s["north"],  # type: ignore[arg-type]
                vrate_fpm=s["vrate"],  # type: ignore[arg-type]
            )
            for s in states
        ]

    return {
        "identification": identification,
        "position, even": position(False),
        "position, odd": position(True),
        "velocity": velocity,
    }


def _seconds(job: Job) -> float:
    start = time.perf_counter()
    job()
    return time.perf_counter() - start


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as cpuinfo:
            for line in cpuinfo:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames-per-kind", type=int, default=20_000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--seed", type=int, default=1090)
    parser.add_argument("--json", type=Path, help="also write the key figures here (uavsim bench)")
    args = parser.parse_args(argv)

    states = _states(args.seed, args.frames_per_kind)
    rows = []
    total_encode = total_decode = 0.0
    for name, encode in _encoders(states).items():
        frames = encode()
        hexes = [frame.hex() for frame in frames]
        assert all(pyModeS.decode(h)["crc_valid"] for h in hexes[:1000])

        def decode(hexes: list[str] = hexes) -> list[pyModeS.Decoded]:
            return [pyModeS.decode(h) for h in hexes]

        # Interleaved, so a change of load on the machine hits both sides alike.
        encode_s = decode_s = math.inf
        for _ in range(args.repeat):
            encode_s = min(encode_s, _seconds(encode))
            decode_s = min(decode_s, _seconds(decode))
        rows.append((name, len(frames), len(frames) / encode_s, len(frames) / decode_s))
        total_encode += encode_s
        total_decode += decode_s
    count = len(states) * len(rows)
    rows.append(("all", count, count / total_encode, count / total_decode))

    print(f"{_cpu_model()}, {os.cpu_count()} logical CPUs, {platform.system()}")
    print(f"python {platform.python_version()}, pyModeS {pyModeS.__version__}")
    print(f"best of {args.repeat} interleaved runs, seed {args.seed}, one process")
    print()
    print(f"| {'message':<16} | {'frames':>7} | {'encode frames/s':>15} "
          f"| {'pyModeS decode frames/s':>23} | {'ratio':>5} |")  # fmt: skip
    print(f"|{'-' * 18}|{'-' * 8}:|{'-' * 16}:|{'-' * 24}:|{'-' * 6}:|")
    for name, frames_count, encode_rate, decode_rate in rows:
        print(
            f"| {name:<16} | {frames_count:>7} | {encode_rate:>15,.0f} "
            f"| {decode_rate:>23,.0f} | {encode_rate / decode_rate:>5.1f} |"
        )
    ratio = rows[-1][2] / rows[-1][3]
    print()
    print(f"encode / decode throughput ratio: {ratio:.2f}")
    if args.json:
        figure = {
            "figure": "ADS-B encode frames/s",
            "value": rows[-1][2],
            "baseline": f"pyModeS decode {rows[-1][3]:,.0f} frames/s",
            "ratio": ratio,
            "target": "ratio >= 1",
            "met": ratio >= 1.0,
        }
        args.json.write_text(json.dumps([figure]))
    return 0 if ratio >= 1.0 else 1


if __name__ == "__main__":
    sys.exit(main())
