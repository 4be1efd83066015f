"""`uavsim campaign`: specs, resumable runs, determinism across workers and Dask, rerun."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from scenarios.campaign import cli
from scenarios.campaign.runner import pool_executor, read_rows, run_campaign
from scenarios.campaign.spec import SpecError, load_spec, parse_spec, plan

SPEC = """\
name: tiny
seed: 3
families:
  - {family: pairwise, count: 2, params: {step_s: 1.0}}
methods: [none, cooperative]
channels: [{name: perfect}, {name: lossy, loss: 0.3, latency_s: 0.5}]
"""


def _spec(tmp_path: Path, text: str = SPEC) -> Path:
    path = tmp_path / "spec.yaml"
    path.write_text(text)
    return path


# ---------------------------------------------------------------------------- spec


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("name: x\nfamilies: [{family: nope}]\n", "families[0].family"),
        ("name: x\nfamilies: [{family: pairwise, count: 0}]\n", "families[0].count"),
        ("name: x\nfamilies: [{family: pairwise, colour: red}]\n", "families[0].colour"),
        ("name: x\nfamilies: [{family: pairwise}]\nmethods: [paper, magic]\n", "methods[1]"),
        ("name: x\nfamilies: [{family: pairwise, params: {nope: 1}}]\n", "families[0].params"),
        ("name: x\nfamilies: []\n", "families"),
        ("families: [{family: pairwise}]\n", "name"),
        ("name: x\nfamilies: [{family: pairwise}, {family: pairwise}]\n", "families[1].label"),
    ],
)
def test_a_bad_spec_names_file_and_field(tmp_path: Path, text: str, field: str) -> None:
    path = _spec(tmp_path, text)
    with pytest.raises(SpecError) as err:
        load_spec(path)
    message = str(err.value)
    assert str(path) in message and field in message
    assert "\n" not in message


def test_a_bad_spec_exits_2_with_one_line(tmp_path: Path) -> None:
    path = _spec(tmp_path, "name: x\nfamilies: [{family: nope}]\n")
    proc = subprocess.run(
        [sys.executable, "-m", "scenarios.cli", "campaign", str(path), "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "families[0].family" in lines[0] and "Traceback" not in proc.stderr


def test_the_campaign_is_the_product_of_geometries_methods_and_channels() -> None:
    spec = parse_spec(
        {
            "name": "p",
            "families": [
                {"family": "super", "sweep": {"n": [2, 4, 8]}},
                {"family": "pairwise", "count": 5},
            ],
            "methods": ["none", "paper"],
            "channels": [{"name": "a"}, {"name": "b", "loss": 0.1}],
        },
        source="inline",
    )
    tasks = plan(spec)
    assert len(tasks) == (3 + 5) * 2 * 2
    assert len({t.case_id for t in tasks}) == len(tasks)
    assert "super-n4-0000__paper__b" in {t.case_id for t in tasks}
    # every method and channel flies the same geometries
    geoms = {
        (t.method, t.channel.name): {
            t.geometry_id for t in tasks if (t.method, t.channel.name) == (m, c)
        }
        for m in ("none", "paper")
        for c in ("a", "b")
        for t in tasks[:1]
    }
    assert len({frozenset(v) for v in geoms.values()}) == 1


SPECS = sorted((Path(__file__).resolve().parents[1] / "scenarios" / "campaigns").glob("*.yaml"))


@pytest.mark.parametrize("path", SPECS, ids=[p.stem for p in SPECS])
def test_every_published_spec_loads_and_plans_cases_that_validate(path: Path) -> None:
    """The specs the README and docs/campaigns/ give commands for: each reads, plans a
    case per geometry, method and channel, and every geometry is a scenario."""
    from scenarios.campaign.runner import case_scenario

    spec = load_spec(path)
    tasks = plan(spec)
    assert tasks and len({t.case_id for t in tasks}) == len(tasks)
    assert spec.name == path.stem
    first_of_each = {t.geometry_id: t for t in reversed(tasks)}
    for task in first_of_each.values():
        assert case_scenario(task).resolution.method == task.method


# ---------------------------------------------------------------------------- runs


def test_a_campaign_resumes_and_is_the_same_whatever_the_workers(tmp_path: Path) -> None:
    spec = load_spec(_spec(tmp_path))
    one, two = tmp_path / "one", tmp_path / "two"
    report = run_campaign(spec, one, pool_executor(1), progress=False)
    assert (report.total, report.ran, report.errors) == (8, 8, 0)
    run_campaign(spec, two, pool_executor(2), progress=False)
    assert (one / "cases.csv").read_bytes() == (two / "cases.csv").read_bytes()

    # again: nothing to do
    again = run_campaign(spec, one, pool_executor(2), progress=False)
    assert (again.skipped, again.ran) == (8, 0)

    # a journal cut short (a killed run) resumes with only the missing cases
    journal = (one / "journal.csv").read_text().splitlines(keepends=True)
    (one / "journal.csv").write_text("".join(journal[:-3]))
    resumed = run_campaign(spec, one, pool_executor(1), progress=False)
    assert (resumed.skipped, resumed.ran) == (5, 3)
    assert (one / "cases.csv").read_bytes() == (two / "cases.csv").read_bytes()

    rows = read_rows(one / "cases.csv")
    none_rows = [r for r in rows if r["method"] == "none"]
    assert all(r["status"] == "ok" for r in rows)
    assert all("wall_s" not in r for r in rows)
    assert len(none_rows) == 4


def test_a_case_that_raises_is_recorded_and_the_campaign_goes_on(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from scenarios.campaign import runner

    spec = load_spec(_spec(tmp_path))
    real = runner.case_scenario

    def broken(task):  # type: ignore[no-untyped-def]
        if task.case_id.startswith("pairwise-0001__cooperative__lossy"):
            raise RuntimeError("boom in the case")
        return real(task)

    monkeypatch.setattr(runner, "case_scenario", broken)
    report = run_campaign(spec, tmp_path / "o", pool_executor(1), progress=False)
    assert (report.ran, report.errors) == (8, 1)
    rows = {r["case_id"]: r for r in read_rows(tmp_path / "o" / "cases.csv")}
    bad = rows["pairwise-0001__cooperative__lossy"]
    assert bad["status"] == "error" and "boom in the case" in bad["error"]
    assert sum(r["status"] == "ok" for r in rows.values()) == 7


def test_a_directory_of_another_spec_is_refused(tmp_path: Path) -> None:
    spec = load_spec(_spec(tmp_path))
    run_campaign(spec, tmp_path / "o", pool_executor(1), progress=False)
    other = load_spec(_spec(tmp_path, SPEC.replace("seed: 3", "seed: 4")))
    with pytest.raises(SpecError, match="another campaign spec"):
        run_campaign(other, tmp_path / "o", pool_executor(1), progress=False)


def test_the_cli_writes_the_report(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "o"
    code = cli.main([str(_spec(tmp_path)), "--out", str(out), "--workers", "2", "--quiet"])
    assert code == 0
    for name in ("cases.csv", "journal.csv", "campaign.json", "metrics.png", "severity.png"):
        assert (out / name).stat().st_size > 0, name
    import json

    doc = json.loads((out / "campaign.json").read_text())
    assert doc["complete"] is True and doc["cases"] == 8
    groups = {(g["method"], g["channel"]): g for g in doc["groups"]}
    assert set(groups) == {(m, c) for m in ("none", "cooperative") for c in ("perfect", "lossy")}
    assert "ipr" in groups[("cooperative", "perfect")] and "ipr" not in groups[("none", "perfect")]

    # --report runs nothing and writes the same table and report from what DIR holds
    table, report = (out / "cases.csv").read_bytes(), (out / "campaign.json").read_bytes()
    (out / "cases.csv").unlink()
    (out / "campaign.json").unlink()
    journal = (out / "journal.csv").read_bytes()
    assert cli.main([str(_spec(tmp_path)), "--out", str(out), "--report", "--quiet"]) == 0
    assert (out / "cases.csv").read_bytes() == table
    assert (out / "campaign.json").read_bytes() == report
    assert (out / "journal.csv").read_bytes() == journal


def test_ctrl_c_keeps_what_is_done_and_the_same_command_goes_on(tmp_path: Path) -> None:
    # 8 quick pairwise cases, then 4 of BlueSky's ring of 4 (seconds each): the signal
    # finds the run going however late a loaded machine wakes this test
    ring = "  - {family: super, sweep: {n: [4]}}\nmethods:"
    spec = _spec(tmp_path, SPEC.replace("methods:", ring))
    out = tmp_path / "o"
    argv = [
        sys.executable,
        "-m",
        "scenarios.cli",
        "campaign",
        str(spec),
        "--out",
        str(out),
        "--workers",
        "2",
        "--quiet",
    ]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    journal = out / "journal.csv"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if journal.exists() and len(journal.read_text().splitlines()) >= 3:
            break
        time.sleep(0.1)
    os.kill(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    kept = len(read_rows(journal))
    assert 2 <= kept < 12
    done = subprocess.run(argv, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert len(read_rows(out / "cases.csv")) == 12
    rows = read_rows(journal)
    assert len(rows) == len({r["case_id"] for r in rows}) == 12  # nothing run twice


@pytest.mark.slow
def test_dask_localcluster_gives_the_same_table_as_the_pool(tmp_path: Path) -> None:
    from distributed import LocalCluster

    spec = load_spec(_spec(tmp_path))
    run_campaign(spec, tmp_path / "pool", pool_executor(2), progress=False)
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        code = cli.main(
            [
                str(_spec(tmp_path)),
                "--out",
                str(tmp_path / "dask"),
                "--dask",
                cluster.scheduler_address,
                "--quiet",
            ]
        )
    assert code == 0
    assert (tmp_path / "pool" / "cases.csv").read_bytes() == (
        tmp_path / "dask" / "cases.csv"
    ).read_bytes()


@pytest.mark.slow
def test_a_rerun_through_the_distributed_run_gives_the_same_figures(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "o"
    spec = _spec(
        tmp_path,
        SPEC.replace("count: 2", "count: 1").replace(
            "channels: [{name: perfect}, {name: lossy, loss: 0.3, latency_s: 0.5}]",
            "channels: [{name: perfect}]",
        ),
    )
    assert cli.main([str(spec), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    code = cli.main([str(out), "--rerun", "pairwise-0000__cooperative__perfect", "--quiet"])
    text = capsys.readouterr().out
    assert code == 0, text
    assert "same figures as the campaign" in text
    assert (out / "rerun" / "pairwise-0000__cooperative__perfect" / "scenario.yaml").exists()


def test_the_table_names_each_sweep_point_of_a_family_in_full() -> None:
    """Two groups of one family that differ only in their sweep point are told apart."""
    from scenarios.campaign.report import Group, format_table

    def group(point: str) -> Group:
        return Group("converging", point, "cooperative", "perfect", (), (), 0, {"n_cases": 3})

    lines = format_table([group("speed_mps=[15, 25]"), group("speed_mps=[40, 55]")]).splitlines()
    assert lines[2].startswith("converging speed_mps=[15, 25] ")
    assert lines[3].startswith("converging speed_mps=[40, 55] ")
    assert len({len(line) for line in lines}) == 1  # the columns still line up
