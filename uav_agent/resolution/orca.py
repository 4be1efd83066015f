"""ORCA, optimal reciprocal collision avoidance, as pure 2-D velocity-space maths.

A baseline for the paper's velocity-obstacle method (:mod:`uav_agent.resolution.paper`).
After
J. van den Berg, S. J. Guy, M. Lin and D. Manocha, "Reciprocal n-Body Collision
Avoidance", ISRR 2009, and the RVO2 library (github.com/snape/RVO2, ``src/Agent.cc``:
``computeNewVelocity``, ``linearProgram1/2/3``). This is an independent re-implementation
in numpy and float64 (RVO2 uses float32), agents only (no static obstacles).

Conventions: x east, y north (m, m/s); headings clockwise from north. Only the first two
columns of positions and velocities are used (the caller picks the neighbours that are not
vertically separated). ``radius_m`` is the protected radius R, the *combined* radius of a
pair (RVO2's ``radius_i + radius_j``).

Half-planes. A half-plane is a directed line (``point``, unit ``direction``); the permitted
side is on the left: velocity v is permitted iff ``det(direction, point - v) <= 0`` and that
determinant is v's violation, m/s. For a neighbour at ``d = p_int - p_own`` with relative
velocity ``w_rel = v_own - v_int``, the velocity obstacle for time horizon tau is the cone
of apex 0 about d, half-angle asin(R / |d|), truncated by the disc of radius R / tau around
d / tau. ``u`` is the smallest change of w_rel that brings it to the boundary of that
obstacle (cut-off circle or one of the two legs, whichever is nearer) and ``n`` the outward
normal there. The own takes ``share`` of it (the reciprocal rule, 1/2; 1 against a
neighbour that does not avoid): ``ORCA = {v : (v - (v_own + share * u)) . n >= 0}``. When
already inside R (collision), the obstacle used is the disc of radius R / time_step around
d / time_step, so the pair separates within one step.

LP-2 (:func:`linear_program_2`): the velocity inside all half-planes and the speed circle
``|v| <= speed_max`` nearest to the preferred velocity, by RVO2's incremental (Seidel-style,
in input order) scheme (each violated line in turn, a 1-D LP on it, :func:`linear_program_1`).
If the half-planes and the circle have no common point, LP-2 reports the first line it
could not satisfy and LP-3 (:func:`linear_program_3`) takes over from there: it minimises
the largest violation of the soft lines (a 3-D LP in (v, t) solved as a sequence of 2-D LPs
on bisector lines, as RVO2 does), keeping ``n_fixed`` leading lines hard.

Manoeuvre box (:func:`orca_velocity`), around the ground speed s and track h of the
current velocity (or of the ``box_velocity`` given): ``|dv| <= dv_max`` and
``|dheading| <= dheading_max``, and ``s + dv >= 0``.

* Convex, in the LP: the upper speed bound becomes the circle ``|v| <= min(speed_max,
  s + dv_max)``; a heading limit below 90 deg becomes two hard half-planes through the
  origin, ``heading(v) <= h + dheading_max`` and ``heading(v) >= h - dheading_max`` (with the
  circle, a sector; it contains 0, so the hard lines are always jointly feasible).
* Not convex, after the LP: the lower speed bound ``|v| >= s - dv_max`` (the outside of a
  disc). A solution slower than it is scaled up along its own direction to that speed (along
  the current track if it is 0); :class:`OrcaResult` reports ``speed_floor_applied`` and the
  scaled velocity may violate ORCA half-planes. A heading limit of 90 deg or more is not
  applied (the allowed set is no longer convex). A hovering own (s = 0) has no heading limit.

Degenerate inputs, handled without dividing by zero: a neighbour at the own position (d = 0)
or a relative velocity exactly at the cut-off centre in the collision case gets a unit
vector of ``-d / |d|`` or east. Lines closer to parallel than ``PARALLEL_EPS`` (sine of the
angle) are treated as parallel.

:class:`OrcaResolver` is the method behind the :class:`~uav_agent.resolution.base.Resolver`
protocol (method ``orca``): each UAV takes half (``share`` 0.5, against every neighbour: from
ADS-B alone a UAV cannot tell who else avoids), radius ``R * margin``, time horizon
``ResolverConfig.orca_tau_s`` (default the look-ahead), the box of the config around the
preferred velocity (the direct-to-goal velocity the guidance passes), speed at most the
preferred speed plus ``dv_max``. It is a :class:`~uav_agent.resolution.base.Steering`
method: the guidance calls :meth:`OrcaResolver.steer` at every tick of a resolution.
"""

from __future__ import annotations

import math
from collections.abc import Sequence, Set
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uav_agent.detection import ConflictInfo, IntruderSet
from uav_agent.resolution.base import Advisory, ResolverConfig, Strategy, make_advisory

__all__ = [
    "PARALLEL_EPS",
    "HalfPlanes",
    "OrcaInputError",
    "OrcaResolver",
    "OrcaResult",
    "heading_half_planes",
    "linear_program_1",
    "linear_program_2",
    "linear_program_3",
    "orca_half_planes",
    "orca_velocity",
]

FloatArray = NDArray[np.float64]

PARALLEL_EPS = 1e-12
"""|det| of two unit line directions at or below which they count as parallel."""


class OrcaInputError(ValueError):
    """An argument of this module is out of its allowed range (the message names it)."""


@dataclass(frozen=True, eq=False)
class HalfPlanes:
    """m directed lines in velocity space; permitted is the left side of each.

    Attributes:
        point: a point on each line, (m, 2), m/s.
        direction: unit direction of each line, (m, 2).
    """

    point: FloatArray
    direction: FloatArray

    def __len__(self) -> int:
        return int(self.point.shape[0])

    def violation(self, v: ArrayLike) -> FloatArray:
        """Signed distance of velocity v to the wrong side of each line, (m,); <= 0 is permitted."""
        vv = np.asarray(v, dtype=np.float64)
        rel = self.point - vv
        return np.asarray(self.direction[:, 0] * rel[:, 1] - self.direction[:, 1] * rel[:, 0])

    def concat(self, other: HalfPlanes) -> HalfPlanes:
        """These lines followed by ``other``'s."""
        return HalfPlanes(
            np.vstack([self.point, other.point]), np.vstack([self.direction, other.direction])
        )


@dataclass(frozen=True, eq=False)
class OrcaResult:
    """An ORCA velocity for the own UAV.

    Attributes:
        v_new_mps: the new velocity, (2,), m/s.
        lp2_feasible: whether every ORCA half-plane (and the box) could be met; if not,
            ``v_new_mps`` is the LP-3 velocity of least maximum violation.
        speed_floor_applied: whether the velocity was scaled up to the box's lower speed
            bound after the LP (it may then violate half-planes).
        v_lp_mps: the LP's velocity, before the speed floor, (2,), m/s.
        half_planes: the lines the LP saw (box lines first, then one per neighbour).
        n_fixed: how many leading lines of ``half_planes`` are hard box lines.
    """

    v_new_mps: FloatArray
    lp2_feasible: bool
    speed_floor_applied: bool
    v_lp_mps: FloatArray
    half_planes: HalfPlanes
    n_fixed: int


def _det(ax: float, ay: float, bx: float, by: float) -> float:
    return ax * by - ay * bx


def _rows(value: ArrayLike, name: str) -> FloatArray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.size == 0:
        return np.zeros((0, 2))
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] not in (2, 3):
        raise OrcaInputError(f"{name} must have shape (n, 2) or (n, 3), got {arr.shape}")
    return np.ascontiguousarray(arr[:, :2])


def _vec(value: ArrayLike, name: str) -> FloatArray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape not in ((2,), (3,)):
        raise OrcaInputError(f"{name} must have shape (2,) or (3,), got {arr.shape}")
    return np.ascontiguousarray(arr[:2])


def _positive(value: float, name: str) -> None:
    if not (value > 0.0 and math.isfinite(value)):
        raise OrcaInputError(f"{name} must be finite and > 0, got {value!r}")


def orca_half_planes(
    p_own: ArrayLike,
    v_own: ArrayLike,
    p_int: ArrayLike,
    v_int: ArrayLike,
    *,
    radius_m: float,
    tau_s: float,
    time_step_s: float = 0.5,
    share: float = 0.5,
) -> HalfPlanes:
    """The ORCA half-plane of permitted own velocities for each neighbour.

    Args:
        p_own, v_own: own position and velocity, (2,) or (3,), m and m/s.
        p_int, v_int: neighbour positions and velocities, (n, 2) or (n, 3).
        radius_m: protected (combined) radius R, m.
        tau_s: time horizon tau, s: only collisions within tau are avoided.
        time_step_s: the step used when already inside R (collision case), s.
        share: the own's part of the avoidance, in (0, 1] (0.5: reciprocal).

    Returns:
        :class:`HalfPlanes` with one line per neighbour, in input order.

    Raises:
        OrcaInputError: a shape or a parameter out of range.
    """
    _positive(radius_m, "radius_m")
    _positive(tau_s, "tau_s")
    _positive(time_step_s, "time_step_s")
    if not 0.0 < share <= 1.0:
        raise OrcaInputError(f"share must be in (0, 1], got {share!r}")
    po, vo = _vec(p_own, "p_own"), _vec(v_own, "v_own")
    pi, vi = _rows(p_int, "p_int"), _rows(v_int, "v_int")
    if pi.shape != vi.shape:
        raise OrcaInputError(
            f"p_int and v_int must have the same shape, got {pi.shape}, {vi.shape}"
        )
    d = pi - po  # relative position of the neighbour
    w_rel = vo - vi  # own velocity relative to the neighbour
    dist2 = d[:, 0] ** 2 + d[:, 1] ** 2
    r = radius_m
    r2 = r * r
    free = dist2 > r2

    # no collision: w from the cut-off centre d / tau to w_rel
    w = w_rel - d / tau_s
    w_len2 = w[:, 0] ** 2 + w[:, 1] ** 2
    dot = w[:, 0] * d[:, 0] + w[:, 1] * d[:, 1]
    on_circle = (dot < 0.0) & (dot * dot > r2 * w_len2)
    with np.errstate(divide="ignore", invalid="ignore"):
        w_len = np.sqrt(w_len2)
        unit_w = w / w_len[:, None]
        leg = np.sqrt(np.maximum(dist2 - r2, 0.0))
        left = (d[:, 0] * w[:, 1] - d[:, 1] * w[:, 0]) > 0.0
        # left leg: d rotated by +asin(R/|d|); right leg: rotated by -asin(R/|d|), reversed
        left_dir = (
            np.column_stack([d[:, 0] * leg - d[:, 1] * r, d[:, 0] * r + d[:, 1] * leg])
            / dist2[:, None]
        )
        right_dir = (
            -np.column_stack([d[:, 0] * leg + d[:, 1] * r, -d[:, 0] * r + d[:, 1] * leg])
            / dist2[:, None]
        )
        leg_dir = np.where(left[:, None], left_dir, right_dir)
        proj = w_rel[:, 0] * leg_dir[:, 0] + w_rel[:, 1] * leg_dir[:, 1]
        u_leg = proj[:, None] * leg_dir - w_rel
        u_circle = (r / tau_s - w_len)[:, None] * unit_w
        dir_circle = np.column_stack([unit_w[:, 1], -unit_w[:, 0]])

        # collision: cut-off circle of the time step
        wc = w_rel - d / time_step_s
        wc_len = np.hypot(wc[:, 0], wc[:, 1])
        unit_wc = wc / wc_len[:, None]
    bad = ~(wc_len > 0.0)
    if np.any(bad):
        dist = np.sqrt(dist2[bad])
        away = np.where(
            dist[:, None] > 0.0, -d[bad] / np.where(dist > 0.0, dist, 1.0)[:, None], [1.0, 0.0]
        )
        unit_wc[bad] = away
    u_coll = (r / time_step_s - wc_len)[:, None] * unit_wc
    dir_coll = np.column_stack([unit_wc[:, 1], -unit_wc[:, 0]])

    direction = np.where(free[:, None], np.where(on_circle[:, None], dir_circle, leg_dir), dir_coll)
    u = np.where(free[:, None], np.where(on_circle[:, None], u_circle, u_leg), u_coll)
    point = vo + share * u
    return HalfPlanes(np.ascontiguousarray(point), np.ascontiguousarray(direction))


def heading_half_planes(track_rad: float, dheading_max_rad: float) -> HalfPlanes:
    """The two lines through the origin that keep the heading within ``track +- dheading_max``.

    Together they permit the wedge of headings ``[h - dheading_max, h + dheading_max]``
    (convex for ``dheading_max < pi/2``) and the origin.

    Raises:
        OrcaInputError: ``dheading_max_rad`` outside ``[0, pi/2)``.
    """
    if not 0.0 <= dheading_max_rad < 0.5 * math.pi:
        raise OrcaInputError(
            f"dheading_max_rad must be in [0, pi/2) for half-planes, got {dheading_max_rad!r}"
        )
    hi = track_rad + dheading_max_rad
    lo = track_rad - dheading_max_rad
    # left of u(hi): heading <= hi; left of -u(lo): heading >= lo
    direction = np.array([[math.sin(hi), math.cos(hi)], [-math.sin(lo), -math.cos(lo)]])
    return HalfPlanes(np.zeros((2, 2)), direction)


def linear_program_1(
    planes: HalfPlanes,
    line_no: int,
    radius: float,
    opt_velocity: FloatArray,
    direction_opt: bool,
) -> FloatArray | None:
    """Optimum on line ``line_no`` within lines ``0 .. line_no - 1`` and the circle ``radius``.

    With ``direction_opt`` the point of the feasible segment furthest along ``opt_velocity``
    (a unit direction), else the point nearest ``opt_velocity``. None if the segment is empty.
    """
    px, py = float(planes.point[line_no, 0]), float(planes.point[line_no, 1])
    dx, dy = float(planes.direction[line_no, 0]), float(planes.direction[line_no, 1])
    dot = px * dx + py * dy
    disc = dot * dot + radius * radius - (px * px + py * py)
    if disc < 0.0:
        return None
    root = math.sqrt(disc)
    t_left, t_right = -dot - root, -dot + root
    pts, dirs = planes.point, planes.direction
    for i in range(line_no):
        ix, iy = float(dirs[i, 0]), float(dirs[i, 1])
        denom = _det(dx, dy, ix, iy)
        numer = _det(ix, iy, px - float(pts[i, 0]), py - float(pts[i, 1]))
        if abs(denom) <= PARALLEL_EPS:
            if numer < 0.0:
                return None
            continue
        t = numer / denom
        if denom >= 0.0:
            t_right = min(t_right, t)
        else:
            t_left = max(t_left, t)
        if t_left > t_right:
            return None
    ox, oy = float(opt_velocity[0]), float(opt_velocity[1])
    if direction_opt:
        t = t_right if ox * dx + oy * dy > 0.0 else t_left
    else:
        t = min(max(dx * (ox - px) + dy * (oy - py), t_left), t_right)
    return np.array([px + t * dx, py + t * dy])


def linear_program_2(
    planes: HalfPlanes,
    radius: float,
    opt_velocity: ArrayLike,
    direction_opt: bool = False,
    start: int = 0,
    result: ArrayLike | None = None,
) -> tuple[FloatArray, int]:
    """The velocity inside all half-planes and ``|v| <= radius`` nearest ``opt_velocity``.

    Args:
        planes: the lines.
        radius: the speed circle, m/s, >= 0.
        opt_velocity: the preferred velocity (with ``direction_opt``: a unit direction to
            go furthest along).
        direction_opt: optimise a direction instead of a distance.
        start, result: internal use (LP-3 restarts); leave at their defaults.

    Returns:
        ``(v, fail)``: ``fail == len(planes)`` when all lines are met, else the index of the
        first line that could not be met, ``v`` then being the optimum of the lines before it.
    """
    opt = np.asarray(opt_velocity, dtype=np.float64)
    if result is not None:
        res = np.asarray(result, dtype=np.float64).copy()
    elif direction_opt:
        res = opt * radius
    elif float(opt @ opt) > radius * radius:
        res = opt / math.hypot(float(opt[0]), float(opt[1])) * radius
    else:
        res = opt.copy()
    pts, dirs = planes.point, planes.direction
    for i in range(start, len(planes)):
        if (
            _det(
                float(dirs[i, 0]),
                float(dirs[i, 1]),
                float(pts[i, 0] - res[0]),
                float(pts[i, 1] - res[1]),
            )
            > 0.0
        ):
            new = linear_program_1(planes, i, radius, opt, direction_opt)
            if new is None:
                return res, i
            res = new
    return res, len(planes)


def linear_program_3(
    planes: HalfPlanes,
    n_fixed: int,
    begin_line: int,
    radius: float,
    result: ArrayLike,
) -> FloatArray:
    """The velocity of least maximum violation of the soft lines, within the hard ones.

    Lines ``0 .. n_fixed - 1`` are hard (they and the circle must be jointly feasible);
    the others are soft. ``begin_line`` and ``result`` are LP-2's failure index and
    velocity (which meets every line before ``begin_line``).

    Returns:
        The velocity, (2,), m/s, inside the circle ``radius`` and the hard lines.
    """
    res = np.asarray(result, dtype=np.float64).copy()
    pts, dirs = planes.point, planes.direction
    distance = 0.0
    for i in range(begin_line, len(planes)):
        ix, iy = float(dirs[i, 0]), float(dirs[i, 1])
        px, py = float(pts[i, 0]), float(pts[i, 1])
        if _det(ix, iy, px - res[0], py - res[1]) <= distance:
            continue
        proj_p = [pts[k] for k in range(n_fixed)]
        proj_d = [dirs[k] for k in range(n_fixed)]
        for j in range(n_fixed, i):
            jx, jy = float(dirs[j, 0]), float(dirs[j, 1])
            qx, qy = float(pts[j, 0]), float(pts[j, 1])
            det_ij = _det(ix, iy, jx, jy)
            if abs(det_ij) <= PARALLEL_EPS:
                if ix * jx + iy * jy > 0.0:
                    continue  # same direction: j is never the binding one together with i
                point = np.array([0.5 * (px + qx), 0.5 * (py + qy)])
            else:
                s = _det(jx, jy, px - qx, py - qy) / det_ij
                point = np.array([px + s * ix, py + s * iy])
            bis = np.array([jx - ix, jy - iy])
            proj_p.append(point)
            proj_d.append(bis / math.hypot(float(bis[0]), float(bis[1])))
        proj = HalfPlanes(np.array(proj_p).reshape(-1, 2), np.array(proj_d).reshape(-1, 2))
        keep = res.copy()
        res, fail = linear_program_2(proj, radius, np.array([-iy, ix]), direction_opt=True)
        if fail < len(proj):
            res = keep  # only by rounding: the previous velocity is feasible for proj
        distance = _det(ix, iy, px - res[0], py - res[1])
    return res


def orca_velocity(
    p_own: ArrayLike,
    v_own: ArrayLike,
    v_pref: ArrayLike,
    p_int: ArrayLike,
    v_int: ArrayLike,
    *,
    radius_m: float,
    tau_s: float,
    speed_max_mps: float,
    time_step_s: float = 0.5,
    share: float = 0.5,
    dv_max_mps: float = math.inf,
    dheading_max_rad: float = math.pi,
    box_velocity: ArrayLike | None = None,
) -> OrcaResult:
    """ORCA's new velocity for the own UAV: nearest ``v_pref`` in all ORCA half-planes.

    Args:
        p_own, v_own, p_int, v_int, radius_m, tau_s, time_step_s, share: as in
            :func:`orca_half_planes`.
        v_pref: preferred velocity (e.g. towards the goal), (2,), m/s.
        speed_max_mps: largest speed, m/s, > 0.
        dv_max_mps: box: largest change of the current ground speed s, m/s, >= 0
            (math.inf for none).
        dheading_max_rad: box: largest track change, rad, in [0, pi]; applied as half-planes
            only below pi/2 (see the module docstring).
        box_velocity: the velocity whose ground speed s and track h the box is around,
            (2,) or (3,), m/s; None (the default) for ``v_own`` (a caller that keeps its
            manoeuvres within a box around its nominal course passes that course here).

    Returns:
        An :class:`OrcaResult`.

    Raises:
        OrcaInputError: a shape or a parameter out of range.
    """
    _positive(speed_max_mps, "speed_max_mps")
    if not dv_max_mps >= 0.0:
        raise OrcaInputError(f"dv_max_mps must be >= 0 (math.inf for none), got {dv_max_mps!r}")
    if not 0.0 <= dheading_max_rad <= math.pi:
        raise OrcaInputError(f"dheading_max_rad must be in [0, pi], got {dheading_max_rad!r}")
    vo = _vec(v_own, "v_own")
    pref = _vec(v_pref, "v_pref")
    lines = orca_half_planes(
        p_own,
        v_own,
        p_int,
        v_int,
        radius_m=radius_m,
        tau_s=tau_s,
        time_step_s=time_step_s,
        share=share,
    )
    vb = vo if box_velocity is None else _vec(box_velocity, "box_velocity")
    s = math.hypot(float(vb[0]), float(vb[1]))
    h = math.atan2(float(vb[0]), float(vb[1])) if s > 0.0 else 0.0
    radius = min(speed_max_mps, s + dv_max_mps)
    n_fixed = 0
    if s > 0.0 and dheading_max_rad < 0.5 * math.pi:
        lines = heading_half_planes(h, dheading_max_rad).concat(lines)
        n_fixed = 2
    v, fail = linear_program_2(lines, radius, pref)
    feasible = fail == len(lines)
    if not feasible:
        v = linear_program_3(lines, n_fixed, fail, radius, v)
    floor = s - dv_max_mps
    speed = math.hypot(float(v[0]), float(v[1]))
    floored = floor > 0.0 and speed < floor
    v_new = v
    if floored:
        unit = v / speed if speed > 0.0 else np.array([math.sin(h), math.cos(h)])
        v_new = unit * floor
    return OrcaResult(v_new, feasible, floored, v, lines, n_fixed)


ORCA_SHARE = 0.5
"""The own UAV's part of every pair's avoidance in :class:`OrcaResolver` (reciprocal)."""


class OrcaResolver:
    """ORCA as the guidance uses it (see the module docstring).

    Stateless between calls. The advisory's strategy is "compound" (ORCA changes speed
    and heading together), "infeasible" when the half-planes and the box have no common
    velocity (the LP-3 velocity is flown), "none" when the preferred velocity is flown
    unchanged; its dv and dheading are from the preferred velocity.

    Raises:
        ValueError: at construction, a parameter of ``config`` out of its range (an
            :class:`OrcaInputError`; the time horizon must be finite, so an infinite
            look-ahead needs ``orca_tau_s``).
    """

    def __init__(self, config: ResolverConfig) -> None:
        _positive(config.radius_m, "radius_m")
        _positive(config.margin, "margin")
        tau = config.lookahead_s if config.orca_tau_s is None else config.orca_tau_s
        _positive(tau, "orca_tau_s (default: lookahead_s)")
        if not (config.dv_max_mps >= 0.0 and math.isfinite(config.dv_max_mps)):
            raise OrcaInputError(f"dv_max_mps must be finite and >= 0, got {config.dv_max_mps!r}")
        if not 0.0 <= config.dheading_max_rad <= math.pi:
            raise OrcaInputError(
                f"dheading_max_rad must be in [0, pi], got {config.dheading_max_rad!r}"
            )
        self.tau_s = tau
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
        """:meth:`steer` from ``v_cmd_mps`` with ``v_cmd_mps`` preferred (one decision)."""
        return self.steer(p_own_m, v_cmd_mps, v_cmd_mps, intruders)

    def steer(
        self,
        p_own_m: FloatArray,
        v_own_mps: FloatArray,
        v_pref_mps: FloatArray,
        intruders: IntruderSet,
        *,
        cooperative: Set[int] = frozenset(),
        v_prev_mps: FloatArray | None = None,
    ) -> Advisory:
        """ORCA's velocity now, against the neighbours that could come within reach.

        ``cooperative`` and ``v_prev_mps`` are not used: ORCA gives every neighbour half
        (module docstring) and has no hysteresis.

        The neighbours are the intruders that could come within ``R * margin`` within the
        time horizon at the fastest allowed speed; ``conflict_indices`` are the rows of
        ``intruders`` whose ORCA half-plane the preferred velocity violates.
        """
        cfg = self.config
        p_own = np.asarray(p_own_m, dtype=np.float64)
        v_pref = np.asarray(v_pref_mps, dtype=np.float64)
        pref_speed = math.hypot(float(v_pref[0]), float(v_pref[1]))
        speed_max = pref_speed + cfg.dv_max_mps
        reach = cfg.radius_m * cfg.margin
        D = intruders.p_m - p_own
        dist = np.hypot(D[:, 0], D[:, 1])
        v_int = np.hypot(intruders.v_mps[:, 0], intruders.v_mps[:, 1])
        rows = np.flatnonzero(dist < reach + (speed_max + v_int) * self.tau_s)
        if len(rows) == 0 or speed_max <= 0.0:
            return make_advisory(cfg, Strategy.NONE, p_own, v_pref, v_pref, (), intruders)
        result = orca_velocity(
            p_own,
            v_own_mps,
            v_pref,
            intruders.p_m[rows],
            intruders.v_mps[rows],
            radius_m=reach,
            tau_s=self.tau_s,
            speed_max_mps=speed_max,
            share=ORCA_SHARE,
            dv_max_mps=cfg.dv_max_mps,
            dheading_max_rad=cfg.dheading_max_rad,
            box_velocity=v_pref,
        )
        lines = result.half_planes
        violated = lines.violation(v_pref)[result.n_fixed :] > 0.0
        indices = tuple(int(rows[k]) for k in np.flatnonzero(violated))
        if np.array_equal(result.v_new_mps, v_pref):
            strategy = Strategy.NONE
        elif result.lp2_feasible:
            strategy = Strategy.COMPOUND
        else:
            strategy = Strategy.INFEASIBLE
        return make_advisory(cfg, strategy, p_own, v_pref, result.v_new_mps, indices, intruders)
