"""From an aircraft's state to the squitters it transmits.

The codec boundary: the state is SI in the local frame (x east, y north in the
origin's tangent plane, altitude in metres, velocities in m/s); the frames
carry WGS-84 latitude and longitude, feet, knots and ft/min.
"""

from __future__ import annotations

from dataclasses import dataclass

from broadcaster.adsb import (
    encode_airborne_position,
    encode_airborne_velocity,
    encode_identification,
)
from broadcaster.geo import GeoOrigin, plane_to_geodetic
from broadcaster.schedule import FrameKind

__all__ = ["FPM_PER_MPS", "FT_PER_M", "KT_PER_MPS", "TransmittedState", "encode_frame"]

FT_PER_M = 1.0 / 0.3048
KT_PER_MPS = 3600.0 / 1852.0
FPM_PER_MPS = 60.0 / 0.3048


@dataclass(frozen=True)
class TransmittedState:
    """What the transmitter knows of itself when a squitter is due."""

    x_m: float
    y_m: float
    alt_m: float
    vx_mps: float
    vy_mps: float
    vz_mps: float


def encode_frame(
    kind: FrameKind,
    icao: int,
    callsign: str,
    state: TransmittedState,
    origin: GeoOrigin,
    *,
    emitter: tuple[int, int] = (4, 0),
) -> bytes:
    """The 14-byte DF17 frame of this kind for this state.

    ``emitter`` is the (typecode, category) of the identification message: the emitter
    category set (4 = A ... 1 = D) and the category in it; (4, 0) = no information.
    """
    if kind is FrameKind.IDENTIFICATION:
        return encode_identification(icao, callsign, typecode=emitter[0], category=emitter[1])
    if kind is FrameKind.VELOCITY:
        return encode_airborne_velocity(
            icao,
            east_kt=state.vx_mps * KT_PER_MPS,
            north_kt=state.vy_mps * KT_PER_MPS,
            vrate_fpm=state.vz_mps * FPM_PER_MPS,
        )
    lat_deg, lon_deg = plane_to_geodetic(state.x_m, state.y_m, origin)
    return encode_airborne_position(
        icao,
        lat_deg,
        lon_deg,
        state.alt_m * FT_PER_M,
        odd=kind is FrameKind.POSITION_ODD,
    )
