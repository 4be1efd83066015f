"""`uavsim compare`: methods side by side, through the real command line."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def compare(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "scenarios.cli", "compare", *args],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=900,
    )


def test_no_resolution_loses_separation_and_the_paper_keeps_it_whatever_the_workers():
    one = compare("head_on", "--methods", "none,paper", "--workers", "1", "--json")
    two = compare("head_on", "--methods", "none,paper", "--workers", "2", "--json")
    assert one.returncode == 0, one.stderr
    assert one.stdout == two.stdout, "the table does not depend on the worker count"
    rows = {r["method"]: r for r in map(json.loads, one.stdout.splitlines())}
    assert rows["none"]["los_pairs"] == 1 and rows["none"]["min_separation_m"] < 1000.0
    assert rows["paper"]["los_pairs"] == 0 and rows["paper"]["min_separation_m"] > 1100.0
    assert rows["paper"]["advisories"] == 2 and rows["paper"]["arrived"] == 2


def test_an_unknown_method_exits_2_naming_the_allowed_ones():
    proc = compare("head_on", "--methods", "paper,bluesky")
    assert proc.returncode == 2
    assert "allowed: none, paper" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_an_unknown_scenario_exits_2():
    proc = compare("no_such_scenario")
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
