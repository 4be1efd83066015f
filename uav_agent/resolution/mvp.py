"""Modified Voltage Potential (MVP) conflict resolution, as BlueSky implements it.

A baseline for the paper's velocity-obstacle method (:mod:`uav_agent.resolution.paper`).
The method is Eby's (M. S. Eby, "A self-organizational approach for resolving air traffic
conflicts", Lincoln Laboratory Journal 7(2), 1994) in the modified form of Hoekstra
(J. M. Hoekstra, "Designing for safety: the free flight air traffic management concept",
PhD thesis, TU Delft, 2002). The equations follow BlueSky (github.com/TUDelft-CNS-ATM/
bluesky): ``bluesky/traffic/asas/statebased.py`` (detection), ``mvp.py`` (the velocity
change and how it is applied), ``pastcpa.py`` (resume rule). This is an independent
re-implementation of those equations, not a copy of that code.

Conventions: x east, y north, z up (m, m/s); headings clockwise from north. The own UAV
is at ``p_own`` with velocity ``v_own``; intruders are rows of ``p_int`` / ``v_int``,
shape (n, 2) for the horizontal plane only or (n, 3) with altitude and vertical speed.
Relative quantities are intruder minus own: ``d = p_int - p_own``, ``v_rel = v_int - v_own``.

Detection (:func:`detect_state_based`), per intruder, horizontal part::

    t_cpa = -(d . v_rel) / max(|v_rel|^2, 1e-6)         (BlueSky's floor on |v_rel|^2)
    d_cpa^2 = | |d|^2 - t_cpa^2 |v_rel|^2 |
    horizontal conflict: d_cpa^2 < R^2; then t_in/out = t_cpa -/+ sqrt(R^2 - d_cpa^2) / |v_rel|

vertical part (3-D only): the times the altitude difference crosses ``+-vertical_m``
(the whole time line when the vertical speeds are equal and ``|dz| < vertical_m``, none when
they are equal and ``|dz| >= vertical_m``). The conflict window is the intersection; a
conflict is ``d_cpa < R and t_in <= t_out and t_out > 0 and t_in < lookahead_s``. Loss of
separation (LoS) is ``|d_h| < R and |dz| < vertical_m``.

Resolution (:func:`mvp_velocity_change`), per conflicting intruder, with ``R_m = R * margin``
(BlueSky's resofach) and the miss vector at the CPA ``m = d_h + v_rel_h t_cpa``, ``|m|``::

    head-on guard: if |m| <= 10 m, m := 10 m * (d_y, -d_x) / |d_h|   (perpendicular to d)
    if R_m < |d_h| and |m| < |d_h|:   (intruder outside the resolution zone)
        erratum = cos(asin(R_m / |d_h|) - asin(|m| / |d_h|))
        dv_pair = (R_m / erratum - |m|) m / (|t_cpa| |m|)
    else:
        dv_pair = (R_m - |m_0|) m / (|t_cpa| |m|)      (|m_0| the miss before the guard)

``dv_pair`` pushes the intruder's relative path out to the circle R_m (tangent to it, the
erratum accounting for the path turning about the intruder's present position); the own
velocity change is the sum of ``-dv_pair`` over the conflicts. BlueSky does not halve the
horizontal part although both aircraft of a pair manoeuvre (each takes the full change);
it halves the vertical part ("cooperative"). Vertical part, with ``H_m = vertical_m *
margin_v`` and the conflict entry time t_in: if ``v_rel_z != 0``, ``t_v = |dz / v_rel_z|``,
``i_v = H_m``, else ``t_v = t_in``, ``i_v = H_m - |dz|``; if ``t_v > lookahead_s`` then
``t_v = t_in``, ``i_v = H_m``; ``dv_pair_z = (i_v / t_v) * (-sign(v_rel_z))`` (``+i_v / t_v``
when ``v_rel_z == 0``). In LoS ``t_in`` is negative and BlueSky divides by it as is. A
pair exactly at its CPA (``t_cpa = 0``, e.g. at the same position) or with ``t_in = 0`` gives
a non-finite change, as in BlueSky; :func:`mvp_resolve` then keeps the current velocity.

Application (:func:`mvp_resolve`): the new horizontal velocity ``v_own + dv`` becomes a
track and a ground speed; :class:`MvpMode` SPEED keeps the track (new ground speed
``|v_own + dv|``), HEADING keeps the ground speed (new track), COMBINED takes both
(BlueSky's swresospd / swresohdg switches under swresohoriz). The vertical speed is kept
(horizontal resolutions only). The result is then clamped to the manoeuvre box
``|dv| <= dv_max_mps``, ``s + dv >= 0``, ``|dheading| <= dheading_max_rad`` around the
current ground speed s and track h (BlueSky clamps only to the performance envelope). A
hovering own (s = 0) takes h = 0, north.

Resume (:func:`past_cpa_resume`, BlueSky's PastCPA): a pair may be released when it is past
its CPA (``d_h . v_rel_h > 0``), not in horizontal LoS (``|d_h| >= R``) and not
"bouncing" (tracks within 30 deg of each other while ``|d_h| < R * margin``). An intruder
that the own is still in conflict with stays held, whatever these say.

All functions are pure and vectorised over intruders; time is not read from a clock.

:class:`MvpResolver` is the method behind the :class:`~uav_agent.resolution.base.Resolver`
protocol, as the guidance uses it (method ``mvp``): cooperative as BlueSky has it (each UAV
of a pair takes the whole horizontal change), in the mode of ``ResolverConfig.mvp_mode``
(default combined), in the box of the config, against the intruders the detector found in
conflict for the velocity being resolved (its cone test is the same straight-line CPA test
as :func:`detect_state_based`, with the vertical window added); it resumes by BlueSky's
PastCPA rule (:meth:`MvpResolver.released`).
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uav_agent.detection import ConflictInfo, IntruderSet
from uav_agent.resolution.base import Advisory, ResolverConfig, Strategy, make_advisory

__all__ = [
    "HEAD_ON_GUARD_M",
    "MvpInputError",
    "MvpMode",
    "MvpResolver",
    "MvpResult",
    "StateBasedConflicts",
    "detect_state_based",
    "mvp_pair_velocity_changes",
    "mvp_resolve",
    "mvp_velocity_change",
    "past_cpa_resume",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

HEAD_ON_GUARD_M = 10.0
"""Miss distance at or below which MVP replaces the miss vector by a perpendicular one, m."""

_VREL2_FLOOR = 1e-6  # BlueSky's lower limit on |v_rel|^2, (m/s)^2
_BOUNCE_TRACK_RAD = math.radians(30.0)  # PastCPA "bouncing" track difference


class MvpInputError(ValueError):
    """An argument of this module is out of its allowed range (the message names it)."""


class MvpMode(enum.Enum):
    """Which part of the MVP velocity is flown (BlueSky RMETHH SPD / HDG / BOTH)."""

    SPEED = "speed"
    HEADING = "heading"
    COMBINED = "combined"


@dataclass(frozen=True, eq=False)
class StateBasedConflicts:
    """State-based (straight-line) conflict detection of own against n intruders.

    All arrays have shape (n,). Times are from now, s; distances horizontal, m.

    Attributes:
        dist_m: horizontal range ``|d_h|``.
        t_cpa_s: time of the horizontal closest point of approach (negative when past).
        d_cpa_m: horizontal miss distance at ``t_cpa_s``.
        t_in_s: start of the conflict window (horizontal and vertical intersected);
            ``1e8`` when there is no horizontal conflict (BlueSky's sentinel).
        t_out_s: end of the conflict window; ``-1e8`` when there is no horizontal conflict.
        in_conflict: the conflict flag (see the module docstring).
        in_los: loss of separation now.
    """

    dist_m: FloatArray
    t_cpa_s: FloatArray
    d_cpa_m: FloatArray
    t_in_s: FloatArray
    t_out_s: FloatArray
    in_conflict: BoolArray
    in_los: BoolArray


@dataclass(frozen=True, eq=False)
class MvpResult:
    """An MVP resolution of the own UAV.

    Attributes:
        dv_mvp_mps: the summed MVP velocity change of own before the mode and the box,
            (2,) or (3,) like the inputs (zero without conflicts).
        v_new_mps: commanded horizontal velocity ``(s + dv) * (sin(h + dh), cos(h + dh))``,
            (2,).
        dv_mps: ground-speed change, in the box.
        dheading_rad: track change, clockwise positive, in the box.
        conflict_indices: intruders in conflict now (the ones resolved against).
        clamped: whether the box changed the mode's velocity.
    """

    dv_mvp_mps: FloatArray
    v_new_mps: FloatArray
    dv_mps: float
    dheading_rad: float
    conflict_indices: tuple[int, ...]
    clamped: bool


def _own_vector(value: ArrayLike, name: str) -> FloatArray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape not in ((2,), (3,)):
        raise MvpInputError(f"{name} must have shape (2,) or (3,), got {arr.shape}")
    return arr


def _intruder_rows(value: ArrayLike, name: str, dim: int) -> FloatArray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.size == 0:
        return np.zeros((0, dim))
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != dim:
        raise MvpInputError(
            f"{name} must have shape (n, {dim}) like the own vectors, got {arr.shape}"
        )
    return arr


def _inputs(
    p_own: ArrayLike, v_own: ArrayLike, p_int: ArrayLike, v_int: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    po = _own_vector(p_own, "p_own")
    vo = _own_vector(v_own, "v_own")
    if po.shape != vo.shape:
        raise MvpInputError(f"p_own and v_own must have the same shape, got {po.shape}, {vo.shape}")
    dim = po.shape[0]
    pi = _intruder_rows(p_int, "p_int", dim)
    vi = _intruder_rows(v_int, "v_int", dim)
    if pi.shape != vi.shape:
        raise MvpInputError(f"p_int and v_int must have the same shape, got {pi.shape}, {vi.shape}")
    return po, vo, pi, vi


def _check_positive(value: float, name: str, *, allow_inf: bool = False) -> None:
    ok = value > 0.0 and (allow_inf or math.isfinite(value))
    if not ok:
        allowed = "> 0 (math.inf allowed)" if allow_inf else "finite and > 0"
        raise MvpInputError(f"{name} must be {allowed}, got {value!r}")


def detect_state_based(
    p_own: ArrayLike,
    v_own: ArrayLike,
    p_int: ArrayLike,
    v_int: ArrayLike,
    *,
    radius_m: float,
    lookahead_s: float,
    vertical_m: float = math.inf,
) -> StateBasedConflicts:
    """Straight-line conflict detection of own against every intruder (BlueSky StateBased).

    Args:
        p_own, v_own: own position and velocity, (2,) or (3,) (z up), m and m/s.
        p_int, v_int: intruder positions and velocities, (n, 2) or (n, 3) like own.
        radius_m: protected radius R, m.
        lookahead_s: look-ahead, s (math.inf for none); a conflict starts before it.
        vertical_m: protected half-height, m (used with 3-D inputs only).

    Returns:
        A :class:`StateBasedConflicts` with one entry per intruder.

    Raises:
        MvpInputError: a shape or a parameter out of range.
    """
    _check_positive(radius_m, "radius_m")
    _check_positive(lookahead_s, "lookahead_s", allow_inf=True)
    _check_positive(vertical_m, "vertical_m", allow_inf=True)
    po, vo, pi, vi = _inputs(p_own, v_own, p_int, v_int)
    return _detect(po, vo, pi, vi, radius_m, lookahead_s, vertical_m)


def _detect(
    po: FloatArray,
    vo: FloatArray,
    pi: FloatArray,
    vi: FloatArray,
    radius_m: float,
    lookahead_s: float,
    vertical_m: float,
) -> StateBasedConflicts:
    dx = pi[:, 0] - po[0]
    dy = pi[:, 1] - po[1]
    du = vi[:, 0] - vo[0]
    dv = vi[:, 1] - vo[1]
    dist = np.sqrt(dx * dx + dy * dy)
    dist2 = dist * dist  # as BlueSky: d_cpa^2 is a difference of squares built from dist
    vrel2 = du * du + dv * dv
    vrel2 = np.where(np.abs(vrel2) < _VREL2_FLOOR, _VREL2_FLOOR, vrel2)
    vrel = np.sqrt(vrel2)
    t_cpa = -(du * dx + dv * dy) / vrel2
    dcpa2 = np.abs(dist2 - t_cpa * t_cpa * vrel2)
    r2 = radius_m * radius_m
    hor = dcpa2 < r2
    half = np.sqrt(np.maximum(0.0, r2 - dcpa2)) / vrel
    t_in = np.where(hor, t_cpa - half, 1e8)
    t_out = np.where(hor, t_cpa + half, -1e8)
    los = dist < radius_m
    if po.shape[0] == 3:
        dz = pi[:, 2] - po[2]
        dvz = vi[:, 2] - vo[2]
        moving = dvz != 0.0
        safe = np.where(moving, dvz, 1.0)
        t_hi = (dz + vertical_m) / -safe
        t_lo = (dz - vertical_m) / -safe
        inside = np.abs(dz) < vertical_m
        t_in_v = np.where(moving, np.minimum(t_hi, t_lo), np.where(inside, -np.inf, np.inf))
        t_out_v = np.where(moving, np.maximum(t_hi, t_lo), np.where(inside, np.inf, -np.inf))
        t_in = np.maximum(t_in_v, t_in)
        t_out = np.minimum(t_out_v, t_out)
        los = los & inside
    conflict = hor & (t_in <= t_out) & (t_out > 0.0) & (t_in < lookahead_s)
    return StateBasedConflicts(
        dist_m=dist,
        t_cpa_s=t_cpa,
        d_cpa_m=np.sqrt(dcpa2),
        t_in_s=t_in,
        t_out_s=t_out,
        in_conflict=conflict,
        in_los=los,
    )


def mvp_pair_velocity_changes(
    p_own: ArrayLike,
    v_own: ArrayLike,
    p_int: ArrayLike,
    v_int: ArrayLike,
    *,
    radius_m: float,
    lookahead_s: float,
    vertical_m: float = math.inf,
    margin: float = 1.0,
    margin_v: float = 1.0,
) -> tuple[FloatArray, StateBasedConflicts]:
    """MVP's per-pair velocity change ``dv_pair`` for every intruder, before summing.

    ``dv_pair`` is the change of the *relative* velocity (intruder minus own) that moves
    the pair's CPA out to ``R * margin`` (see the module docstring); the own's share is
    ``-dv_pair`` with the vertical part halved. Rows of intruders that are not in conflict
    are zero.

    Args:
        p_own, v_own, p_int, v_int, radius_m, lookahead_s, vertical_m: as in
            :func:`detect_state_based` (detection uses R, not ``R * margin``).
        margin: horizontal resolution factor (BlueSky resofach), > 0.
        margin_v: vertical resolution factor (BlueSky resofacv), > 0; 3-D inputs only.

    Returns:
        ``(dv_pair, detection)``: dv_pair of shape (n, 2) or (n, 3), m/s, and the detection.

    Raises:
        MvpInputError: a shape or a parameter out of range (3-D inputs need a finite
            ``vertical_m``).
    """
    _check_positive(radius_m, "radius_m")
    _check_positive(lookahead_s, "lookahead_s", allow_inf=True)
    _check_positive(vertical_m, "vertical_m", allow_inf=True)
    _check_positive(margin, "margin")
    _check_positive(margin_v, "margin_v")
    po, vo, pi, vi = _inputs(p_own, v_own, p_int, v_int)
    if po.shape[0] == 3 and not math.isfinite(vertical_m):
        raise MvpInputError(f"vertical_m must be finite with 3-D inputs, got {vertical_m!r}")
    det = _detect(po, vo, pi, vi, radius_m, lookahead_s, vertical_m)
    return _pair_changes(
        po, vo, pi, vi, det, radius_m * margin, vertical_m * margin_v, lookahead_s
    ), det


def _pair_changes(
    po: FloatArray,
    vo: FloatArray,
    pi: FloatArray,
    vi: FloatArray,
    det: StateBasedConflicts,
    r_m: float,
    h_m: float,
    lookahead_s: float,
) -> FloatArray:
    out = np.zeros_like(pi)
    idx = np.flatnonzero(det.in_conflict)
    if idx.size == 0:
        return out
    d = pi[idx] - po
    w = vi[idx] - vo
    dist = det.dist_m[idx]
    t_cpa = det.t_cpa_s[idx]
    mx = d[:, 0] + w[:, 0] * t_cpa
    my = d[:, 1] + w[:, 1] * t_cpa
    miss0 = np.sqrt(mx * mx + my * my)
    intrusion = r_m - miss0
    head_on = miss0 <= HEAD_ON_GUARD_M
    with np.errstate(divide="ignore", invalid="ignore"):
        miss = np.where(head_on, HEAD_ON_GUARD_M, miss0)
        mx = np.where(head_on, d[:, 1] / dist * HEAD_ON_GUARD_M, mx)
        my = np.where(head_on, -d[:, 0] / dist * HEAD_ON_GUARD_M, my)
        outside = (r_m < dist) & (miss < dist)
        ratio_r = np.where(outside, r_m / dist, 0.0)
        ratio_m = np.where(outside, miss / dist, 0.0)
        erratum = np.cos(np.arcsin(ratio_r) - np.arcsin(ratio_m))
        gain = np.where(outside, r_m / erratum - miss, intrusion)
        scale = gain / (np.abs(t_cpa) * miss)
        out[idx, 0] = scale * mx
        out[idx, 1] = scale * my
        if po.shape[0] == 3:
            dz = d[:, 2]
            wz = w[:, 2]
            t_in = det.t_in_s[idx]
            moving = np.abs(wz) > 0.0
            i_v = np.where(moving, h_m, h_m - np.abs(dz))
            t_v = np.where(moving, np.abs(dz / np.where(moving, wz, 1.0)), t_in)
            late = t_v > lookahead_s
            t_v = np.where(late, t_in, t_v)
            i_v = np.where(late, h_m, i_v)
            out[idx, 2] = np.where(moving, (i_v / t_v) * -np.sign(wz), i_v / t_v)
    return out


def mvp_velocity_change(
    p_own: ArrayLike,
    v_own: ArrayLike,
    p_int: ArrayLike,
    v_int: ArrayLike,
    *,
    radius_m: float,
    lookahead_s: float,
    vertical_m: float = math.inf,
    margin: float = 1.0,
    margin_v: float = 1.0,
) -> tuple[FloatArray, StateBasedConflicts]:
    """The own UAV's summed MVP velocity change: ``sum(-dv_pair)``, vertical part halved.

    Arguments as in :func:`mvp_pair_velocity_changes`. Returns ``(dv, detection)``, dv of
    shape (2,) or (3,), m/s (zero without conflicts).
    """
    pairs, det = mvp_pair_velocity_changes(
        p_own,
        v_own,
        p_int,
        v_int,
        radius_m=radius_m,
        lookahead_s=lookahead_s,
        vertical_m=vertical_m,
        margin=margin,
        margin_v=margin_v,
    )
    own = -pairs
    if own.shape[1] == 3:
        own[:, 2] *= 0.5
    return np.asarray(own.sum(axis=0), dtype=np.float64), det


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def mvp_resolve(
    p_own: ArrayLike,
    v_own: ArrayLike,
    p_int: ArrayLike,
    v_int: ArrayLike,
    *,
    radius_m: float,
    lookahead_s: float,
    vertical_m: float = math.inf,
    margin: float = 1.0,
    margin_v: float = 1.0,
    mode: MvpMode = MvpMode.COMBINED,
    dv_max_mps: float = math.inf,
    dheading_max_rad: float = math.pi,
) -> MvpResult:
    """Resolve by MVP and fly it as a speed, heading or combined change inside the box.

    Args:
        p_own, v_own, p_int, v_int, radius_m, lookahead_s, vertical_m, margin, margin_v:
            as in :func:`mvp_pair_velocity_changes`.
        mode: which part of the MVP velocity is flown (:class:`MvpMode`).
        dv_max_mps: largest ground-speed change, m/s, >= 0 (math.inf for none); also
            ``s + dv >= 0``.
        dheading_max_rad: largest track change, rad, in [0, pi].

    Returns:
        An :class:`MvpResult`; without conflicts, or with a non-finite MVP change (see the
        module docstring), the current horizontal velocity (dv = dheading = 0).

    Raises:
        MvpInputError: a shape or a parameter out of range.
    """
    if not dv_max_mps >= 0.0:
        raise MvpInputError(f"dv_max_mps must be >= 0 (math.inf for none), got {dv_max_mps!r}")
    if not 0.0 <= dheading_max_rad <= math.pi:
        raise MvpInputError(f"dheading_max_rad must be in [0, pi], got {dheading_max_rad!r}")
    if not isinstance(mode, MvpMode):
        raise MvpInputError(
            f"mode must be an MvpMode ({', '.join(m.name for m in MvpMode)}), got {mode!r}"
        )
    dv_mvp, det = mvp_velocity_change(
        p_own,
        v_own,
        p_int,
        v_int,
        radius_m=radius_m,
        lookahead_s=lookahead_s,
        vertical_m=vertical_m,
        margin=margin,
        margin_v=margin_v,
    )
    vo = np.asarray(v_own, dtype=np.float64)
    s = math.hypot(float(vo[0]), float(vo[1]))
    h = math.atan2(float(vo[0]), float(vo[1])) if s > 0.0 else 0.0
    conflicts = tuple(int(i) for i in np.flatnonzero(det.in_conflict))
    if not conflicts or not np.all(np.isfinite(dv_mvp)):
        return MvpResult(dv_mvp, vo[:2].copy(), 0.0, 0.0, conflicts, False)
    nx = float(vo[0] + dv_mvp[0])
    ny = float(vo[1] + dv_mvp[1])
    gs_new = math.hypot(nx, ny)
    trk_new = math.atan2(nx, ny)
    if mode is MvpMode.SPEED:
        dv, dh = gs_new - s, 0.0
    elif mode is MvpMode.HEADING:
        dv, dh = 0.0, _wrap(trk_new - h)
    else:
        dv, dh = gs_new - s, _wrap(trk_new - h)
    dv_c = min(max(dv, max(-dv_max_mps, -s)), dv_max_mps)
    dh_c = min(max(dh, -dheading_max_rad), dheading_max_rad)
    clamped = dv_c != dv or dh_c != dh
    if mode is MvpMode.COMBINED and not clamped:
        v_new = np.array([nx, ny])
    else:
        v_new = np.array([(s + dv_c) * math.sin(h + dh_c), (s + dv_c) * math.cos(h + dh_c)])
    return MvpResult(dv_mvp, v_new, dv_c, dh_c, conflicts, clamped)


def past_cpa_resume(
    p_own: ArrayLike,
    v_own: ArrayLike,
    p_int: ArrayLike,
    v_int: ArrayLike,
    *,
    radius_m: float,
    margin: float = 1.0,
) -> BoolArray:
    """BlueSky's PastCPA resume rule: which resolved intruders own may stop avoiding.

    Per intruder (horizontal components only): past CPA (``d . v_rel > 0``) and not in
    horizontal LoS (``|d| >= R``) and not bouncing (tracks within 30 deg while
    ``|d| < R * margin``). The caller keeps resolving while any intruder it resolved
    against is False here or is still detected in conflict.

    Returns:
        A bool array of shape (n,).

    Raises:
        MvpInputError: a shape or a parameter out of range.
    """
    _check_positive(radius_m, "radius_m")
    _check_positive(margin, "margin")
    po, vo, pi, vi = _inputs(p_own, v_own, p_int, v_int)
    dx = pi[:, 0] - po[0]
    dy = pi[:, 1] - po[1]
    du = vi[:, 0] - vo[0]
    dv = vi[:, 1] - vo[1]
    past = dx * du + dy * dv > 0.0
    dist = np.hypot(dx, dy)
    hor_los = dist < radius_m
    trk_own = math.atan2(float(vo[0]), float(vo[1]))
    trk_int = np.arctan2(vi[:, 0], vi[:, 1])
    diff = np.abs((trk_int - trk_own + math.pi) % (2.0 * math.pi) - math.pi)
    bouncing = (diff < _BOUNCE_TRACK_RAD) & (dist < radius_m * margin)
    return np.asarray(past & ~hor_los & ~bouncing, dtype=np.bool_)


_STRATEGY_OF_MODE = {
    MvpMode.SPEED: Strategy.SPEED,
    MvpMode.HEADING: Strategy.HEADING,
    MvpMode.COMBINED: Strategy.COMPOUND,
}


class MvpResolver:
    """BlueSky's MVP as the guidance uses it (see the module docstring).

    Stateless between calls; ``escalate_from`` is ignored (MVP has one manoeuvre). The
    advisory's strategy names the mode (combined is reported as "compound").

    Raises:
        ValueError: at construction, a parameter of ``config`` out of its range (an
            :class:`MvpInputError`).
    """

    def __init__(self, config: ResolverConfig) -> None:
        _check_positive(config.radius_m, "radius_m")
        _check_positive(config.lookahead_s, "lookahead_s", allow_inf=True)
        _check_positive(config.margin, "margin")
        if not (config.dv_max_mps >= 0.0 and math.isfinite(config.dv_max_mps)):
            raise MvpInputError(f"dv_max_mps must be finite and >= 0, got {config.dv_max_mps!r}")
        if not 0.0 <= config.dheading_max_rad <= math.pi:
            raise MvpInputError(
                f"dheading_max_rad must be in [0, pi], got {config.dheading_max_rad!r}"
            )
        try:
            self.mode = MvpMode(config.mvp_mode)
        except ValueError:
            allowed = ", ".join(m.value for m in MvpMode)
            raise MvpInputError(
                f"mvp_mode must be one of {allowed}, got {config.mvp_mode!r}"
            ) from None
        self.config = config

    def resolve(
        self,
        p_own_m: FloatArray,
        v_cmd_mps: FloatArray,
        intruders: IntruderSet,
        conflicts: Sequence[ConflictInfo],
        *,
        escalate_from: Strategy | None = None,
    ) -> Advisory:
        """The summed MVP change against the intruders of ``conflicts``, in the box.

        NONE when MVP finds nothing to change (no conflict by its own state-based test,
        or a pair exactly at its CPA, where the change is not finite).
        """
        cfg = self.config
        wanted = {c.icao for c in conflicts}
        rows = [k for k, icao in enumerate(intruders.icao) if icao in wanted]
        p_own = np.asarray(p_own_m, dtype=np.float64)
        v_cmd = np.asarray(v_cmd_mps, dtype=np.float64)
        result = mvp_resolve(
            p_own,
            v_cmd,
            intruders.p_m[rows].reshape(-1, 2),
            intruders.v_mps[rows].reshape(-1, 2),
            radius_m=cfg.radius_m,
            lookahead_s=cfg.lookahead_s,
            margin=cfg.margin,
            mode=self.mode,
            dv_max_mps=cfg.dv_max_mps,
            dheading_max_rad=cfg.dheading_max_rad,
        )
        indices = tuple(rows[i] for i in result.conflict_indices)
        moved = result.dv_mps != 0.0 or result.dheading_rad != 0.0
        strategy = _STRATEGY_OF_MODE[self.mode] if indices and moved else Strategy.NONE
        return make_advisory(
            cfg,
            strategy,
            p_own,
            v_cmd,
            result.v_new_mps,
            indices if strategy is not Strategy.NONE else (),
            intruders,
        )

    def released(self, p_own_m: FloatArray, v_cmd_mps: FloatArray, intruders: IntruderSet) -> bool:
        """BlueSky's PastCPA for every one of ``intruders`` (:func:`past_cpa_resume`)."""
        if len(intruders) == 0:
            return True
        free = past_cpa_resume(
            p_own_m,
            v_cmd_mps,
            intruders.p_m,
            intruders.v_mps,
            radius_m=self.config.radius_m,
            margin=self.config.margin,
        )
        return bool(free.all())
