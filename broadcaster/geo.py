"""WGS-84 geodetic <-> local ENU around a scenario origin (pymap3d does the geodesy).

The local frame is East-North-Up: x east, y north, z up, metres, with its origin
at the scenario's `origin` (latitude, longitude, ellipsoidal height). Altitudes
in this project are heights above the WGS-84 ellipsoid at the codec boundary;
ADS-B barometric altitude is treated as the same height (no atmosphere model):
a simulator choice, stated here once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pymap3d

__all__ = ["GeoOrigin", "enu_to_geodetic", "geodetic_to_enu"]


@dataclass(frozen=True)
class GeoOrigin:
    """The origin of a local ENU frame.

    lat_deg: geodetic latitude, -90 <= lat_deg <= 90.
    lon_deg: longitude, -180 <= lon_deg <= 180.
    alt_m: height above the WGS-84 ellipsoid, metres.
    """

    lat_deg: float
    lon_deg: float
    alt_m: float = 0.0

    def __post_init__(self) -> None:
        for name, value, low, high in (
            ("lat_deg", self.lat_deg, -90.0, 90.0),
            ("lon_deg", self.lon_deg, -180.0, 180.0),
            ("alt_m", self.alt_m, -1.0e4, 1.0e5),
        ):
            if not (math.isfinite(value) and low <= value <= high):
                raise ValueError(f"{name}: {value!r} is outside {low:g} <= {name} <= {high:g}")


def geodetic_to_enu(
    lat_deg: float, lon_deg: float, alt_m: float, origin: GeoOrigin
) -> tuple[float, float, float]:
    """WGS-84 (lat_deg, lon_deg, alt_m) -> local (x_east_m, y_north_m, z_up_m)."""
    e, n, u = pymap3d.geodetic2enu(
        lat_deg, lon_deg, alt_m, origin.lat_deg, origin.lon_deg, origin.alt_m
    )
    return float(e), float(n), float(u)


def enu_to_geodetic(
    x_east_m: float, y_north_m: float, z_up_m: float, origin: GeoOrigin
) -> tuple[float, float, float]:
    """Local (x_east_m, y_north_m, z_up_m) -> WGS-84 (lat_deg, lon_deg, alt_m).

    Longitude is wrapped to [-180, 180).
    """
    lat, lon, alt = pymap3d.enu2geodetic(
        x_east_m, y_north_m, z_up_m, origin.lat_deg, origin.lon_deg, origin.alt_m
    )
    lon_wrapped = (float(lon) + 180.0) % 360.0 - 180.0
    return float(lat), lon_wrapped, float(alt)
