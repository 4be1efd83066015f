"""LoS against channel loss and latency, over the showcase encounters and ring8.

Each point is one lockstep run of the scenario with the channel model set to
the given loss probability and fixed latency (plus 0.1 s jitter when the
latency is not 0), driven in process (scenarios/inprocess.py: the same cores and
the same frame timing as over Zenoh, so the same result, in a fraction of the
time). The baseline of each curve is the same scenario on a perfect channel,
in the same run.

    python bench/bench_channel.py [--scenarios ...] [--loss 0 0.1 ...] [--latency 0 0.5 ...]
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from scenarios.inprocess import run_in_process  # noqa: E402
from scenarios.schema import load_scenario, scenario_to_dict  # noqa: E402


def point(base: dict, loss: float, latency_s: float) -> tuple[int, float, str]:
    scenario = copy.deepcopy(base)
    scenario["adsb"].update(
        loss=loss, latency_s=latency_s, latency_jitter_s=0.1 if latency_s else 0.0
    )
    r = run_in_process(scenario)
    first = sorted({s[0] for s in r.strategies.values() if s})
    return len(r.los_pairs), r.min_separation_m, "/".join(first) or "-"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--scenarios",
        nargs="+",
        default=["showcase_speed", "showcase_heading", "showcase_compound", "ring8"],
    )
    parser.add_argument("--loss", nargs="+", type=float, default=[0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    parser.add_argument("--latency", nargs="+", type=float, default=[0.0, 0.25, 0.5, 1.0])
    parser.add_argument("--json", type=Path, help="also write the key figures here (uavsim bench)")
    args = parser.parse_args(argv)
    print("| scenario | loss | latency s | LoS pairs | min separation m | first strategies |")
    print("|---|---|---|---|---|---|")
    at_30_05 = []  # (scenario, LoS pairs) at 30 % loss and 0.5 s latency
    for name in args.scenarios:
        base = scenario_to_dict(load_scenario(REPO / "scenarios" / f"{name}.yaml"))
        points = [(loss, 0.0) for loss in args.loss] + [(0.0, lat) for lat in args.latency if lat]
        points.append((0.3, 0.5))
        for loss, latency in dict.fromkeys(points):
            los, min_sep, first = point(base, loss, latency)
            if (loss, latency) == (0.3, 0.5):
                at_30_05.append((name, los))
            print(
                f"| {name} | {loss:.2f} | {latency:.2f} | {los} | {min_sep:.0f} | {first} |",
                flush=True,
            )
    if args.json:
        los_total = sum(los for _, los in at_30_05)
        figure = {
            "figure": "LoS pairs at 30 % loss, 0.5 s latency",
            "value": los_total,
            "baseline": "perfect channel: see the table",
            "ratio": None,
            "target": f"0 over {', '.join(n for n, _ in at_30_05)}",
            "met": los_total == 0,
        }
        args.json.write_text(json.dumps([figure]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
