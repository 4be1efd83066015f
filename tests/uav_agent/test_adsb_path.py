"""The agent's mind through the real air interface, and without Zenoh."""

import math
import subprocess
import sys

import numpy as np
import pytest

from broadcaster.frames import TransmittedState, encode_frame
from broadcaster.geo import GeoOrigin
from broadcaster.schedule import SquitterSchedule
from uav_agent.reception import PositionReport, Receiver, VelocityReport
from uav_agent.tracking import make_tracker

ORIGIN = GeoOrigin(47.0, 8.0, 400.0)


@pytest.mark.parametrize("filter_name", ["ukf", "ekf", "kf"])
def test_straight_flight_through_adsb_is_tracked_within_15_m_rms(filter_name):
    icao = 0x3C6586
    schedule = SquitterSchedule(icao, seed=5)
    rx = Receiver(ORIGIN, own_icao=0x111111)
    tracker = make_tracker(filter_name=filter_name)
    v = np.array([120.0, -60.0, 2.0])  # east, north, up m/s
    p0 = np.array([-20_000.0, 15_000.0, 1500.0])
    errors = []
    for k in range(1201):  # 120 s at 0.1 s
        t_s = k * 0.1
        for due in schedule.due(t_s):
            p = p0 + v * due.t_s
            frame = encode_frame(due.kind, icao, "TEST1", TransmittedState(*p, *v), ORIGIN)
            report = rx.receive(frame, due.t_s)
            if isinstance(report, PositionReport):
                tracker.update_position(icao, report.t_s, (report.x_m, report.y_m, report.alt_m))
            elif isinstance(report, VelocityReport):
                tracker.update_velocity(
                    icao, report.t_s, (report.vx_mps, report.vy_mps, report.vz_mps)
                )
        if t_s >= 20.0 and icao in tracker:  # settled
            (x, y, _), _ = tracker.straight_states(t_s)[icao]
            truth = p0 + v * t_s
            errors.append(math.hypot(x - truth[0], y - truth[1]))
    rms = math.sqrt(np.mean(np.square(errors)))
    assert len(errors) > 900
    assert rms < 15.0, rms
    assert rx.stats.rejected_total == 0


def test_no_core_module_imports_zenoh():
    core_modules = [
        "broadcaster.adsb",
        "broadcaster.crc",
        "broadcaster.geo",
        "broadcaster.schedule",
        "broadcaster.channel",
        "broadcaster.frames",
        "broadcaster.bus.keys",
        "uav_agent.reception",
        "uav_agent.tracking",
        "uav_agent.vo",
        "uav_agent.resolution",
        "uav_agent.guidance",
        "uav_agent.kinematics",
        "uav_agent.core",
        "traffic_gen.script",
        "traffic_gen.core",
        "scenarios.schema",
        "scenarios.metrics",
        "scenarios.record",
    ]
    code = "import importlib, sys\n" + "".join(
        f"importlib.import_module({m!r})\n" for m in core_modules
    )
    code += "print('zenoh' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
