"""Record the reference results of the scenario library (what test_golden.py compares with).

Run from the repository root, only when a change of behaviour is intended and explained
in its commit (the house rebuild recorded these before it moved anything)::

    python tests/golden/record.py              # every scenario recorded here already
    python tests/golden/record.py head_on ring8

For each scenario it runs the real distributed ``uavsim run`` and keeps, under
``tests/golden/<name>/``: ``summary.json`` without its wall-clock field, ``events.jsonl``
as written, and the SHA-256 and size of ``trajectories.csv`` (megabytes for the larger
scenarios, so its digest stands in for it).
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
GOLDEN = Path(__file__).resolve().parent
WALL_CLOCK_FIELDS = ("wall_time_s",)


def comparable_summary(path: Path) -> str:
    summary = json.loads(path.read_text())
    for name in WALL_CLOCK_FIELDS:
        summary.pop(name, None)
    return json.dumps(summary, indent=1, sort_keys=True) + "\n"


def digest(path: Path) -> dict[str, object]:
    data = path.read_bytes()
    return {"sha256": hashlib.sha256(data).hexdigest(), "bytes": len(data)}


def keep(run_dir: Path, into: Path) -> None:
    into.mkdir(parents=True, exist_ok=True)
    (into / "summary.json").write_text(comparable_summary(run_dir / "summary.json"))
    (into / "events.jsonl").write_bytes((run_dir / "events.jsonl").read_bytes())
    (into / "trajectories.json").write_text(
        json.dumps(digest(run_dir / "trajectories.csv"), indent=1) + "\n"
    )


def main(argv: list[str]) -> int:
    names = argv or sorted(p.name for p in GOLDEN.iterdir() if (p / "summary.json").is_file())
    for name in names:
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / name
            proc = subprocess.run(
                [
                    sys.executable,
                    "-m",
                    "scenarios.cli",
                    "run",
                    f"scenarios/{name}.yaml",
                    "--out",
                    out,
                ],
                cwd=REPO,
                capture_output=True,
                text=True,
            )
            if proc.returncode != 0:
                print(f"{name}: uavsim run exited {proc.returncode}\n{proc.stderr}")
                return 1
            keep(out, GOLDEN / name)
            print(f"{name}: recorded")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
