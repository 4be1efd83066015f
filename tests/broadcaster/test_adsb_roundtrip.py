"""Seeded round trip of 100,000 random aircraft states through pyModeS.

Each state is encoded as an identification, an even and an odd position and a
velocity squitter; pyModeS decodes all four. Inputs cover the whole globe with
extra weight where encoders go wrong: latitudes within 1e-6 deg either side of
every NL transition, CPR zone edges, the poles, the antimeridian, the 25-ft /
Gillham altitude switch, the subtype 1 / 2 speed switch and the limits of every
field. The checks are the ones a receiver would notice:

- every frame is CRC-valid to pyModeS, with the right ICAO and typecode;
- callsign, category and altitude decode exactly (altitude to its 25-ft or
  100-ft step);
- the even/odd pair resolves globally to within half a CPR step of the input
  (``Dlat_i / 2^18`` and ``Dlon_i / 2^18``, with ``Dlon_i = 360 / max(NL - i, 1)``
  at the decoded latitude), for either frame as the newer; where pyModeS
  declines the pair (the two latitudes lie in different NL zones) that must
  really be the case, and each frame must still resolve locally;
- velocity components within half a step (0.5 kt, 2 kt supersonic), vertical
  rate within 32 ft/min, GNSS-baro difference within 12.5 ft.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

import pyModeS
import pytest
from pyModeS.position import airborne_position_pair, airborne_position_with_ref, cprNL

from broadcaster.adsb import (
    CALLSIGN_ALPHABET,
    encode_airborne_position,
    encode_airborne_velocity,
    encode_identification,
)

N_STATES = 100_000
N_CHUNKS = 10
SEED = 1090
CPR_HALF_STEPS = 2**18
EPS_DEG = 1e-10


def _nl_transitions() -> list[float]:
    """Latitudes where pyModeS's NL steps down, found by bisection (59->58 ... 2->1)."""
    found = []
    for nl in range(59, 1, -1):
        low, high = 0.0, 90.0
        while high - low > 1e-13:
            mid = (low + high) / 2
            low, high = (mid, high) if cprNL(mid) >= nl else (low, mid)
        found.append(low)
    return found


TRANSITIONS = _nl_transitions()


@dataclass(frozen=True)
class State:
    icao: int
    callsign: str
    ident_typecode: int
    category: int
    lat_deg: float
    lon_deg: float
    alt_ft: float
    pos_typecode: int
    surveillance_status: int
    nic_b: int
    time_flag: bool
    east_kt: float
    north_kt: float
    vrate_fpm: float | None
    vrate_source: str
    gnss_baro_diff_ft: float | None
    nac_v: int
    intent_change: bool
    ifr: bool


def _sign(rng: random.Random) -> int:
    return rng.choice((-1, 1))


def _latitude(rng: random.Random) -> float:
    u = rng.random()
    if u < 0.45:
        return rng.uniform(-87.0, 87.0)
    if u < 0.70:  # within 1e-6 deg of an NL transition, either side
        return _sign(rng) * (rng.choice(TRANSITIONS) + _sign(rng) * rng.uniform(0.0, 1e-6))
    if u < 0.75:
        return _sign(rng) * (rng.choice(TRANSITIONS) + rng.choice((-1e-6, 0.0, 1e-6)))
    if u < 0.85:  # CPR latitude zone edges, where YZ wraps
        dlat = rng.choice((6.0, 360.0 / 59))
        edge = dlat * rng.randint(-14, 14)
        return edge + _sign(rng) * rng.uniform(0.0, 1e-7)
    if u < 0.92:
        specials = (0.0, 1e-9, -1e-9, 86.999999, -86.999999, 87.0 - 1e-7, 87.0, -87.0, 90.0)
        return rng.choice(specials) * rng.choice((1, 1, -1))
    return rng.uniform(-90.0, 90.0)


def _longitude(rng: random.Random, lat: float) -> float:
    u = rng.random()
    if u < 0.60:
        return rng.uniform(-180.0, 180.0)
    if u < 0.75:  # the antimeridian
        return _sign(rng) * rng.choice((180.0, 180.0 - rng.uniform(0.0, 1e-6)))
    if u < 0.88:  # CPR longitude zone edges at this latitude
        dlon = 360.0 / max(cprNL(lat) - rng.randint(0, 1), 1)
        edge = dlon * rng.randint(0, int(360 / dlon)) - 180.0
        return min(max(edge + _sign(rng) * rng.uniform(0.0, 1e-7), -180.0), 180.0)
    return _sign(rng) * rng.uniform(0.0, 1e-6)


def _altitude(rng: random.Random) -> float:
    u = rng.random()
    if u < 0.75:
        return rng.uniform(-1000.0, 50175.0)
    if u < 0.95:  # Gillham
        return rng.uniform(50175.0, 126700.0)
    return rng.choice((-1000.0, 0.0, 50175.0, 50187.4, 50187.6, 126700.0, 126649.9))


def _velocity_kt(rng: random.Random) -> tuple[float, float]:
    u = rng.random()
    if u < 0.03:
        return 0.0, 0.0
    if u < 0.08:  # the subtype switch: a component just either side of 1021.5 kt
        big = _sign(rng) * (1021.5 + _sign(rng) * rng.uniform(0.0, 1e-3))
        small = rng.uniform(-200.0, 200.0)
        return (big, small) if rng.random() < 0.5 else (small, big)
    speed = rng.uniform(0.0, 1500.0)
    track = math.radians(rng.choice((0.0, 90.0, 180.0, 270.0)) if u < 0.1 else rng.uniform(0, 360))
    return speed * math.sin(track), speed * math.cos(track)


def _vrate_fpm(rng: random.Random) -> float | None:
    u = rng.random()
    if u < 0.90:
        return rng.uniform(-32000.0, 32000.0)
    if u < 0.95:
        return _sign(rng) * rng.uniform(32000.0, 32607.9)
    return 0.0 if u < 0.98 else None


def _gnss_baro_diff_ft(rng: random.Random) -> float | None:
    u = rng.random()
    if u < 0.95:
        return rng.uniform(-3125.0, 3125.0)
    if u < 0.98:
        return _sign(rng) * rng.uniform(3125.0, 3137.4)
    return None


def make_states(seed: int, count: int) -> list[State]:
    rng = random.Random(seed)
    states = []
    for _ in range(count):
        lat = _latitude(rng)
        east, north = _velocity_kt(rng)
        states.append(
            State(
                icao=rng.getrandbits(24),
                callsign="".join(rng.choices(CALLSIGN_ALPHABET, k=rng.randint(0, 8))),
                ident_typecode=rng.randint(1, 4),
                category=rng.randint(0, 7),
                lat_deg=lat,
                lon_deg=_longitude(rng, lat),
                alt_ft=_altitude(rng),
                pos_typecode=rng.randint(9, 18),
                surveillance_status=rng.randint(0, 3),
                nic_b=rng.randint(0, 1),
                time_flag=rng.random() < 0.5,
                east_kt=east,
                north_kt=north,
                vrate_fpm=_vrate_fpm(rng),
                vrate_source=rng.choice(("gnss", "baro")),
                gnss_baro_diff_ft=_gnss_baro_diff_ft(rng),
                nac_v=rng.randint(0, 7),
                intent_change=rng.random() < 0.5,
                ifr=rng.random() < 0.5,
            )
        )
    return states


def ground_velocity_kt(gs: int, track: float, step: int) -> tuple[int, int]:
    """The integer (east, north) behind pyModeS's ``int(hypot)`` and ``atan2`` track.

    The same search as in test_adsb_velocity: exactly one pair of multiples of
    the step reproduces both numbers.
    """
    s, c = math.sin(math.radians(track)), math.cos(math.radians(track))

    def counts(share: float) -> range:
        # |component| = G * share for some G in [gs, gs + 1).
        return range(math.floor(gs * share / step), math.ceil((gs + 1) * share / step) + 1)

    found = []
    for e_count in counts(abs(s)):
        east = int(math.copysign(e_count * step, s))
        for n_count in counts(abs(c)):
            north = int(math.copysign(n_count * step, c))
            if int(math.sqrt(east * east + north * north)) != gs:
                continue
            trk = math.degrees(math.atan2(east, north))
            if (trk + 360 if trk < 0 else trk) == track:
                found.append((east, north))
    assert len(set(found)) == 1, (gs, track, found)
    return found[0]


def _lon_error_deg(decoded: float, truth: float) -> float:
    return abs((decoded - truth + 180.0) % 360.0 - 180.0)


def _check_position(state: State, lat: float, lon: float, odd: bool) -> None:
    i = 1 if odd else 0
    lat_tol = 360.0 / (60 - i) / CPR_HALF_STEPS + EPS_DEG
    lon_tol = 360.0 / max(cprNL(lat) - i, 1) / CPR_HALF_STEPS + EPS_DEG
    assert abs(lat - state.lat_deg) <= lat_tol, (state, lat, odd)
    assert _lon_error_deg(lon, state.lon_deg) <= lon_tol, (state, lon, odd)


def _decoded_frame(frame: bytes, state: State, typecode: int) -> pyModeS.Decoded:
    decoded = pyModeS.decode(frame.hex())
    assert decoded["crc_valid"] is True, state
    assert decoded["df"] == 17 and decoded["icao"] == f"{state.icao:06X}", state
    assert decoded["typecode"] == typecode, state
    return decoded


def check_state(state: State) -> bool:
    """Encode and decode one state; return True if pyModeS declined the CPR pair."""
    ident = _decoded_frame(
        encode_identification(
            state.icao, state.callsign, typecode=state.ident_typecode, category=state.category
        ),
        state,
        state.ident_typecode,
    )
    assert ident["callsign"] == state.callsign.strip(), state
    assert ident["category"] == state.category, state

    frames = {}
    for odd in (False, True):
        frame = encode_airborne_position(
            state.icao,
            state.lat_deg,
            state.lon_deg,
            state.alt_ft,
            odd=odd,
            typecode=state.pos_typecode,
            surveillance_status=state.surveillance_status,
            nic_b=state.nic_b,
            time_flag=state.time_flag,
        )
        decoded = _decoded_frame(frame, state, state.pos_typecode)
        assert decoded["cpr_format"] == int(odd), state
        assert decoded["surveillance_status"] == state.surveillance_status, state
        assert decoded["nic_b"] == state.nic_b, state
        altitude = decoded["altitude"]
        step = 25 if math.floor((state.alt_ft + 1000) / 25 + 0.5) <= 2047 else 100
        assert (altitude + 1000) % step == 0, (state, altitude)
        assert abs(altitude - state.alt_ft) <= step / 2, (state, altitude)
        frames[odd] = decoded
        # Local decoding against the true position: each frame on its own.
        lat, lon = airborne_position_with_ref(
            int(odd), decoded["cpr_lat"], decoded["cpr_lon"], state.lat_deg, state.lon_deg
        )
        _check_position(state, lat, lon, odd)
    counts = (
        frames[False]["cpr_lat"],
        frames[False]["cpr_lon"],
        frames[True]["cpr_lat"],
        frames[True]["cpr_lon"],
    )
    declined = False
    for even_is_newer in (True, False):
        position = airborne_position_pair(*counts, even_is_newer=even_is_newer)
        if position is None:
            declined = True
            local = [
                airborne_position_with_ref(
                    fmt, frames[bool(fmt)]["cpr_lat"], frames[bool(fmt)]["cpr_lon"],
                    state.lat_deg, state.lon_deg,
                )[0]
                for fmt in (0, 1)
            ]  # fmt: skip
            assert cprNL(local[0]) != cprNL(local[1]), state
        else:
            _check_position(state, position[0], position[1], odd=not even_is_newer)

    velocity = _decoded_frame(
        encode_airborne_velocity(
            state.icao,
            east_kt=state.east_kt,
            north_kt=state.north_kt,
            vrate_fpm=state.vrate_fpm,
            vrate_source=state.vrate_source,
            gnss_baro_diff_ft=state.gnss_baro_diff_ft,
            nac_v=state.nac_v,
            intent_change=state.intent_change,
            ifr=state.ifr,
        ),
        state,
        19,
    )
    supersonic = max(abs(state.east_kt), abs(state.north_kt)) >= 1021.5
    assert velocity["subtype"] == (2 if supersonic else 1), state
    step_kt = 4 if supersonic else 1
    east, north = ground_velocity_kt(velocity["groundspeed"], velocity["track"], step_kt)
    assert abs(east - state.east_kt) <= step_kt / 2 + 1e-9, (state, east)
    assert abs(north - state.north_kt) <= step_kt / 2 + 1e-9, (state, north)
    assert velocity["nac_v"] == state.nac_v, state
    assert velocity["vr_source"] == state.vrate_source.upper(), state
    if state.vrate_fpm is None:
        assert velocity["vertical_rate"] is None, state
    else:
        vrate = velocity["vertical_rate"]
        assert vrate % 64 == 0 and abs(vrate - state.vrate_fpm) <= 32, (state, vrate)
    if state.gnss_baro_diff_ft is None:
        assert velocity["geo_minus_baro"] is None, state
    else:
        diff = velocity["geo_minus_baro"]
        assert abs(diff - state.gnss_baro_diff_ft) <= 12.5, (state, diff)
    return declined


def _near_transition(lat: float) -> bool:
    return any(abs(abs(lat) - b) < 360.0 / 59 / 2**17 for b in TRANSITIONS)


@pytest.mark.slow
@pytest.mark.parametrize("chunk", range(N_CHUNKS))
def test_round_trip_through_pymodes(chunk: int) -> None:
    states = make_states(SEED + chunk, N_STATES // N_CHUNKS)
    declined = [state for state in states if check_state(state)]
    # pyModeS may decline a pair only when it straddles an NL transition (then
    # roughly half of the states sampled within 1e-6 deg of one).
    assert all(_near_transition(state.lat_deg) for state in declined)


def test_sampling_reaches_the_edges() -> None:
    # The generator really produces the cases the round trip claims to cover.
    states = make_states(SEED, N_STATES // N_CHUNKS)
    near = [s for s in states if any(0 < abs(abs(s.lat_deg) - b) <= 1e-6 for b in TRANSITIONS)]
    below = [s for s in near if any(0 < b - abs(s.lat_deg) <= 1e-6 for b in TRANSITIONS)]
    assert len(near) > 2000 and 0.3 < len(below) / len(near) < 0.7
    assert sum(abs(s.lon_deg) == 180.0 for s in states) > 100
    assert sum(180.0 - abs(s.lon_deg) < 1e-6 for s in states) > 1000
    assert sum(s.alt_ft > 50175.0 for s in states) > 1500
    assert max(math.hypot(s.east_kt, s.north_kt) for s in states) > 1490
    assert sum(max(abs(s.east_kt), abs(s.north_kt)) >= 1021.5 for s in states) > 500
    vrates = [s.vrate_fpm for s in states if s.vrate_fpm is not None]
    assert min(vrates) < -32000 and max(vrates) > 32000
    assert sum(abs(s.lat_deg) == 90.0 for s in states) > 10
