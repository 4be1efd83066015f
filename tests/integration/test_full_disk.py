"""A full disk: `uavsim run --out` on a tiny file system (a tmpfs) that fills up.

Each case runs the real `uavsim run` (real agent processes, real Zenoh) in a private
mount namespace (`unshare -rm`), with `--out` on a tmpfs mounted there: nothing
leaks to the machine and the mount goes away with the namespace, whatever happens.
Before the namespace ends, the output folder is copied out for the checks.

- The disk fills during the run (the journal, written as the run goes, is what
  grows): the run stops at once and cleanly, exit 4, one line naming the file and
  the error; every journal line but perhaps a cut last one is whole JSON, and the
  records in it are complete up to where the run stopped.
- The disk fills while the results are written at the end: exit 4, the files written
  before are whole (JSON parses, every CSV row is complete), the one that did not fit
  is absent, no partial file is left.
- The disk is full before the run: exit 2 and one line before anything starts.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _namespaces_work() -> bool:
    if shutil.which("unshare") is None:
        return False
    probe = subprocess.run(
        ["unshare", "-rm", "sh", "-c", "mount -t tmpfs -o size=64k tmpfs /mnt"],
        capture_output=True,
    )
    return probe.returncode == 0


pytestmark = pytest.mark.skipif(
    not _namespaces_work(), reason="cannot mount a tmpfs in a private mount namespace here"
)


def run_on_tmpfs(
    tmp_path: Path, size: str, *run_args: str, fill: bool = False
) -> tuple[int, list[str], Path]:
    """`uavsim run head_on --out <tmpfs>/run ...` on a tmpfs of `size`; returns the
    exit code, the stderr lines and a copy of the output folder."""
    mnt, copy = tmp_path / "mnt", tmp_path / "copy"
    mnt.mkdir()
    fill_cmd = f"dd if=/dev/zero of={mnt}/filler bs=4k 2>/dev/null; " if fill else ""
    script = (
        f"mount -t tmpfs -o size={size} tmpfs {mnt} && {fill_cmd}"
        f"{sys.executable} -m scenarios.cli run head_on --out {mnt}/run --quiet "
        + " ".join(run_args)
        + f"; echo rc=$? >&3; if [ -d {mnt}/run ]; then cp -a {mnt}/run {copy}; fi"
    )
    done = subprocess.run(
        ["unshare", "-rm", "bash", "-c", f"exec 3>{tmp_path / 'rc'}; {script}"],
        capture_output=True,
        text=True,
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        timeout=180,
    )
    rc_text = (tmp_path / "rc").read_text().strip()
    assert rc_text.startswith("rc="), (rc_text, done.stderr[-2000:])
    return int(rc_text[3:]), done.stderr.splitlines(), copy


def _journal_lines(path: Path) -> list[dict]:
    """The whole JSON lines of a journal; only the last line may be cut short."""
    lines = path.read_text().split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    records = []
    for i, line in enumerate(lines):
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError:
            assert i == len(lines) - 1, f"line {i + 1} of {len(lines)} is not whole JSON"
    return records


def test_disk_full_mid_run_stops_cleanly_with_the_journal_kept(tmp_path: Path) -> None:
    # head_on's journal grows ~7 kB per simulated second: 512 KiB fill up at t ~ 70 s
    # of the 340 s run.
    rc, stderr, out = run_on_tmpfs(tmp_path, "512k")
    assert rc == 4, stderr
    assert not any("Traceback" in line for line in stderr), stderr
    assert len(stderr) == 1, stderr
    line = stderr[0]
    assert line.startswith(f"uavsim run: --out: {tmp_path}/mnt/run/journal.jsonl: cannot write: ")
    assert "No space left on device" in line and "the run was stopped at t=" in line
    stopped_at_s = float(line.split("stopped at t=")[1].split(" s")[0])
    assert 10.0 < stopped_at_s < 300.0  # mid-run, not at the end

    records = _journal_lines(out / "journal.jsonl")
    truth_t: dict[str, set[float]] = {}
    for r in records:
        if r["kind"] == "truth":
            for a in r["aircraft"]:
                truth_t.setdefault(a["id"], set()).add(round(r["t_s"], 6))
    # both UAVs' truth at every step from 0 up to some point near the stop: nothing
    # before the failure is missing
    assert set(truth_t) == {"west", "east"}
    for aircraft_id, times in truth_t.items():
        last = max(times)
        assert last > 0.8 * stopped_at_s - 5.0, aircraft_id
        steps = round(last / 0.1)
        assert times >= {round(k * 0.1, 6) for k in range(steps)}, aircraft_id
    # the scenario and the process configurations written before the run are whole
    assert json.loads((out / "scenario.json").read_text())["name"] == "head_on"
    # nothing else was written, and no partial file is left
    leftovers = {p.name for p in out.iterdir()} - {"journal.jsonl", "scenario.json"}
    assert leftovers <= {"config", "logs"}, leftovers


def test_disk_full_while_writing_results_keeps_every_file_written_whole(tmp_path: Path) -> None:
    # A 20 s run journals ~140 kB; 300 KiB leave room for some of the results
    # (~320 kB in all), not for every one.
    rc, stderr, out = run_on_tmpfs(tmp_path, "300k", "--duration-s", "20")
    assert rc == 4, stderr
    assert len(stderr) == 1 and "Traceback" not in stderr[0], stderr
    prefix = f"uavsim run: --out: {tmp_path}/mnt/run/"
    assert stderr[0].startswith(prefix) and "No space left on device" in stderr[0]
    failed = stderr[0][len(prefix) :].split(":")[0]
    assert "the run reached t=20.0 s" in stderr[0]
    names = {p.name for p in out.iterdir()}
    assert failed not in names
    assert not [n for n in names if "partial" in n], names
    # the journal fitted: the whole run is in it
    assert _journal_lines(out / "journal.jsonl")[-1]["kind"] in ("final", "truth", "events")
    if "summary.json" in names:
        summary = json.loads((out / "summary.json").read_text())
        assert summary["los_count"] == 0 and summary["faults"] == []
    for name in ("trajectories.csv", "tracks.csv"):
        if name in names:
            rows = list(csv.reader((out / name).open()))
            assert rows and all(len(r) == len(rows[0]) for r in rows), name
    if "events.jsonl" in names:
        for line in (out / "events.jsonl").read_text().splitlines():
            json.loads(line)
    for name in ("trajectories.png", "separation.png"):
        if name in names:
            assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    assert "summary.json" in names  # the first output is small: it always fits


def test_disk_already_full_is_exit_2_before_the_run(tmp_path: Path) -> None:
    rc, stderr, out = run_on_tmpfs(tmp_path, "256k", fill=True)
    assert rc == 2
    assert stderr == [
        f"uavsim run: --out: {tmp_path}/mnt/run: cannot write there: no space left on the device"
    ]
    assert not out.exists()  # the check leaves nothing behind
