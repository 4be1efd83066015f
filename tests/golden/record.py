"""Record the reference results of the scenario library (what test_golden.py compares with).

Run from the repository root, only when a change of behaviour is intended and explained
in its commit (the house rebuild recorded these before it moved anything)::

    python tests/golden/record.py              # every scenario recorded here already
    python tests/golden/record.py head_on ring8

For each scenario it runs the real distributed ``uavsim run`` and keeps, under
``tests/golden/<platform>/<name>/``: ``summary.json`` without its wall-clock field,
``events.jsonl`` as written, and the SHA-256 and size of ``trajectories.csv`` (megabytes
for the larger scenarios, so its digest stands in for it).

``<platform>`` is the floating-point platform (:func:`platform_key`): numpy and OpenBLAS
pick their SIMD kernels by CPU, and an AVX-512 machine and an AVX2 machine round the same
sums differently in the last bit, which moves a separation by a millimetre and, in the
long crowds, more. Results are a pure function of the file, the seed and the platform;
each platform has its own reference, recorded from the same code. A platform without
one skips the comparison and says how to record it.
"""

from __future__ import annotations

import functools
import hashlib
import json
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
GOLDEN = Path(__file__).resolve().parent
WALL_CLOCK_FIELDS = ("wall_time_s",)


@functools.cache
def platform_key() -> str:
    """The floating-point platform: the machine and the widest x86-64 level numpy uses.

    ``x86-64-v4`` (AVX-512) and ``x86-64-v3`` (AVX2 + FMA) are the two seen here; any other
    machine is named by ``platform.machine()``.
    """
    import platform

    from numpy._core._multiarray_umath import __cpu_features__ as features

    machine = platform.machine()
    if machine not in ("x86_64", "AMD64"):
        return machine
    for level in ("X86_V4", "X86_V3", "X86_V2"):
        if features.get(level):
            return "x86-64-" + level[-2:].lower()
    return "x86-64"


def platform_dir(platform: str | None = None) -> Path:
    """Where the reference results for ``platform`` (default: this one) are."""
    return GOLDEN / (platform or platform_key())


def reference_dir(name: str, platform: str | None = None) -> Path:
    """Where the reference results of scenario ``name`` for ``platform`` (default: this one) are."""
    return platform_dir(platform) / name


def reference_summary(name: str) -> dict[str, object]:
    """The recorded summary of ``name``: this platform's, else the first recorded
    (``x86-64-v4``): for tests that read facts of a run which no rounding moves."""
    path = reference_dir(name) / "summary.json"
    if not path.is_file():
        path = reference_dir(name, "x86-64-v4") / "summary.json"
    return dict(json.loads(path.read_text()))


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


def recorded(platform: str | None = None) -> set[str]:
    """The scenarios with a reference for ``platform`` (default: this one)."""
    folder = platform_dir(platform)
    if not folder.is_dir():
        return set()
    return {p.name for p in folder.iterdir() if (p / "summary.json").is_file()}


def main(argv: list[str]) -> int:
    every = set().union(*(recorded(p.name) for p in GOLDEN.iterdir() if p.is_dir()))
    names = argv or sorted(every)
    print(f"recording for the platform {platform_key()}")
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
            keep(out, reference_dir(name))
            print(f"{name}: recorded")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
