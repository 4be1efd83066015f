"""Conflict detection: which intruders own would meet, horizontally and vertically.

One vectorised pass over every intruder per call: the horizontal collision-cone test of
:func:`uav_agent.vo.detect_many` (protected radius, look-ahead on the entry time), then
the vertical window of :func:`uav_agent.vo.vertical_conflict` evaluated for all of them at
once. Rules, for own velocity v against intruder i:

* a horizontal conflict needs the cone test (entry into the radius before the look-ahead);
* an intruder already inside the radius but with the range opening is left alone (flying
  on is the cure), whatever the vertical geometry;
* the conflict stands only if the two are vertically closer than the vertical separation
  at some time of the horizontal conflict window clamped to the look-ahead,
  ``[max(t_in, 0), min(max(t_out, t_in), lookahead)]`` (as :func:`uav_agent.vo.detect_3d`;
  ``t_in`` is before the look-ahead for every horizontal conflict, so the window is never
  empty).

The detector has no state; the intruder estimates come in as an :class:`IntruderSet`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from uav_agent import vo

__all__ = ["ConflictInfo", "Detector", "DetectorConfig", "Intruder", "IntruderSet"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Intruder:
    """An intruder as the agent believes it to be (from its track), at the decision time."""

    icao: int
    p_m: tuple[float, float]
    v_mps: tuple[float, float]
    alt_m: float
    vz_mps: float


@dataclass(frozen=True, eq=False)
class IntruderSet:
    """The intruder estimates of one decision, as arrays (one row per intruder).

    Attributes:
        intruders: the intruders themselves, in row order.
        icao: their addresses, in row order.
        p_m: horizontal positions (n, 2), m (x east, y north).
        v_mps: horizontal velocities (n, 2), m/s.
        alt_m: altitudes (n,), m.
        vz_mps: vertical speeds (n,), m/s, positive up.
    """

    intruders: tuple[Intruder, ...]
    icao: tuple[int, ...]
    p_m: FloatArray
    v_mps: FloatArray
    alt_m: FloatArray
    vz_mps: FloatArray

    @classmethod
    def of(cls, intruders: Sequence[Intruder]) -> IntruderSet:
        """The set of ``intruders``, rows in the given order."""
        rows = tuple(intruders)
        return cls(
            intruders=rows,
            icao=tuple(i.icao for i in rows),
            p_m=np.array([i.p_m for i in rows], dtype=np.float64).reshape(-1, 2),
            v_mps=np.array([i.v_mps for i in rows], dtype=np.float64).reshape(-1, 2),
            alt_m=np.array([i.alt_m for i in rows], dtype=np.float64),
            vz_mps=np.array([i.vz_mps for i in rows], dtype=np.float64),
        )

    def __len__(self) -> int:
        return len(self.intruders)


@dataclass(frozen=True)
class ConflictInfo:
    """A conflict the detector found with one intruder.

    Attributes:
        icao: the intruder.
        t_cpa_s: time of the closest horizontal approach, s from the decision time.
        miss_m: horizontal range at that time, m.
        los: loss of horizontal separation now (range below the radius).
    """

    icao: int
    t_cpa_s: float
    miss_m: float
    los: bool


@dataclass(frozen=True)
class DetectorConfig:
    """The separation to keep and how far ahead to look.

    Attributes:
        radius_m: horizontal protected radius, m, finite and > 0.
        vertical_sep_m: vertical separation, m, > 0.
        lookahead_s: look-ahead on the entry time into the radius, s, > 0 (inf for none).
    """

    radius_m: float = 10_000.0
    vertical_sep_m: float = 304.8
    lookahead_s: float = 300.0

    def __post_init__(self) -> None:
        if not (self.radius_m > 0.0 and math.isfinite(self.radius_m)):
            raise ValueError(f"radius_m must be finite and > 0, got {self.radius_m!r}")
        if not self.vertical_sep_m > 0.0:
            raise ValueError(f"vertical_sep_m must be > 0, got {self.vertical_sep_m!r}")
        if not self.lookahead_s > 0.0:
            raise ValueError(
                f"lookahead_s must be > 0 (math.inf for none), got {self.lookahead_s!r}"
            )


class Detector:
    """Finds the intruders in conflict with a candidate own velocity (see the module doc).

    The vertical window ends at the look-ahead: vertical proximity that would come only
    after it is, like a horizontal entry after it, not a conflict yet.
    """

    def __init__(self, config: DetectorConfig) -> None:
        self.config = config

    def detect(
        self,
        p_own_m: tuple[float, float],
        v_own_mps: tuple[float, float],
        alt_own_m: float,
        vz_own_mps: float,
        intruders: IntruderSet,
        *,
        radius_m: float | None = None,
    ) -> tuple[ConflictInfo, ...]:
        """The conflicts of own velocity ``v_own_mps`` with ``intruders``, in row order.

        ``radius_m`` overrides the configured radius (e.g. an enlarged one for a resume
        test); the vertical separation and the look-ahead are the configured ones.
        """
        cfg = self.config
        if len(intruders) == 0:
            return ()
        radius = cfg.radius_m if radius_m is None else radius_m
        if not (radius > 0.0 and math.isfinite(radius)):
            raise ValueError(f"radius_m must be finite and > 0, got {radius!r}")
        p_own = np.asarray(p_own_m, dtype=np.float64)
        v_own = np.asarray(v_own_mps, dtype=np.float64)
        P, V = intruders.p_m, intruders.v_mps
        D = P - p_own
        W = V - v_own
        # The cone test alone first (detect_many's own first step, the same values): most
        # ticks have no conflict, and then the times and angles are not needed.
        conflict, los = vo.cone_mask(D, v_own - V, radius, cfg.lookahead_s)
        opening = los & (D[:, 0] * W[:, 0] + D[:, 1] * W[:, 1] >= 0.0)
        candidate = conflict & ~opening
        if not candidate.any():
            return ()
        found = vo.detect_many(p_own, v_own, P, V, radius_m=radius, lookahead_s=cfg.lookahead_s)
        t0 = np.where(candidate, np.maximum(found.t_in_s, 0.0), 0.0)
        t1 = np.where(candidate, np.minimum(np.maximum(found.t_out_s, t0), cfg.lookahead_s), 0.0)
        dz0 = intruders.alt_m - float(alt_own_m)
        vz = intruders.vz_mps - float(vz_own_mps)
        with np.errstate(divide="ignore", invalid="ignore"):
            t_star = np.minimum(np.maximum(-dz0 / vz, t0), t1)
            close = np.where(
                vz == 0.0,
                np.abs(dz0) < cfg.vertical_sep_m,
                np.abs(dz0 + vz * t_star) < cfg.vertical_sep_m,
            )
        return tuple(
            ConflictInfo(
                intruders.icao[k],
                float(found.t_cpa_s[k]),
                float(found.miss_m[k]),
                bool(found.los[k]),
            )
            for k in np.flatnonzero(candidate & close).tolist()
        )
