"""Velocity-obstacle (VO) conflict detection: the collision-cone test of Tong et al. 2023, sec. 3.1.

Geometry (horizontal plane, x east, y north, SI units)::

    D     = p_int - p_own          relative position of the intruder, d = |D|
    v_rel = v_own - v_int          velocity of own relative to the intruder
    r(t)  = D - v_rel * t          intruder position relative to own at time t

    beta  = asin(R / d)            half-angle of the collision cone (paper eq. 18)
    eps   = angle(v_rel, D)        in [0, pi]

Own is in conflict with the intruder when the ray of ``v_rel`` enters the protected
circle of radius R around the intruder, i.e. ``eps < beta``. The paper obtains eps from the
angle formulas of eqs. 19-21; these only hold with the intruder's angle measured from the
-X axis (eq. 20 typo; the README, "Where we depart from the paper"), so this module does
not use them. It evaluates the test with vectors instead, without any trigonometry::

    eps < beta   <=>   D . v_rel > 0   and   cross(D, v_rel)^2 < R^2 |v_rel|^2

(the first condition says the closest approach is in the future, the second that the
miss distance ``dcpa = |cross(D, v_rel)| / |v_rel|`` is below R). ``eps_rad`` and
``beta_rad`` are still reported for display.

Conventions chosen here (the resolution module follows the same ones):

* Boundary: the cone is open. A relative velocity exactly on the cone edge (eps == beta,
  the trajectory grazes the circle at exactly R) is *not* a conflict; neither is a range
  of exactly R (loss of separation is ``range < R``).
* Look-ahead: a conflict needs the entry into the protected circle, ``t_in`` (the first
  time the range drops below R), to come before ``lookahead_s`` (strictly: entry exactly
  at the look-ahead is not a conflict). This is BlueSky's ``tin < dtlookahead`` rule; it is
  at least as safe as asking for ``t_cpa < lookahead`` because ``t_in <= t_cpa``. In
  velocity space it truncates the cone by the circle of radius R/T around v_int + D/T:
  ``t_in < T  <=>  t_cpa < T  or  |D - T v_rel| < R`` (for a relative velocity in the cone).
* Loss of separation (d < R) is always reported, whatever the velocities and the look-ahead,
  as a ``Conflict`` with ``los=True``; then ``t_in_s = 0``, ``t_cpa_s`` is the future closest
  approach (0 when already diverging), ``t_out_s`` the time the range is back to R.
* Zero relative velocity: no conflict unless already in loss of separation.

Vertical (3-D) case: the paper works in one horizontal plane. ``vertical_conflict`` tests
whether two aircraft are vertically closer than ``vertical_sep_m`` at some time inside a
window, and ``detect_3d`` combines it with the horizontal test over the horizontal
conflict window ``[t_in, min(t_out, lookahead)]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "Conflict",
    "Detections",
    "cone_mask",
    "conflict_mask",
    "detect",
    "detect_3d",
    "detect_many",
    "min_range_m",
    "vertical_conflict",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class Conflict:
    """A predicted conflict with one intruder (all fields horizontal, SI units).

    Attributes:
        t_cpa_s: time of the closest future approach, s (0 if already diverging).
        miss_m: range at ``t_cpa_s`` (dcpa), m.
        eps_rad: angle between the relative velocity and the line of sight, rad
            (nan for zero relative velocity).
        beta_rad: collision-cone half-angle ``asin(R / d)``, rad (pi/2 inside the circle).
        los: loss of separation now (range < R).
        t_in_s: time the range first drops below R, s (0 for a loss of separation).
        t_out_s: time the range is back to R, s (inf for zero relative velocity).
        range_m: current range d, m.
    """

    t_cpa_s: float
    miss_m: float
    eps_rad: float
    beta_rad: float
    los: bool
    t_in_s: float
    t_out_s: float
    range_m: float


@dataclass(frozen=True, eq=False)
class Detections:
    """Vectorised result of :func:`detect_many`; every array has the broadcast shape.

    Same meaning as the fields of :class:`Conflict`, plus ``conflict`` (the decision).
    For pairs that are not in conflict the fields are still filled where defined:
    ``t_cpa_s``/``miss_m`` always, ``t_in_s``/``t_out_s`` only when the relative velocity
    is in the (untruncated) cone or in loss of separation (nan otherwise).
    """

    conflict: BoolArray
    los: BoolArray
    t_cpa_s: FloatArray
    miss_m: FloatArray
    eps_rad: FloatArray
    beta_rad: FloatArray
    t_in_s: FloatArray
    t_out_s: FloatArray
    range_m: FloatArray

    def at(self, index: int | tuple[int, ...]) -> Conflict | None:
        """The :class:`Conflict` of one pair, or None if that pair is not in conflict."""
        if not bool(self.conflict[index]):
            return None
        return Conflict(
            t_cpa_s=float(self.t_cpa_s[index]),
            miss_m=float(self.miss_m[index]),
            eps_rad=float(self.eps_rad[index]),
            beta_rad=float(self.beta_rad[index]),
            los=bool(self.los[index]),
            t_in_s=float(self.t_in_s[index]),
            t_out_s=float(self.t_out_s[index]),
            range_m=float(self.range_m[index]),
        )


def _check(radius_m: float, lookahead_s: float) -> None:
    if not radius_m > 0.0 or not math.isfinite(radius_m):
        raise ValueError(f"radius_m must be finite and > 0, got {radius_m!r}")
    if not lookahead_s > 0.0:
        raise ValueError(f"lookahead_s must be > 0 (math.inf for none), got {lookahead_s!r}")


def _vec2(name: str, value: ArrayLike) -> FloatArray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[-1] != 2:
        raise ValueError(
            f"{name} must have a last axis of length 2 (x east, y north), got {arr.shape}"
        )
    return arr


def cone_mask(
    D: FloatArray, v_rel: FloatArray, radius_m: float, lookahead_s: float
) -> tuple[BoolArray, BoolArray]:
    """(conflict, los) for relative positions D and relative velocities v_rel (..., 2).

    The decision of :func:`detect_many` on relative quantities (``D = p_int - p_own``,
    ``v_rel = v_own - v_int``, broadcast together), without argument checks: for callers
    that already hold them, such as the resolution geometry.
    """
    dx, dy = D[..., 0], D[..., 1]
    vx, vy = v_rel[..., 0], v_rel[..., 1]
    r2 = radius_m * radius_m
    d2 = dx * dx + dy * dy
    vv = vx * vx + vy * vy
    dot = dx * vx + dy * vy
    cross = dx * vy - dy * vx
    los = d2 < r2
    in_cone = (dot > 0.0) & (cross * cross < r2 * vv)
    if math.isinf(lookahead_s):
        hit = in_cone
    else:
        T = lookahead_s
        ex = dx - T * vx
        ey = dy - T * vy
        hit = in_cone & ((T * vv > dot) | (ex * ex + ey * ey < r2))
    return np.asarray(los | hit), np.asarray(los)


def conflict_mask(
    p_own_m: ArrayLike,
    v_own_mps: ArrayLike,
    p_int_m: ArrayLike,
    v_int_mps: ArrayLike,
    *,
    radius_m: float,
    lookahead_s: float = math.inf,
) -> BoolArray:
    """Only the decision of :func:`detect_many` (cheaper), same broadcasting rules."""
    _check(radius_m, lookahead_s)
    D = _vec2("p_int_m", p_int_m) - _vec2("p_own_m", p_own_m)
    v_rel = _vec2("v_own_mps", v_own_mps) - _vec2("v_int_mps", v_int_mps)
    return cone_mask(D, v_rel, radius_m, lookahead_s)[0]


def detect_many(
    p_own_m: ArrayLike,
    v_own_mps: ArrayLike,
    p_int_m: ArrayLike,
    v_int_mps: ArrayLike,
    *,
    radius_m: float,
    lookahead_s: float = math.inf,
) -> Detections:
    """Cone test of many pairs at once (numpy broadcasting over the leading axes).

    Typical use: own ``(2,)`` against intruders ``(n, 2)`` gives arrays of shape ``(n,)``;
    candidate own velocities ``(m, 1, 2)`` against intruders ``(n, 2)`` give ``(m, n)``.

    Args:
        p_own_m: own position (..., 2), m.
        v_own_mps: own velocity (..., 2), m/s.
        p_int_m: intruder positions (..., 2), m.
        v_int_mps: intruder velocities (..., 2), m/s.
        radius_m: protected radius R (sum of both radii), m, > 0.
        lookahead_s: look-ahead T, s, > 0; ``math.inf`` for none (the paper).

    Returns:
        :class:`Detections`; see the module docstring for the conventions.
    """
    _check(radius_m, lookahead_s)
    D = _vec2("p_int_m", p_int_m) - _vec2("p_own_m", p_own_m)
    v_rel = _vec2("v_own_mps", v_own_mps) - _vec2("v_int_mps", v_int_mps)
    D, v_rel = np.broadcast_arrays(D, v_rel)
    conflict, los = cone_mask(D, v_rel, radius_m, lookahead_s)

    dx, dy = D[..., 0], D[..., 1]
    vx, vy = v_rel[..., 0], v_rel[..., 1]
    r2 = radius_m * radius_m
    d2 = dx * dx + dy * dy
    vv = vx * vx + vy * vy
    dot = dx * vx + dy * vy
    cross = dx * vy - dy * vx
    moving = vv > 0.0
    approaching = moving & (dot > 0.0)
    in_cone = approaching & (cross * cross < r2 * vv)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_cpa = np.where(approaching, dot / vv, 0.0)
        # cross^2 / vv is the exact dcpa^2 (no cancellation, unlike d2 - dot^2 / vv)
        miss2 = np.where(approaching, cross * cross / vv, d2)
        sq = np.sqrt(np.maximum(r2 * vv - cross * cross, 0.0))
        # stable root of |D - v t|^2 = R^2: t_in = (d2 - R2) / (dot + sq)
        t_in = np.where(los, 0.0, np.where(in_cone, (d2 - r2) / (dot + sq), np.nan))
        t_out_moving = (dot + sq) / vv
        t_out = np.where(
            los, np.where(moving, t_out_moving, np.inf), np.where(in_cone, t_out_moving, np.nan)
        )
        eps = np.where(moving, np.arctan2(np.abs(cross), dot), np.nan)
        d = np.sqrt(d2)
        beta = np.where(d > radius_m, np.arcsin(np.minimum(radius_m / d, 1.0)), 0.5 * math.pi)
    return Detections(
        conflict=conflict,
        los=los,
        t_cpa_s=np.asarray(t_cpa, dtype=np.float64),
        miss_m=np.sqrt(miss2),
        eps_rad=np.asarray(eps, dtype=np.float64),
        beta_rad=np.asarray(beta, dtype=np.float64),
        t_in_s=np.asarray(t_in, dtype=np.float64),
        t_out_s=np.asarray(t_out, dtype=np.float64),
        range_m=d,
    )


def detect(
    p_own_m: ArrayLike,
    v_own_mps: ArrayLike,
    p_int_m: ArrayLike,
    v_int_mps: ArrayLike,
    *,
    radius_m: float,
    lookahead_s: float = math.inf,
) -> Conflict | None:
    """Cone test of own against one intruder.

    Args:
        p_own_m: own position (x east, y north), m.
        v_own_mps: own velocity, m/s.
        p_int_m: intruder position, m.
        v_int_mps: intruder velocity, m/s.
        radius_m: protected radius R, m, > 0.
        lookahead_s: look-ahead T, s; a conflict needs its entry time t_in < T.

    Returns:
        A :class:`Conflict` (``los=True`` if the range is already below R), or None if the
        relative velocity is outside (or on the edge of) the collision cone, or enters the
        protected circle only at or after the look-ahead.
    """
    for name, value in (
        ("p_own_m", p_own_m),
        ("v_own_mps", v_own_mps),
        ("p_int_m", p_int_m),
        ("v_int_mps", v_int_mps),
    ):
        if np.shape(value) != (2,):
            raise ValueError(f"{name} must be a 2-vector (x east, y north), got {np.shape(value)}")
    return detect_many(
        p_own_m, v_own_mps, p_int_m, v_int_mps, radius_m=radius_m, lookahead_s=lookahead_s
    ).at(())


def min_range_m(
    p_own_m: ArrayLike,
    v_own_mps: ArrayLike,
    p_int_m: ArrayLike,
    v_int_mps: ArrayLike,
    *,
    lookahead_s: float = math.inf,
) -> FloatArray:
    """Smallest predicted range over ``[0, lookahead_s]`` for straight flight, m (broadcast)."""
    if not lookahead_s > 0.0:
        raise ValueError(f"lookahead_s must be > 0 (math.inf for none), got {lookahead_s!r}")
    D = _vec2("p_int_m", p_int_m) - _vec2("p_own_m", p_own_m)
    v_rel = _vec2("v_own_mps", v_own_mps) - _vec2("v_int_mps", v_int_mps)
    vv = np.sum(v_rel * v_rel, axis=-1)
    dot = np.sum(D * v_rel, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.clip(np.where(vv > 0.0, dot / vv, 0.0), 0.0, lookahead_s)
    r = D - v_rel * t[..., None]
    return np.asarray(np.hypot(r[..., 0], r[..., 1]), dtype=np.float64)


def vertical_conflict(
    alt_own_m: float,
    vz_own_mps: float,
    alt_int_m: float,
    vz_int_mps: float,
    *,
    vertical_sep_m: float,
    t_window_s: tuple[float, float],
) -> bool:
    """Are the two aircraft vertically closer than ``vertical_sep_m`` inside a time window?

    The vertical distance ``dz(t) = (alt_int - alt_own) + (vz_int - vz_own) t`` is linear in
    time, so its smallest magnitude over the closed window ``[t0, t1]`` is at the zero
    crossing clamped into the window. Strict: exactly ``vertical_sep_m`` apart is separated.

    Args:
        alt_own_m, alt_int_m: altitudes, m.
        vz_own_mps, vz_int_mps: vertical speeds (positive up), m/s.
        vertical_sep_m: vertical separation, m, > 0.
        t_window_s: ``(t0, t1)`` with finite ``t0 <= t1`` (t1 may be inf), s from now;
            normally the horizontal conflict window ``(t_in, min(t_out, lookahead))``.
    """
    t0, t1 = float(t_window_s[0]), float(t_window_s[1])
    if not vertical_sep_m > 0.0:
        raise ValueError(f"vertical_sep_m must be > 0, got {vertical_sep_m!r}")
    if not (math.isfinite(t0) and t0 <= t1):
        raise ValueError(f"t_window_s must be (t0, t1) with finite t0 <= t1, got {t_window_s!r}")
    dz0 = float(alt_int_m) - float(alt_own_m)
    vz = float(vz_int_mps) - float(vz_own_mps)
    if vz == 0.0:
        return abs(dz0) < vertical_sep_m
    t_star = min(max(-dz0 / vz, t0), t1)
    return abs(dz0 + vz * t_star) < vertical_sep_m


def detect_3d(
    p_own_m: ArrayLike,
    v_own_mps: ArrayLike,
    p_int_m: ArrayLike,
    v_int_mps: ArrayLike,
    *,
    radius_m: float,
    vertical_sep_m: float,
    lookahead_s: float = math.inf,
) -> Conflict | None:
    """Horizontal cone test plus the vertical test over the horizontal conflict window.

    Positions and velocities are 3-vectors (x east, y north, z up). A conflict needs the
    horizontal conflict of :func:`detect` and vertical proximity (``|dz| < vertical_sep_m``)
    at some time in ``[t_in, min(t_out, lookahead)]``. The returned fields are the horizontal
    ones, except ``los``, which is the 3-D loss of separation (inside both now).

    The resolution (:mod:`uav_agent.resolution`) is horizontal: a caller in 3-D passes it the
    intruders that are in 3-D conflict, plus, to be conservative, those for which
    ``vertical_conflict(..., t_window_s=(0, lookahead))`` holds, because a horizontal
    manoeuvre moves the horizontal window.
    """
    p_own = np.asarray(p_own_m, dtype=np.float64)
    v_own = np.asarray(v_own_mps, dtype=np.float64)
    p_int = np.asarray(p_int_m, dtype=np.float64)
    v_int = np.asarray(v_int_mps, dtype=np.float64)
    for name, arr in (("p_own_m", p_own), ("v_own_mps", v_own), ("p_int_m", p_int)):
        if arr.shape != (3,):
            raise ValueError(f"{name} must be a 3-vector (x east, y north, z up), got {arr.shape}")
    if v_int.shape != (3,):
        raise ValueError(f"v_int_mps must be a 3-vector (x east, y north, z up), got {v_int.shape}")
    horizontal = detect(
        p_own[:2], v_own[:2], p_int[:2], v_int[:2], radius_m=radius_m, lookahead_s=lookahead_s
    )
    if horizontal is None:
        return None
    window = (horizontal.t_in_s, min(horizontal.t_out_s, lookahead_s))
    if not vertical_conflict(
        p_own[2], v_own[2], p_int[2], v_int[2], vertical_sep_m=vertical_sep_m, t_window_s=window
    ):
        return None
    los_3d = horizontal.los and abs(float(p_int[2] - p_own[2])) < vertical_sep_m
    return replace(horizontal, los=los_3d)
