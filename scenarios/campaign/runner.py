"""Run a campaign's cases on a process pool or a Dask cluster, resumably.

Each case is flown in process (:func:`scenarios.inprocess.summarise_in_process`: the
lockstep run's own cores and scoring, so its figures are the ``summary.json`` that
``uavsim run`` would write) and reduced to one row of
:class:`~scenarios.campaign.stats.CaseMetrics`. The results directory holds:

``spec.yaml``
    the spec the directory belongs to (running again with another spec is refused);
``journal.csv``
    one row per finished case, appended and flushed as each finishes, in completion
    order, with its wall time; a case that raised is a row with ``status`` "error" and
    the error. Running the same command again skips every case in the journal, so an
    interrupted campaign (Ctrl-C, a killed machine) resumes where it stopped;
``cases.csv``
    the same rows sorted by case id, without wall time: the campaign's results table,
    the same bytes for the same spec whatever the worker count or the scheduler.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import os
import sys
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from scenarios.campaign.spec import CampaignSpec, CaseTask, SpecError, dump_spec, load_spec, plan
from scenarios.campaign.stats import CaseMetrics, case_metrics
from scenarios.compare import case_scenario as with_method
from scenarios.families import Family, generate_case, params_from
from scenarios.schema import Scenario, scenario_from_dict
from uav_agent.resolution import ResolutionMethod

__all__ = [
    "CASE_COLUMNS",
    "COLUMNS",
    "RunReport",
    "case_scenario",
    "cell_text",
    "read_rows",
    "run_campaign",
    "run_task",
]

CASE_COLUMNS: tuple[str, ...] = (
    "case_id",
    "geometry_id",
    "label",
    "family",
    "point",
    "index",
    "method",
    "channel",
    "status",
    "error",
)
METRIC_COLUMNS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(CaseMetrics))
COLUMNS: tuple[str, ...] = CASE_COLUMNS + METRIC_COLUMNS
JOURNAL_COLUMNS: tuple[str, ...] = (*COLUMNS, "wall_s")


def case_scenario(task: CaseTask) -> Scenario:
    """The scenario of a case: its family's geometry, flown by ``task.method`` on its channel."""
    family = Family(task.family)
    case = generate_case(family, task.seed, task.index, params_from(family, dict(task.params)))
    scenario = scenario_from_dict(case.scenario, source=task.geometry_id)
    return with_method(scenario, ResolutionMethod(task.method), task.channel)


def cell_text(value: Any) -> str:
    """A value as the results tables write it (None empty, floats by repr)."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(value)
    return str(value)


def run_task(task: CaseTask) -> dict[str, str]:
    """Fly one case and return its journal row (never raises: an error is a row)."""
    from scenarios.inprocess import summarise_in_process

    t0 = time.perf_counter()
    row: dict[str, Any] = {
        "case_id": task.case_id,
        "geometry_id": task.geometry_id,
        "label": task.label,
        "family": task.family,
        "point": task.point_text,
        "index": task.index,
        "method": task.method,
        "channel": task.channel.name,
        "status": "ok",
        "error": "",
    }
    try:
        metrics = case_metrics(summarise_in_process(case_scenario(task)))
        row.update(dataclasses.asdict(metrics))
    except Exception as exc:  # a case that raises is recorded, the campaign goes on
        row["status"] = "error"
        row["error"] = " ".join(f"{type(exc).__name__}: {exc}".split())[:500]
        row.update({c: None for c in METRIC_COLUMNS})
    row["wall_s"] = round(time.perf_counter() - t0, 3)
    return {c: cell_text(row.get(c)) for c in JOURNAL_COLUMNS}


def read_rows(path: Path) -> list[dict[str, str]]:
    """The rows of a journal or cases table (empty when the file does not exist)."""
    if not path.exists():
        return []
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


class _Journal:
    """The append-only journal: a row written and flushed to disk as each case finishes."""

    def __init__(self, path: Path) -> None:
        new = not path.exists() or path.stat().st_size == 0
        self._file = path.open("a", newline="")
        self._writer = csv.DictWriter(self._file, fieldnames=JOURNAL_COLUMNS)
        if new:
            self._writer.writeheader()
            self._flush()

    def _flush(self) -> None:
        self._file.flush()
        os.fsync(self._file.fileno())

    def write(self, row: dict[str, str]) -> None:
        self._writer.writerow(row)
        self._flush()

    def close(self) -> None:
        self._file.close()


class _Progress:
    """One line on stderr: cases done, ETA, LoS and errors so far."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total = total
        self.enabled = enabled and total > 0
        self.done = 0
        self.ran = 0
        self.los = 0
        self.errors = 0
        self.t0 = time.monotonic()
        self.tty = sys.stderr.isatty()
        self._last = -1.0

    def update(self, row: dict[str, str], *, final: bool = False, before: bool = False) -> None:
        """Count a finished case (``before``: one done by an earlier run, not in the ETA)."""
        if row:
            self.done += 1
            self.ran += 0 if before else 1
            if row["status"] != "ok":
                self.errors += 1
            elif row.get("los_pairs"):
                self.los += int(row["los_pairs"])
        if not self.enabled:
            return
        now = time.monotonic()
        if not final and now - self._last < (0.2 if self.tty else 10.0):
            return
        self._last = now
        elapsed = now - self.t0
        left = self.total - self.done
        eta = elapsed / self.ran * left if self.ran else math.nan
        bar = "#" * int(30 * self.done / self.total)
        eta_text = "--:--" if math.isnan(eta) else f"{int(eta // 60)}:{int(eta % 60):02d}"
        text = (
            f"[{bar:<30}] {self.done}/{self.total} cases  ETA {eta_text}  "
            f"LoS {self.los}  errors {self.errors}"
        )
        end = "\n" if final or not self.tty else ""
        sys.stderr.write(("\r" if self.tty else "") + text + end)
        sys.stderr.flush()


Executor = Callable[[list[CaseTask]], Iterator[dict[str, str]]]


def pool_executor(workers: int) -> Executor:
    """Cases on a local process pool of ``workers`` processes, rows as they finish."""

    def run(tasks: list[CaseTask]) -> Iterator[dict[str, str]]:
        if workers == 1:
            for task in tasks:
                yield run_task(task)
            return
        with ProcessPoolExecutor(max_workers=workers) as pool:
            pending: set[Future[dict[str, str]]] = set()
            queue = iter(tasks)
            try:
                # keep the pool fed without materialising thousands of futures at once
                for task in _take(queue, 4 * workers):
                    pending.add(pool.submit(run_task, task))
                while pending:
                    finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in finished:
                        yield fut.result()
                    for task in _take(queue, len(finished)):
                        pending.add(pool.submit(run_task, task))
            except BaseException:
                pool.shutdown(wait=False, cancel_futures=True)
                raise

    return run


def dask_executor(address: str) -> Executor:
    """Cases on the Dask distributed cluster whose scheduler is at ``address``.

    As on the pool, at most four cases per worker thread are on the cluster at a time:
    with all of a campaign's cases submitted at once the scheduler's own work grows with
    the queue (measured on 2 cores, where it shares them with the workers: 1,000 cases
    took 1.65x the pool's time, 100 cases 1.26x).
    """

    def run(tasks: list[CaseTask]) -> Iterator[dict[str, str]]:
        from distributed import Client, as_completed

        with Client(address, timeout="30s") as client:
            queue = iter(tasks)
            in_flight = 4 * max(1, sum(client.nthreads().values()))
            pending = {
                client.submit(run_task, t, key=t.case_id, pure=False)
                for t in _take(queue, in_flight)
            }
            running = as_completed(pending)
            try:
                for fut in running:
                    pending.discard(fut)
                    row = fut.result()
                    fut.release()
                    for task in _take(queue, 1):
                        nxt = client.submit(run_task, task, key=task.case_id, pure=False)
                        pending.add(nxt)
                        running.add(nxt)
                    yield row
            except BaseException:
                client.cancel(list(pending))
                raise

    return run


def _take(it: Iterator[CaseTask], n: int) -> list[CaseTask]:
    out = []
    for _ in range(n):
        try:
            out.append(next(it))
        except StopIteration:
            break
    return out


@dataclass(frozen=True)
class RunReport:
    """What a campaign run did."""

    total: int  # cases in the campaign
    skipped: int  # already in the journal
    ran: int  # flown by this run
    errors: int  # rows with status "error" in the journal
    interrupted: bool


def prepare_dir(spec: CampaignSpec, out_dir: Path) -> None:
    """Create ``out_dir`` for ``spec``, or check that it already belongs to it.

    Raises:
        SpecError: ``out_dir`` holds the results of another spec.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    stored = out_dir / "spec.yaml"
    text = dump_spec(spec)
    if stored.exists():
        if load_spec(stored) != spec:
            raise SpecError(
                f"{out_dir}: holds the results of another campaign spec ({stored}); "
                "use a new --out directory"
            )
        return
    stored.write_text(text)


def run_campaign(
    spec: CampaignSpec,
    out_dir: Path,
    executor: Executor,
    *,
    progress: bool = True,
    retry_errors: bool = False,
) -> RunReport:
    """Run every case of ``spec`` not yet in ``out_dir``'s journal; write ``cases.csv``.

    Ctrl-C (KeyboardInterrupt) stops the run: the journal keeps every finished case,
    ``cases.csv`` is written from it, and the report says ``interrupted``.
    """
    prepare_dir(spec, out_dir)
    journal_path = out_dir / "journal.csv"
    tasks = plan(spec)
    done = {
        r["case_id"]: r for r in read_rows(journal_path) if r["status"] == "ok" or not retry_errors
    }
    todo = [t for t in tasks if t.case_id not in done]
    bar = _Progress(len(tasks), progress)
    for row in done.values():
        bar.update(row, before=True)
    journal = _Journal(journal_path)
    interrupted = False
    ran = 0
    try:
        for row in executor(todo):
            journal.write(row)
            ran += 1
            bar.update(row)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        journal.close()
        bar.update({}, final=True)
    rows = write_cases(tasks, journal_path, out_dir / "cases.csv")
    return RunReport(
        total=len(tasks),
        skipped=len(done),
        ran=ran,
        errors=sum(1 for r in rows if r["status"] != "ok"),
        interrupted=interrupted,
    )


def write_cases(tasks: Iterable[CaseTask], journal: Path, out: Path) -> list[dict[str, str]]:
    """``cases.csv``: the journal's last row per case of ``tasks``, sorted by case id,
    without wall time. Returns the rows."""
    wanted = {t.case_id for t in tasks}
    latest: dict[str, dict[str, str]] = {}
    for row in read_rows(journal):
        if row["case_id"] in wanted:
            latest[row["case_id"]] = row
    rows = [latest[k] for k in sorted(latest)]
    tmp = out.with_suffix(".csv.tmp")
    with tmp.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    tmp.replace(out)
    return rows
