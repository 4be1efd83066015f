"""WGS-84 geodetic <-> local ENU around a scenario origin (pymap3d does the geodesy).

The local frame is East-North-Up: x east, y north, z up, metres, with its origin
at the scenario's `origin` (latitude, longitude, ellipsoidal height).

The simulated world is flat: aircraft move in the horizontal tangent plane of
the origin (x, y) and carry their altitude separately, as a height above the
WGS-84 ellipsoid. `plane_to_geodetic` and `geodetic_to_plane` map that plane
to latitude and longitude and back (the point of the tangent plane vertically
below or above the aircraft), so that Earth curvature never leaks into the
vertical: two aircraft at 1,000 m are at the same altitude however far apart.
ADS-B barometric altitude is treated as that same height (no atmosphere
model): a simulator choice, stated here once. The full ENU conversions are
there too for callers that want them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pymap3d

__all__ = [
    "GeoOrigin",
    "enu_to_geodetic",
    "geodetic_to_enu",
    "geodetic_to_plane",
    "plane_to_geodetic",
]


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


def plane_to_geodetic(x_east_m: float, y_north_m: float, origin: GeoOrigin) -> tuple[float, float]:
    """A point (x_east_m, y_north_m) of the origin's tangent plane -> (lat_deg, lon_deg)."""
    lat, lon, _ = enu_to_geodetic(x_east_m, y_north_m, 0.0, origin)
    return lat, lon


def geodetic_to_plane(lat_deg: float, lon_deg: float, origin: GeoOrigin) -> tuple[float, float]:
    """(lat_deg, lon_deg) -> the tangent-plane point (x_east_m, y_north_m) of that vertical.

    The inverse of `plane_to_geodetic`: the plane rises above the ellipsoid by
    about d**2 / (2 R_earth) at distance d; each pass moves the trial height by
    the point's offset from the plane (`up`), and three passes leave less than
    a millimetre at 300 km.
    """
    height_m = origin.alt_m
    e = n = 0.0
    for _ in range(3):
        e, n, up = geodetic_to_enu(lat_deg, lon_deg, height_m, origin)
        height_m -= up
    return e, n
