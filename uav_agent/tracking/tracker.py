"""The Tracker: the tracks of all aircraft heard over ADS-B, over one filter bank.

Pure core: no Zenoh, no clock, no I/O; every call takes the simulated time ``t_s``.

:class:`Tracker` owns what does not depend on the filter: ICAO addresses, the velocity
hints of aircraft without a track yet, the counters, the timeout and drop rule, the
log messages, and the buffering of a tick's updates. The filters are a
:class:`~uav_agent.tracking.bank.FilterBank`; :func:`make_tracker` builds the tracker
for a filter name.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterator, Mapping
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uav_agent.tracking.bank import FilterBank
from uav_agent.tracking.batched import BatchedUkf
from uav_agent.tracking.per_track import TrackBank
from uav_agent.tracking.types import (
    COUNTER_KEYS,
    TRACKER_FILTER_NAMES,
    FilterName,
    Kind,
    Outcome,
    StraightState,
    TrackEstimate,
    TrackingConfig,
    VelocityFix,
    check_icao,
    check_positive,
    covariance3,
    initial_velocity,
    is_finite,
    log_outcome,
    parse_filter_name,
    vector3,
)

__all__ = ["TrackView", "Tracker", "TrackerPool", "make_tracker"]

logger = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]


def make_tracker(
    filter_name: FilterName | str = FilterName.UKF,
    track_timeout_s: float = 10.0,
    *,
    config: TrackingConfig | None = None,
    owner: str = "",
    buffered: bool | None = None,
) -> Tracker:
    """Build the :class:`Tracker` for a filter name.

    Args:
        filter_name: "ukf" | "ekf" | "kf" (one filterpy filter per track,
            :class:`~uav_agent.tracking.per_track.TrackBank`) or "ukf-batched" (the
            "ukf" maths for all tracks at once, :class:`~uav_agent.tracking.batched.BatchedUkf`).
        track_timeout_s: a track is dropped by :meth:`Tracker.drop_stale` after more than
            this many seconds without an accepted update, s (> 0).
        config: noise and gating parameters of every track; ``TrackingConfig()``.
        owner: who owns this tracker (e.g. the UAV id), shown in log messages.
        buffered: queue the updates of a tick until the next read (see :class:`Tracker`);
            by default only for "ukf-batched", whose cost is per batch.

    Raises:
        ValueError: unknown ``filter_name`` (naming the allowed names) or a
            non-positive ``track_timeout_s``.
    """
    name = parse_filter_name(filter_name, TRACKER_FILTER_NAMES)
    check_positive("track_timeout_s", track_timeout_s)
    cfg = config if config is not None else TrackingConfig()
    bank: FilterBank = BatchedUkf(cfg) if name is FilterName.UKF_BATCHED else TrackBank(name, cfg)
    if buffered is None:
        buffered = name is FilterName.UKF_BATCHED
    return Tracker(bank, track_timeout_s, owner=owner, buffered=buffered)


class TrackerPool:
    """The trackers of many agents stepped in one process, their updates applied together.

    A driver that steps many agent cores in one process (:mod:`scenarios.inprocess`, what
    campaigns and benchmarks run) builds each core's tracker from one pool. The
    "ukf-batched" trackers with the same :class:`TrackingConfig` then share one
    :class:`~uav_agent.tracking.batched.BatchedUkf` and one queue: a read of any of them
    applies the queued measurements of all of them, so a process with twenty agents
    makes one bank step per round of measurements instead of twenty. A batched step
    acts on each track's own rows only, so every tracker's results are the ones it
    gives alone (tests check the in-process run against the distributed one, where
    each agent has its own bank); only the cost changes. Trackers of the other filters
    ("ukf", "ekf", "kf": one filterpy filter per track) are built as by
    :func:`make_tracker`: they have no per-batch cost to share.
    """

    def __init__(self) -> None:
        self._shared: dict[TrackingConfig, tuple[BatchedUkf, list[_Queued]]] = {}

    def make_tracker(
        self,
        filter_name: FilterName | str = FilterName.UKF,
        track_timeout_s: float = 10.0,
        *,
        config: TrackingConfig | None = None,
        owner: str = "",
    ) -> Tracker:
        """:func:`make_tracker`'s tracker, over the pool's shared bank where there is one."""
        name = parse_filter_name(filter_name, TRACKER_FILTER_NAMES)
        if name is not FilterName.UKF_BATCHED:
            return make_tracker(name, track_timeout_s, config=config, owner=owner)
        cfg = config if config is not None else TrackingConfig()
        if cfg not in self._shared:
            self._shared[cfg] = (BatchedUkf(cfg), [])
        bank, queue = self._shared[cfg]
        tracker = Tracker(bank, track_timeout_s, owner=owner, buffered=True)
        tracker._queue = queue
        return tracker


class _Pending(NamedTuple):
    slot: int
    kind: Kind
    t_s: float
    z: FloatArray
    R: FloatArray
    icao: int
    seq: int  # submission number, to keep last_outcome the outcome of the newest


_Queued = tuple["Tracker", _Pending]  # a queued measurement and the tracker it is for


def _apply(bank: FilterBank, queued: list[_Queued]) -> list[Outcome]:
    """Apply queued measurements to ``bank``; their outcomes, in the order they came.

    Round k holds the k-th queued measurement of every track, positions and velocities
    together: one batched step per round (a track measured twice takes its
    measurements in two rounds, in the order they came). Each measurement's outcome
    goes into its own tracker's bookkeeping.
    """
    rounds: list[list[int]] = []
    seen: dict[int, int] = {}
    for i, (_, op) in enumerate(queued):
        k = seen.get(op.slot, 0)
        seen[op.slot] = k + 1
        if k == len(rounds):
            rounds.append([])
        rounds[k].append(i)
    outcomes: list[Outcome] = [Outcome.ACCEPTED] * len(queued)
    for members in rounds:
        ops = [queued[i][1] for i in members]
        step_outcomes = bank.step_tracks(
            np.array([op.slot for op in ops], dtype=np.intp),
            np.array([op.t_s for op in ops]),
            np.array([op.z for op in ops]),
            np.array([op.R for op in ops]),
            [op.kind for op in ops],
        )
        for i, outcome in zip(members, step_outcomes, strict=True):
            outcomes[i] = outcome
            tracker, op = queued[i]
            tracker._record(op, outcome)
    return outcomes


class Tracker:
    """Tracks of all aircraft heard over ADS-B, keyed by ICAO address (int), over a bank.

    Fully usable as constructed; :func:`make_tracker` picks the bank by filter name.
    :attr:`counters` has one entry per ``f"{kind}_{outcome}"`` (see
    :class:`~uav_agent.tracking.types.Outcome`) plus ``tracks_dropped``.

    Buffering (``buffered=True``): :meth:`update_position` and :meth:`update_velocity`
    of an existing track only check and queue the measurement; the queue is applied at
    :meth:`flush` or at any read (:meth:`drop_stale`, :meth:`straight_states`,
    :meth:`estimates`, :attr:`counters`, :attr:`tracks`), in rounds: the k-th queued
    measurement of every track in round k, one bank step per round. What does not depend
    on a filter is done at once: shape errors raise, non-finite values are counted as
    ``rejected_invalid``, a fix of an unknown aircraft starts its track (so
    ``icao in tracker`` and ``len`` are current), a velocity without a track is kept as
    a hint. So the update methods return False for a measurement refused at once and
    True otherwise ("queued or used"); the real outcome of each queued measurement is in
    the list :meth:`flush` returns. With ``buffered=False`` every update is applied at
    once and returns whether it was used (accepted or re-initialising).

    Args:
        bank: the filters of the tracks (empty; the tracker owns it from now on).
        track_timeout_s: drop a track after more than this many seconds without an
            accepted update, s (> 0).
        owner: who owns this tracker (e.g. the UAV id), shown in log messages.
        buffered: queue updates until the next read (see above).

    Raises:
        ValueError: a non-positive ``track_timeout_s``.
    """

    def __init__(
        self,
        bank: FilterBank,
        track_timeout_s: float = 10.0,
        *,
        owner: str = "",
        buffered: bool = False,
    ) -> None:
        check_positive("track_timeout_s", track_timeout_s)
        self._bank = bank
        self._track_timeout_s = float(track_timeout_s)
        self._config = bank.config
        self._owner = owner
        self._buffered = bool(buffered)
        self._slots: dict[int, int] = {}  # icao -> slot, in the order the tracks started
        self._last_outcome: dict[int, Outcome] = {}
        self._last_seq: dict[int, int] = {}  # icao -> seq of the outcome in _last_outcome
        self._seq = 0
        # The queue of updates not yet applied; a TrackerPool's trackers share one.
        self._queue: list[_Queued] = []
        self._velocity_hints: dict[int, VelocityFix] = {}
        self._counters: dict[str, int] = dict.fromkeys(COUNTER_KEYS, 0)
        self._position_R = self._config.position_R
        self._velocity_R = self._config.velocity_R

    def __repr__(self) -> str:
        return (
            f"Tracker(filter_name={str(self.filter_name)!r}, "
            f"track_timeout_s={self._track_timeout_s!r}, owner={self._owner!r}, "
            f"tracks={len(self._slots)}, pending={self.pending})"
        )

    # ------------------------------------------------------------------ inspection

    @property
    def filter_name(self) -> FilterName:
        return self._bank.filter_name

    @property
    def track_timeout_s(self) -> float:
        return self._track_timeout_s

    @property
    def config(self) -> TrackingConfig:
        return self._config

    @property
    def owner(self) -> str:
        return self._owner

    @property
    def buffered(self) -> bool:
        return self._buffered

    @property
    def bank(self) -> FilterBank:
        """The filters behind the tracks, for inspection only (do not change them)."""
        self.flush()
        return self._bank

    @property
    def tracks(self) -> Mapping[int, TrackView]:
        """Read-only views of the live tracks, in the order they started."""
        self.flush()
        return _TrackViews(self)

    @property
    def counters(self) -> dict[str, int]:
        """A copy of the update counters, summed over all tracks ever held."""
        self.flush()
        return dict(self._counters)

    @property
    def pending(self) -> int:
        """Number of this tracker's queued measurements."""
        return sum(1 for tracker, _ in self._queue if tracker is self)

    def __len__(self) -> int:
        return len(self._slots)

    def __contains__(self, icao: object) -> bool:
        return icao in self._slots

    def _count(self, kind: Kind, outcome: Outcome) -> None:
        self._counters[f"{kind}_{outcome}"] += 1

    def _label(self, icao: int) -> str:
        return f"{self._owner} {icao:06X}".strip()

    # --------------------------------------------------------------------- updates

    def update_position(
        self, icao: int, t_s: float, p_m: ArrayLike, R: ArrayLike | None = None
    ) -> bool:
        """Feed a decoded position fix (3,) ENU m at ``t_s``; a new ICAO starts a track.

        Returns whether the fix was used (a new track counts as used); when buffered,
        False when refused at once and True otherwise (see the class docstring).
        """
        icao = check_icao(icao)
        z = vector3("p_m", p_m)
        if icao in self._slots:
            return self._submit(icao, Kind.POSITION, t_s, z, R, self._position_R)
        if not is_finite(t_s, z) or (R is not None and not is_finite(R)):
            self._count(Kind.POSITION, Outcome.REJECTED_INVALID)
            return False
        R_z = covariance3("R", R, self._position_R)
        hint = self._velocity_hints.pop(icao, None)
        if hint is not None and abs(t_s - hint.t_s) > self._track_timeout_s:
            hint = None
        early_hint = hint if hint is not None and hint.t_s <= t_s else None
        v_mean, v_P = initial_velocity(self._config, t_s, early_hint)
        self._slots[icao] = self._bank.add_track(float(t_s), z, R_z, v_mean, v_P)
        self._last_outcome[icao] = Outcome.CREATED
        self._last_seq[icao] = self._seq
        self._count(Kind.POSITION, Outcome.CREATED)
        logger.debug("%s: new %s track %06X at t_s=%.3f", self._owner, self.filter_name, icao, t_s)
        if hint is not None and early_hint is None:
            self.update_velocity(icao, hint.t_s, hint.v_mps, hint.R)
        return True

    def update_velocity(
        self, icao: int, t_s: float, v_mps: ArrayLike, R: ArrayLike | None = None
    ) -> bool:
        """Feed a decoded velocity (3,) ENU m/s at ``t_s``.

        Without a track yet the newest velocity is kept to initialise the track at its
        first position fix, and False is returned (counted as ``velocity_no_track``).
        Otherwise as :meth:`update_position`.
        """
        icao = check_icao(icao)
        v = vector3("v_mps", v_mps)
        if icao in self._slots:
            return self._submit(icao, Kind.VELOCITY, t_s, v, R, self._velocity_R)
        R_v = None if R is None else covariance3("R", R, self._velocity_R)
        if not is_finite(t_s, v) or (R_v is not None and not is_finite(R_v)):
            self._count(Kind.VELOCITY, Outcome.REJECTED_INVALID)
            return False
        old = self._velocity_hints.get(icao)
        if old is None or t_s >= old.t_s:
            self._velocity_hints[icao] = VelocityFix(float(t_s), v, R_v)
        self._count(Kind.VELOCITY, Outcome.NO_TRACK)
        return False

    def _submit(
        self,
        icao: int,
        kind: Kind,
        t_s: float,
        z: FloatArray,
        R: ArrayLike | None,
        default_R: FloatArray,
    ) -> bool:
        R_z = covariance3("R", R, default_R)
        self._seq += 1
        # is_finite costs ~20 us; the default R is finite, three floats are cheap.
        if not (
            math.isfinite(t_s)
            and all(map(math.isfinite, z.tolist()))
            and (R is None or bool(np.isfinite(R_z).all()))
        ):
            self._last_outcome[icao] = Outcome.REJECTED_INVALID
            self._last_seq[icao] = self._seq
            self._count(kind, Outcome.REJECTED_INVALID)
            log_outcome(logger, self._label(icao), kind, Outcome.REJECTED_INVALID, t_s, z=z)
            return False
        op = _Pending(self._slots[icao], kind, float(t_s), z, R_z, icao, self._seq)
        self._queue.append((self, op))
        if self._buffered:
            return True
        return self.flush()[-1] in (Outcome.ACCEPTED, Outcome.REINITIALISED)

    def flush(self) -> list[Outcome]:
        """Apply the queued measurements; return this tracker's outcomes in the order they came.

        A tracker of a :class:`TrackerPool` applies those of the pool's other trackers too.
        """
        queue = self._queue
        if not queue:
            return []
        queued = queue[:]
        queue.clear()
        outcomes = _apply(self._bank, queued)
        return [o for (tracker, _), o in zip(queued, outcomes, strict=True) if tracker is self]

    def _record(self, op: _Pending, outcome: Outcome) -> None:
        if op.seq > self._last_seq[op.icao]:
            self._last_outcome[op.icao] = outcome
            self._last_seq[op.icao] = op.seq
        self._count(op.kind, outcome)
        if outcome is not Outcome.ACCEPTED:
            self._log_outcome(op, outcome)

    def _log_outcome(self, op: _Pending, outcome: Outcome) -> None:
        bank = self._bank
        log_outcome(
            logger,
            self._label(op.icao),
            op.kind,
            outcome,
            op.t_s,
            track_t_s=bank.time_of(op.slot),
            d2=bank.mahalanobis2_of(op.slot),
            gate_threshold=bank.gate_threshold,
            rejections=self._config.max_consecutive_rejections,
        )

    # ----------------------------------------------------------------------- reads

    def drop_stale(self, t_s: float) -> list[int]:
        """Drop tracks silent for more than ``track_timeout_s`` at ``t_s``; return their ICAOs.

        Velocity frames of aircraft without a track are forgotten after the same time.
        """
        self.flush()
        dropped: list[int] = []
        if self._slots:
            icaos = list(self._slots)
            stale = (t_s - self._bank.data_times(list(self._slots.values()))) > (
                self._track_timeout_s
            )
            if stale.any():
                dropped = [icao for icao, s in zip(icaos, stale.tolist(), strict=True) if s]
                self._bank.remove_tracks([self._slots.pop(icao) for icao in dropped])
                for icao in dropped:
                    del self._last_outcome[icao], self._last_seq[icao]
                    logger.info(
                        "%s: track %06X dropped at t_s=%.3f (timeout)", self._owner, icao, t_s
                    )
        self._counters["tracks_dropped"] += len(dropped)
        for icao in [
            i for i, h in self._velocity_hints.items() if t_s - h.t_s > self._track_timeout_s
        ]:
            del self._velocity_hints[icao]
        return dropped

    def straight_states(self, t_s: float) -> dict[int, StraightState]:
        """Every live track's (position, velocity) at ``t_s``, extrapolated in a straight line.

        What conflict detection uses: the velocity-obstacle test assumes straight flight
        anyway, and this does not shrink toward the unscented mean over a coast.
        """
        self.flush()
        icaos = list(self._slots)
        states = self._bank.straight_states(list(self._slots.values()), t_s)
        return dict(zip(icaos, states, strict=True))

    def estimates(self, t_s: float) -> dict[int, TrackEstimate]:
        """Every live track predicted to ``t_s`` (the filters are not changed)."""
        self.flush()
        icaos = list(self._slots)
        return dict(zip(icaos, self._bank.estimates(list(self._slots.values()), t_s), strict=True))

    # ------------------------------------------------------------ per-track reads

    def _slot_of(self, icao: int) -> int:
        self.flush()
        return self._slots[icao]

    def _last_outcome_of(self, icao: int) -> Outcome:
        self.flush()
        return self._last_outcome[icao]


class TrackView:
    """Read-only view of one live track of a :class:`Tracker`.

    Every read applies the tracker's pending updates first; after the track is dropped
    a read raises KeyError.
    """

    def __init__(self, tracker: Tracker, icao: int) -> None:
        self._tracker = tracker
        self.icao = icao

    def __repr__(self) -> str:
        return f"TrackView(icao={self.icao:06X})"

    def _slot(self) -> int:
        return self._tracker._slot_of(self.icao)

    @property
    def filter_name(self) -> FilterName:
        return self._tracker.filter_name

    @property
    def t_s(self) -> float:
        """Time of the filter state, s (the newest accepted measurement)."""
        return self._tracker.bank.time_of(self._slot())

    @property
    def last_data_t_s(self) -> float:
        """Time of the newest accepted (or re-initialising) measurement, s."""
        return float(self._tracker.bank.data_times([self._slot()])[0])

    @property
    def x(self) -> FloatArray:
        """A copy of the filter state at :attr:`t_s` (order: :mod:`uav_agent.motion`)."""
        return self._tracker.bank.state_of(self._slot())[0]

    @property
    def P(self) -> FloatArray:  # noqa: N802 (textbook letter)
        """A copy of the state covariance at :attr:`t_s`."""
        return self._tracker.bank.state_of(self._slot())[1]

    @property
    def last_outcome(self) -> Outcome:
        """What happened to the newest measurement of this track."""
        return self._tracker._last_outcome_of(self.icao)

    @property
    def last_mahalanobis2(self) -> float:
        """Squared Mahalanobis distance of the last gated measurement."""
        return self._tracker.bank.mahalanobis2_of(self._slot())

    def predict_at(self, t_s: float) -> TrackEstimate:
        """The estimate at ``t_s`` without changing the filter."""
        return self._tracker.bank.estimates([self._slot()], t_s)[0]

    def straight_at(self, t_s: float) -> StraightState:
        """Position and velocity at ``t_s``, extrapolated in a straight line."""
        return self._tracker.bank.straight_states([self._slot()], t_s)[0]


class _TrackViews(Mapping[int, TrackView]):
    def __init__(self, tracker: Tracker) -> None:
        self._tracker = tracker

    def __getitem__(self, icao: int) -> TrackView:
        if icao not in self._tracker:
            raise KeyError(icao)
        return TrackView(self._tracker, icao)

    def __iter__(self) -> Iterator[int]:
        return iter(list(self._tracker._slots))

    def __len__(self) -> int:
        return len(self._tracker._slots)
