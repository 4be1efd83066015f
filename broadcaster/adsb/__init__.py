"""Bit-exact ADS-B 1090ES DF17 encoder (DO-260B), the counterpart of pyModeS.

Three extended-squitter messages, one module each (the bit map is at the top
of each module):

- :func:`encode_identification` — BDS 0,8, TC 1-4 (:mod:`.identification`)
- :func:`encode_airborne_position` — BDS 0,5, TC 9-18, CPR (:mod:`.position`)
- :func:`encode_airborne_velocity` — BDS 0,9, TC 19, subtypes 1-2
  (:mod:`.velocity`)

Each returns the 14-byte frame (DF=17, CA=5, ICAO, ME, parity). Inputs are in
the units of the message (ft, kt, ft/min, degrees), as the names say. Pure
functions: no I/O, no clock, no state. Bad input raises an
:class:`EncodeError` (a :class:`ValueError`) that names the field and its
allowed range; nothing is clipped.
"""

from broadcaster.adsb._common import parse_icao
from broadcaster.adsb.errors import (
    EncodeError,
    FieldTypeError,
    InvalidCallsignError,
    InvalidIcaoError,
    NotFiniteError,
    OutOfRangeError,
)
from broadcaster.adsb.identification import CALLSIGN_ALPHABET, encode_identification
from broadcaster.adsb.position import (
    ALT_FT_MAX,
    ALT_FT_MIN,
    ALT_FT_Q1_MAX,
    altitude_code,
    cpr_encode_airborne,
    cpr_nl,
    encode_airborne_position,
)
from broadcaster.adsb.velocity import (
    GNSS_BARO_DIFF_FT_LIMIT,
    SPEED_KT_LIMIT,
    VRATE_FPM_LIMIT,
    encode_airborne_velocity,
)

__all__ = [
    "ALT_FT_MAX",
    "ALT_FT_MIN",
    "ALT_FT_Q1_MAX",
    "CALLSIGN_ALPHABET",
    "GNSS_BARO_DIFF_FT_LIMIT",
    "SPEED_KT_LIMIT",
    "VRATE_FPM_LIMIT",
    "EncodeError",
    "FieldTypeError",
    "InvalidCallsignError",
    "InvalidIcaoError",
    "NotFiniteError",
    "OutOfRangeError",
    "altitude_code",
    "cpr_encode_airborne",
    "cpr_nl",
    "encode_airborne_position",
    "encode_airborne_velocity",
    "encode_identification",
    "parse_icao",
]
