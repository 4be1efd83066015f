"""The exact velocity-space geometry of the paper's resolution (Tong et al. 2023, sec. 3.2, 4).

Everything happens in own-velocity space (x east, y north, m/s). With the conventions of
:mod:`uav_agent.vo`, intruder i forbids the open set

    VO_i = { w : the relative velocity w - v_int_i is in conflict per vo.detect }

which is the collision cone with apex ``v_int_i``, axis along ``D_i = p_int_i - p_own`` and
half-angle ``beta_i = asin(R / d_i)``; its two edges are the rays
``v_int_i + t * rot(D_i/d_i, +-beta_i)``, t >= 0. With a finite look-ahead T the cone is
truncated exactly as ``detect`` truncates it (entry time t_in < T): the part near the apex
is cut off by the circle of radius R/T centred on ``v_int_i + D_i/T`` (the set stays
convex). A consequence worth knowing: a slow-down can leave a truncated cone by pushing the
entry exactly to the horizon, and the conflict then comes back at the next ticks (BlueSky
has the same property); a caller that dislikes this resolves with a longer look-ahead than
it detects with. An intruder already closer than R (loss of separation) forbids every
velocity that still closes on it, the open half-plane ``D_i . (w - v_int_i) > 0``: a
resolution cannot undo a loss of separation, it can only stop the range from shrinking.

R here is the resolution radius ``radius_m * margin``. Every intruder passed in
constrains the new velocity (the union of all cones is avoided, so a manoeuvre never
steers into a new conflict); the ones in conflict now are listed in
``Advisory.conflict_indices`` and resolution is needed only if at least one of them is (an
intruder inside R counts only while the range still shrinks). For the 3-D case see
:func:`uav_agent.vo.detect_3d`: the caller passes the intruders that are not vertically
separated over the look-ahead.

The manoeuvre is ``w = (s + dv) * u(h + dheading)`` with ``u(h) = (sin h, cos h)``, s and h
the current ground speed and track (clockwise from north, so a positive dheading is a right
turn), inside the box ``|dv| <= dv_max``, ``s + dv >= 0``, ``|dheading| <= dheading_max``
(a hovering own, s = 0, takes h = 0, north, and has no heading strategy). A
``speed_range`` ``(lo, hi)``, when given, is the range of speeds the airframe flies: the
speed strategy then takes only a new speed inside it (for a box that is not centred on the
cruise speed; heading and compound keep the whole box, see
:class:`~uav_agent.resolution.cooperative.CooperativeResolver.steer`).

* speed: along the current track (the ray ``sigma * u(h)``), the smallest ``|dv|``;
* heading: on the circle ``|w| = s``, the smallest ``|dheading|``; both turn directions are
  considered (the paper's eq. 29 allows only ``dheading >= 0``, its sec. 5 uses
  ``[-pi/4, pi/4]``);
* compound: the smallest cost ``k1 |dv| + k2 tan|dheading|`` (``cost="paper"``, eq. 32,
  which adds m/s to a tangent) or ``k1 |dv| / dv_max + k2 tan|dheading| / tan(dheading_max)``
  (``cost="normalised"``) over the whole box. It may come out as a pure speed or heading
  change, it is still reported as "compound".

The paper derives these from sine-rule triangles (eqs. 22-27, 30-31), which carry typos
(eq. 26 has a stray -alpha, eq. 31 a misplaced bracket, eq. 20 holds only with theta from
the -X axis). This module solves them exactly with vectors instead. The feasible set is
closed and the costs grow with ``|dv|`` and ``|dheading|``, so an optimum lies on the
boundary of the union of the obstacles: on a cone edge (a ray), on a truncation arc (a
circle) or on a half-plane line. Every candidate is therefore one of

* an intersection of two of these curves with each other, with the box (circles
  ``|w| = s + dv_max``, ``|w| = s - dv_max``, rays at ``h +- dheading_max``) or with the
  lines where the cost has a kink (the current track ray ``dheading = 0``, the circle
  ``|w| = s``, ``dv = 0``), all in closed form; the speed and heading strategies need only
  the last two kinds;
* the minimum of the cost along a piece of a curve between two such points (compound only),
  bracketed on a 13-point grid that is zoomed in 11 times (to ~1e-9 of the piece);
* a box point ``(+-dv_max, 0)``, ``(0, +-dheading_max)``.

Each candidate is mapped to (dv, dheading), clipped into the box, rebuilt as
``(s + dv) u(h + dheading)`` and kept only if the cone test of :mod:`uav_agent.vo` (same
radius, same look-ahead) finds no conflict with any intruder. To make that check robust the
curves are built for a radius larger by a relative 1e-9 (half-planes shifted by 1e-9 of the
speed scale): the result lies a hair outside the true boundary, and ``vo.detect`` on the
resolved velocity returns None (except for intruders already in loss of separation, whose
range then no longer decreases). Ties go to the right turn, then to the faster solution.

Priority: the first strategy in ``priority`` that has a solution wins (the paper's order,
sec. 4, is speed, heading, compound). If none has, the advisory is "infeasible" and carries
the velocity of the box that maximises the smallest predicted range to any intruder within
the look-ahead (straight flight; a 15 x 15 grid of the box refined by pattern search), ties
going to the lower cost. The search covers the manoeuvres the priority allows: the whole
box if it holds "compound", else only the speed line and/or the heading arc.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from uav_agent import vo
from uav_agent.resolution.base import Cost, Strategy

__all__ = ["ResolutionProblem"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

_HAIR = 1e-9  # relative inflation of the obstacles, see the module docstring
_BOUND, _BOX, _KRAY, _KCIRC = 0, 1, 2, 3  # curve roles: obstacle, box, dh = 0 ray, dv = 0 circle


def _wrap(angle: FloatArray) -> FloatArray:
    return np.asarray((angle + math.pi) % (2.0 * math.pi) - math.pi, dtype=np.float64)


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.asarray(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0], dtype=np.float64)


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.asarray(a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1], dtype=np.float64)


def _quadratic_roots(A: FloatArray, B: FloatArray, C: FloatArray) -> FloatArray:
    """Real roots of A x^2 + B x + C = 0, both of each (nan/inf when absent); stable form."""
    with np.errstate(divide="ignore", invalid="ignore"):
        q = -0.5 * (B + np.copysign(np.sqrt(B * B - 4.0 * A * C), B))
        return np.concatenate([q / A, C / q])


class ResolutionProblem:
    """The resolution geometry of one call: own, the intruders, the box and the cost.

    Built per call by a resolution method, which does the bookkeeping (priority, advisory);
    ``speed``, ``heading`` and ``compound`` return the optimal ``(dv, dheading)`` of their
    strategy or None, ``maximin`` the fallback of the infeasible case.
    """

    def __init__(
        self,
        p_own: FloatArray,
        v_own: FloatArray,
        P: FloatArray,
        V: FloatArray,
        *,
        radius_m: float,
        lookahead_s: float,
        dv_max: float,
        dh_max: float,
        k1: float,
        k2: float,
        cost: Cost,
        speed_range: tuple[float, float] | None = None,
    ) -> None:
        self.R = radius_m
        self.T = lookahead_s
        self.P = P
        self.V = V
        self.D = P - p_own
        self.d = np.hypot(self.D[:, 0], self.D[:, 1])
        self.los = self.d < radius_m
        self.s = float(math.hypot(v_own[0], v_own[1]))
        self.h = float(math.atan2(v_own[0], v_own[1])) if self.s > 0.0 else 0.0
        self.dv_lo = max(-dv_max, -self.s)
        self.dv_hi = dv_max
        self.speed_range = speed_range
        self.dh_max = dh_max
        self.k1 = k1
        self.k2 = k2
        if cost == Cost.PAPER:
            self.c1, self.c2 = k1, k2
        else:
            self.c1 = k1 / dv_max if dv_max > 0.0 else 0.0
            self.c2 = k2 / math.tan(dh_max) if dh_max > 0.0 else 0.0
        vmax = float(np.max(np.hypot(V[:, 0], V[:, 1]))) if len(V) else 0.0
        self.scale = self.s + dv_max + vmax + 1.0
        self.tol_v = 1e-12 * self.scale
        self._curves_built = False
        self._obstacles_built = False

    # --- mapping and tests -------------------------------------------------------------

    def velocity(self, dv: FloatArray, dh: FloatArray) -> FloatArray:
        speed = self.s + dv
        heading = self.h + dh
        x = speed * np.sin(heading)
        out = np.empty((*np.shape(x), 2))
        out[..., 0] = x
        out[..., 1] = speed * np.cos(heading)
        return out

    def dv_dh(self, W: FloatArray) -> tuple[FloatArray, FloatArray]:
        speed = np.hypot(W[..., 0], W[..., 1])
        dh = np.where(speed > 0.0, _wrap(np.arctan2(W[..., 0], W[..., 1]) - self.h), 0.0)
        return speed - self.s, dh

    def cost(self, dv: FloatArray, dh: FloatArray) -> FloatArray:
        with np.errstate(invalid="ignore", over="ignore"):
            return np.asarray(
                self.c1 * np.abs(dv) + self.c2 * np.tan(np.minimum(np.abs(dh), 0.5 * math.pi)),
                dtype=np.float64,
            )

    def feasible(self, W: FloatArray) -> BoolArray:
        """(m,) True where own velocity W (m, 2) conflicts with no intruder."""
        rel = W[:, None, :] - self.V[None, :, :]
        conflict, _ = vo.cone_mask(self.D[None, :, :], rel, self.R, self.T)
        closing = _dot(self.D[None, :, :], rel) > 0.0
        bad = np.where(self.los[None, :], closing, conflict)
        return np.asarray(~bad.any(axis=1))

    def conflicts_now(self, v_own: FloatArray) -> tuple[tuple[int, ...], bool]:
        """The intruders in conflict with own velocity ``v_own`` (2,), and whether to resolve.

        The indices include intruders in loss of separation even when diverging; resolution
        is needed only if some conflict remains once an intruder inside the radius counts
        only while the range still shrinks.
        """
        rel_now = v_own[None, :] - self.V
        now, los = vo.cone_mask(self.D, rel_now, self.R, self.T)
        closing = _dot(self.D, rel_now) > 0.0
        needed = bool(np.any(np.where(los, closing, now)))
        return tuple(int(i) for i in np.flatnonzero(now)), needed

    def in_box(self, dv: FloatArray, dh: FloatArray, tol_v: float, tol_h: float) -> BoolArray:
        return np.asarray(
            (dv >= self.dv_lo - tol_v)
            & (dv <= self.dv_hi + tol_v)
            & (np.abs(dh) <= self.dh_max + tol_h)
        )

    def settle(self, dv: FloatArray, dh: FloatArray) -> tuple[FloatArray, FloatArray, BoolArray]:
        """Clip candidates into the box and test them: (dv, dh, ok)."""
        ok = self.in_box(dv, dh, 1e-9 * self.scale, 1e-11)
        dv = np.minimum(np.maximum(dv, self.dv_lo), self.dv_hi)
        dh = np.minimum(np.maximum(dh, -self.dh_max), self.dh_max)
        W = self.velocity(dv, dh)
        ok &= self.feasible(W)
        return dv, dh, ok

    # --- curves --------------------------------------------------------------------------

    def _obstacles(self) -> None:
        """Obstacle boundaries: cone edges and half-plane lines (P + t E), truncation arcs."""
        if self._obstacles_built:
            return
        self._obstacles_built = True
        r_hair = self.R * (1.0 + _HAIR)
        self.r_hair = r_hair
        present = self.d > 0.0  # coincident: every motion opens the range, nothing to forbid
        cone = np.flatnonzero(present & ~self.los)
        half = np.flatnonzero(present & self.los)
        with np.errstate(divide="ignore", invalid="ignore"):
            U = self.D / self.d[:, None]
        # cone edges: the line of sight rotated by +-beta, from the apex v_int
        Uc, Vc, Dc = U[cone], self.V[cone], self.D[cone]
        beta = np.arcsin(np.minimum(r_hair / self.d[cone], 1.0))
        cb, sb = np.cos(beta)[:, None], np.sin(beta)[:, None]
        perp = np.stack([-Uc[:, 1], Uc[:, 0]], axis=-1)  # U rotated +90 deg (counter-clockwise)
        E_edges = np.concatenate([Uc * cb + perp * sb, Uc * cb - perp * sb])
        P_edges = np.concatenate([Vc, Vc])
        # half-planes of the intruders inside R: D . (w - v_int) = -hair
        Uh = U[half]
        self.U_half = Uh
        self.V_half = self.V[half]
        self.half_shift = _HAIR * self.scale
        P_half = self.V_half - self.half_shift * Uh
        E_half = np.stack([-Uh[:, 1], Uh[:, 0]], axis=-1)
        self.cone = cone
        self.half = half
        self.ob_P = np.concatenate([P_edges, P_half]).reshape(-1, 2)
        self.ob_E = np.concatenate([E_edges, E_half]).reshape(-1, 2)
        self.ob_lo = np.concatenate([np.zeros(2 * len(cone)), np.full(len(half), -math.inf)])
        self.ob_owner = np.concatenate([cone, cone, half]).astype(int)
        self.ob_C = np.zeros((0, 2))
        self.ob_tangents = np.zeros((0, 6))
        if math.isfinite(self.T) and len(cone):
            # truncation arcs, and where each edge touches its own arc
            C1 = Vc + Dc / self.T
            self.ob_C = C1
            C2 = np.concatenate([C1, C1])
            t_touch = _dot(np.concatenate([Dc, Dc]) / self.T, E_edges)
            foot = P_edges + t_touch[:, None] * E_edges
            psi = np.arctan2(foot[:, 1] - C2[:, 1], foot[:, 0] - C2[:, 0])
            line_id = np.arange(2 * len(cone), dtype=float)
            circle_id = np.concatenate([np.arange(len(cone)), np.arange(len(cone))]).astype(float)
            self.ob_tangents = np.column_stack([foot, line_id, t_touch, circle_id, psi])
        self.ob_r = r_hair / self.T if math.isfinite(self.T) else 0.0

    def _build_curves(self) -> None:
        """All curves of the compound search: obstacles, then box and kink curves."""
        if self._curves_built:
            return
        self._curves_built = True
        self._obstacles()
        nb = len(self.ob_P)
        heads = self.h + np.array([self.dh_max, -self.dh_max, 0.0])
        self.kray = nb + 2
        self.LP = np.concatenate([self.ob_P, np.zeros((3, 2))])
        self.LE = np.concatenate([self.ob_E, np.stack([np.sin(heads), np.cos(heads)], axis=-1)])
        self.Llo = np.concatenate([self.ob_lo, np.zeros(3)])
        self.Lhi = np.full(nb + 3, math.inf)
        self.Lrole = np.array([_BOUND] * nb + [_BOX, _BOX, _KRAY])
        self.Lowner = np.concatenate([self.ob_owner, [-1, -1, -1]]).astype(int)
        nc = len(self.ob_C)
        radii = [self.s + self.dv_hi]
        roles = [_BOX]
        if self.s + self.dv_lo > 0.0:
            radii.append(self.s + self.dv_lo)
            roles.append(_BOX)
        self.kcirc = -1
        if self.s > 0.0:
            self.kcirc = nc + len(radii)
            radii.append(self.s)
            roles.append(_KCIRC)
        self.CC = np.concatenate([self.ob_C, np.zeros((len(radii), 2))])
        self.Cr = np.concatenate([np.full(nc, self.ob_r), radii])
        self.Crole = np.array([_BOUND] * nc + roles, dtype=int)
        self.Cowner = np.concatenate([self.cone[:nc], np.full(len(radii), -1)]).astype(int)
        self.tangents = self.ob_tangents

    # --- intersections (vectorised over pairs) -------------------------------------------

    def _line_line(
        self, ia: NDArray[np.int_], ib: NDArray[np.int_]
    ) -> tuple[FloatArray, FloatArray, FloatArray, NDArray[np.int_], NDArray[np.int_]]:
        """Points, param on line ia, param on line ib, ia, ib; only valid intersections."""
        E1, E2 = self.LE[ia], self.LE[ib]
        den = _cross(E1, E2)
        r = self.LP[ib] - self.LP[ia]
        with np.errstate(divide="ignore", invalid="ignore"):
            a = _cross(r, E2) / den
            b = _cross(r, E1) / den
        tol = self.tol_v
        ok = (
            (np.abs(den) > 1e-13)
            & (a >= self.Llo[ia] - tol)
            & (a <= self.Lhi[ia] + tol)
            & (b >= self.Llo[ib] - tol)
            & (b <= self.Lhi[ib] + tol)
        )
        pts = self.LP[ia] + a[:, None] * E1
        return pts[ok], a[ok], b[ok], ia[ok], ib[ok]

    def _line_circle(
        self, ia: NDArray[np.int_], ib: NDArray[np.int_]
    ) -> tuple[FloatArray, FloatArray, FloatArray, NDArray[np.int_], NDArray[np.int_]]:
        """Points, param on line, angle on circle, line index, circle index."""
        P, E = self.LP[ia], self.LE[ia]
        C, rho = self.CC[ib], self.Cr[ib]
        f = P - C
        b = _dot(E, f)
        c = _dot(f, f) - rho * rho
        disc = b * b - c
        sq = np.sqrt(np.maximum(disc, 0.0))
        a = np.concatenate([-b - sq, -b + sq])
        iia = np.concatenate([ia, ia])
        iib = np.concatenate([ib, ib])
        ok = np.concatenate([disc >= 0.0, disc > 0.0])
        tol = self.tol_v
        ok &= (a >= self.Llo[iia] - tol) & (a <= self.Lhi[iia] + tol)
        pts = self.LP[iia] + a[:, None] * self.LE[iia]
        rel = pts - self.CC[iib]
        psi = np.arctan2(rel[:, 1], rel[:, 0])
        return pts[ok], a[ok], psi[ok], iia[ok], iib[ok]

    def _circle_circle(
        self, ia: NDArray[np.int_], ib: NDArray[np.int_]
    ) -> tuple[FloatArray, FloatArray, FloatArray, NDArray[np.int_], NDArray[np.int_]]:
        """Points, angle on circle ia, angle on circle ib, circle indices."""
        C1, r1 = self.CC[ia], self.Cr[ia]
        C2, r2 = self.CC[ib], self.Cr[ib]
        dvec = C2 - C1
        dd = np.hypot(dvec[:, 0], dvec[:, 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            a = (r1 * r1 - r2 * r2 + dd * dd) / (2.0 * dd)
            h2 = r1 * r1 - a * a
            ex = dvec / dd[:, None]
        ok = (dd > 0.0) & (h2 >= 0.0)
        hh = np.sqrt(np.maximum(h2, 0.0))
        mid = C1 + a[:, None] * ex
        perp = np.stack([-ex[:, 1], ex[:, 0]], axis=-1)
        pts = np.concatenate([mid + hh[:, None] * perp, mid - hh[:, None] * perp])
        iia = np.concatenate([ia, ia])
        iib = np.concatenate([ib, ib])
        ok2 = np.concatenate([ok, ok & (h2 > 0.0)])
        r_1 = pts - self.CC[iia]
        r_2 = pts - self.CC[iib]
        psi1 = np.arctan2(r_1[:, 1], r_1[:, 0])
        psi2 = np.arctan2(r_2[:, 1], r_2[:, 0])
        return pts[ok2], psi1[ok2], psi2[ok2], iia[ok2], iib[ok2]

    # --- strategies -----------------------------------------------------------------------

    def min_range(self, W: FloatArray) -> FloatArray:
        """(m,) smallest predicted range to any intruder within the look-ahead, m."""
        rel = W[:, None, :] - self.V[None, :, :]
        vv = _dot(rel, rel)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(vv > 0.0, _dot(self.D[None, :, :], rel) / vv, 0.0)
        t = np.minimum(np.maximum(t, 0.0), self.T)
        miss = self.D[None, :, :] - rel * t[..., None]
        return np.asarray(np.hypot(miss[..., 0], miss[..., 1]).min(axis=1), dtype=np.float64)

    def speed(self) -> tuple[float, float] | None:
        """Smallest |dv| along the track: crossings of the ray sigma u(h), in closed form."""
        self._obstacles()
        ux, uy = math.sin(self.h), math.cos(self.h)
        sigmas = [np.zeros(1)]
        if len(self.cone):
            D, V = self.D[self.cone], self.V[self.cone]
            r2 = self.r_hair * self.r_hair
            # cone edges: cross(D, sigma u - V)^2 = R^2 |sigma u - V|^2
            a = D[:, 0] * uy - D[:, 1] * ux
            b = D[:, 1] * V[:, 0] - D[:, 0] * V[:, 1]
            uv = V[:, 0] * ux + V[:, 1] * uy
            sigmas.append(
                _quadratic_roots(a * a - r2, 2.0 * (a * b + r2 * uv), b * b - r2 * _dot(V, V))
            )
            if math.isfinite(self.T):
                # truncation arc: |D + T V - T sigma u| = R
                G = D + self.T * V
                gu = G[:, 0] * ux + G[:, 1] * uy
                with np.errstate(invalid="ignore"):
                    sq = np.sqrt(gu * gu - _dot(G, G) + r2)
                sigmas.append(np.concatenate([gu - sq, gu + sq]) / self.T)
        if len(self.half):
            # half-plane line: U . (sigma u - V) = -hair
            den = self.U_half[:, 0] * ux + self.U_half[:, 1] * uy
            with np.errstate(divide="ignore", invalid="ignore"):
                sigmas.append((_dot(self.U_half, self.V_half) - self.half_shift) / den)
        sigma = np.concatenate(sigmas)
        sigma = sigma[np.isfinite(sigma)]
        dv, dh, ok = self.settle(sigma - self.s, np.zeros_like(sigma))
        if self.speed_range is not None:
            lo, hi = self.speed_range
            ok &= (self.s + dv >= lo - 1e-9) & (self.s + dv <= hi + 1e-9)
        return self._pick(dv[ok], dh[ok], np.abs(dv[ok]), 1e-9 * self.scale)

    def heading(self) -> tuple[float, float] | None:
        """Smallest |dheading| at constant speed: crossings of the circle |w| = s."""
        if self.s <= 0.0:
            return None
        self._obstacles()
        s2 = self.s * self.s
        # lines P + t E (|E| = 1) against the circle of radius s about the origin
        P, E = self.ob_P, self.ob_E
        b = _dot(E, P)
        with np.errstate(invalid="ignore"):
            sq = np.sqrt(b * b - _dot(P, P) + s2)
        pts = [P + (-b - sq)[:, None] * E, P + (-b + sq)[:, None] * E]
        if len(self.ob_C):
            # truncation arcs against the same circle
            C, r = self.ob_C, self.ob_r
            dd = np.hypot(C[:, 0], C[:, 1])
            with np.errstate(divide="ignore", invalid="ignore"):
                ex = C / dd[:, None]
                a = (s2 - r * r + dd * dd) / (2.0 * dd)
                hh = np.sqrt(s2 - a * a)
            perp = np.stack([-ex[:, 1], ex[:, 0]], axis=-1)
            pts += [a[:, None] * ex + hh[:, None] * perp, a[:, None] * ex - hh[:, None] * perp]
        W = np.concatenate(pts)
        W = W[np.isfinite(W).all(axis=1)]
        dh = _wrap(np.arctan2(W[:, 0], W[:, 1]) - self.h)
        dv, dh, ok = self.settle(np.zeros_like(dh), dh)
        return self._pick(dv[ok], dh[ok], np.abs(dh[ok]), 1e-12)

    def compound(self) -> tuple[float, float] | None:
        self._build_curves()
        nl, nc = len(self.LP), len(self.CC)
        cand_dv: list[FloatArray] = []
        cand_dh: list[FloatArray] = []
        # breakpoints on the obstacle curves: (curve index, parameter)
        l_id: list[NDArray[np.int_]] = []
        l_par: list[FloatArray] = []
        c_id: list[NDArray[np.int_]] = []
        c_par: list[FloatArray] = []

        def add_points(pts: FloatArray, on_kray: BoolArray, on_kcirc: BoolArray) -> None:
            dv, dh = self.dv_dh(pts)
            cand_dv.append(np.where(on_kcirc, 0.0, dv))
            cand_dh.append(np.where(on_kray, 0.0, dh))

        def record_lines(idx: NDArray[np.int_], par: FloatArray) -> None:
            keep = self.Lrole[idx] == _BOUND
            l_id.append(idx[keep])
            l_par.append(par[keep])

        def record_circles(idx: NDArray[np.int_], par: FloatArray) -> None:
            keep = self.Crole[idx] == _BOUND
            c_id.append(idx[keep])
            c_par.append(par[keep])

        # line-line pairs with at least one obstacle line
        ia, ib = np.triu_indices(nl, 1)
        keep = (self.Lrole[ia] == _BOUND) | (self.Lrole[ib] == _BOUND)
        pts, a, b, iva, ivb = self._line_line(ia[keep], ib[keep])
        add_points(
            pts, (self.Lrole[iva] == _KRAY) | (self.Lrole[ivb] == _KRAY), np.zeros(len(pts), bool)
        )
        record_lines(iva, a)
        record_lines(ivb, b)

        # line-circle pairs; an intruder's own edge and arc touch, handled by the tangents
        ia = np.repeat(np.arange(nl), nc)
        ib = np.tile(np.arange(nc), nl)
        keep = (self.Lrole[ia] == _BOUND) | (self.Crole[ib] == _BOUND)
        keep &= ~((self.Lowner[ia] >= 0) & (self.Lowner[ia] == self.Cowner[ib]))
        pts, a, psi, iia, iib = self._line_circle(ia[keep], ib[keep])
        add_points(pts, self.Lrole[iia] == _KRAY, self.Crole[iib] == _KCIRC)
        record_lines(iia, a)
        record_circles(iib, psi)

        # circle-circle pairs
        ia, ib = np.triu_indices(nc, 1)
        keep = (self.Crole[ia] == _BOUND) | (self.Crole[ib] == _BOUND)
        pts, p1, p2, iia, iib = self._circle_circle(ia[keep], ib[keep])
        add_points(
            pts,
            np.zeros(len(pts), bool),
            (self.Crole[iia] == _KCIRC) | (self.Crole[iib] == _KCIRC),
        )
        record_circles(iia, p1)
        record_circles(iib, p2)

        # tangent points of each edge with its own truncation arc
        tg = self.tangents
        if len(tg):
            add_points(tg[:, 0:2], np.zeros(len(tg), bool), np.zeros(len(tg), bool))
            record_lines(tg[:, 2].astype(int), tg[:, 3])
            record_circles(tg[:, 4].astype(int), tg[:, 5])

        # box points on the kink lines
        cand_dv.append(np.array([self.dv_hi, self.dv_lo, 0.0, 0.0]))
        cand_dh.append(np.array([0.0, 0.0, self.dh_max, -self.dh_max]))

        # minima of the cost along the pieces of the obstacle curves
        dv_s, dh_s = self._stationary(
            np.concatenate(l_id), np.concatenate(l_par), np.concatenate(c_id), np.concatenate(c_par)
        )
        cand_dv.append(dv_s)
        cand_dh.append(dh_s)

        dv, dh, ok = self.settle(np.concatenate(cand_dv), np.concatenate(cand_dh))
        dv, dh = dv[ok], dh[ok]
        cost = self.cost(dv, dh)
        return self._pick(dv, dh, cost, 1e-12 * (1.0 + float(np.max(cost, initial=0.0))))

    @staticmethod
    def _pick(
        dv: FloatArray, dh: FloatArray, key: FloatArray, quantum: float
    ) -> tuple[float, float] | None:
        """Smallest key; keys within ``quantum`` tie, then the right turn, then the faster,
        then the smaller changes."""
        if len(dv) == 0:
            return None
        right = -np.sign(np.round(dh / 1e-9))  # ignore signs of numerically zero changes
        faster = -np.sign(np.round(dv / 1e-6))
        order = np.lexsort((np.abs(dh), np.abs(dv), faster, right, np.round(key / quantum)))
        j = int(order[0])
        return float(dv[j]), float(dh[j])

    def _stationary(
        self,
        l_id: NDArray[np.int_],
        l_par: FloatArray,
        c_id: NDArray[np.int_],
        c_par: FloatArray,
    ) -> tuple[FloatArray, FloatArray]:
        """Cost minima on the feasible in-box pieces of the obstacle curves.

        A piece runs between two consecutive breakpoints of a curve. Between them neither
        the feasibility nor the signs of dv and dheading change, so the cost is smooth; its
        minimum is bracketed on a grid and the bracket zoomed in (13 points, 11 rounds:
        ~1e-9 of the piece).
        """
        # line pieces
        order = np.lexsort((l_par, l_id))
        lid, lpar = l_id[order], l_par[order]
        same = lid[1:] == lid[:-1]
        line_curve = lid[:-1][same]
        line_a, line_b = lpar[:-1][same], lpar[1:][same]
        # circle pieces, with the piece that wraps round from the last breakpoint to the first
        obstacle_circles = np.flatnonzero(self.Crole == _BOUND)
        bare = np.setdiff1d(obstacle_circles, c_id)
        c_id = np.concatenate([c_id, bare])
        c_par = np.concatenate([c_par, np.full(len(bare), -math.pi)])
        order = np.lexsort((c_par, c_id))
        cid, cpar = c_id[order], c_par[order]
        same = cid[1:] == cid[:-1]
        first = np.flatnonzero(np.r_[True, ~same]) if len(cid) else np.zeros(0, dtype=int)
        last = np.r_[first[1:] - 1, len(cid) - 1] if len(cid) else first
        circ_curve = np.concatenate([cid[:-1][same], cid[first]])
        circ_a = np.concatenate([cpar[:-1][same], cpar[last]])
        circ_b = np.concatenate([cpar[1:][same], cpar[first] + 2.0 * math.pi])

        nlp = len(line_curve)
        B = np.concatenate([self.LP[line_curve], self.CC[circ_curve]]).reshape(-1, 2)
        A = np.concatenate([self.LE[line_curve], np.zeros((len(circ_curve), 2))]).reshape(-1, 2)
        rho = np.concatenate([np.zeros(nlp), self.Cr[circ_curve]])
        lo = np.concatenate([line_a, circ_a])
        hi = np.concatenate([line_b, circ_b])
        if len(lo) == 0:
            return np.zeros(0), np.zeros(0)

        ch, sh = math.cos(self.h), math.sin(self.h)

        def xy(t: FloatArray, B: FloatArray, A: FloatArray, rho: FloatArray) -> FloatArray:
            # lines have rho = 0, circles A = 0
            x = B[:, 0:1] + t * A[:, 0:1] + rho[:, None] * np.cos(t)
            y = B[:, 1:2] + t * A[:, 1:2] + rho[:, None] * np.sin(t)
            return np.stack([x, y], axis=-1)

        def cost_xy(W: FloatArray) -> FloatArray:
            x, y = W[..., 0], W[..., 1]
            along = x * sh + y * ch
            right = x * ch - y * sh
            with np.errstate(divide="ignore", invalid="ignore"):
                tan_dh = np.where(along > 0.0, np.abs(right) / along, np.inf)
            return np.asarray(
                self.c1 * np.abs(np.hypot(x, y) - self.s) + self.c2 * tan_dh, dtype=np.float64
            )

        # keep the pieces whose midpoint is inside the box and feasible
        mid = xy(0.5 * (lo + hi)[:, None], B, A, rho)[:, 0, :]
        dv_m, dh_m = self.dv_dh(mid)
        good = (hi > lo) & self.in_box(dv_m, dh_m, 0.0, 0.0) & self.feasible(mid)
        if not good.any():
            return np.zeros(0), np.zeros(0)
        B, A, rho, lo, hi = B[good], A[good], rho[good], lo[good], hi[good]

        frac = np.linspace(0.0, 1.0, 13)[None, :]
        rows = np.arange(len(lo))
        for _ in range(11):
            ts = lo[:, None] + (hi - lo)[:, None] * frac
            j = np.argmin(cost_xy(xy(ts, B, A, rho)), axis=1)
            lo, hi = ts[rows, np.maximum(j - 1, 0)], ts[rows, np.minimum(j + 1, 12)]
        dv, dh = self.dv_dh(xy(0.5 * (lo + hi)[:, None], B, A, rho)[:, 0, :])
        return dv, dh

    def maximin(self, allowed: tuple[Strategy, ...]) -> tuple[float, float]:
        """The velocity with the largest smallest predicted range (the infeasible case).

        Searched over the manoeuvres that ``allowed`` permits: the whole box if it holds
        "compound", else the current-track line (speed) and/or the constant-speed arc
        (heading). A grid, then a pattern search; ties go to the lower cost.
        """
        modes: list[tuple[FloatArray, FloatArray, FloatArray]] = []
        if Strategy.COMPOUND in allowed:
            grid_v, grid_h = np.meshgrid(
                np.linspace(self.dv_lo, self.dv_hi, 15),
                np.linspace(-self.dh_max, self.dh_max, 15),
                indexing="ij",
            )
            steps = [(i, k) for i in (-1, 0, 1) for k in (-1, 0, 1) if i or k]
            modes.append((grid_v.ravel(), grid_h.ravel(), np.array(steps, dtype=float)))
        else:
            if Strategy.SPEED in allowed:
                grid = np.linspace(self.dv_lo, self.dv_hi, 41)
                modes.append((grid, np.zeros_like(grid), np.array([(-1.0, 0.0), (1.0, 0.0)])))
            if Strategy.HEADING in allowed and self.s > 0.0:
                grid = np.linspace(-self.dh_max, self.dh_max, 41)
                modes.append((np.zeros_like(grid), grid, np.array([(0.0, -1.0), (0.0, 1.0)])))
        step_v0 = (self.dv_hi - self.dv_lo) / 14.0
        step_h0 = 2.0 * self.dh_max / 14.0
        quantum = 1e-9 * self.R

        def score(dv: FloatArray, dh: FloatArray) -> FloatArray:
            return self.min_range(self.velocity(dv, dh))

        def best(dv: FloatArray, dh: FloatArray) -> tuple[float, float, float]:
            sc = score(dv, dh)
            j = int(np.lexsort((-dv, -dh, self.cost(dv, dh), -np.round(sc / quantum)))[0])
            return float(dv[j]), float(dh[j]), float(sc[j])

        results: list[tuple[float, float, float]] = []
        for grid_v, grid_h, moves in modes:
            bdv, bdh, bs = best(grid_v, grid_h)
            step_v, step_h = step_v0, step_h0
            for _ in range(40):
                ndv = np.minimum(np.maximum(bdv + moves[:, 0] * step_v, self.dv_lo), self.dv_hi)
                ndh = np.minimum(np.maximum(bdh + moves[:, 1] * step_h, -self.dh_max), self.dh_max)
                cdv, cdh, cs = best(np.append(ndv, bdv), np.append(ndh, bdh))
                if (cdv, cdh) != (bdv, bdh):
                    bdv, bdh, bs = cdv, cdh, cs
                else:
                    step_v *= 0.5
                    step_h *= 0.5
                    if step_v < 1e-3 and step_h < 1e-5:
                        break
            results.append((bdv, bdh, bs))
        if not results:
            return 0.0, 0.0
        dv_r = np.array([r[0] for r in results])
        dh_r = np.array([r[1] for r in results])
        dv_b, dh_b, _ = best(dv_r, dh_r)
        return dv_b, dh_b
