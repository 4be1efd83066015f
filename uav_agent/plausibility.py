"""Kinematic plausibility of ADS-B reports: could one real aircraft have sent these?

ADS-B is unauthenticated: anyone can transmit a DF17 frame with any address and
any position. A receiver with no other surveillance cannot prove a report
true, but it can refuse what no aircraft could do, and refuse to let a second
voice take over an address that already has a consistent history. The checks
here are pure (no I/O, no clock: every report carries its time) and run on
decoded reports in the local ENU frame, in SI units.

Checks on one report against the aircraft's own history (the reason each one
is counted under, in `uav_agent.reception.Receiver.stats.rejected`):

    position fix  vs the last accepted fix
                    faster than max_speed_mps .................. implausible_speed
                    climbing faster than max_climb_mps ......... implausible_climb
                  vs its dead-reckoned path (the last accepted fix, and the
                  oldest one of the last dead_reckoning_window_s, moved along
                  the accepted velocity reports) ............... position_jump
                  equal to a fix this aircraft reported at least
                  replay_min_age_s ago (a recording re-sent) ... replayed
                  on a second, self-consistent stream of fixes
                  interleaved with the first (two transmitters
                  with one address) ............................ duplicate_address
    velocity      ground speed > max_speed_mps ................. implausible_speed
                  |vertical rate| > max_climb_mps .............. implausible_climb
                  speed changed faster than max_accel_mps2 ..... implausible_accel
                  track changed with a lateral acceleration
                  above max_lateral_accel_mps2 ................. implausible_turn
                  vs the velocity fitted to the last
                  anchor_window_s of accepted fixes ............ velocity_mismatch

Identity policy (what makes the checks more than a speed limit):

- The first consistent stream of fixes of an address is its *primary*
  stream. A fix that fits it is accepted; a fix that does not is never
  allowed to drag it: it goes to a *candidate* stream and is rejected.
- Any position violation against an established primary (two or more fixes),
  and any impossible velocity report, makes the address *suspect* for
  hold_down_s (60 s) after the last violation. While suspect, a candidate
  stream is never promoted, and once the primary has been silent for stale_s
  no report of the address is accepted at all: a track that went physically
  impossible coasts out and is dropped, it is not re-aimed. After the
  hold-down the address is re-acquired as a new aircraft, from a candidate of
  confirm_fixes mutually consistent fixes.
- A primary of a single fix is not established: if a consistent candidate
  forms while it gets no second fix, the single fix was the fluke (a bad
  global CPR decode) and the candidate replaces it, without suspicion.
- Ghosts: an aircraft first heard after the receiver's warm-up (warmup_s from
  the first own-ship position; before that every aircraft is "new") whose
  first fix is already inside the own ship's protected zone (the guidance
  radius and vertical separation) did not fly there: nobody heard it come.
  It is rejected as `ghost`, and suspect; every fix inside the zone extends
  the hold-down, and every frame of a ghost is rejected as `ghost` while it
  lasts. A re-acquisition inside the zone is a ghost too.
- Before its first fix an address's velocity reports are only hints (the
  tracker starts the track with the newest one): they pass, and the first fix
  is refused, and the address made suspect, if that hint is impossible.
- Velocity reports of a live primary are checked; only an impossible one
  (speed, climb) makes the address suspect: a spoofer sending velocities
  must not silence a real aircraft. The fitted position history decides: a
  velocity that agrees with it is accepted even if it jumps from the last
  accepted one (that one was wrong). Without enough history for a fit, a
  jumpy velocity is accepted after velocity_reinit_rejections in a row,
  unless the address is suspect.

What is out of reach without independent surveillance (multilateration,
active interrogation): a transmitter that flies a consistent, physically
possible track from the start. Such a ghost is an aircraft as far as ADS-B
can tell, and is avoided. The first primary also wins by seniority: if a
spoofer is heard before the real aircraft, the real one is the "duplicate".

Tolerances are sized for the simulator's channel: CPR quantisation (~5 m),
velocity in whole knots (0.5 m/s per axis), navigation noise up to ~30 m
1-sigma per axis (tracking_5_1 uses 25 m), and arrival-time stamping.
Real recordings stamp frames more coarsely (often to the whole second):
time_resolution_s widens the time-based tolerances by that much (see
PlausibilityConfig); at 0, the default, the checks are exactly as above. A
source may declare its own resolution per address (`TrafficPlausibility.
declare_time_resolution`, from the frame's FrameMeta: an ingested recording):
that address is then judged with the larger of the two, every other address
with the global config.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from enum import StrEnum
from typing import Final, NamedTuple

__all__ = [
    "REASONS",
    "FittedVelocity",
    "Fix",
    "OwnShip",
    "PlausibilityConfig",
    "RejectReason",
    "TrafficPlausibility",
    "Velocity",
    "dead_reckoned",
    "fit_velocity",
    "fix_step_violation",
    "inside_zone",
    "is_replay",
    "velocity_change_violation",
    "velocity_limit_violation",
    "velocity_mismatch",
]


class RejectReason(StrEnum):
    """Why a report is refused; the values are the receiver's counter keys."""

    IMPLAUSIBLE_SPEED = "implausible_speed"
    IMPLAUSIBLE_CLIMB = "implausible_climb"
    IMPLAUSIBLE_ACCEL = "implausible_accel"
    IMPLAUSIBLE_TURN = "implausible_turn"
    POSITION_JUMP = "position_jump"
    VELOCITY_MISMATCH = "velocity_mismatch"
    REPLAYED = "replayed"
    DUPLICATE_ADDRESS = "duplicate_address"
    GHOST = "ghost"
    SUSPECT = "suspect"


REASONS: Final = tuple(RejectReason)
"""Every rejection reason of this module (counter keys of the receiver), in order."""


class Fix(NamedTuple):
    """A decoded position: local ENU metres at t_s; lat/lon kept as a CPR reference."""

    t_s: float
    x_m: float
    y_m: float
    alt_m: float
    lat_deg: float = 0.0
    lon_deg: float = 0.0


class Velocity(NamedTuple):
    """A decoded velocity report at t_s: east, north, up in m/s."""

    t_s: float
    vx_mps: float
    vy_mps: float
    vz_mps: float = 0.0


@dataclass(frozen=True, slots=True)
class OwnShip:
    """Where the receiving aircraft is, and its protected zone (for the ghost test)."""

    t_s: float
    x_m: float
    y_m: float
    alt_m: float
    zone_radius_m: float
    zone_vertical_m: float


class FittedVelocity(NamedTuple):
    """Least-squares constant-velocity fit to a few fixes.

    vx_mps, vy_mps: the slope; t_mean_s: the time it belongs to (the mean fix
    time); sigma_mps: its standard error per axis, from the fit residuals;
    scatter_m: the residuals' standard deviation per axis (position noise,
    plus the bend of a turn).
    """

    vx_mps: float
    vy_mps: float
    t_mean_s: float
    sigma_mps: float
    scatter_m: float


@dataclass(frozen=True)
class PlausibilityConfig:
    """Limits and tolerances of the checks (see the module docstring).

    enabled: False accepts every decoded report (for comparisons: then only the
        tracker's gate stands between the air and the guidance).
    max_speed_mps: no aircraft in this airspace is faster (600 m/s: beyond any
        UAV and civil aircraft, far below a CPR zone error).
    max_climb_mps: 30,000 ft/min.
    speed_allowance_m, climb_allowance_m: added to the speed and climb limits
        for quantisation and noise of the two fixes.
    max_accel_mps2: along-track speed change, 2.5 g.
    max_lateral_accel_mps2: turn (centripetal) acceleration, 3 g: 34 deg/s at
        50 m/s, 8.9 deg/s at 194 m/s.
    manoeuvre_accel_mps2: what a real aircraft sustains for seconds, 1.5 g (a
        3 deg/s turn is 3.1 m/s^2 at 60 m/s and 10.2 at 194 m/s; a 3 deg/s
        turn plus 2 m/s^2 at 290 m/s): the allowance of the velocity check,
        and the only acceleration a suspect address is granted.
    velocity_tolerance_mps: quantisation of two velocity reports (1 kt per
        axis; 4 kt supersonic) and timing.
    position_tolerance_m: dead-reckoning tolerance before the aircraft has a
        position history: two fixes with 30 m of noise per axis each are more
        than 200 m apart once in ~10^5.
    position_floor_m, position_sigmas: with a history, the tolerance is
        position_sigmas * sqrt(2) times the scatter of its recent fixes about
        a straight line, at least position_floor_m (50 m: CPR steps and
        timing; 8 sigmas: a false alarm less than once in 10^6 even when the
        scatter is underestimated by 30 %).
    noise_lag_s: the scatter is measured on fixes at least this old.
    dead_reckoning_window_s: the long dead-reckoning baseline.
    velocity_memory_s: an older velocity report is not compared with a new one.
    anchor_window_s, anchor_min_fixes, anchor_min_span_s, anchor_max_age_s:
        the position history a velocity report is compared with.
    anchor_sigmas: the fit's standard errors allowed on top.
    history_s: how long fixes are kept for the replay test.
    replay_min_age_s, replay_tolerance_m: a replayed fix repeats one at least
        this old, to within this distance (a re-sent frame decodes to exactly
        the same position).
    stale_s: a primary stream silent this long no longer anchors a suspect address.
    hold_down_s: how long an address stays suspect after its last violation.
    confirm_fixes: consistent fixes needed to re-acquire a suspect address.
    warmup_s: the time, from the first own-ship position, during which every
        aircraft heard is simply "new" (the receiver has just switched on).
    hint_age_s: a velocity report this recent starts the track with the first
        fix (the tracker's velocity hint): the first fix checks it.
    time_resolution_s: how coarse the reports' times are (a recording stamped
        in whole seconds: 1.0). Where a check divides by or compares a time
        difference, that difference may be off by this much: the speed, climb
        and acceleration limits and the velocity agreement allow it, and the
        dead-reckoning tolerance grows by the speed times it. 0 (the
        simulator's exact times) is the checks as they were.
    """

    enabled: bool = True
    max_speed_mps: float = 600.0
    max_climb_mps: float = 152.4
    speed_allowance_m: float = 50.0
    climb_allowance_m: float = 30.0
    max_accel_mps2: float = 25.0
    max_lateral_accel_mps2: float = 30.0
    manoeuvre_accel_mps2: float = 15.0
    velocity_tolerance_mps: float = 3.0
    position_tolerance_m: float = 200.0
    position_floor_m: float = 50.0
    position_sigmas: float = 8.0
    noise_lag_s: float = 2.0
    dead_reckoning_window_s: float = 8.0
    velocity_memory_s: float = 5.0
    anchor_window_s: float = 6.0
    anchor_min_fixes: int = 4
    anchor_min_span_s: float = 1.5
    anchor_max_age_s: float = 3.0
    anchor_sigmas: float = 4.0
    history_s: float = 300.0
    replay_min_age_s: float = 3.0
    replay_tolerance_m: float = 15.0
    stale_s: float = 5.0
    hold_down_s: float = 60.0
    confirm_fixes: int = 3
    warmup_s: float = 10.0
    hint_age_s: float = 10.0
    time_resolution_s: float = 0.0

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            if name == "enabled":
                continue
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name}: {value!r} must be a finite number >= 0")
        for name in ("anchor_min_fixes", "confirm_fixes"):
            if getattr(self, name) < 1 or int(getattr(self, name)) != getattr(self, name):
                raise ValueError(f"{name}: {getattr(self, name)!r} must be an integer >= 1")
        if self.anchor_min_fixes < 3:
            raise ValueError(f"anchor_min_fixes: {self.anchor_min_fixes!r} must be >= 3")

    @property
    def max_total_accel_mps2(self) -> float:
        return math.hypot(self.max_accel_mps2, self.max_lateral_accel_mps2)


# ----------------------------------------------------------------------------- pure checks


def fix_step_violation(prev: Fix, new: Fix, config: PlausibilityConfig) -> RejectReason | None:
    """The reason why `new` cannot follow `prev` (speed, then climb), or None."""
    # one frame period: allow quantisation jitter; coarse times may hide up to a resolution
    dt_s = max(new.t_s - prev.t_s + config.time_resolution_s, 0.1)
    if math.hypot(new.x_m - prev.x_m, new.y_m - prev.y_m) > (
        config.max_speed_mps * dt_s + config.speed_allowance_m
    ):
        return RejectReason.IMPLAUSIBLE_SPEED
    if abs(new.alt_m - prev.alt_m) > config.max_climb_mps * dt_s + config.climb_allowance_m:
        return RejectReason.IMPLAUSIBLE_CLIMB
    return None


def velocity_limit_violation(v: Velocity, config: PlausibilityConfig) -> RejectReason | None:
    """The reason why no aircraft here flies at `v`, or None."""
    if math.hypot(v.vx_mps, v.vy_mps) > config.max_speed_mps:
        return RejectReason.IMPLAUSIBLE_SPEED
    if abs(v.vz_mps) > config.max_climb_mps:
        return RejectReason.IMPLAUSIBLE_CLIMB
    return None


def velocity_change_violation(
    prev: Velocity, new: Velocity, config: PlausibilityConfig, *, sustained: bool = False
) -> RejectReason | None:
    """The reason why `new` cannot follow `prev`, or None: its speed changed faster
    than max_accel_mps2 (IMPLAUSIBLE_ACCEL) or its direction with a lateral
    acceleration above max_lateral_accel_mps2 (IMPLAUSIBLE_TURN).

    sustained: hold the change to manoeuvre_accel_mps2 instead (what a normal
    aircraft does; used for a suspect address).
    """
    dt_s = max(new.t_s - prev.t_s, 0.0) + config.time_resolution_s
    tol = config.velocity_tolerance_mps
    along_max = config.manoeuvre_accel_mps2 if sustained else config.max_accel_mps2
    across_max = config.manoeuvre_accel_mps2 if sustained else config.max_lateral_accel_mps2
    dvx, dvy = new.vx_mps - prev.vx_mps, new.vy_mps - prev.vy_mps
    speed = math.hypot(prev.vx_mps, prev.vy_mps)
    if speed < 5.0:  # no direction to turn from: any change is an acceleration
        if math.hypot(dvx, dvy) > math.hypot(along_max, across_max) * dt_s + tol:
            return RejectReason.IMPLAUSIBLE_ACCEL
        return None
    ux, uy = prev.vx_mps / speed, prev.vy_mps / speed
    along = dvx * ux + dvy * uy
    across = abs(dvx * uy - dvy * ux)
    if across > across_max * dt_s + tol:
        return RejectReason.IMPLAUSIBLE_TURN
    if abs(along) > along_max * dt_s + tol:
        return RejectReason.IMPLAUSIBLE_ACCEL
    return None


def fit_velocity(fixes: Iterable[Fix]) -> FittedVelocity | None:
    """Least-squares velocity of the fixes (at least 3, at distinct times); None if degenerate."""
    pts = fixes if isinstance(fixes, list) else list(fixes)
    n = len(pts)
    if n < 3:
        return None
    # One pass of sums, relative to the first fix (small numbers, no cancellation).
    t0, x0, y0 = pts[0].t_s, pts[0].x_m, pts[0].y_m
    st = sx = sy = stt = stx = sty = sxx = syy = 0.0
    for f in pts:
        t, x, y = f.t_s - t0, f.x_m - x0, f.y_m - y0
        st += t
        sx += x
        sy += y
        stt += t * t
        stx += t * x
        sty += t * y
        sxx += x * x
        syy += y * y
    ctt = stt - st * st / n
    if ctt <= 1e-9:
        return None
    ctx, cty = stx - st * sx / n, sty - st * sy / n
    vx, vy = ctx / ctt, cty / ctt
    ss = (sxx - sx * sx / n - vx * ctx) + (syy - sy * sy / n - vy * cty)
    scatter = math.sqrt(max(ss, 0.0) / (2 * (n - 2)))
    return FittedVelocity(vx, vy, t0 + st / n, scatter / math.sqrt(ctt), scatter)


def velocity_mismatch(
    fit: FittedVelocity,
    v: Velocity,
    config: PlausibilityConfig,
    *,
    offset_mps: tuple[float, float] = (0.0, 0.0),
    since_s: float | None = None,
    with_fit_error: bool = True,
) -> bool:
    """True if the reported velocity `v` disagrees with the velocity fitted to the
    positions.

    The fit is the mean velocity of its window; `offset_mps` is how much the
    aircraft's velocity has changed since then, as far as is known (the newest
    accepted report minus the mean of the accepted reports over the window),
    and `since_s` the time over which it may have changed unknown
    (default: from the fit's mean time to `v`). Allowed: quantisation,
    manoeuvre_accel_mps2 over `since_s`, and (with_fit_error) the fit's own
    standard error times anchor_sigmas.
    """
    dt_s = (abs(v.t_s - fit.t_mean_s) if since_s is None else since_s) + config.time_resolution_s
    tol = config.velocity_tolerance_mps + config.manoeuvre_accel_mps2 * dt_s
    if with_fit_error:
        tol += config.anchor_sigmas * fit.sigma_mps
    return (
        math.hypot(v.vx_mps - fit.vx_mps - offset_mps[0], v.vy_mps - fit.vy_mps - offset_mps[1])
        > tol
    )


def dead_reckoned(
    start: Fix, velocities: Sequence[Velocity], t_s: float
) -> tuple[float, float, float] | None:
    """(x_m, y_m, stray_s2): `start` moved to t_s along the velocity reports.

    `velocities` in time order. Each report holds until the next one; the one
    in force at start.t_s (or the oldest one, if all are newer) holds from the
    start. An aircraft whose acceleration stays below a strays at most
    a * stray_s2 metres from that path. None without any report.
    """
    if not velocities:
        return None
    t0_s = start.t_s
    if t_s <= t0_s:
        return start.x_m, start.y_m, 0.0
    chain: list[Velocity] = []  # newest first
    for u in reversed(velocities):
        if u.t_s >= t_s:
            continue
        chain.append(u)
        if u.t_s <= t0_s:
            break
    if not chain:
        chain.append(velocities[0])
    # Oldest first. Each report r holds over [t, end_s]; stray_s2 adds the integral of
    # |tau - r| over it: how far, per m/s^2, a path strays from one held report.
    x, y, t = start.x_m, start.y_m, t0_s
    stray_s2 = 0.0
    current = chain[-1]
    for i in range(len(chain) - 2, -2, -1):
        end_s = chain[i].t_s if i >= 0 else t_s
        x += current.vx_mps * (end_s - t)
        y += current.vy_mps * (end_s - t)
        r = current.t_s
        if r <= t:
            stray_s2 += ((end_s - r) ** 2 - (t - r) ** 2) / 2.0
        elif r >= end_s:
            stray_s2 += ((r - t) ** 2 - (r - end_s) ** 2) / 2.0
        else:
            stray_s2 += ((r - t) ** 2 + (end_s - r) ** 2) / 2.0
        if i >= 0:
            t, current = end_s, chain[i]
    return x, y, stray_s2


def is_replay(history: Iterable[Fix], fix: Fix, config: PlausibilityConfig) -> bool:
    """True if `fix` repeats a fix of `history` at least replay_min_age_s old."""
    tol = config.replay_tolerance_m
    latest = fix.t_s - config.replay_min_age_s
    earliest = fix.t_s - config.history_s
    for old in history:
        if (
            earliest <= old.t_s <= latest
            and abs(old.x_m - fix.x_m) <= tol
            and abs(old.y_m - fix.y_m) <= tol
            and abs(old.alt_m - fix.alt_m) <= 2.0 * tol
        ):
            return True
    return False


def inside_zone(own: OwnShip, fix: Fix) -> bool:
    """True if `fix` lies inside the own ship's protected zone (cylinder)."""
    return (
        math.hypot(fix.x_m - own.x_m, fix.y_m - own.y_m) < own.zone_radius_m
        and abs(fix.alt_m - own.alt_m) < own.zone_vertical_m
    )


# ----------------------------------------------------------------------------- the policy


@dataclass
class _Stream:
    """Fixes believed to come from one transmitter, oldest first.

    The fixes are also filed in a grid of CELL_M squares, so that the replay
    test looks at the few fixes near a position, not at the whole history.
    """

    CELL_M = 50.0

    fixes: deque[Fix]
    start_t_s: float
    count: int = 1
    fit: tuple[int, FittedVelocity | None] = (0, None)  # (count when fitted, fit)
    noise: tuple[int, float | None] = (0, None)  # (count when estimated, scatter_m)
    cells: dict[tuple[int, int], list[Fix]] = field(default_factory=dict)

    @classmethod
    def start(cls, fix: Fix, maxlen: int) -> _Stream:
        stream = cls(deque([fix], maxlen=maxlen), fix.t_s)
        stream._file(fix)
        return stream

    @property
    def last(self) -> Fix:
        return self.fixes[-1]

    def _cell(self, x_m: float, y_m: float) -> tuple[int, int]:
        return math.floor(x_m / self.CELL_M), math.floor(y_m / self.CELL_M)

    def _file(self, fix: Fix) -> None:
        self.cells.setdefault(self._cell(fix.x_m, fix.y_m), []).append(fix)

    def add(self, fix: Fix) -> None:
        if len(self.fixes) == self.fixes.maxlen:
            oldest = self.fixes[0]
            key = self._cell(oldest.x_m, oldest.y_m)
            filed = self.cells[key]
            filed.remove(oldest)
            if not filed:
                del self.cells[key]
        self.fixes.append(fix)
        self._file(fix)
        self.count += 1

    def near(self, fix: Fix, radius_m: float) -> Iterator[Fix]:
        """The fixes filed in the cells within radius_m of `fix` (a superset)."""
        x0, y0 = self._cell(fix.x_m - radius_m, fix.y_m - radius_m)
        x1, y1 = self._cell(fix.x_m + radius_m, fix.y_m + radius_m)
        for ix in range(x0, x1 + 1):
            for iy in range(y0, y1 + 1):
                yield from self.cells.get((ix, iy), ())

    def oldest_since(self, since_s: float) -> Fix:
        """The oldest fix at or after since_s (the newest fix if none is)."""
        oldest = self.fixes[-1]
        for f in reversed(self.fixes):
            if f.t_s < since_s:
                break
            oldest = f
        return oldest

    def recent(self, since_s: float) -> list[Fix]:
        out: list[Fix] = []
        for f in reversed(self.fixes):
            if f.t_s < since_s:
                break
            out.append(f)
        out.reverse()
        return out


@dataclass
class _State:
    first_heard_s: float
    primary: _Stream | None = None
    candidate: _Stream | None = None
    velocities: deque[Velocity] = field(default_factory=lambda: deque(maxlen=48))


@dataclass
class _Suspicion:
    until_s: float
    ghost: bool = False


class TrafficPlausibility:
    """Per-address plausibility state; `position` and `velocity` return None or a reason.

    A rejected report changes no accepted state (it may start or extend a
    candidate stream and the suspicion of its address). Suspicion survives
    `forget`, so that a track dropped for being impossible is not re-created
    from the same impossible stream a moment later.
    """

    def __init__(self, config: PlausibilityConfig | None = None) -> None:
        self.config = config if config is not None else PlausibilityConfig()
        self._states: dict[int, _State] = {}
        # Addresses whose source declared a coarser time resolution than the global
        # config's: their own config (one object per resolution, shared).
        self._configs: dict[int, PlausibilityConfig] = {}
        self._by_resolution: dict[float, PlausibilityConfig] = {}
        self._suspicions: dict[int, _Suspicion] = {}
        self._own: OwnShip | None = None
        self._warmup_end_s = math.inf
        c = self.config
        self._history_len = max(16, math.ceil(c.history_s * 2.5))  # 2 Hz and margin

    # ------------------------------------------------------------------ inputs
    def set_own_ship(self, own: OwnShip) -> None:
        if self._own is None:
            self._warmup_end_s = own.t_s + self.config.warmup_s
        self._own = own

    def heard(self, icao: int, t_s: float) -> None:
        """Any valid frame of this address was heard (starts its 'first heard' clock)."""
        if icao not in self._states:
            self._states[icao] = _State(first_heard_s=t_s)

    def declare_time_resolution(self, icao: int, time_resolution_s: float) -> None:
        """The source of this address stamps its times to `time_resolution_s`:
        every check of the address uses the global config with time_resolution_s
        max(global, declared). Declared with each frame (it lasts until `forget`);
        a declaration at or below the global resolution changes nothing."""
        if time_resolution_s <= self.config.time_resolution_s:
            return
        config = self._by_resolution.get(time_resolution_s)
        if config is None:
            if len(self._by_resolution) >= 64:  # a source cannot grow it frame by frame
                self._by_resolution.clear()
            config = replace(self.config, time_resolution_s=time_resolution_s)
            self._by_resolution[time_resolution_s] = config
        self._configs[icao] = config

    def config_of(self, icao: int) -> PlausibilityConfig:
        """The config the checks of this address use (see `declare_time_resolution`)."""
        return self._configs.get(icao, self.config)

    def forget(self, icao: int) -> None:
        """Drop the address's streams (its track is gone) and its declared resolution;
        its suspicion stays."""
        self._states.pop(icao, None)
        self._configs.pop(icao, None)

    def prune(self, before_s: float, max_suspicions: int) -> None:
        """Drop suspicions that ended before `before_s`, then the soonest-ending
        ones beyond `max_suspicions` (a flood of addresses must not grow memory)."""
        for icao in [i for i, s in self._suspicions.items() if s.until_s < before_s]:
            del self._suspicions[icao]
        excess = len(self._suspicions) - max_suspicions
        if excess > 0:
            ending = sorted(self._suspicions.items(), key=lambda item: item[1].until_s)
            for icao, _ in ending[:excess]:
                del self._suspicions[icao]

    def suspect(self, icao: int, t_s: float) -> bool:
        s = self._suspicions.get(icao)
        return s is not None and t_s < s.until_s

    def reference(self, icao: int, t_s: float, max_age_s: float) -> Fix | None:
        """The newest fix to decode this address's CPR against locally (primary first)."""
        st = self._states.get(icao)
        if st is None:
            return None
        for stream in (st.primary, st.candidate):
            if stream is not None and 0.0 <= t_s - stream.last.t_s <= max_age_s:
                return stream.last
        return None

    # ------------------------------------------------------------------ positions
    def position(self, icao: int, fix: Fix) -> RejectReason | None:
        st = self._states.get(icao)
        if st is None:
            st = self._states[icao] = _State(first_heard_s=fix.t_s)
        c = self._configs.get(icao, self.config)
        if not c.enabled:
            if st.primary is None:
                st.primary = _Stream.start(fix, self._history_len)
            else:
                st.primary.add(fix)
            return None
        suspicion = self._suspicions.get(icao)
        active = suspicion is not None and fix.t_s < suspicion.until_s
        primary = st.primary
        if primary is None:
            return self._acquire(icao, st, fix, suspicion, active, c)

        last = primary.last
        violation = fix_step_violation(last, fix, c) or self._dead_reckoning(
            st, primary, fix, c, sustained=active
        )
        stale = fix.t_s - last.t_s > c.stale_s
        if not violation and not (stale and active):
            primary.add(fix)
            return None

        if is_replay(primary.near(fix, c.replay_tolerance_m), fix, c):
            self._mark(icao, fix.t_s)
            return RejectReason.REPLAYED
        joined, candidate_violation = self._feed_candidate(st, fix, c)
        candidate = st.candidate
        assert candidate is not None
        if primary.count == 1 and candidate.count >= 2 and last.t_s < candidate.start_t_s:
            # The single fix was the fluke (a bad global decode), not the stream.
            st.primary, st.candidate = candidate, None
            return None
        interleaved = last.t_s > candidate.start_t_s
        reason = (
            RejectReason.DUPLICATE_ADDRESS
            if joined and interleaved
            else violation or RejectReason.SUSPECT
        )
        if reason is not RejectReason.SUSPECT and (primary.count >= 2 or candidate_violation):
            self._mark(icao, fix.t_s)
            active = True
        if stale and not active and candidate.count >= c.confirm_fixes:
            return self._promote(icao, st, fix)
        return reason

    def _acquire(
        self,
        icao: int,
        st: _State,
        fix: Fix,
        suspicion: _Suspicion | None,
        active: bool,
        c: PlausibilityConfig,
    ) -> RejectReason | None:
        """A fix of an address without a primary stream (`c`: the address's config)."""
        own = self._own
        if (
            own is not None
            and fix.t_s >= self._warmup_end_s
            and (st.first_heard_s >= self._warmup_end_s or suspicion is not None)
            and inside_zone(own, fix)
        ):
            self._feed_candidate(st, fix, c)
            self._mark(icao, fix.t_s, ghost=True)
            return RejectReason.GHOST
        if suspicion is None:
            hint = st.velocities[-1] if st.velocities else None
            if hint is not None and fix.t_s - hint.t_s <= c.hint_age_s:
                limit = velocity_limit_violation(hint, c)
                if limit:  # the track would start at an impossible velocity
                    self._feed_candidate(st, fix, c)
                    self._mark(icao, fix.t_s)
                    return limit
            st.primary = _Stream.start(fix, self._history_len)
            return None
        _, violation = self._feed_candidate(st, fix, c)
        if violation:
            self._mark(icao, fix.t_s)
            active = True
        if active:
            return RejectReason.GHOST if suspicion.ghost else (violation or RejectReason.SUSPECT)
        candidate = st.candidate
        if candidate is not None and candidate.count >= c.confirm_fixes:
            return self._promote(icao, st, fix)
        return RejectReason.SUSPECT

    def _promote(self, icao: int, st: _State, fix: Fix) -> RejectReason | None:
        """The candidate becomes the primary (re-acquisition after the hold-down)."""
        own = self._own
        if own is not None and fix.t_s >= self._warmup_end_s and inside_zone(own, fix):
            self._mark(icao, fix.t_s, ghost=True)
            return RejectReason.GHOST
        st.primary, st.candidate = st.candidate, None
        st.velocities.clear()
        self._suspicions.pop(icao, None)
        return None

    def _feed_candidate(
        self, st: _State, fix: Fix, c: PlausibilityConfig
    ) -> tuple[bool, RejectReason | None]:
        """Add `fix` to the candidate stream if it fits, else restart the candidate.

        Returns (joined, violation): whether it extended the candidate, and the
        reason it contradicts a recent candidate (None if it does not; the
        address then has no consistent stream at all).
        """
        cand = st.candidate
        if cand is not None and fix.t_s - cand.last.t_s <= c.stale_s:
            violation = fix_step_violation(cand.last, fix, c)
            if not violation:
                cand.add(fix)
                return True, None
            st.candidate = _Stream.start(fix, self._history_len)
            return False, violation
        st.candidate = _Stream.start(fix, self._history_len)
        return False, None

    def _dead_reckoning(
        self, st: _State, primary: _Stream, fix: Fix, c: PlausibilityConfig, *, sustained: bool
    ) -> RejectReason | None:
        """POSITION_JUMP if `fix` is off the path of its own velocity reports, else None.

        The path may bend with max_total_accel_mps2 (manoeuvre_accel_mps2 for a
        suspect address: it is granted what a normal aircraft does, no more).
        """
        if not st.velocities:
            return None
        scatter_m = self._scatter(primary, c)
        if scatter_m is None:
            tol_m = c.position_tolerance_m
        else:
            tol_m = max(c.position_floor_m, c.position_sigmas * math.sqrt(2.0) * scatter_m)
        if c.time_resolution_s:  # the fix's time, hence where it should be, is that coarse
            v = st.velocities[-1]
            tol_m += c.time_resolution_s * math.hypot(v.vx_mps, v.vy_mps)
        accel = c.manoeuvre_accel_mps2 if sustained else c.max_total_accel_mps2
        starts = [primary.last]
        oldest = primary.oldest_since(fix.t_s - c.dead_reckoning_window_s)
        if oldest is not primary.last:
            starts.append(oldest)
        for start in starts:
            moved = dead_reckoned(start, st.velocities, fix.t_s)
            if moved is None:
                return None
            x, y, stray_s2 = moved
            tol = tol_m + c.velocity_tolerance_mps * (fix.t_s - start.t_s) + accel * stray_s2
            if math.hypot(fix.x_m - x, fix.y_m - y) > tol:
                return RejectReason.POSITION_JUMP
        return None

    def _scatter(self, primary: _Stream, c: PlausibilityConfig) -> float | None:
        """The position scatter of the primary's fixes, from a window that ends
        noise_lag_s before its newest fix (cached per fix): a drift that slipped
        through the tolerance must not widen the tolerance it is judged by."""
        count, scatter = primary.noise
        if count == primary.count or (scatter is not None and primary.count - count < 4):
            return scatter  # a slow estimate: refreshed every fourth fix
        end_s = primary.last.t_s - c.noise_lag_s
        window = [f for f in primary.recent(end_s - c.anchor_window_s) if f.t_s <= end_s]
        scatter = None
        if len(window) >= c.anchor_min_fixes and (
            window[-1].t_s - window[0].t_s >= c.anchor_min_span_s
        ):
            fit = fit_velocity(window)
            scatter = None if fit is None else fit.scatter_m
        primary.noise = (primary.count, scatter)
        return scatter

    def _fit(self, primary: _Stream, c: PlausibilityConfig) -> FittedVelocity | None:
        """The straight-line fit to the primary's last anchor_window_s (cached per fix)."""
        count, fit = primary.fit
        if count == primary.count:
            return fit
        window = primary.recent(primary.last.t_s - c.anchor_window_s)
        fit = None
        if len(window) >= c.anchor_min_fixes and (
            window[-1].t_s - window[0].t_s >= c.anchor_min_span_s
        ):
            fit = fit_velocity(window)
        primary.fit = (primary.count, fit)
        return fit

    def _mark(self, icao: int, t_s: float, *, ghost: bool = False) -> None:
        until = t_s + self._configs.get(icao, self.config).hold_down_s
        s = self._suspicions.get(icao)
        if s is None:
            self._suspicions[icao] = _Suspicion(until, ghost)
        else:
            s.until_s = max(s.until_s, until)
            s.ghost = s.ghost or ghost

    # ------------------------------------------------------------------ velocities
    def velocity(self, icao: int, v: Velocity) -> RejectReason | None:
        st = self._states.get(icao)
        if st is None:
            st = self._states[icao] = _State(first_heard_s=v.t_s)
        c = self._configs.get(icao, self.config)
        if not c.enabled:
            st.velocities.append(v)
            return None
        suspicion = self._suspicions.get(icao)
        active = suspicion is not None and v.t_s < suspicion.until_s
        primary = st.primary
        if active and (primary is None or v.t_s - primary.last.t_s > c.stale_s):
            assert suspicion is not None
            return (
                RejectReason.GHOST if suspicion.ghost else RejectReason.SUSPECT
            )  # nothing left to anchor it
        if primary is None:
            # Only a hint for the track's start; the first fix checks the newest one.
            st.velocities.append(v)
            return None
        limit = velocity_limit_violation(v, c)
        if limit:
            self._mark(icao, v.t_s)
            return limit
        prev = st.velocities[-1] if st.velocities else None
        change: RejectReason | None = None
        if prev is not None and (active or v.t_s - prev.t_s <= c.velocity_memory_s):
            change = velocity_change_violation(prev, v, c, sustained=active)
        fit = self._fit(primary, c) if v.t_s - primary.last.t_s <= c.anchor_max_age_s else None
        offset_mps: tuple[float, float] = (0.0, 0.0)
        since_s: float | None = None
        if fit is not None:
            known = self._known_change(st, primary, fit, v.t_s, c)
            if known is not None:
                offset_mps, since_s = known
        if fit is not None and velocity_mismatch(fit, v, c, offset_mps=offset_mps, since_s=since_s):
            self._mark(icao, v.t_s)
            return change or RejectReason.VELOCITY_MISMATCH
        if change and (
            fit is None
            or (
                active
                and velocity_mismatch(
                    fit, v, c, offset_mps=offset_mps, since_s=since_s, with_fit_error=False
                )
            )
        ):
            # Unless the positions vouch for it (then the velocity it jumped from
            # was the wrong one; a suspect address needs a tight fit), a jump is refused.
            self._mark(icao, v.t_s)
            return change
        st.velocities.append(v)
        return None

    def _known_change(
        self, st: _State, primary: _Stream, fit: FittedVelocity, t_s: float, c: PlausibilityConfig
    ) -> tuple[tuple[float, float], float] | None:
        """How the accepted velocity reports say the velocity changed since the
        fit's window (see `velocity_mismatch`), and the time left unaccounted."""
        start_s, end_s = primary.last.t_s - c.anchor_window_s, primary.last.t_s
        n = 0
        sx = sy = st_s = 0.0
        for u in reversed(st.velocities):
            if u.t_s < start_s:
                break
            if u.t_s <= end_s:
                n += 1
                sx += u.vx_mps
                sy += u.vy_mps
                st_s += u.t_s
        if n < c.anchor_min_fixes:
            return None
        prev = st.velocities[-1]
        offset = (prev.vx_mps - sx / n, prev.vy_mps - sy / n)
        return offset, abs(t_s - prev.t_s) + abs(st_s / n - fit.t_mean_s)

    def __len__(self) -> int:
        return len(self._states)
