"""Every process's typed configuration, built from a validated `Scenario` in one place.

The runner (`uavsim run`), the in-process driver (`scenarios.inprocess`) and a
deployed agent (`scenarios.deploy`) all build the cores' configurations here,
so a scenario field reaches a core by exactly one route. The process shells
(`python -m uav_agent`, `python -m traffic_gen`) receive what is built here as
one JSON file each, written by `broadcaster.config.to_data` and read back by
`broadcaster.config.from_data`.
"""

from __future__ import annotations

import math

from broadcaster.bus.node import TRAFFIC_ID, NodeSettings
from broadcaster.channel import ChannelModel
from broadcaster.channel.rf1090 import (
    RX_MTL_DBM,
    TX_POWER_DBM,
    EmitterGroup,
    FruitKind,
    FruitSource,
    Rf1090Model,
    RxClass,
    TxClass,
    watts_to_dbm,
)
from broadcaster.geo import GeoOrigin
from scenarios.schema import IntruderSpec, Scenario, ScenarioError, UavSpec
from traffic_gen.process import TrafficConfig, TrafficProcessConfig
from traffic_gen.script import IntruderScript
from uav_agent.core import AgentConfig, ArrivalAction
from uav_agent.guidance import GuidanceConfig
from uav_agent.kinematics import Limits
from uav_agent.process import AgentProcessConfig
from uav_agent.resolution import Cost, ResolutionMethod, Strategy

__all__ = [
    "agent_config",
    "agent_process",
    "intruder_script",
    "node_settings",
    "process_ids",
    "traffic_config",
    "traffic_process",
]


def process_ids(scenario: Scenario) -> tuple[str, ...]:
    """The ids of every lockstep process: one per UAV, named by its id, then
    `traffic` (broadcaster.bus.node.TRAFFIC_ID) if the scenario has intruders."""
    ids = tuple(u.id for u in scenario.uavs)
    return (*ids, TRAFFIC_ID) if scenario.intruders else ids


def node_settings(scenario: Scenario, run: str, proc_id: str) -> NodeSettings:
    """The lockstep NodeSettings of process `proc_id` of a run of `scenario`."""
    return NodeSettings(
        run=run,
        proc_id=proc_id,
        peers=tuple(sorted(set(process_ids(scenario)) - {proc_id})),
        step_s=scenario.step_s,
        duration_s=scenario.duration_s,
        clock=scenario.clock,
        time_scale=scenario.time_scale,
        clock_offset_s=next((u.clock_offset_s for u in scenario.uavs if u.id == proc_id), 0.0),
    )


def _origin(scenario: Scenario) -> GeoOrigin:
    o = scenario.origin
    return GeoOrigin(o.lat_deg, o.lon_deg, o.alt_m)


def _channel(scenario: Scenario) -> ChannelModel:
    a = scenario.adsb
    return ChannelModel(
        loss=a.loss,
        latency_s=a.latency_s,
        latency_jitter_s=a.latency_jitter_s,
        position_noise_m=a.position_noise_m,
        seed=scenario.seed,
    )


def _tx_dbm(scenario: Scenario, tx_class: str) -> float:
    """EIRP of a transmitter class under the scenario's channel: power plus antenna gain."""
    ch = scenario.adsb.channel
    cls = TxClass(tx_class)
    power = watts_to_dbm(ch.uas_tx_power_w) if cls is TxClass.UAS else TX_POWER_DBM[cls]
    return power + ch.tx_antenna_gain_dbi


def _rf1090(scenario: Scenario) -> Rf1090Model | None:
    """The 1090 model's numbers for every receiver of the scenario; None unless
    ``adsb.channel.model`` is 1090."""
    ch = scenario.adsb.channel
    if ch.model != "1090":
        return None
    tx = [(u.icao_int, _tx_dbm(scenario, ch.uav_tx_class)) for u in scenario.uavs]
    tx += [(i.icao_int, _tx_dbm(scenario, ch.intruder_tx_class)) for i in scenario.intruders]
    fruit = tuple(
        FruitSource(kind, rate, ch.fruit_power_min_dbm, ch.fruit_power_max_dbm)
        for kind, rate in (
            (FruitKind.MODE_AC, ch.fruit_mode_ac_per_s),
            (FruitKind.MODE_S_SHORT, ch.fruit_mode_s_short_per_s),
            (FruitKind.MODE_S_LONG, ch.fruit_mode_s_long_per_s),
        )
        if rate > 0.0
    )
    groups = tuple(
        EmitterGroup(
            g.count,
            g.radius_m,
            _tx_dbm(scenario, g.tx_class),
            g.alt_min_m,
            g.alt_max_m,
            rate_per_s=g.rate_per_s,
        )
        for g in ch.background
    )
    return Rf1090Model(
        mtl_dbm=RX_MTL_DBM[RxClass(ch.rx_class)],
        rx_gain_dbi=ch.rx_antenna_gain_dbi,
        capture_db=ch.capture_db,
        default_tx_dbm=_tx_dbm(scenario, ch.uav_tx_class),
        tx_dbm_by_icao=tuple(sorted(tx)),
        groups=groups,
        fruit=fruit,
        seed=scenario.seed,
    )


def _uav(scenario: Scenario, uav_id: str) -> UavSpec:
    for u in scenario.uavs:
        if u.id == uav_id:
            return u
    known = ", ".join(u.id for u in scenario.uavs)
    raise ScenarioError(
        f"{scenario.source}: id: {uav_id!r} is not a UAV of scenario {scenario.name!r} ({known})"
    )


def agent_config(scenario: Scenario, uav_id: str) -> AgentConfig:
    """The AgentConfig of UAV `uav_id`; ScenarioError naming the known ids if there is none."""
    uav = _uav(scenario, uav_id)
    sep, det, res = scenario.separation, scenario.detection, scenario.resolution
    perf, trk = scenario.performance, scenario.tracker
    dv_max = res.dv_max_mps
    return AgentConfig(
        id=uav.id,
        icao=uav.icao_int,
        callsign=uav.callsign,
        start_m=uav.start_m,
        alt_m=uav.alt_m,
        heading_rad=math.radians(uav.heading_deg),
        speed_mps=uav.speed_mps,
        goal_m=uav.goal_m,
        origin=_origin(scenario),
        step_s=scenario.step_s,
        guidance=GuidanceConfig(
            radius_m=sep.horizontal_m,
            vertical_m=sep.vertical_m,
            lookahead_s=det.lookahead_s,
            dv_max_mps=dv_max,
            dheading_max_rad=math.radians(res.dheading_max_deg),
            k1=res.k1,
            k2=res.k2,
            cost=Cost(res.cost),
            margin=res.margin,
            priority=tuple(Strategy(p) for p in res.priority),
            hold_s=res.hold_s,
            method=ResolutionMethod(uav.method_in(res)),
            mvp_mode=res.mvp_mode,
            orca_tau_s=res.orca_tau_s,
        ),
        limits=Limits(
            turn_rate_max_radps=math.radians(perf.turn_rate_max_dps),
            accel_mps2=perf.accel_mps2,
            speed_min_mps=max(0.0, uav.speed_mps - dv_max),
            speed_max_mps=uav.speed_mps + dv_max,
        ),
        channel=_channel(scenario),
        seed=scenario.seed,
        filter_name=trk.filter,
        track_timeout_s=trk.track_timeout_s,
        surveillance_range_m=scenario.adsb.surveillance_range_m,
        on_arrival=ArrivalAction(scenario.on_arrival_of(uav)),
        depart_s=uav.depart_s,
        rf1090=_rf1090(scenario),
    )


def agent_process(scenario: Scenario, run: str, uav_id: str) -> AgentProcessConfig:
    """What `python -m uav_agent` of UAV `uav_id` is handed in a run `run`."""
    return AgentProcessConfig(
        node=node_settings(scenario, run, uav_id), agent=agent_config(scenario, uav_id)
    )


def intruder_script(spec: IntruderSpec) -> IntruderScript:
    """The traffic generator's script of one scenario intruder."""
    return IntruderScript(
        id=spec.id,
        icao=spec.icao_int,
        callsign=spec.callsign,
        start_m=spec.start_m,
        alt_m=spec.alt_m,
        heading_deg=spec.heading_deg,
        speed_mps=spec.speed_mps,
        turn_rate_dps=spec.turn_rate_dps,
        waypoints_m=spec.waypoints_m,
        speed_changes=tuple(sorted((c.t_s, c.speed_mps) for c in spec.speed_changes)),
    )


def traffic_config(scenario: Scenario) -> TrafficConfig:
    """The traffic generator's configuration: every intruder of the scenario."""
    return TrafficConfig(
        intruders=tuple(intruder_script(i) for i in scenario.intruders),
        origin=_origin(scenario),
        step_s=scenario.step_s,
        channel=_channel(scenario),
        seed=scenario.seed,
    )


def traffic_process(scenario: Scenario, run: str) -> TrafficProcessConfig:
    """What `python -m traffic_gen` is handed in a run `run`."""
    return TrafficProcessConfig(
        node=node_settings(scenario, run, TRAFFIC_ID), traffic=traffic_config(scenario)
    )
