"""Every library scenario gives the results recorded before the house was rebuilt.

Behaviour must not change while the code moves: for each scenario the real distributed
``uavsim run`` (lockstep, so its results are a pure function of the file and its seed)
must write the same ``summary.json`` (wall-clock time aside) and ``events.jsonl``, byte
for byte, and a ``trajectories.csv`` with the same SHA-256, as recorded in
``tests/golden/<platform>/<name>/`` by ``tests/golden/record.py``. A change that moves
results on purpose re-records them in the same commit and says why.

The platform is the floating-point one (``record.platform_key()``: ``x86-64-v4`` with
AVX-512, ``x86-64-v3`` with AVX2): numpy's and OpenBLAS's kernels round differently in the
last bit from one to the other, so each has its own reference, recorded from the same
code. On a platform without one, the comparisons skip and say how to record it.
"""

from __future__ import annotations

import difflib
import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
GOLDEN = REPO / "tests" / "golden"
sys.path.insert(0, str(GOLDEN))
from record import (  # noqa: E402
    comparable_summary,
    digest,
    platform_key,
    recorded,
    reference_dir,
)

QUICK = [
    "head_on",
    "showcase_speed",
    "showcase_heading",
    "showcase_compound",
    "showcase_heading_pair",
    "paper_speed",
    "paper_heading",
    "paper_compound",
    "tracking_5_1",
]
LONG = ["ring8", "ring8_dense", "converging20"]


def test_every_scenario_of_the_house_rebuild_has_a_golden_record_on_each_platform() -> None:
    """The library as it was when the records were made; scenarios added later are not here."""
    library = {p.stem for p in (REPO / "scenarios").glob("*.yaml")}
    platforms = sorted(p.name for p in GOLDEN.iterdir() if p.is_dir() and recorded(p.name))
    assert platforms == ["x86-64-v3", "x86-64-v4"]
    for platform in platforms:
        assert recorded(platform) == set(QUICK) | set(LONG), platform
        assert recorded(platform) <= library


def _reference(name: str) -> Path:
    folder = reference_dir(name)
    if not (folder / "summary.json").is_file():
        pytest.skip(
            f"no reference results for the floating-point platform {platform_key()}: record"
            " them with `python tests/golden/record.py` from a commit whose results are known"
        )
    return folder


def _diff(expected: str, got: str, name: str) -> str:
    lines = difflib.unified_diff(
        expected.splitlines(), got.splitlines(), f"golden/{name}", "this run", lineterm="", n=1
    )
    return "\n".join(list(lines)[:40])


@pytest.mark.parametrize("name", QUICK + [pytest.param(n, marks=pytest.mark.slow) for n in LONG])
def test_scenario_results_are_unchanged(name: str, tmp_path: Path) -> None:
    gold = _reference(name)
    out = tmp_path / name
    proc = subprocess.run(
        [sys.executable, "-m", "scenarios.cli", "run", f"scenarios/{name}.yaml", "--out", out],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=1200,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    expected, got = (gold / "summary.json").read_text(), comparable_summary(out / "summary.json")
    assert got == expected, "summary.json differs:\n" + _diff(expected, got, "summary.json")
    expected, got = (gold / "events.jsonl").read_text(), (out / "events.jsonl").read_text()
    assert got == expected, "events.jsonl differs:\n" + _diff(expected, got, "events.jsonl")
    assert digest(out / "trajectories.csv") == json.loads(
        (gold / "trajectories.json").read_text()
    ), "trajectories.csv differs from the recorded one"


@pytest.mark.parametrize("name", QUICK)
def test_the_in_process_driver_scores_a_run_as_the_distributed_one(name: str) -> None:
    """summarise_in_process gives the distributed run's summary.json byte for byte.

    In process the agents' trackers share one batched bank (TrackerPool), which these
    runs check changes nothing (tests/uav_agent/test_tracker_pool.py does it for four
    trackers with gate rejections, re-initialisations and timeouts).
    """
    from scenarios.inprocess import summarise_in_process
    from scenarios.schema import load_scenario

    summary = summarise_in_process(load_scenario(REPO / "scenarios" / f"{name}.yaml"))
    summary.pop("wall_time_s")
    got = json.dumps(summary, indent=1, sort_keys=True) + "\n"
    expected = (_reference(name) / "summary.json").read_text()
    assert got == expected, "in-process summary differs:\n" + _diff(expected, got, "summary.json")
