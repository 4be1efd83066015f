"""Airborne velocity message (BDS 0,9), TC 19, ground-velocity subtypes 1 and 2.

DO-260B §2.2.3.2.6.1 (subtype 1, subsonic) and §2.2.3.2.6.2 (subtype 2,
supersonic). ME field, 56 bits, numbered as in the standard (ME bit 1 = frame
bit 33)::

    ME bits  1-5   6-8   9    10   11-13  14   15-24   25   26-35
            +-----+----+----+----+------+----+-------+----+-------+
            | TC  | ST | IC |IFR | NACv |Dew | Vew   |Dns | Vns   |
            | =19 |1,2 |    |    |      |    | (10)  |    | (10)  |
            +-----+----+----+----+------+----+-------+----+-------+
    ME bits  36   37   38-46  47-48  49   50-56
            +----+----+------+------+----+-------+
            |Src |Svr | VR   | res  | Sd | dAlt  |
            |    |    | (9)  | =00  |    | (7)   |
            +----+----+------+------+----+-------+

    ST    subtype: 1 = ground speed, subsonic (1-kt steps);
                   2 = ground speed, supersonic (4-kt steps)
    IC    intent change flag          IFR  IFR capability flag
    NACv  navigation accuracy category for velocity, 0-7
    Dew   0 = eastward, 1 = westward;  Vew  = |east| / step + 1  (0 = no data)
    Dns   0 = northward, 1 = southward; Vns = |north| / step + 1 (0 = no data)
    Src   vertical-rate source, 0 = GNSS (geometric), 1 = barometric
    Svr   0 = up, 1 = down;  VR = |vertical rate| / 64 ft/min + 1 (0 = no data)
    Sd    0 = GNSS altitude above baro, 1 = below;
          dAlt = |GNSS - baro| / 25 ft + 1 (0 = no data)

Every magnitude is rounded to the nearest step. The all-ones codes mean "more
than the largest step" (Vew/Vns 1023: > 1021.5 kt subtype 1, > 4086 kt
subtype 2; VR 511: > 32,608 ft/min; dAlt 127: > 3,137.5 ft); the encoder does
not emit them and rejects values that would need them.
"""

from __future__ import annotations

import math

from broadcaster.adsb._common import check_flag, check_int, check_real, df17_frame, parse_icao
from broadcaster.adsb.errors import FieldTypeError, OutOfRangeError

__all__ = [
    "GNSS_BARO_DIFF_FT_LIMIT",
    "SPEED_KT_LIMIT",
    "VRATE_FPM_LIMIT",
    "encode_airborne_velocity",
]

_TC_VELOCITY = 19

SPEED_KT_LIMIT: dict[int, float] = {1: 1021.5, 2: 4086.0}
"""Per subtype, the exclusive bound on each velocity component's magnitude in kt."""
_SPEED_STEP_KT = {1: 1, 2: 4}
_SPEED_MAX_CODE = 1021  # + 1 = 1022, the largest code with an exact value

VRATE_FPM_LIMIT = 32608.0
"""Exclusive bound on the vertical-rate magnitude in ft/min (largest code 510)."""
_VRATE_STEP_FPM = 64
_VRATE_MAX_CODE = 509

GNSS_BARO_DIFF_FT_LIMIT = 3137.5
"""Exclusive bound on the GNSS-minus-baro difference magnitude in ft (code 126)."""
_DIFF_STEP_FT = 25
_DIFF_MAX_CODE = 125

_VRATE_SOURCES = {"gnss": 0, "baro": 1}

_INF = math.inf


def _speed_allowed(field: str, subtype: int, chosen: bool) -> str:
    note = f"subtype {subtype}, chosen for this speed" if chosen else f"subtype {subtype}"
    limit = SPEED_KT_LIMIT[subtype]
    return f"-{limit:g} < {field} < {limit:g} ({note})"


# Messages are built once here: formatting them per call would cost more than
# the encoding itself.
_SPEED_ALLOWED = {
    (field, subtype, chosen): _speed_allowed(field, subtype, chosen)
    for field in ("east_kt", "north_kt")
    for subtype in SPEED_KT_LIMIT
    for chosen in (False, True)
}
_AUTO_ALLOWED = {
    field: f"-{SPEED_KT_LIMIT[2]:g} < {field} < {SPEED_KT_LIMIT[2]:g} "
    f"(subtype 1 below {SPEED_KT_LIMIT[1]:g} kt, else 2)"
    for field in ("east_kt", "north_kt")
}
_VRATE_ALLOWED = f"-{VRATE_FPM_LIMIT:g} < vrate_fpm < {VRATE_FPM_LIMIT:g}"
_DIFF_ALLOWED = f"-{GNSS_BARO_DIFF_FT_LIMIT:g} < gnss_baro_diff_ft < {GNSS_BARO_DIFF_FT_LIMIT:g}"


def _signed_code(
    number: float, step: float, max_code: int, field: str, value: object, allowed: str
) -> tuple[int, int]:
    """Return ``(sign_bit, code)`` with code = round(|number| / step) + 1."""
    magnitude = math.floor(abs(number) / step + 0.5)
    if magnitude > max_code:
        raise OutOfRangeError(field, value, allowed)
    return (1 if number < 0 else 0), magnitude + 1


def encode_airborne_velocity(
    icao: str | int,
    *,
    east_kt: float,
    north_kt: float,
    vrate_fpm: float | None,
    subtype: int | None = None,
    vrate_source: str = "gnss",
    gnss_baro_diff_ft: float | None = 0,
    nac_v: int = 0,
    intent_change: bool = False,
    ifr: bool = False,
) -> bytes:
    """Encode a DF17 airborne velocity squitter (ground velocity, subtype 1 or 2).

    Args:
        icao: 24-bit address, 6 hex digits (case-insensitive) or an int.
        east_kt: east component of the ground velocity in kt (west negative).
        north_kt: north component of the ground velocity in kt (south negative).
        vrate_fpm: vertical rate in ft/min, climb positive,
            -32608 < vrate_fpm < 32608; None sends "no vertical-rate data".
        subtype: 1 (subsonic, 1-kt steps, each component -1021.5 < v < 1021.5)
            or 2 (supersonic, 4-kt steps, -4086 < v < 4086). None picks 1, or
            2 when a component is beyond subtype 1's range.
        vrate_source: ``"gnss"`` (geometric) or ``"baro"`` (barometric).
        gnss_baro_diff_ft: GNSS (geometric) altitude minus barometric altitude
            in ft, -3137.5 < diff < 3137.5; None sends "no data".
        nac_v: navigation accuracy category for velocity, 0 to 7.
        intent_change: the intent change flag.
        ifr: the IFR capability flag.

    Returns:
        The 14-byte (112-bit) frame, parity included.

    Raises:
        OutOfRangeError, NotFiniteError, FieldTypeError, InvalidIcaoError: all
            :class:`ValueError`, naming the field and its allowed range.
    """
    address = parse_icao(icao)
    if subtype is None:
        east = check_real("east_kt", east_kt, _AUTO_ALLOWED["east_kt"], -_INF, _INF)
        north = check_real("north_kt", north_kt, _AUTO_ALLOWED["north_kt"], -_INF, _INF)
        limit = SPEED_KT_LIMIT[1]
        st = 1 if abs(east) < limit and abs(north) < limit else 2
        chosen = True
    else:
        st = check_int("subtype", subtype, 0, 7)
        if st not in SPEED_KT_LIMIT:
            raise OutOfRangeError(
                "subtype", subtype, "subtype in {1, 2} (ground velocity; 3-4 airspeed unsupported)"
            )
        chosen = False
        east_allowed = _SPEED_ALLOWED["east_kt", st, False]
        north_allowed = _SPEED_ALLOWED["north_kt", st, False]
        east = check_real("east_kt", east_kt, east_allowed, -_INF, _INF)
        north = check_real("north_kt", north_kt, north_allowed, -_INF, _INF)
    step = _SPEED_STEP_KT[st]
    ew_sign, ew_code = _signed_code(
        east, step, _SPEED_MAX_CODE, "east_kt", east_kt, _SPEED_ALLOWED["east_kt", st, chosen]
    )
    ns_sign, ns_code = _signed_code(
        north, step, _SPEED_MAX_CODE, "north_kt", north_kt, _SPEED_ALLOWED["north_kt", st, chosen]
    )

    if vrate_fpm is None:
        vr_sign, vr_code = 0, 0
    else:
        vrate = check_real("vrate_fpm", vrate_fpm, _VRATE_ALLOWED, -_INF, _INF)
        vr_sign, vr_code = _signed_code(
            vrate, _VRATE_STEP_FPM, _VRATE_MAX_CODE, "vrate_fpm", vrate_fpm, _VRATE_ALLOWED
        )
    if type(vrate_source) is not str:
        raise FieldTypeError("vrate_source", vrate_source, "'gnss' or 'baro'")
    vr_src = _VRATE_SOURCES.get(vrate_source)
    if vr_src is None:
        raise OutOfRangeError("vrate_source", vrate_source, "vrate_source in {'gnss', 'baro'}")
    if gnss_baro_diff_ft is None:
        diff_sign, diff_code = 0, 0
    else:
        diff = check_real("gnss_baro_diff_ft", gnss_baro_diff_ft, _DIFF_ALLOWED, -_INF, _INF)
        diff_sign, diff_code = _signed_code(
            diff, _DIFF_STEP_FT, _DIFF_MAX_CODE, "gnss_baro_diff_ft", gnss_baro_diff_ft,
            _DIFF_ALLOWED,
        )  # fmt: skip
    nac = check_int("nac_v", nac_v, 0, 7)
    ic = 1 if check_flag("intent_change", intent_change) else 0
    ifr_bit = 1 if check_flag("ifr", ifr) else 0

    me = (
        (_TC_VELOCITY << 51) | (st << 48) | (ic << 47) | (ifr_bit << 46) | (nac << 43)
        | (ew_sign << 42) | (ew_code << 32) | (ns_sign << 31) | (ns_code << 21)
        | (vr_src << 20) | (vr_sign << 19) | (vr_code << 10)
        | (diff_sign << 7) | diff_code
    )  # fmt: skip
    return df17_frame(address, me)
