"""`uavsim run`: launch a scenario as many processes, keep the clock, record, score.

The runner is the hub of a local run: its Zenoh session is a router on a free
loopback port, every agent and the traffic generator connect to it as clients
(a star: measured ~2x faster than a full mesh at 20 processes, and sound for
per-sender end-of-step markers). The runner does not tick anything in
lockstep: the processes clock themselves from each other's markers; the
runner says `start` once every process has heard every other (the two-way
hello), then only records what is published and watches liveliness.

Everything recorded is kept in memory and also journaled, as received, to
`journal.jsonl` in the output folder (flushed every second), so a run that is
interrupted still leaves its records on disk. At the end the record is scored
(scenarios.metrics) and written (scenarios.report). A journal that cannot be written
(a full disk) stops the run at once, cleanly: exit 4, `RunResult.output_error` names
the file and the error. In real time the summary says whether the machine kept up
(scenarios.realtime_health), and a process found frozen that steps again is reported
as "stalled" for as long as it was silent.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import queue
import signal
import socket
import subprocess
import sys
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import zenoh

from broadcaster.bus.keys import RunKeys
from broadcaster.bus.node import TRAFFIC_ID
from broadcaster.bus.wire import (
    Ctl,
    CtlCommand,
    Hello,
    hello_interval_s,
)
from broadcaster.bus.zenoh_io import make_config, zenoh_argv
from broadcaster.config import dump_json
from scenarios.assemble import agent_process, process_ids, traffic_process
from scenarios.metrics import summarise
from scenarios.realtime_health import realtime_health
from scenarios.record import Fault, FaultKind
from scenarios.recorder import Recorder
from scenarios.report import format_table, write_outputs
from scenarios.schema import Scenario, scenario_to_dict

__all__ = ["RunOptions", "RunResult", "run_scenario"]

log = logging.getLogger(__name__)

EXIT_OK = 0
EXIT_LOS = 1
EXIT_INVALID = 2
EXIT_FAULT = 3
EXIT_OUTPUT = 4  # the output folder could not be written (a full disk): the run was stopped
RUNNER_ID = "runner"
# A process that stops answering (frozen by SIGSTOP, a hung machine) loses its
# Zenoh links, and so its liveliness token, after this lease: the runner then
# reports it "frozen" (still a process) or "died" (gone). Not shorter: a process
# starved of CPU on an overloaded machine misses its keep-alives for a second or
# two, and a link the router drops takes the samples put until the client has
# reconnected with it (1.5 s lost several seconds of records of 20 agents on one
# CPU: tests/integration/test_overload.py).
LEASE_S = 5.0
FROZEN_AFTER_S = 2.0  # after the lease: silent this long with its token gone
# Real time: the runner records every process's samples as they come (they queue in its
# inbox while it works). A run whose recording falls this far (wall s) behind
# every process at once, a fleet far too large for the machine, is stopped with an
# "overloaded" fault of the runner, keeping what it has: its figures would be those of
# a machine that could not keep up, and the queue grows without end. One slow or stopped
# process is not this (the others are current); a recording a few seconds behind on a
# loaded machine catches up (tests/integration/test_overload.py).
RECORDING_BEHIND_LIMIT_S = 30.0
DRAIN_BUDGET_S = 0.2  # the recording loop looks at its processes at least this often


@dataclass(frozen=True)
class RunOptions:
    out_dir: Path
    progress: bool = True
    fail_on_los: bool = False
    start_timeout_s: float = 60.0
    stall_timeout_s: float = 60.0
    # For fault tests: extra arguments per process id.
    extra_args: dict[str, list[str]] = field(default_factory=dict)
    # The run id (default <name>-<8 hex>), and a hook called as on_ready(run_id,
    # router endpoint) once the router is up, before any process starts (the ADS-B
    # feed of `uavsim run --feed` attaches there).
    run_id: str | None = None
    on_ready: Callable[[str, str], None] | None = None
    # Called with the recorder about every 0.1 s while the run records (the live view of
    # `uavsim run --view` reads the new samples of its record); an exception it raises is
    # logged and the run goes on.
    on_progress: Callable[[Recorder], None] | None = None


@dataclass
class RunResult:
    exit_code: int
    summary: dict[str, Any]
    out_dir: Path
    # One line each, for the terminal: why the outputs could not be written (exit 4),
    # and the overload verdict of a real-time run that fell behind.
    output_error: str | None = None
    overload: str | None = None


def _output_error(
    exc: OSError, default_path: Path, t_s: float | None, *, stopped: bool = False
) -> str:
    """One line: the path, the OS's error, and how far the run got."""
    path = exc.filename or default_path
    what = f"{path}: cannot write: {exc.strerror or exc}"
    if exc.errno is not None:
        what += f" (errno {exc.errno})"
    if t_s is None:
        return what + "; the run did not start"
    if stopped:
        return (
            f"{what}; the run was stopped at t={t_s:.1f} s; what was written before is "
            "kept (journal.jsonl up to there, its last line may be cut short)"
        )
    return f"{what}; the run reached t={t_s:.1f} s; the files written before it are kept whole"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class _Progress:
    """A one-line progress bar on stderr: simulated time, conflicts and LoS so far."""

    def __init__(self, enabled: bool, duration_s: float) -> None:
        self.enabled = enabled
        self.duration_s = duration_s
        self.tty = sys.stderr.isatty()
        self._last_draw = 0.0
        self._last_decile = -1

    def update(self, t_s: float, conflicts: int, los: int, *, final: bool = False) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        fraction = min(max(t_s / self.duration_s, 0.0), 1.0) if self.duration_s > 0 else 1.0
        text = (
            f"[{'#' * int(fraction * 30):<30}] t={t_s:7.1f}/{self.duration_s:.0f} s  "
            f"conflicts {conflicts}  LoS {los}"
        )
        if self.tty:
            if final or now - self._last_draw >= 0.1:
                sys.stderr.write("\r" + text + ("\n" if final else ""))
                sys.stderr.flush()
                self._last_draw = now
        else:
            decile = int(fraction * 10)
            if final or decile > self._last_decile:
                self._last_decile = decile
                sys.stderr.write(text + "\n")
                sys.stderr.flush()


def _spawn(argv: list[str], log_path: Path) -> subprocess.Popen[bytes]:
    log_file = open(log_path, "wb")  # noqa: SIM115 - owned by the child for its lifetime
    try:
        return subprocess.Popen(
            argv,
            stdout=log_file,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            start_new_session=True,
        )
    finally:
        log_file.close()


def _write_process_configs(scenario: Scenario, run_id: str, folder: Path) -> dict[str, Path]:
    """Write each process's typed configuration to <folder>/<process id>.json."""
    folder.mkdir(exist_ok=True)
    files: dict[str, Path] = {}
    for pid in process_ids(scenario):
        config = (
            traffic_process(scenario, run_id)
            if pid == TRAFFIC_ID
            else agent_process(scenario, run_id, pid)
        )
        files[pid] = folder / f"{pid}.json"
        files[pid].write_text(dump_json(config))
    return files


def run_scenario(scenario: Scenario, options: RunOptions) -> RunResult:
    """Run one scenario to the end and write its outputs; see the module docstring."""
    scenario_dict = scenario_to_dict(scenario)
    out_dir = options.out_dir
    run_id = options.run_id or f"{scenario.name}-{uuid.uuid4().hex[:8]}"
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / "logs").mkdir(exist_ok=True)
        scenario_json = out_dir / "scenario.json"
        scenario_json.write_text(json.dumps(scenario_dict, indent=2, sort_keys=True) + "\n")
        config_files = _write_process_configs(scenario, run_id, out_dir / "config")
        journal = open(out_dir / "journal.jsonl", "w")  # noqa: SIM115
    except OSError as exc:
        message = _output_error(exc, out_dir, None)
        return RunResult(EXIT_OUTPUT, {}, out_dir, output_error=message)

    keys = RunKeys(run_id)
    endpoint = f"tcp/127.0.0.1:{_free_port()}"
    procs_ids = list(process_ids(scenario))
    inbox: queue.SimpleQueue[tuple[str, bytes, bytes | None] | tuple[str, str]] = (
        queue.SimpleQueue()
    )

    def on_sample(sample: zenoh.Sample) -> None:
        try:
            att = sample.attachment
            inbox.put(
                (
                    str(sample.key_expr),
                    sample.payload.to_bytes(),
                    att.to_bytes() if att is not None else None,
                )
            )
        except Exception:
            pass

    def on_alive(sample: zenoh.Sample) -> None:
        with contextlib.suppress(Exception):
            parsed = keys.parse(str(sample.key_expr))
            if parsed is not None:
                inbox.put(
                    ("@alive" if sample.kind == zenoh.SampleKind.PUT else "@gone", parsed.name)
                )

    stop = {"requested": False}

    def request_stop(signum: int, _frame: object) -> None:
        stop["requested"] = True

    old = {s: signal.signal(s, request_stop) for s in (signal.SIGINT, signal.SIGTERM)}
    procs: dict[str, subprocess.Popen[bytes]] = {}
    faults: list[Fault] = []
    wall_start = time.monotonic()
    progress = _Progress(options.progress, scenario.duration_s)
    child_zenoh = zenoh_argv(
        mode="client", connect=[endpoint], multicast_scouting=False, lease_s=LEASE_S
    )
    config = make_config(
        mode="router", listen=[endpoint], multicast_scouting=False, lease_s=LEASE_S
    )
    recorder = Recorder(scenario_dict, keys, journal)
    try:
        with zenoh.open(config) as session:
            sub = session.declare_subscriber(keys.everything, on_sample)
            live = session.liveliness().declare_subscriber(keys.alive_all, on_alive, history=True)
            try:
                if options.on_ready is not None:
                    options.on_ready(run_id, endpoint)
                for pid in procs_ids:
                    module = "traffic_gen" if pid == TRAFFIC_ID else "uav_agent"
                    argv = [sys.executable, "-m", module, "--config-json", str(config_files[pid])]
                    argv += child_zenoh + options.extra_args.get(pid, [])
                    procs[pid] = _spawn(argv, out_dir / "logs" / f"{pid}.log")
                wall_t0 = _start(
                    session, keys, recorder, inbox, procs, procs_ids, options, stop, faults
                )
                if wall_t0 is not None:
                    _record(
                        session,
                        keys,
                        recorder,
                        inbox,
                        procs,
                        procs_ids,
                        options,
                        stop,
                        faults,
                        progress,
                        scenario,
                        wall_t0,
                    )
            finally:
                live.undeclare()
                sub.undeclare()
                _reap(procs)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        recorder.flush()
        with contextlib.suppress(OSError):  # a full disk: recorder.journal_error has it
            journal.close()

    # A process that exited with an error is a fault even if it said goodbye.
    for pid, p in procs.items():
        if p.returncode not in (0, None) and not any(f.id == pid for f in faults):
            faults.append(
                Fault(
                    _last_t(recorder, pid, scenario),
                    pid,
                    FaultKind.DIED,
                    f"exit code {p.returncode}",
                )
            )
    for f in faults:
        recorder.record.add_fault(f)
    wall_time_s = time.monotonic() - wall_start
    summary = summarise(
        scenario_dict,
        recorder.record,
        seed=scenario.seed,
        wall_time_s=wall_time_s,
        sim_time_s=recorder.sim_time_s,
    )
    # How each process ran on this machine (ticks, late ticks, CPU, memory, real-time
    # latency): wall-clock facts, kept out of the deterministic summary; in real time the
    # summary says whether the machine kept up (scenarios.realtime_health).
    processes = {pid: recorder.final[pid].get("node", {}) for pid in sorted(recorder.final)}
    health = None
    if scenario.clock == "realtime":
        health = realtime_health(processes, tuple(procs_ids))
        summary["realtime"] = health.to_summary()
    output_error = None
    if recorder.journal_error is not None:
        output_error = _output_error(
            recorder.journal_error, out_dir / "journal.jsonl", recorder.sim_time_s, stopped=True
        )
    try:
        write_outputs(out_dir, scenario_dict, recorder.record, summary)
        (out_dir / "processes.json").write_text(
            json.dumps(processes, indent=2, sort_keys=True) + "\n"
        )
    except OSError as exc:
        output_error = output_error or _output_error(
            exc, out_dir / "processes.json", recorder.sim_time_s
        )
    if options.progress:
        print(format_table(summary))
        print(f"results in {out_dir}")
    overload = health.message() if health is not None else None
    if output_error is not None:
        code = EXIT_OUTPUT
    elif faults or stop["requested"]:
        code = EXIT_FAULT
    elif options.fail_on_los and summary.get("los_count", 0) > 0:
        code = EXIT_LOS
    else:
        code = EXIT_OK
    return RunResult(code, summary, out_dir, output_error=output_error, overload=overload)


def _last_t(recorder: Recorder, pid: str, scenario: Scenario) -> float:
    return max(recorder.synced.get(pid, 0), 0) * scenario.step_s


def _drain(
    recorder: Recorder, inbox: queue.SimpleQueue[Any], timeout_s: float, on_gone: Any
) -> bool:
    """Record what has come, waiting up to ``timeout_s`` for the first item; True if
    anything came. Returns after :data:`DRAIN_BUDGET_S` even if more is waiting (a
    recording that cannot keep up would otherwise never return to its checks)."""
    try:
        item = inbox.get(timeout=timeout_s)
    except queue.Empty:
        return False
    until = time.monotonic() + DRAIN_BUDGET_S
    while True:
        if item[0] == "@gone":
            on_gone(item[1])
        elif item[0] != "@alive":
            recorder.handle(*item)
        if time.monotonic() > until:
            return True
        try:
            item = inbox.get_nowait()
        except queue.Empty:
            return True


def _start(
    session: zenoh.Session,
    keys: RunKeys,
    recorder: Recorder,
    inbox: queue.SimpleQueue[Any],
    procs: dict[str, subprocess.Popen[bytes]],
    procs_ids: list[str],
    options: RunOptions,
    stop: dict[str, bool],
    faults: list[Fault],
) -> float | None:
    """Hello until everyone heard everyone, then say start; the start's wall-clock epoch
    (s), or None if that never happens."""
    everyone = set(procs_ids) | {RUNNER_ID}
    deadline = time.monotonic() + options.start_timeout_s
    next_hello = 0.0
    hello_every_s = hello_interval_s(len(everyone))
    while not stop["requested"]:
        now = time.monotonic()
        if now >= next_hello:
            session.put(keys.hello(RUNNER_ID), Hello(frozenset(recorder.hello)).encode())
            next_hello = now + hello_every_s
        _drain(recorder, inbox, 0.02, lambda _pid: None)
        if all(everyone - {p} <= recorder.hello.get(p, set()) for p in procs_ids):
            wall_t0 = time.time() + 0.1
            session.put(
                keys.ctl,
                Ctl(CtlCommand.START, wall_t0=wall_t0).encode(),
                congestion_control=zenoh.CongestionControl.BLOCK,
            )
            return wall_t0
        dead = [pid for pid, p in procs.items() if p.poll() is not None]
        if dead or now > deadline:
            for pid in dead or [p for p in procs_ids if p not in recorder.hello]:
                code = procs[pid].poll()
                detail = (
                    f"exit code {code} before start" if code is not None else "never said hello"
                )
                kind = FaultKind.DIED if code is not None else FaultKind.LATE
                faults.append(Fault(0.0, pid, kind, detail))
            return None
    return None


def _record(
    session: zenoh.Session,
    keys: RunKeys,
    recorder: Recorder,
    inbox: queue.SimpleQueue[Any],
    procs: dict[str, subprocess.Popen[bytes]],
    procs_ids: list[str],
    options: RunOptions,
    stop: dict[str, bool],
    faults: list[Fault],
    progress: _Progress,
    scenario: Scenario,
    wall_t0: float,
) -> None:
    """Record until every process has sent its final record, died, or stalled; in real
    time, stop the run if the recording falls :data:`RECORDING_BEHIND_LIMIT_S` behind."""
    stop_sent = False
    # Real time: how far ahead of true time each process's clock runs (wall s).
    ahead_s = {pid: 0.0 for pid in procs_ids} | {
        u.id: u.clock_offset_s / scenario.time_scale for u in scenario.uavs
    }

    def recording_behind_s() -> float | None:
        """Wall s since the newest marker of the most current live process was due
        (None before any has sent one, or when none is left)."""
        now = time.time()
        behind = []
        for pid in procs_ids:
            if pid in recorder.final or pid in recorder.gone:
                continue
            step = recorder.synced.get(pid, -1)
            if step < 0:
                continue  # not stepping yet
            due = wall_t0 + step * scenario.step_s / scenario.time_scale - ahead_s[pid]
            behind.append(now - due)
        return min(behind) if behind else None

    # A lost liveliness token is only a suspicion: the final record of a process
    # that ended normally may still be on its way, and a loaded machine can
    # delay keep-alives. The verdict comes when the process has exited without
    # its final record ("died"), or stays silent with its token gone ("frozen").
    suspects: dict[str, tuple[float, int]] = {}
    # In real time nobody waits for anybody, so a process found frozen that steps again
    # was only stalled: its fault is rewritten as "stalled" with how long it was
    # silent (pid -> index of its fault, its marker step at the verdict).
    frozen: dict[str, tuple[int, int]] = {}
    last_step: dict[str, tuple[int, float]] = {}  # pid -> (marker step, when it came)

    def gone(pid: str) -> None:
        if pid in procs and pid not in recorder.final and pid not in recorder.gone:
            suspects.setdefault(pid, (time.monotonic(), recorder.synced.get(pid, -1)))

    def fault(pid: str, kind: FaultKind, detail: str) -> None:
        recorder.gone.add(pid)
        suspects.pop(pid, None)
        t_s = _last_t(recorder, pid, scenario)
        faults.append(Fault(t_s, pid, kind, detail))
        if kind is FaultKind.FROZEN and scenario.clock == "realtime":
            frozen[pid] = (len(faults) - 1, recorder.synced.get(pid, -1))
        session.put(keys.ctl, Ctl(CtlCommand.PEER_GONE, peer=pid).encode())
        log.warning("process %s %s at t=%.1f s", pid, kind, t_s)

    def resumed(pid: str) -> None:
        index, _ = frozen.pop(pid)
        silent_s = time.monotonic() - last_step.get(pid, (0, wall_start))[1]
        was = faults[index]
        faults[index] = Fault(
            was.t_s,
            pid,
            FaultKind.STALLED,
            f"no progress for {silent_s:.1f} s (its liveliness lost), then it went on",
        )
        recorder.gone.discard(pid)
        log.warning("process %s went on after %.1f s without progress", pid, silent_s)

    last_activity = wall_start = time.monotonic()
    while True:
        if _drain(recorder, inbox, 0.1, gone):
            last_activity = time.monotonic()
        for pid in procs_ids:
            step = recorder.synced.get(pid, -1)
            if pid in frozen and (step > frozen[pid][1] or pid in recorder.final):
                resumed(pid)
            if step != last_step.get(pid, (-1, 0.0))[0]:
                last_step[pid] = (step, time.monotonic())
        progress.update(recorder.sim_time_s, recorder.conflicts, len(recorder.los_pairs))
        if options.on_progress is not None:
            try:
                options.on_progress(recorder)
            except Exception:
                log.warning("runner: the progress hook failed", exc_info=True)
        for pid, p in procs.items():
            if pid in recorder.final or pid in recorder.gone:
                suspects.pop(pid, None)
                continue
            if p.poll() is not None:
                # Exited without its final record: give its last samples a moment (a
                # process that ends normally waits until its final record is in).
                _drain(recorder, inbox, 0.3, gone)
                if pid not in recorder.final:
                    fault(
                        pid, FaultKind.DIED, f"exit code {p.returncode} before the end of the run"
                    )
            elif pid in suspects:
                since, synced = suspects[pid]
                if recorder.synced.get(pid, -1) > synced:
                    suspects.pop(pid)  # it is still stepping: a transient link loss
                elif time.monotonic() - since > FROZEN_AFTER_S:
                    fault(
                        pid,
                        FaultKind.FROZEN,
                        "liveliness lost and no progress; the process is still there",
                    )
        if all(pid in recorder.final or pid in recorder.gone for pid in procs_ids):
            break
        if recorder.journal_error is not None:
            stop["requested"] = True  # the disk is full: stop cleanly, keep what is written
        if scenario.clock == "realtime" and not stop["requested"] and not recorder.final:
            behind_s = recording_behind_s()
            if behind_s is not None and behind_s > RECORDING_BEHIND_LIMIT_S:
                t_s = recorder.sim_time_s
                faults.append(
                    Fault(
                        t_s,
                        RUNNER_ID,
                        FaultKind.OVERLOADED,
                        f"the recording fell {behind_s:.1f} s behind every process at"
                        f" t={t_s:.1f} s: this machine cannot record {len(procs_ids)}"
                        " processes in real time; the run was stopped there, with its"
                        " records up to then",
                    )
                )
                log.error(
                    "the recording fell %.1f s behind every process at t=%.1f s: stopping"
                    " the run (fewer processes, --clock lockstep, or a machine with more"
                    " cores)",
                    behind_s,
                    t_s,
                )
                stop["requested"] = True
        if stop["requested"] and not stop_sent:
            session.put(keys.ctl, Ctl(CtlCommand.STOP).encode())
            stop_sent = True
        if time.monotonic() - last_activity > options.stall_timeout_s:
            for pid in procs_ids:
                if pid not in recorder.final and pid not in recorder.gone:
                    recorder.gone.add(pid)
                    faults.append(
                        Fault(
                            _last_t(recorder, pid, scenario), pid, FaultKind.FROZEN, "no progress"
                        )
                    )
            break
    # Every process is in or gone: tell each one with its final record in that it may close
    # its session. Not earlier: a process's final record says it has ended its last step,
    # and in lockstep that it has heard every peer's frames of it. Told at once, a fast
    # process closed while its last frames were still queued towards a slower one, and the
    # news of its going (its liveliness) could overtake them: the slower one stopped
    # waiting for them, and a frame or two went uncounted, depending on the machine's load.
    for pid in recorder.final:
        session.put(
            keys.ctl,
            Ctl(CtlCommand.RECORDED, peer=pid).encode(),
            congestion_control=zenoh.CongestionControl.BLOCK,  # never dropped
        )
    progress.update(recorder.sim_time_s, recorder.conflicts, len(recorder.los_pairs), final=True)


def _reap(procs: dict[str, subprocess.Popen[bytes]]) -> None:
    deadline = time.monotonic() + 10.0
    for p in procs.values():
        with contextlib.suppress(subprocess.TimeoutExpired):
            p.wait(timeout=max(deadline - time.monotonic(), 0.1))
    for p in procs.values():
        if p.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(p.pid, signal.SIGKILL)
            p.wait()
