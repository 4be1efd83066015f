"""Airborne position message (BDS 0,5) with barometric altitude, TC 9-18.

DO-260B §2.2.3.2.3 (ME layout), §2.2.3.2.3.4 (altitude), Appendix A.1.7 (CPR).
ME field, 56 bits, numbered as in the standard (ME bit 1 = frame bit 33)::

    ME bits  1-5   6-7   8    9-20     21   22   23-39          40-56
            +-----+-----+----+--------+----+----+--------------+--------------+
            | TC  | SS  | NB | ALT    | T  | F  | LAT-CPR YZ   | LON-CPR XZ   |
            |9..18|     |    | (12)   |    |    | (17)         | (17)         |
            +-----+-----+----+--------+----+----+--------------+--------------+

    TC   type code 9-18: barometric altitude; the value states NUCp / NIC
    SS   surveillance status (0 none, 1 permanent alert, 2 temporary alert, 3 SPI)
    NB   NIC supplement-B (single-antenna flag in version-0 transponders)
    T    time flag (1 = time of applicability synchronised to UTC)
    F    CPR format (0 = even, 1 = odd)

ALT, the 12-bit altitude code (the 13-bit Mode S AC code without its M bit)::

      ALT bit  1  2  3  4  5  6  7  8  9 10 11 12
              C1 A1 C2 A2 C4 A4 B1  Q B2 D2 B4 D4

- Q = 1: the 11 bits other than Q, read as one binary number N from bit 1 to
  bit 12, give ``altitude = 25 * N - 1000`` ft: -1,000 to 50,175 ft.
- Q = 0: 100-ft Gillham (Mode C) code, used here above 50,175 ft and up to
  126,700 ft. ``D2 D4 A1 A2 A4 B1 B2 B4`` is the Gray-coded 500-ft count
  (``n500``), ``C1 C2 C4`` the 100-ft count (``n100`` in 1..5, Gray-coded,
  5 sent as 7, counted downwards when ``n500`` is odd), and
  ``altitude = 500 * n500 + 100 * n100 - 1300`` ft.
- All twelve bits zero means "no altitude"; it is never produced here.

CPR (Appendix A.1.7.1, airborne, Nb = 17): with NZ = 15 and i = 0 (even) or
1 (odd)::

    Dlat_i = 360 / (4 NZ - i)
    YZ_i   = floor(2^17 * MOD(lat, Dlat_i) / Dlat_i + 1/2)
    Rlat_i = Dlat_i * (YZ_i / 2^17 + floor(lat / Dlat_i))
    Dlon_i = 360 / (NL(Rlat_i) - i)      (360 when NL(Rlat_i) - i = 0)
    XZ_i   = floor(2^17 * MOD(lon, Dlon_i) / Dlon_i + 1/2)

and the fields carry ``YZ_i mod 2^17`` and ``XZ_i mod 2^17``. NL comes from
Rlat, the latitude the receiver will decode, not from the input latitude: near
an NL transition the two can differ, and only Rlat keeps the longitude zone of
encoder and decoder the same. The decoded position lies within half a CPR step
of the input: ``Dlat_i / 2^18`` in latitude, ``Dlon_i / 2^18`` in longitude.
"""

from __future__ import annotations

import math
from bisect import bisect_left

from broadcaster.adsb._common import check_flag, check_int, check_real, df17_frame, parse_icao
from broadcaster.adsb.errors import OutOfRangeError

__all__ = [
    "ALT_FT_MAX",
    "ALT_FT_MIN",
    "ALT_FT_Q1_MAX",
    "altitude_code",
    "cpr_encode_airborne",
    "cpr_nl",
    "encode_airborne_position",
]

ALT_FT_MIN = -1000
"""Lowest altitude the 12-bit code carries (Q = 1, N = 0)."""
ALT_FT_Q1_MAX = 50175
"""Highest altitude of the 25-ft (Q = 1) code; above it the Gillham code is used."""
ALT_FT_MAX = 126700
"""Highest altitude of the 100-ft Gillham code (n500 = 255, n100 = 5)."""

_NZ = 15
_CPR_SCALE = 1 << 17
_CPR_MASK = _CPR_SCALE - 1
_DLAT_DEG = (360.0 / (4 * _NZ), 360.0 / (4 * _NZ - 1))  # even, odd


def _nl_transition_latitudes_deg() -> tuple[float, ...]:
    """Latitudes where NL steps from k to k - 1, for k = 59 down to 2, ascending.

    Inverts A.1.7.2, ``NL = floor(2 pi / acos(1 - (1 - cos(pi / 2NZ)) / cos^2 lat))``:
    NL >= k exactly when ``cos^2 lat >= (1 - cos(pi / 2NZ)) / (1 - cos(2 pi / k))``.
    The k = 2 transition is 87 deg in exact arithmetic and is pinned there.
    """
    a = 1.0 - math.cos(math.pi / (2 * _NZ))
    latitudes = [
        math.degrees(math.acos(math.sqrt(a / (1.0 - math.cos(2.0 * math.pi / k)))))
        for k in range(4 * _NZ - 1, 2, -1)
    ]
    latitudes.append(87.0)
    return tuple(latitudes)


_NL_TRANSITIONS_DEG = _nl_transition_latitudes_deg()
_NL_MAX = 4 * _NZ - 1  # 59


def cpr_nl(lat_deg: float) -> int:
    """Return NL, the number of CPR longitude zones at a latitude (A.1.7.2).

    59 at the equator, 2 at +-87 deg, 1 poleward of +-87 deg. Exactly on a
    transition latitude the lower count applies, as in DO-260B's NL table
    (``NL = 59 if |lat| < 10.47047130 ...``), except at +-87 deg, which the
    standard assigns NL = 2.

    Args:
        lat_deg: latitude in degrees, -90 <= lat_deg <= 90.
    """
    abs_lat = abs(lat_deg)
    if abs_lat == 87.0:
        return 2
    # Transitions <= abs_lat have been crossed.
    crossed = bisect_left(_NL_TRANSITIONS_DEG, abs_lat)
    if crossed < len(_NL_TRANSITIONS_DEG) and _NL_TRANSITIONS_DEG[crossed] == abs_lat:
        crossed += 1
    return _NL_MAX - crossed


def cpr_encode_airborne(lat_deg: float, lon_deg: float, *, odd: bool) -> tuple[int, int]:
    """Return the 17-bit airborne CPR counts ``(YZ, XZ)`` of a position (A.1.7.1).

    Inputs are not range-checked here; :func:`encode_airborne_position` does.

    Args:
        lat_deg: latitude in degrees.
        lon_deg: longitude in degrees.
        odd: True for the odd format (i = 1), False for even (i = 0).
    """
    i = 1 if odd else 0
    dlat = _DLAT_DEG[i]
    lat_zones = lat_deg / dlat
    lat_zone = math.floor(lat_zones)
    yz = math.floor(_CPR_SCALE * (lat_zones - lat_zone) + 0.5)
    # Rlat uses YZ before the mod 2^17: YZ = 2^17 is the next zone's start.
    rlat = dlat * (lat_zone + yz / _CPR_SCALE)
    lon_zone_count = cpr_nl(rlat) - i
    dlon = 360.0 / lon_zone_count if lon_zone_count > 0 else 360.0
    lon_zones = lon_deg / dlon
    xz = math.floor(_CPR_SCALE * (lon_zones - math.floor(lon_zones)) + 0.5)
    return yz & _CPR_MASK, xz & _CPR_MASK


def _gray(value: int) -> int:
    return value ^ (value >> 1)


def altitude_code(alt_ft: float) -> int:
    """Return the 12-bit ALT field for a barometric altitude (§2.2.3.2.3.4).

    Rounds to the nearest 25 ft (Q = 1) from -1,000 to 50,175 ft; above that to
    the nearest 100 ft in the Gillham code (Q = 0), up to 126,700 ft.

    Args:
        alt_ft: barometric (pressure) altitude in feet,
            -1000 <= alt_ft <= 126700.

    Raises:
        NotFiniteError, OutOfRangeError, FieldTypeError: as for ``alt_ft`` of
            :func:`encode_airborne_position`.
    """
    alt = check_real(
        "alt_ft", alt_ft, f"{ALT_FT_MIN} <= alt_ft <= {ALT_FT_MAX}", ALT_FT_MIN, ALT_FT_MAX
    )
    n25 = math.floor((alt - ALT_FT_MIN) / 25.0 + 0.5)
    if n25 <= 0x7FF:
        # N's bits 10..4 above Q, bits 3..0 below it.
        return ((n25 >> 4) << 5) | 0x10 | (n25 & 0xF)
    # Gillham: 100-ft steps counted from -1,200 ft.
    n100_total = math.floor((alt + 1200.0) / 100.0 + 0.5)
    n500, step = divmod(n100_total, 5)
    n100 = 5 - step if n500 & 1 else step + 1
    if n100 == 5:
        n100 = 7
    g500 = _gray(n500)  # D2 D4 A1 A2 A4 B1 B2 B4, MSB first
    g100 = _gray(n100)  # C1 C2 C4, MSB first
    d2, d4 = (g500 >> 7) & 1, (g500 >> 6) & 1
    a1, a2, a4 = (g500 >> 5) & 1, (g500 >> 4) & 1, (g500 >> 3) & 1
    b1, b2, b4 = (g500 >> 2) & 1, (g500 >> 1) & 1, g500 & 1
    c1, c2, c4 = (g100 >> 2) & 1, (g100 >> 1) & 1, g100 & 1
    # C1 A1 C2 A2 C4 A4 B1 Q B2 D2 B4 D4, with Q = 0.
    return (
        (c1 << 11) | (a1 << 10) | (c2 << 9) | (a2 << 8) | (c4 << 7) | (a4 << 6)
        | (b1 << 5) | (b2 << 3) | (d2 << 2) | (b4 << 1) | d4
    )  # fmt: skip


_TC_ALLOWED = "9 <= typecode <= 18 (barometric altitude; GNSS-height typecodes 20-22 unsupported)"


def encode_airborne_position(
    icao: str | int,
    lat_deg: float,
    lon_deg: float,
    alt_ft: float,
    *,
    odd: bool,
    typecode: int = 11,
    surveillance_status: int = 0,
    nic_b: int = 0,
    time_flag: bool = False,
) -> bytes:
    """Encode a DF17 airborne position squitter with barometric altitude.

    Args:
        icao: 24-bit address, 6 hex digits (case-insensitive) or an int.
        lat_deg: WGS-84 latitude in degrees, -90 <= lat_deg <= 90.
        lon_deg: WGS-84 longitude in degrees, -180 <= lon_deg <= 180.
        alt_ft: barometric altitude in feet, -1000 <= alt_ft <= 126700; 25-ft
            steps up to 50,175 ft, 100-ft Gillham steps above.
        odd: CPR format, True = odd, False = even. A receiver needs one of
            each (or a reference position) to resolve the position.
        typecode: 9 to 18 (barometric altitude); states the position
            integrity (NIC with ``nic_b``).
        surveillance_status: 0 to 3 (0 = no condition).
        nic_b: NIC supplement-B, 0 or 1.
        time_flag: True if the time of applicability is UTC-synchronised.

    Returns:
        The 14-byte (112-bit) frame, parity included.

    Raises:
        OutOfRangeError, NotFiniteError, FieldTypeError, InvalidIcaoError: all
            :class:`ValueError`, naming the field and its allowed range.
    """
    address = parse_icao(icao)
    tc = check_int("typecode", typecode, 0, 31)
    if not 9 <= tc <= 18:
        raise OutOfRangeError("typecode", typecode, _TC_ALLOWED)
    ss = check_int("surveillance_status", surveillance_status, 0, 3)
    nic = 1 if check_flag("nic_b", nic_b) else 0
    t_bit = 1 if check_flag("time_flag", time_flag) else 0
    f_bit = 1 if check_flag("odd", odd) else 0
    lat = check_real("lat_deg", lat_deg, "-90 <= lat_deg <= 90", -90.0, 90.0)
    lon = check_real("lon_deg", lon_deg, "-180 <= lon_deg <= 180", -180.0, 180.0)
    ac = altitude_code(alt_ft)
    yz, xz = cpr_encode_airborne(lat, lon, odd=bool(f_bit))
    me = (
        (tc << 51) | (ss << 49) | (nic << 48) | (ac << 36)
        | (t_bit << 35) | (f_bit << 34) | (yz << 17) | xz
    )  # fmt: skip
    return df17_frame(address, me)
