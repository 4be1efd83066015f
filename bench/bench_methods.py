"""Per-call cost of the baseline resolutions (MVP, ORCA) and the cooperative method
against the paper's method.

    python bench/bench_methods.py [--intruders 20] [--geometries 50] [--repeat 5] [--seed 3]

The same seeded geometries for all three: own at the origin flying north, ``--intruders``
intruders around it within a few kilometres, most of them converging on it. Per geometry
one call of each:

* paper: ``uav_agent.resolution.resolve`` called as ``uav_agent.guidance`` calls it
  (the intruders within reach during the look-ahead; whole cones, look-ahead inf; speed,
  heading, compound priority; the manoeuvre box);
* mvp: ``uav_agent.resolution.mvp.mvp_resolve`` (combined mode, same box and radius, look-ahead);
* orca: ``uav_agent.resolution.orca.orca_velocity`` (preferred velocity = current, tau = look-ahead,
  same box);
* cooperative: ``CooperativeResolver.steer`` as the guidance calls it at every tick of a
  resolution (every intruder cooperating, preferred and previous velocity = current; a
  tick whose box around the goal is closed solves a second time, around the flown velocity).

Each figure is the best of ``--repeat`` passes over all geometries (the methods taking
turns, so that a change in machine load hits all of them); BLAS is held to one thread.
``--json`` writes one figure per baseline: its microseconds per call, the paper method's as
the baseline, and the ratio baseline / paper (target: no dearer than the paper's method).
Exit status 1 if a baseline is dearer. The cooperative method is the paper's solution on
other cones, so it has no such target: its figure is printed, not judged.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import json
import math
import platform
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np  # after the BLAS thread settings above: read when numpy loads

from uav_agent.detection import Intruder, IntruderSet
from uav_agent.resolution import CooperativeResolver, ResolverConfig, resolve
from uav_agent.resolution.mvp import MvpMode, detect_state_based, mvp_resolve
from uav_agent.resolution.orca import orca_velocity

RADIUS_M = 100.0
MARGIN = 1.05
LOOKAHEAD_S = 60.0
DV_MAX_MPS = 28.0
DHEADING_MAX_RAD = math.pi / 4
TARGET_RATIO = 1.0


@dataclass(frozen=True)
class Geometry:
    """Own state and n intruders (x east, y north), m and m/s."""

    p_own: np.ndarray  # (2,)
    v_own: np.ndarray  # (2,)
    p_int: np.ndarray  # (n, 2)
    v_int: np.ndarray  # (n, 2)


def make_geometries(count: int, n: int, seed: int) -> list[Geometry]:
    """Seeded geometries; about half the intruders are aimed near own's path ahead."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        v_own = np.array([0.0, float(rng.uniform(10.0, 30.0))])
        t_meet = rng.uniform(15.0, 90.0, n)
        meet = np.column_stack([rng.normal(0.0, RADIUS_M, n), v_own[1] * t_meet])
        speed = rng.uniform(10.0, 30.0, n)
        heading = rng.uniform(0.0, 2.0 * math.pi, n)
        v_int = np.column_stack([speed * np.sin(heading), speed * np.cos(heading)])
        aimed = meet - v_int * t_meet[:, None]
        scattered = rng.uniform(-4000.0, 4000.0, (n, 2))
        p_int = np.where((rng.random(n) < 0.5)[:, None], aimed, scattered)
        out.append(Geometry(np.zeros(2), v_own, p_int, v_int))
    return out


def call_paper(g: Geometry) -> object:
    # as uav_agent.guidance: only the intruders that could come within reach during the
    # look-ahead, against whole cones (look-ahead inf)
    speed_bound = float(np.hypot(*g.v_own)) + DV_MAX_MPS
    reach = RADIUS_M * MARGIN + (speed_bound + np.hypot(g.v_int[:, 0], g.v_int[:, 1])) * LOOKAHEAD_S
    near = np.hypot(*(g.p_int - g.p_own).T) < reach
    return resolve(
        g.p_own,
        g.v_own,
        list(zip(g.p_int[near], g.v_int[near], strict=True)),
        radius_m=RADIUS_M,
        dv_max_mps=DV_MAX_MPS,
        dheading_max_rad=DHEADING_MAX_RAD,
        k1=0.4,
        k2=0.6,
        cost="paper",
        margin=MARGIN,
        lookahead_s=math.inf,
        priority=("speed", "heading", "compound"),
    )


def call_mvp(g: Geometry) -> object:
    return mvp_resolve(
        g.p_own,
        g.v_own,
        g.p_int,
        g.v_int,
        radius_m=RADIUS_M,
        lookahead_s=LOOKAHEAD_S,
        margin=MARGIN,
        mode=MvpMode.COMBINED,
        dv_max_mps=DV_MAX_MPS,
        dheading_max_rad=DHEADING_MAX_RAD,
    )


def call_orca(g: Geometry) -> object:
    s = float(np.hypot(*g.v_own))
    return orca_velocity(
        g.p_own,
        g.v_own,
        g.v_own,
        g.p_int,
        g.v_int,
        radius_m=RADIUS_M * MARGIN,
        tau_s=LOOKAHEAD_S,
        speed_max_mps=s + DV_MAX_MPS,
        dv_max_mps=DV_MAX_MPS,
        dheading_max_rad=DHEADING_MAX_RAD,
    )


COOPERATIVE = CooperativeResolver(
    ResolverConfig(
        radius_m=RADIUS_M,
        lookahead_s=LOOKAHEAD_S,
        dv_max_mps=DV_MAX_MPS,
        dheading_max_rad=DHEADING_MAX_RAD,
        margin=MARGIN,
    )
)


def call_cooperative(g: Geometry) -> object:
    intruders = IntruderSet.of(
        [
            Intruder(0x100 + k, (float(p[0]), float(p[1])), (float(v[0]), float(v[1])), 0.0, 0.0)
            for k, (p, v) in enumerate(zip(g.p_int, g.v_int, strict=True))
        ]
    )
    cooperating = frozenset(i.icao for i in intruders.intruders)
    return COOPERATIVE.steer(
        g.p_own, g.v_own, g.v_own, intruders, cooperative=cooperating, v_prev_mps=g.v_own
    )


METHODS: dict[str, Callable[[Geometry], object]] = {
    "paper": call_paper,
    "mvp": call_mvp,
    "orca": call_orca,
    "cooperative": call_cooperative,
}


def time_methods(geometries: Sequence[Geometry], repeat: int) -> dict[str, float]:
    """Best seconds per call of each method over ``repeat`` passes, methods taking turns."""
    best = dict.fromkeys(METHODS, math.inf)
    for _ in range(repeat):
        for name, fn in METHODS.items():
            t0 = time.perf_counter()
            for g in geometries:
                fn(g)
            best[name] = min(best[name], (time.perf_counter() - t0) / len(geometries))
    return best


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--intruders", type=int, default=20)
    parser.add_argument("--geometries", type=int, default=50)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--seed", type=int, default=3)
    parser.add_argument("--json", type=Path, help="also write the key figures here (uavsim bench)")
    args = parser.parse_args(argv)
    if args.intruders < 1 or args.geometries < 1 or args.repeat < 1:
        parser.error("--intruders, --geometries and --repeat must be >= 1")

    geometries = make_geometries(args.geometries, args.intruders, args.seed)
    in_conflict = [
        int(
            detect_state_based(
                g.p_own, g.v_own, g.p_int, g.v_int, radius_m=RADIUS_M, lookahead_s=LOOKAHEAD_S
            ).in_conflict.sum()
        )
        for g in geometries
    ]
    for fn in METHODS.values():  # warm-up (imports, caches)
        fn(geometries[0])
    load0 = os.getloadavg()[0]
    print(
        f"# {platform.processor() or platform.machine()}, {os.cpu_count()} logical CPUs, "
        f"{platform.system()}; Python {platform.python_version()}, numpy {np.__version__}; "
        f"BLAS threads {os.environ['OPENBLAS_NUM_THREADS']}"
    )
    print(
        f"# {time.strftime('%Y-%m-%d')}, {args.geometries} geometries x {args.intruders} "
        f"intruders, repeat {args.repeat}, seed {args.seed}; intruders in conflict per "
        f"geometry (look-ahead {LOOKAHEAD_S:g} s): mean {np.mean(in_conflict):.1f}, "
        f"max {max(in_conflict)}"
    )
    print()
    best = time_methods(geometries, args.repeat)
    paper_us = best["paper"] * 1e6
    print("| method      | us/call | ratio to paper |")
    print("|-------------|--------:|---------------:|")
    for name, sec in best.items():
        print(f"| {name:<11} | {sec * 1e6:7.1f} | {sec * 1e6 / paper_us:14.3f} |")
    print()
    print(f"# load average {load0:.1f} at start, {os.getloadavg()[0]:.1f} at end")
    figures = []
    for name in ("mvp", "orca"):
        us = best[name] * 1e6
        ratio = us / paper_us
        figures.append(
            {
                "figure": f"{name} us/call at {args.intruders} intruders",
                "value": us,
                "baseline": f"paper resolve {paper_us:.0f} us/call",
                "ratio": ratio,
                "target": f"{name} / paper <= {TARGET_RATIO:g}",
                "met": ratio <= TARGET_RATIO,
            }
        )
    if args.json:
        args.json.write_text(json.dumps(figures))
    return 0 if all(f["met"] for f in figures) else 1


if __name__ == "__main__":
    sys.exit(main())
