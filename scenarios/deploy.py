"""`uavsim agent --config agent.yaml`: one UAV on its companion computer.

One YAML file says everything a deployed agent needs — who it is, where it
starts, where it goes, the airspace rules, whom to talk to and with which
certificates::

    run: fleet1                 # the fleet's key prefix: every member uses the same
    start_utc: 1765600000.0     # UNIX seconds (GNSS time) when t = 0; null: now
    duration_s: 3600            # how long to fly before stopping on its own
    time_scale: 1               # simulated s per wall s: 1 in flight; more for demos and tests
    log_dir: logs               # optional: <log_dir>/<id>.jsonl, the UAV's own record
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

Validation reuses the scenario schema: the file is checked as a one-UAV
scenario, and a bad field fails at load with one line naming the file and the
field (`uav.speed_mps: -5 must be a finite number > 0`), exit code 2.
"""

from __future__ import annotations

import logging
import math
import sys
import time
from pathlib import Path
from typing import Any

import yaml

from broadcaster.bus.node import NodeSettings
from broadcaster.bus.zenoh_io import TlsFiles, make_config
from scenarios.schema import ScenarioError, parse_scenario, scenario_to_dict

__all__ = ["AgentFile", "load_agent_file", "main"]

_TOP = {
    "run",
    "start_utc",
    "time_scale",
    "duration_s",
    "log_dir",
    "uav",
    "zenoh",
    "tls",
    "origin",
    "separation",
    "detection",
    "resolution",
    "adsb",
    "tracker",
    "performance",
}
_ZENOH = {"mode", "connect", "listen", "multicast_scouting", "config"}
_TLS = {"ca", "cert", "key", "mtls"}
_SCENARIO_SECTIONS = (
    "origin",
    "separation",
    "detection",
    "resolution",
    "adsb",
    "tracker",
    "performance",
)


class AgentFile:
    """A validated agent file: the one-UAV scenario plus the deployment settings."""

    def __init__(
        self,
        scenario: dict[str, Any],
        uav_id: str,
        settings: NodeSettings,
        zenoh: dict[str, Any],
        tls: TlsFiles | None,
    ) -> None:
        self.scenario = scenario
        self.uav_id = uav_id
        self.settings = settings
        self.zenoh = zenoh
        self.tls = tls

    def zenoh_config(self) -> Any:
        return make_config(
            mode=self.zenoh["mode"],
            connect=self.zenoh["connect"],
            listen=self.zenoh["listen"],
            config_file=self.zenoh["config"],
            multicast_scouting=self.zenoh["multicast_scouting"],
            tls=self.tls,
        )


def _fail(path: Path, field: str, message: str) -> ScenarioError:
    return ScenarioError(f"{path}: {field}: {message}")


def _strings(path: Path, field: str, value: Any) -> list[str]:
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
        raise _fail(path, field, f"{value!r} must be a list of endpoints like tcp/10.0.0.2:7447")
    return list(value)


def load_agent_file(path: str | Path) -> AgentFile:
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
            raise _fail(path, str(key), f"unknown key; allowed: {', '.join(sorted(_TOP))}")
    for required in ("run", "uav"):
        if required not in data:
            raise _fail(path, required, "missing")

    run = data["run"]
    if not isinstance(run, str) or not run:
        raise _fail(path, "run", f"{run!r} must be the fleet's run id (A-Z a-z 0-9 _ -)")
    duration_s = data.get("duration_s", 3600.0)
    if (
        isinstance(duration_s, bool)
        or not isinstance(duration_s, int | float)
        or not (math.isfinite(duration_s) and duration_s > 0)
    ):
        raise _fail(path, "duration_s", f"{duration_s!r} must be a finite number > 0")
    start_utc = data.get("start_utc")
    if start_utc is not None and (
        isinstance(start_utc, bool)
        or not isinstance(start_utc, int | float)
        or not math.isfinite(start_utc)
    ):
        raise _fail(path, "start_utc", f"{start_utc!r} must be UNIX seconds (GNSS time) or null")
    time_scale = data.get("time_scale", 1.0)
    if (
        isinstance(time_scale, bool)
        or not isinstance(time_scale, int | float)
        or not (math.isfinite(time_scale) and time_scale > 0)
    ):
        raise _fail(path, "time_scale", f"{time_scale!r} must be a finite number > 0")
    log_dir = data.get("log_dir")
    if log_dir is not None and not isinstance(log_dir, str):
        raise _fail(path, "log_dir", f"{log_dir!r} must be a folder path")

    zenoh_in = data.get("zenoh") or {}
    if not isinstance(zenoh_in, dict):
        raise _fail(path, "zenoh", "must be a mapping")
    for key in zenoh_in:
        if key not in _ZENOH:
            raise _fail(path, f"zenoh.{key}", f"unknown key; allowed: {', '.join(sorted(_ZENOH))}")
    mode = zenoh_in.get("mode", "peer")
    if mode not in ("peer", "client"):
        raise _fail(path, "zenoh.mode", f"{mode!r} must be one of peer, client")
    zenoh = {
        "mode": mode,
        "connect": _strings(path, "zenoh.connect", zenoh_in.get("connect", [])),
        "listen": _strings(path, "zenoh.listen", zenoh_in.get("listen", [])),
        "multicast_scouting": bool(zenoh_in.get("multicast_scouting", True)),
        "config": zenoh_in.get("config"),
    }

    tls = None
    if data.get("tls") is not None:
        tls_in = data["tls"]
        if not isinstance(tls_in, dict):
            raise _fail(path, "tls", "must be a mapping with ca, cert, key")
        for key in tls_in:
            if key not in _TLS:
                raise _fail(path, f"tls.{key}", f"unknown key; allowed: {', '.join(sorted(_TLS))}")
        files = {}
        for key in ("ca", "cert", "key"):
            value = tls_in.get(key)
            if not isinstance(value, str):
                raise _fail(path, f"tls.{key}", "missing: a PEM file path")
            resolved = (path.parent / value).resolve()
            if not resolved.is_file():
                raise _fail(path, f"tls.{key}", f"{value!r}: no such file")
            files[key] = str(resolved)
        tls = TlsFiles(files["ca"], files["cert"], files["key"], bool(tls_in.get("mtls", True)))

    scenario_data: dict[str, Any] = {
        "name": run,
        "duration_s": duration_s,
        "clock": "realtime",
        "uavs": [data["uav"]],
    }
    for section in _SCENARIO_SECTIONS:
        if section in data:
            scenario_data[section] = data[section]
    try:
        scenario = parse_scenario(scenario_data, source=str(path))
    except ScenarioError as exc:
        raise ScenarioError(
            str(exc).replace("uavs[0]", "uav").replace(": name:", ": run:")
        ) from None
    scenario_dict = scenario_to_dict(scenario)
    uav_id = scenario.uavs[0].id
    settings = NodeSettings(
        run=run,
        proc_id=uav_id,
        peers=(),
        step_s=scenario.step_s,
        duration_s=scenario.duration_s,
        clock="realtime",
        time_scale=float(time_scale),
        start_wall_epoch_s=float(start_utc) if start_utc is not None else time.time(),
        log_dir=str((path.parent / log_dir).resolve()) if log_dir else None,
    )
    return AgentFile(scenario_dict, uav_id, settings, zenoh, tls)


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
    return run_agent(agent.scenario, agent.uav_id, agent.settings, zenoh_config)
