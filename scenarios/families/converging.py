"""The ``converging`` family: a seeded crowd of UAVs converging on the middle of a field.

The library's ``converging20`` is this family's case for numpy ``default_rng(20)`` with
the default parameters (``tests/scenarios/test_library.py`` checks that the file is that
case, to the byte). A campaign flies other seeds, sizes, radii and speeds of the same
geometry, which is what the generalisation of a crowd method is measured on.

How a case is drawn, each UAV in turn, until ``n`` are placed (a draw whose start or goal
is nearer than ``spacing_m`` to one already placed is thrown away and drawn again):

1. the start's bearing from the origin, uniform over 360 deg;
2. the start's and the goal's distances from the origin, each uniform over
   ``field_radius_m``;
3. the goal's bearing: the start's opposite, turned by U(-``goal_spread_deg``,
   +``goal_spread_deg``);
4. the speed, uniform over ``speed_mps``, rounded to 0.5 m/s.

Starts and goals are rounded to 10 m, the heading (straight at the goal) to 0.1 deg.
Then the scripted intruders, which never avoid (the first ``intruders`` of three, whose
draws are taken whatever their number): one at 45 m/s straight across from the west,
one at 35 m/s along three waypoints from the south, one at 30 m/s from the north-east
slowing to 20 m/s at t = 200 s; their start points scale with the field's outer radius
(12 km out at 10 km). Last, the scenario's ``seed`` (the channel's and the squitter
schedules' draws). The duration is the longest straight flight plus 30 %, up to the next
10 s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from broadcaster.config import setting
from scenarios.families.params import span

__all__ = ["ConvergingParams", "converging_case"]


@dataclass(frozen=True)
class ConvergingParams:
    """Parameters of the ``converging`` family (defaults: the library's converging20)."""

    n: int = setting(default=20, ge=2, le=200, doc="number of UAVs")
    field_radius_m: tuple[float, float] = span(
        (8000.0, 10000.0), gt=0.0, unit="m", doc="starts and goals this far from the origin"
    )
    goal_spread_deg: float = setting(
        default=40.0, ge=0.0, le=90.0, unit="deg", doc="goal bearing: opposite the start +- this"
    )
    speed_mps: tuple[float, float] = span(
        (25.0, 40.0), gt=0.0, unit="m/s", doc="each UAV's cruise speed"
    )
    spacing_m: float = setting(
        default=2000.0, ge=0.0, unit="m", doc="least distance between starts, and between goals"
    )
    intruders: int = setting(default=3, ge=0, le=3, doc="scripted intruders crossing the field")
    alt_m: float = setting(default=150.0, ge=0.0, unit="m", doc="every aircraft's altitude")
    separation_m: float = setting(default=1000.0, gt=0.0, unit="m", doc="R, horizontal")
    vertical_separation_m: float = setting(default=100.0, gt=0.0, unit="m", doc="R, vertical")
    lookahead_s: float = setting(default=120.0, gt=0.0, unit="s", doc="detection look-ahead")
    dv_max_mps: float = setting(default=8.0, gt=0.0, unit="m/s", doc="largest speed change")
    dheading_max_deg: float = setting(
        default=45.0, gt=0.0, le=180.0, unit="deg", doc="largest heading change"
    )
    step_s: float = setting(default=0.5, gt=0.0, le=1.0, unit="s")


_ATTEMPTS = 100_000


def _point(bearing_deg: float, distance_m: float) -> tuple[float, float]:
    """(east, north) at a bearing clockwise from north, rounded to 10 m."""
    h = np.radians(bearing_deg)
    return (round(float(distance_m * np.sin(h)), -1), round(float(distance_m * np.cos(h)), -1))


def converging_case(
    params: ConvergingParams, rng: np.random.Generator, name: str
) -> tuple[dict[str, Any], dict[str, Any]]:
    """One case (module docstring); raises ValueError when ``n`` UAVs cannot be placed."""
    p = params
    r_lo, r_hi = p.field_radius_m
    s_lo, s_hi = p.speed_mps
    starts: list[tuple[float, float]] = []
    goals: list[tuple[float, float]] = []
    uavs: list[dict[str, Any]] = []
    for _attempt in range(_ATTEMPTS):
        if len(uavs) == p.n:
            break
        bearing = rng.uniform(0.0, 360.0)
        r0, r1 = rng.uniform(r_lo, r_hi, size=2)
        goal_bearing = bearing + 180.0 + rng.uniform(-p.goal_spread_deg, p.goal_spread_deg)
        speed = round(float(rng.uniform(s_lo, s_hi)) * 2) / 2
        start, goal = _point(bearing, r0), _point(goal_bearing, r1)
        if any(math.dist(start, q) < p.spacing_m for q in starts):
            continue
        if any(math.dist(goal, q) < p.spacing_m for q in goals):
            continue
        starts.append(start)
        goals.append(goal)
        heading = math.degrees(math.atan2(goal[0] - start[0], goal[1] - start[1])) % 360.0
        uavs.append(
            {
                "id": f"u{len(uavs):02d}",
                "start_m": list(start),
                "alt_m": p.alt_m,
                "heading_deg": round(heading, 1) % 360.0,
                "speed_mps": speed,
                "goal_m": list(goal),
            }
        )
    if len(uavs) < p.n:
        raise ValueError(
            f"converging: cannot place {p.n} UAVs {p.spacing_m:g} m apart on a field of radius "
            f"{r_lo:g}-{r_hi:g} m; lower n or spacing_m, or widen field_radius_m"
        )
    scale = r_hi / 10000.0
    y0, x1, hdg = (round(float(v), -1) for v in rng.uniform(-3000.0 * scale, 3000.0 * scale, 3))
    far = 12000.0 * scale
    scripted = [
        {
            "id": "x_straight",
            "start_m": [-far, y0],
            "alt_m": p.alt_m,
            "heading_deg": 90.0,
            "speed_mps": 45.0,
        },
        {
            "id": "x_waypoints",
            "start_m": [x1, -far],
            "alt_m": p.alt_m,
            "heading_deg": 0.0,
            "speed_mps": 35.0,
            "waypoints_m": [[x1, -2000.0 * scale], [-x1 / 2, 2000.0 * scale], [-x1 / 2, far]],
        },
        {
            "id": "x_slowing",
            "start_m": [9000.0 * scale, 9000.0 * scale],
            "alt_m": p.alt_m,
            "heading_deg": round(225.0 + hdg / (300.0 * scale), 1),
            "speed_mps": 30.0,
            "speed_changes": [{"t_s": 200.0, "speed_mps": 20.0}],
        },
    ]
    seed = int(rng.integers(2**31))
    max_straight_s = max(math.dist(u["start_m"], u["goal_m"]) / u["speed_mps"] for u in uavs)
    scenario: dict[str, Any] = {
        "name": name,
        "description": (
            f"{p.n} UAVs at {s_lo:g}-{s_hi:g} m/s converging across a field of radius "
            f"{r_lo / 1000:g}-{r_hi / 1000:g} km with {p.intruders} scripted intruders; "
            f"R = {p.separation_m:g} m (seeded, generated)."
        ),
        "seed": seed,
        "duration_s": float(math.ceil(1.3 * max_straight_s / 10.0) * 10),
        "step_s": p.step_s,
        "separation": {"horizontal_m": p.separation_m, "vertical_m": p.vertical_separation_m},
        "detection": {"lookahead_s": p.lookahead_s},
        "resolution": {"dv_max_mps": p.dv_max_mps, "dheading_max_deg": p.dheading_max_deg},
        "uavs": uavs,
    }
    if p.intruders:
        scenario["intruders"] = scripted[: p.intruders]
    return scenario, {}
