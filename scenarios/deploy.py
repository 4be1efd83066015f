"""`uavsim agent --config agent.yaml`: one UAV on its companion computer.

One YAML file says everything a deployed agent needs — who it is, where it
starts, where it goes, the airspace rules, whom to talk to and with which
certificates::

    run: fleet1                 # the fleet's key prefix: every member uses the same
    start_utc: 1765600000.0     # UNIX seconds (GNSS time) when t = 0; null: now
    duration_s: 3600            # how long to fly before stopping on its own
    time_scale: 1               # simulated s per wall s: 1 in flight; more for demos and tests
    log_dir: logs               # optional: <log_dir>/<id>.jsonl, the UAV's own record
                                # (truth, events; its final record is the last line)
    uav: {id, icao?, callsign?, start_m: [x, y], alt_m, heading_deg, speed_mps, goal_m: [x, y]}
    origin / separation / detection / resolution / adsb / tracker / performance:
                                # optional, exactly as in a scenario file (same defaults)
    zenoh: {mode: peer | client, connect: [ENDPOINT...], listen: [ENDPOINT...],
            multicast_scouting: true, config: zenoh.json5?}
    tls: {ca: ca.pem, cert: uav1.pem, key: uav1.key, mtls: true}   # optional

The agent runs on the real-time clock: simulated time is GNSS time minus
`start_utc`, so agents on different computers agree on t without talking
about it (time synchronisation is assumed, as every ADS-B transmitter assumes
GNSS time). It does not wait for a runner or for its peers: a member that
joins late simply starts hearing the others and building its tracks.

Validation is the strict typed reader of `broadcaster.config`: the deployment
keys are the fields of :class:`Deployment`, the airspace sections are the
scenario schema's own (`scenarios.schema`), and the whole is then checked as a
one-UAV scenario. A bad field fails at load with one line naming the file and
the field (`uav.speed_mps: -5 must be a finite number > 0`), exit code 2.
"""

from __future__ import annotations

import logging
import math
import re
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from broadcaster.bus.node import NodeSettings
from broadcaster.bus.zenoh_io import TlsFiles, make_config
from broadcaster.config import ConfigError, from_data, must, setting
from scenarios.assemble import agent_config
from scenarios.schema import Scenario, ScenarioError, UavSpec, parse_scenario, scenario_to_dict
from uav_agent.process import AgentProcessConfig

__all__ = ["AgentFile", "Deployment", "TlsSection", "ZenohSection", "load_agent_file", "main"]

_SCENARIO_SECTIONS = (
    "origin",
    "separation",
    "detection",
    "resolution",
    "adsb",
    "tracker",
    "performance",
)


_RUN_RE = re.compile(r"[A-Za-z0-9_-]+")


def _run_id(value: Any) -> str:
    if not isinstance(value, str) or not _RUN_RE.fullmatch(value):
        raise must(value, "the fleet's run id (A-Z a-z 0-9 _ -)")
    return value


def _utc(value: Any) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise must(value, "UNIX seconds (GNSS time) or null")
    return float(value)


def _endpoints(value: Any) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
        raise must(value, "a list of endpoints like tcp/10.0.0.2:7447")
    return tuple(value)


def _pem(value: Any) -> str:
    if not isinstance(value, str) or not value:
        raise must(value, "a PEM file path")
    return value


@dataclass(frozen=True)
class ZenohSection:
    """How the agent's Zenoh session joins the fleet."""

    mode: str = setting(default="peer", choices=("peer", "client"))
    connect: tuple[str, ...] = setting(default=(), check=_endpoints, allowed="list of endpoints")
    listen: tuple[str, ...] = setting(default=(), check=_endpoints, allowed="list of endpoints")
    multicast_scouting: bool = True
    config: str | None = setting(default=None, doc="a zenoh.json5 file")


@dataclass(frozen=True)
class TlsSection:
    """Certificates (paths relative to the agent file) for TLS links."""

    ca: str = setting(check=_pem, allowed="a PEM file path")
    cert: str = setting(check=_pem, allowed="a PEM file path")
    key: str = setting(check=_pem, allowed="a PEM file path")
    mtls: bool = True


@dataclass(frozen=True)
class Deployment:
    """The deployment keys of an agent file (the airspace sections are the scenario's)."""

    run: str = setting(check=_run_id, allowed="the fleet's run id (A-Z a-z 0-9 _ -)")
    uav: UavSpec = setting()  # noqa: RUF009 (a field specifier, no default)
    start_utc: float | None = setting(
        default=None, check=_utc, allowed="UNIX s (GNSS time) of t = 0, or null: now", unit="s"
    )
    duration_s: float = setting(default=3600.0, gt=0.0, unit="s")
    time_scale: float = setting(default=1.0, gt=0.0, doc="simulated s per wall s")
    log_dir: str | None = setting(default=None, doc="<log_dir>/<id>.jsonl: the UAV's record")
    zenoh: ZenohSection = ZenohSection()
    tls: TlsSection | None = None


_DEPLOYMENT_KEYS = (
    "run",
    "uav",
    "start_utc",
    "duration_s",
    "time_scale",
    "log_dir",
    "zenoh",
    "tls",
)
_TOP = sorted((*_DEPLOYMENT_KEYS, *_SCENARIO_SECTIONS))


@dataclass(frozen=True)
class AgentFile:
    """A validated agent file: the one-UAV scenario, the agent process's configuration
    and how to reach the fleet."""

    scenario: Scenario
    process: AgentProcessConfig
    zenoh: ZenohSection
    tls: TlsFiles | None

    @property
    def uav_id(self) -> str:
        return self.process.agent.id

    @property
    def settings(self) -> NodeSettings:
        return self.process.node

    def scenario_dict(self) -> dict[str, Any]:
        return scenario_to_dict(self.scenario)

    def zenoh_config(self) -> Any:
        return make_config(
            mode=self.zenoh.mode,
            connect=list(self.zenoh.connect),
            listen=list(self.zenoh.listen),
            config_file=self.zenoh.config,
            multicast_scouting=self.zenoh.multicast_scouting,
            tls=self.tls,
        )


def _fail(path: Path, field: str, message: str) -> ScenarioError:
    return ScenarioError(f"{path}: {field}: {message}")


def _tls_files(path: Path, tls: TlsSection) -> TlsFiles:
    files = {}
    for key in ("ca", "cert", "key"):
        value = getattr(tls, key)
        resolved = (path.parent / value).resolve()
        if not resolved.is_file():
            raise _fail(path, f"tls.{key}", f"{value!r}: no such file")
        files[key] = str(resolved)
    return TlsFiles(files["ca"], files["cert"], files["key"], tls.mtls)


def load_agent_file(path: str | Path) -> AgentFile:
    """Read and validate an agent file; ScenarioError (one line: file, field) if bad."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else "syntax"
        raise ScenarioError(f"{path}: {where}: not valid YAML") from None
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: the file must be a YAML mapping")
    for key in data:
        if key not in _TOP:
            raise _fail(path, str(key), f"unknown key; allowed: {', '.join(_TOP)}")
    if data.get("zenoh") is None:
        data = {**data, "zenoh": {}}
    try:
        deployment = from_data(
            Deployment, {k: v for k, v in data.items() if k in _DEPLOYMENT_KEYS}, source=str(path)
        )
    except ConfigError as exc:
        raise ScenarioError(str(exc)) from None
    tls = _tls_files(path, deployment.tls) if deployment.tls is not None else None

    scenario_data: dict[str, Any] = {
        "name": deployment.run,
        "duration_s": deployment.duration_s,
        "clock": "realtime",
        "uavs": [data["uav"]],
        **{k: data[k] for k in _SCENARIO_SECTIONS if k in data},
    }
    try:
        scenario = parse_scenario(scenario_data, source=str(path))
    except ScenarioError as exc:
        raise ScenarioError(str(exc).replace("uavs[0]", "uav")) from None
    uav_id = scenario.uavs[0].id
    log_dir = deployment.log_dir
    settings = NodeSettings(
        run=deployment.run,
        proc_id=uav_id,
        peers=(),
        step_s=scenario.step_s,
        duration_s=scenario.duration_s,
        clock="realtime",
        time_scale=deployment.time_scale,
        start_wall_epoch_s=(
            deployment.start_utc if deployment.start_utc is not None else time.time()
        ),
        log_dir=str((path.parent / log_dir).resolve()) if log_dir else None,
        clock_offset_s=scenario.uavs[0].clock_offset_s,  # a fault for tests; 0 in flight
    )
    process = AgentProcessConfig(node=settings, agent=agent_config(scenario, uav_id))
    return AgentFile(scenario, process, deployment.zenoh, tls)


def main(config_path: str, *, log_level: str = "WARNING") -> int:
    try:
        agent = load_agent_file(config_path)
    except ScenarioError as exc:
        print(exc, file=sys.stderr)
        return 2
    logging.basicConfig(
        level=log_level.upper(),
        format=f"%(asctime)s {agent.uav_id} %(name)s %(levelname)s %(message)s",
    )
    from uav_agent.process import run_agent

    try:
        zenoh_config = agent.zenoh_config()
    except Exception as exc:  # zenoh reports bad endpoints or config files here
        print(f"{config_path}: zenoh: {exc}", file=sys.stderr)
        return 2
    return run_agent(agent.process, zenoh_config)
