"""Geographic tiles of the ADS-B key space (broadcaster.tiles)."""

import math
import random

import pytest

from broadcaster.tiles import MAX_TILES, TILE_M, WIDE, tile_of, tiles_within


def test_tiles_are_named_by_floor_of_the_position():
    assert tile_of(0.0, 0.0) == "0_0"
    assert tile_of(TILE_M - 0.01, -0.01) == "0_-1"
    assert tile_of(-TILE_M, 2.5 * TILE_M) == "-1_2"
    assert tile_of(math.nan, 0.0) == WIDE


def test_every_sender_within_range_is_in_a_listened_tile_and_far_ones_are_not():
    rng = random.Random(7)
    for _ in range(2000):
        range_m = rng.uniform(500.0, 20_000.0)
        x, y = rng.uniform(-50_000, 50_000), rng.uniform(-50_000, 50_000)
        tiles = tiles_within(x, y, range_m)
        assert tiles is not None and WIDE in tiles
        bearing = rng.uniform(0, 2 * math.pi)
        near = rng.uniform(0, range_m)
        assert tile_of(x + near * math.sin(bearing), y + near * math.cos(bearing)) in tiles
        # beyond range plus a tile's diagonal nothing is heard
        far = range_m + TILE_M * math.sqrt(2) + 1.0
        assert tile_of(x + far * math.sin(bearing), y + far * math.cos(bearing)) not in tiles


def test_a_small_range_listens_to_few_tiles_an_unlimited_one_to_all():
    # 2 km around the middle of a tile: that tile alone (and WIDE)
    assert tiles_within(TILE_M / 2, TILE_M / 2, 2000.0) == {WIDE, "0_0"}
    # at a corner, the four tiles that meet there
    assert tiles_within(0.0, 0.0, 100.0) == {WIDE, "0_0", "-1_0", "0_-1", "-1_-1"}
    assert tiles_within(0.0, 0.0, None) is None
    assert tiles_within(0.0, 0.0, math.inf) is None
    # a range that needs more than MAX_TILES tiles listens to all
    assert tiles_within(0.0, 0.0, TILE_M * math.sqrt(MAX_TILES)) is None


@pytest.mark.parametrize("range_m", [5000.0, 20_000.0])
def test_the_tile_count_stays_within_the_limit(range_m):
    tiles = tiles_within(1234.0, -5678.0, range_m)
    assert tiles is not None and len(tiles) - 1 <= MAX_TILES
