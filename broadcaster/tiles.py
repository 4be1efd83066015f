"""Geographic tiles of the ADS-B key space: an agent receives only what is in range.

Every squitter is published under the tile its sender is in (``air/adsb/<tile>/<ICAO>``,
see :mod:`broadcaster.bus.keys`), a square of ``TILE_M`` on the scenario's local plane
(x east, y north, metres around the scenario origin), named ``"<i>_<j>"`` with
``i = floor(x / TILE_M)``, ``j = floor(y / TILE_M)``. An agent with a finite
surveillance range (the range of its receiver) listens to every tile that comes
within that range of its own position, and follows them as it moves; Zenoh then
never delivers it the frames of the others. Senders that cannot say where they
are (ingest of a real receiver, replay) publish under ``WIDE``, which every
listener hears.

The tile size is one constant for every fleet, so agents with different ranges
share one key space. A range that would need more than ``MAX_TILES`` tiles, or an
unlimited one (the paper's perfect surveillance, the default), listens to all
tiles: ``tiles_within`` returns None.

Pure: no Zenoh, no clock.
"""

from __future__ import annotations

import math
from typing import Final

__all__ = ["MAX_TILES", "TILE_M", "WIDE", "tile_of", "tiles_within"]

TILE_M: Final = 5000.0
MAX_TILES: Final = 100
WIDE: Final = "wide"


def tile_of(x_m: float, y_m: float) -> str:
    """The tile of a position on the local plane."""
    if not (math.isfinite(x_m) and math.isfinite(y_m)):
        return WIDE
    return f"{math.floor(x_m / TILE_M)}_{math.floor(y_m / TILE_M)}"


def tiles_within(x_m: float, y_m: float, range_m: float | None) -> frozenset[str] | None:
    """Every tile with a point within range_m of (x_m, y_m), plus WIDE; None: all tiles."""
    if range_m is None or not math.isfinite(range_m) or not math.isfinite(x_m + y_m):
        return None
    i0, i1 = math.floor((x_m - range_m) / TILE_M), math.floor((x_m + range_m) / TILE_M)
    j0, j1 = math.floor((y_m - range_m) / TILE_M), math.floor((y_m + range_m) / TILE_M)
    if (i1 - i0 + 1) * (j1 - j0 + 1) > MAX_TILES:
        return None
    tiles = {WIDE}
    for i in range(i0, i1 + 1):
        # distance from the point to the tile's square, per axis
        dx = max(i * TILE_M - x_m, 0.0, x_m - (i + 1) * TILE_M)
        for j in range(j0, j1 + 1):
            dy = max(j * TILE_M - y_m, 0.0, y_m - (j + 1) * TILE_M)
            if math.hypot(dx, dy) <= range_m:
                tiles.add(f"{i}_{j}")
    return frozenset(tiles)
