"""Lockstep speed: simulated seconds per wall second of whole distributed runs.

For each scenario it runs `uavsim run` (real processes, real Zenoh on loopback,
the lockstep clock) and, in the same invocation, the baseline: the same agent
cores driven in one process with frames handed over directly (no Zenoh, no
processes, the same per-step work). The ratio distributed / in-process says
what the distribution costs on this machine, independent of how fast the
machine is today; simulated / wall says how far ahead of real time it runs.

    python bench/bench_lockstep.py [--scenarios paper_heading ring8] [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from scenarios.inprocess import run_in_process  # noqa: E402
from scenarios.schema import load_scenario, scenario_to_dict  # noqa: E402

TARGET_X_RT = {"paper_heading": 200, "ring8": 50}  # issue 7


def in_process(scenario_path: Path) -> tuple[float, float, int]:
    """Drive every core of the scenario in this process: (sim s, wall s, steps)."""
    result = run_in_process(scenario_to_dict(load_scenario(scenario_path)))
    return result.sim_time_s, result.wall_time_s, result.steps


def distributed(scenario_path: Path, out_dir: Path) -> tuple[float, float]:
    """`uavsim run` in lockstep: (sim s, wall s of the stepping, from summary.json)."""
    t0 = time.perf_counter()
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "scenarios.cli",
            "run",
            str(scenario_path),
            "--out",
            str(out_dir),
            "--quiet",
        ],
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    wall_total = time.perf_counter() - t0
    if proc.returncode not in (0, 1):
        raise SystemExit(
            f"run of {scenario_path} failed ({proc.returncode}): {proc.stderr[-2000:]}"
        )
    summary = json.loads((out_dir / "summary.json").read_text())
    print(f"  ({scenario_path.stem}: whole command {wall_total:.1f} s incl. start-up and report)")
    return float(summary["sim_time_s"]), float(summary["wall_time_s"])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--scenarios", nargs="+", default=["paper_heading", "ring8"])
    parser.add_argument("--out", type=Path, help="keep the runs here (default: a temporary folder)")
    parser.add_argument("--json", type=Path, help="also write the key figures here (uavsim bench)")
    args = parser.parse_args(argv)
    out_root = args.out or Path(tempfile.mkdtemp(prefix="bench_lockstep_"))
    rows = []
    for name in args.scenarios:
        path = REPO / "scenarios" / f"{name}.yaml"
        sim_b, wall_b, steps = in_process(path)
        sim_d, wall_d = distributed(path, out_root / name)
        rows.append(
            (name, steps, sim_b / wall_b, sim_d / wall_d, (sim_d / wall_d) / (sim_b / wall_b))
        )
    print(f"machine: {os.cpu_count()} cores; load average {os.getloadavg()[0]:.1f}")
    head = ("scenario", "steps", "in-process x RT", "distributed x RT", "ratio")
    print(f"{head[0]:16s} {head[1]:>7s} {head[2]:>16s} {head[3]:>17s} {head[4]:>6s}")
    for name, steps, base, dist, ratio in rows:
        print(f"{name:16s} {steps:7d} {base:16.1f} {dist:17.1f} {ratio:6.2f}")
    if args.json:
        figures = [
            {
                "figure": f"lockstep {name}, x real time",
                "value": dist,
                "baseline": f"in one process {base:.0f}x",
                "ratio": ratio,
                "target": f">= {TARGET_X_RT.get(name, 1)}x real time",
                "met": dist >= TARGET_X_RT.get(name, 1),
            }
            for name, steps, base, dist, ratio in rows
        ]
        args.json.write_text(json.dumps(figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
