"""Tracking of ADS-B targets: one filtered track per aircraft, keyed by ICAO address.

Pure core: no Zenoh, no clock, no I/O; every call takes the simulated time ``t_s``.

Filters (selected by name, :class:`FilterName`; :func:`make_tracker` builds the tracker):

* ``"ukf"`` -- filterpy ``UnscentedKalmanFilter`` with
  ``MerweScaledSigmaPoints(alpha=1e-3, beta=2, kappa=0)`` (the paper's choice) on the
  Cartesian coordinated-turn (CT) model of :mod:`uav_agent.motion`.
* ``"ekf"`` -- filterpy ``ExtendedKalmanFilter`` on the same CT model, propagated
  through the exact transition and linearised with its analytic Jacobian.
* ``"kf"`` -- filterpy linear ``KalmanFilter`` on the constant-velocity (CV) model.
* ``"ukf-batched"`` (tracker only, no single :class:`Track`) -- the ``"ukf"`` filter for
  all tracks at once in vectorised numpy (:mod:`uav_agent.tracking.batched`, no
  filterpy): the same results, a fraction of the cost per track. The default of agents
  and scenarios; filterpy (``"ukf"``) stays the reference. filterpy and scipy are
  imported only when a filterpy filter is built or ``TrackingConfig.gate_threshold`` is
  read, so this package itself is light.

Modules, each importing only those above it in this list:

* :mod:`~uav_agent.tracking.types` -- :class:`FilterName`, :class:`Kind`,
  :class:`Outcome`, :class:`TrackingConfig`, :class:`VelocityFix`,
  :class:`TrackEstimate`, :data:`COUNTER_KEYS` and the input checks.
* :mod:`~uav_agent.tracking.bank` -- the :class:`FilterBank` protocol: the filters of
  many tracks in slots (add from a fix, gated step of a set of tracks, reads, remove).
* :mod:`~uav_agent.tracking.batched` -- :class:`BatchedUkf`, the numpy bank.
* :mod:`~uav_agent.tracking.per_track` -- :class:`Track` (one filterpy filter) and
  :class:`TrackBank` (a bank of Tracks).
* :mod:`~uav_agent.tracking.tracker` -- :class:`Tracker` (ICAO addresses, velocity
  hints, counters, timeouts, drop rule, log messages, buffering) over a bank, and
  :func:`make_tracker`.

State order: see :mod:`uav_agent.motion` (CT: ``[x, y, vx, vy, omega, z, vz]``, CV: the
same without ``omega``; ENU metres and m/s, ``omega > 0`` = right turn). Inside the
filters the textbook letters are kept: ``x`` state, ``P`` its covariance, ``Q`` process
noise, ``R`` measurement noise, ``S`` innovation covariance.

Measurements: ADS-B position frames give ``p = (x, y, z)`` and velocity frames give
``v = (vx, vy, vz)``; they arrive at different times, each predicts the filter to its
own time (variable ``dt``) and updates through its own measurement function (both are
linear selections of the state, so ``S = P[idx, idx] + R`` for every filter).

Defaults (:class:`TrackingConfig`, all parameters):

* Measurement noise: horizontal position 10 m per axis (CPR quantisation ~5 m
  plus a GNSS error of the order of NACp 9, EPU < 30 m at 95 %), altitude 5 m
  (25 ft quantisation plus baro error), velocity 0.5 m/s per axis (1 kt
  quantisation), vertical rate 0.5 m/s.
* Process noise: white acceleration 1.0 m^2/s^3 per horizontal axis, 0.5 m^2/s^3
  vertically, white turn-rate acceleration 1e-4 rad^2/s^3 (omega wanders by ~0.6
  deg/s per sqrt(s)); chosen for fixed-wing UAVs at 20-200 m/s, whose steady turns the
  CT model carries in ``omega`` and whose turn entries and exits are the noise.

Track life cycle:

* A track starts from its first decoded position fix. Its velocity is unknown
  (mean 0, sigma 100 m/s per horizontal axis, 10 m/s vertically, turn rate 0 with
  sigma 0.1 rad/s) unless a velocity frame arrived first: the :class:`Tracker` keeps the
  newest velocity of an unknown aircraft and, if it is not newer than the fix, uses it
  as the initial velocity with covariance ``R_v`` inflated by the white acceleration
  over its age; a velocity newer than the fix is applied as an ordinary update.
* Gating: before an update the squared Mahalanobis distance ``y^T S^-1 y`` of the
  innovation ``y`` against the predicted measurement covariance ``S`` is compared with
  the chi-square quantile for 3 degrees of freedom (``gate_probability`` 0.999 ->
  16.27). A rejected measurement leaves the filter as it was (the prediction made
  for the test is undone) and is counted. After ``max_consecutive_rejections`` (default 3)
  rejections of the same kind in a row the track re-initialises from the newest
  one instead of locking itself out: a position fix restarts the track at that fix
  (velocity mean kept, velocity and turn-rate covariance reset to the initial
  values); a velocity fix replaces the velocity states (covariance ``R``, turn rate
  reset). This returns True and is counted as ``reinitialised``.
* Measurements older than the track's time are rejected as ``rejected_out_of_order``;
  equal times are fine (a position and a velocity frame of the same tick).
  Non-finite values are rejected as ``rejected_invalid``; wrong shapes raise ValueError.
* A track coasts on its motion model when no data arrives; the :class:`Tracker` drops
  it after more than ``track_timeout_s`` (default 10 s) without an accepted update.

ICAO addresses are ``int`` (24 bits, ``0 <= icao <= 0xFFFFFF``); convert a pyModeS hex
string with ``int(icao_hex, 16)``. Log messages show them as 6 upper-case hex digits.
"""

from uav_agent.tracking.bank import FilterBank
from uav_agent.tracking.batched import BatchedUkf
from uav_agent.tracking.per_track import Track, TrackBank
from uav_agent.tracking.tracker import Tracker, TrackerPool, TrackView, make_tracker
from uav_agent.tracking.types import (
    BATCHED_FILTER_NAME,
    COUNTER_KEYS,
    FILTER_NAMES,
    TRACKER_FILTER_NAMES,
    UKF_ALPHA,
    UKF_BETA,
    UKF_KAPPA,
    FilterName,
    Kind,
    Outcome,
    StraightState,
    TrackEstimate,
    TrackingConfig,
    VelocityFix,
)

__all__ = [
    "BATCHED_FILTER_NAME",
    "COUNTER_KEYS",
    "FILTER_NAMES",
    "TRACKER_FILTER_NAMES",
    "UKF_ALPHA",
    "UKF_BETA",
    "UKF_KAPPA",
    "BatchedUkf",
    "FilterBank",
    "FilterName",
    "Kind",
    "Outcome",
    "StraightState",
    "Track",
    "TrackBank",
    "TrackEstimate",
    "TrackView",
    "Tracker",
    "TrackerPool",
    "TrackingConfig",
    "VelocityFix",
    "make_tracker",
]
