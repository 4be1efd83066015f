"""Per-track cost of a tracking tick: filterpy UKF per track vs the batched numpy UKF.

    python bench/bench_tracker.py [--tracks 1 10 50 100] [--repeat 5] [--seed 7]

One tick gives every track one measurement at its own time (a different ``dt`` per
track; positions and velocities on alternate ticks) and costs a predict, a gate test
and an update per track. Three ways, the same measurements, in the same run:

* filterpy: one ``uav_agent.tracking.Track`` (filterpy ``UnscentedKalmanFilter``) per
  track, ``track.update_position(...)`` per measurement (the reference);
* batched tracker: ``make_tracker("ukf-batched")``, ``update_position(icao, ...)`` per
  measurement, then ``flush()`` (what an agent does in a tick);
* batched core: ``BatchedUkf.step`` on the tick's arrays (the numpy floor).

Each figure is the best of ``--repeat`` runs, the three taking turns so that a change
in machine load hits all of them; BLAS is held to one thread. The final states of the
three are compared (they must agree to ``np.allclose``). Then the import time and RSS
growth of ``import uav_agent.tracking.batched`` vs ``import filterpy.kalman``, each in fresh
subprocesses after ``import numpy`` (median of ``--repeat``).

Exit status 1 if the batched tracker is not at least 10 times cheaper per track than
filterpy at 50 tracks (when 50 is among ``--tracks``).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import json
import platform
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np  # after the BLAS thread settings above: read when numpy loads

from uav_agent.motion import CT_POSITION_INDEX, CT_VELOCITY_INDEX, ct_transition
from uav_agent.tracking import BatchedUkf, FilterName, Kind, Track, TrackingConfig, make_tracker

TICK_S = 0.5
TARGET_RATIO_AT_50 = 10.0


@dataclass(frozen=True)
class Scenario:
    """Seeded measurements of ``n`` aircraft: a first fix, then one per track per tick."""

    first_t_s: np.ndarray  # (n,)
    first_p_m: np.ndarray  # (n, 3)
    t_s: np.ndarray  # (ticks, n)
    z: np.ndarray  # (ticks, n, 3): positions on even ticks, velocities on odd ones

    @property
    def n(self) -> int:
        return int(self.first_t_s.shape[0])

    @property
    def ticks(self) -> int:
        return int(self.t_s.shape[0])


def make_scenario(n: int, ticks: int, seed: int) -> Scenario:
    rng = np.random.default_rng(seed)
    heading = rng.uniform(0.0, 2 * np.pi, n)
    speed = rng.uniform(20.0, 200.0, n)
    x = np.column_stack(
        [
            rng.uniform(-2e4, 2e4, (n, 2)),
            speed * np.sin(heading),
            speed * np.cos(heading),
            rng.normal(0.0, 0.02, n),
            rng.uniform(100.0, 3000.0, n),
            rng.normal(0.0, 2.0, n),
        ]
    )
    pos, vel = list(CT_POSITION_INDEX), list(CT_VELOCITY_INDEX)
    t_now = rng.uniform(0.0, TICK_S, n)
    first_p = x[:, pos] + rng.normal(0.0, 1.0, (n, 3)) * [10.0, 10.0, 5.0]
    first_t = t_now.copy()
    t_all = np.empty((ticks, n))
    z_all = np.empty((ticks, n, 3))
    for k in range(ticks):
        t_next = (k + 1) * TICK_S + rng.uniform(0.0, TICK_S, n)
        for i in range(n):
            x[i] = ct_transition(x[i], float(t_next[i] - t_now[i]))
        t_now = t_next
        t_all[k] = t_now
        if k % 2 == 0:
            z_all[k] = x[:, pos] + rng.normal(0.0, 1.0, (n, 3)) * [10.0, 10.0, 5.0]
        else:
            z_all[k] = x[:, vel] + rng.normal(0.0, 0.5, (n, 3))
    return Scenario(first_t, first_p, t_all, z_all)


def _kind(k: int) -> Kind:
    return Kind.POSITION if k % 2 == 0 else Kind.VELOCITY


# Each runner: setup (untimed) returns the tick loop (timed) and a state getter.
Runner = Callable[[Scenario], tuple[Callable[[], None], Callable[[], np.ndarray]]]


def filterpy_runner(sc: Scenario) -> tuple[Callable[[], None], Callable[[], np.ndarray]]:
    tracks = [Track(float(sc.first_t_s[i]), sc.first_p_m[i]) for i in range(sc.n)]
    t_list, z_list = sc.t_s.tolist(), list(sc.z)

    def run() -> None:
        for k in range(sc.ticks):
            t_k, z_k = t_list[k], z_list[k]
            if k % 2 == 0:
                for track, t, z in zip(tracks, t_k, z_k, strict=True):
                    track.update_position(t, z)
            else:
                for track, t, z in zip(tracks, t_k, z_k, strict=True):
                    track.update_velocity(t, z)

    return run, lambda: np.array([t.x for t in tracks])


def batched_tracker_runner(sc: Scenario) -> tuple[Callable[[], None], Callable[[], np.ndarray]]:
    tracker = make_tracker(FilterName.UKF_BATCHED)
    icaos = list(range(0x100000, 0x100000 + sc.n))
    for i, icao in enumerate(icaos):
        tracker.update_position(icao, float(sc.first_t_s[i]), sc.first_p_m[i])
    t_list, z_list = sc.t_s.tolist(), list(sc.z)

    def run() -> None:
        for k in range(sc.ticks):
            t_k, z_k = t_list[k], z_list[k]
            update = tracker.update_position if k % 2 == 0 else tracker.update_velocity
            for icao, t, z in zip(icaos, t_k, z_k, strict=True):
                update(icao, t, z)
            tracker.flush()

    return run, lambda: np.array([tracker.tracks[i].x for i in icaos])


def batched_core_runner(sc: Scenario) -> tuple[Callable[[], None], Callable[[], np.ndarray]]:
    cfg = TrackingConfig()
    bank = BatchedUkf(cfg, capacity=sc.n)
    tracker = make_tracker(
        FilterName.UKF_BATCHED, config=cfg
    )  # only to build the first states like Track does
    slots = []
    for i in range(sc.n):
        tracker.update_position(i, float(sc.first_t_s[i]), sc.first_p_m[i])
        view = tracker.tracks[i]
        slots.append(bank.add(view.x, view.P, view.t_s))
    slot_array = np.array(slots)
    R = {Kind.POSITION: cfg.position_R, Kind.VELOCITY: cfg.velocity_R}

    def run() -> None:
        for k in range(sc.ticks):
            kind = _kind(k)
            bank.step(slot_array, sc.t_s[k], sc.z[k], R[kind], kind)

    return run, lambda: bank.x[slot_array].copy()


RUNNERS: dict[str, Runner] = {
    "filterpy": filterpy_runner,
    "batched tracker": batched_tracker_runner,
    "batched core": batched_core_runner,
}


def time_tracks(n: int, repeat: int, seed: int) -> tuple[dict[str, float], float]:
    """Best per-track cost of one tick (s) per runner, and the largest state difference."""
    ticks = max(20, min(400, 2000 // n))
    sc = make_scenario(n, ticks, seed)
    best = dict.fromkeys(RUNNERS, float("inf"))
    finals: dict[str, np.ndarray] = {}
    for _ in range(repeat):
        for name, runner in RUNNERS.items():
            run, state = runner(sc)
            t0 = time.perf_counter()
            run()
            elapsed = time.perf_counter() - t0
            best[name] = min(best[name], elapsed / (ticks * n))
            finals[name] = state()
    ref = finals["filterpy"]
    for name, x in finals.items():
        if not np.allclose(x, ref):
            raise AssertionError(f"{name} disagrees with filterpy at {n} tracks")
    diff = max(float(np.max(np.abs(x - ref))) for x in finals.values())
    return best, diff


_IMPORT_PROBE = """
import os, sys, time
import numpy
def rss():
    with open('/proc/self/statm') as f:
        return int(f.read().split()[1]) * os.sysconf('SC_PAGE_SIZE')
r0, t0 = rss(), time.perf_counter()
import {module}
t1, r1 = time.perf_counter(), rss()
heavy = sorted({{m.split('.')[0] for m in sys.modules}} & {{'filterpy', 'scipy', 'matplotlib'}})
print(t1 - t0, r1 - r0, ','.join(heavy) or '-')
"""


def time_imports(modules: Sequence[str], repeat: int) -> dict[str, tuple[float, float, str]]:
    """Median import time (s) and RSS growth (bytes) per module, fresh processes, taking turns."""
    samples: dict[str, list[tuple[float, float, str]]] = {m: [] for m in modules}
    for _ in range(repeat):
        for module in modules:
            out = subprocess.run(
                [sys.executable, "-c", _IMPORT_PROBE.format(module=module)],
                capture_output=True,
                text=True,
                check=True,
            ).stdout.split()
            samples[module].append((float(out[0]), float(out[1]), out[2]))
    return {
        m: (
            statistics.median(s[0] for s in v),
            statistics.median(s[1] for s in v),
            v[-1][2],
        )
        for m, v in samples.items()
    }


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--tracks", type=int, nargs="+", default=[1, 10, 50, 100])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--json", type=Path, help="also write the key figures here (uavsim bench)")
    args = parser.parse_args(argv)

    import filterpy

    load0 = os.getloadavg()[0]
    print(
        f"# {_cpu_model()}, {os.cpu_count()} logical CPUs, {platform.system()}; "
        f"Python {platform.python_version()}, numpy {np.__version__}, "
        f"filterpy {filterpy.__version__}; BLAS threads {os.environ['OPENBLAS_NUM_THREADS']}"
    )
    print(f"# {time.strftime('%Y-%m-%d')}, repeat {args.repeat}, seed {args.seed}")
    print()
    print("| tracks | filterpy us/track | batched tracker us/track | batched core us/track "
          "| ratio filterpy / batched tracker | ratio filterpy / core |")  # fmt: skip
    print("|-------:|------------------:|-------------------------:|----------------------:"
          "|---------------------------------:|----------------------:|")  # fmt: skip
    ratios: dict[int, float] = {}
    per_track_us: dict[int, tuple[float, float]] = {}
    max_diff = 0.0
    for n in args.tracks:
        best, diff = time_tracks(n, args.repeat, args.seed)
        max_diff = max(max_diff, diff)
        ref, bat, core = (best[k] * 1e6 for k in ("filterpy", "batched tracker", "batched core"))
        ratios[n] = ref / bat
        per_track_us[n] = (ref, bat)
        print(
            f"| {n:6d} | {ref:17.1f} | {bat:24.1f} | {core:21.1f} "
            f"| {ref / bat:32.1f} | {ref / core:21.1f} |",
            flush=True,
        )
    print()
    print(f"Largest |x batched - x filterpy| over the final states: {max_diff:.3g}")
    print()
    imports = time_imports(["uav_agent.tracking.batched", "filterpy.kalman"], args.repeat)
    print("| import (after numpy)    | time ms | RSS growth MB | heavy modules loaded |")
    print("|-------------------------|--------:|--------------:|----------------------|")
    for module, (t, rss, heavy) in imports.items():
        print(f"| `{module}` | {t * 1e3:7.0f} | {rss / 2**20:13.1f} | {heavy} |")
    print()
    print(f"# load average {load0:.1f} at start, {os.getloadavg()[0]:.1f} at end")
    if args.json and 50 in ratios:
        figure = {
            "figure": "batched UKF us/track at 50 tracks",
            "value": per_track_us[50][1],
            "baseline": f"filterpy {per_track_us[50][0]:.0f} us/track",
            "ratio": ratios[50],
            "target": f"filterpy / batched >= {TARGET_RATIO_AT_50:g}",
            "met": ratios[50] >= TARGET_RATIO_AT_50,
        }
        args.json.write_text(json.dumps([figure]))
    if 50 in ratios:
        print(f"**Per-track cost ratio at 50 tracks: {ratios[50]:.1f}x** (target >= 10x)")
        return 0 if ratios[50] >= TARGET_RATIO_AT_50 else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
