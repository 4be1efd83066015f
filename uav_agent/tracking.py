"""Tracking of ADS-B targets: one filtered track per aircraft, keyed by ICAO address.

Pure core: no Zenoh, no clock, no I/O; every call takes the simulated time ``t_s``.

Filters (selected by name, same interface behind :class:`Track`):

* ``"ukf"`` -- filterpy ``UnscentedKalmanFilter`` with
  ``MerweScaledSigmaPoints(alpha=1e-3, beta=2, kappa=0)`` (the paper's choice) on the
  Cartesian coordinated-turn (CT) model of :mod:`uav_agent.motion`.
* ``"ekf"`` -- filterpy ``ExtendedKalmanFilter`` on the same CT model, propagated
  through the exact transition and linearised with its analytic Jacobian.
* ``"kf"`` -- filterpy linear ``KalmanFilter`` on the constant-velocity (CV) model.
* ``"ukf-batched"`` (:class:`Tracker` only) -- the ``"ukf"`` filter for all tracks at
  once in vectorised numpy (:mod:`uav_agent.batched_ukf`, no filterpy): the same
  results, a fraction of the cost per track. The default of agents and scenarios;
  filterpy (``"ukf"``) stays the reference. filterpy and scipy are imported only
  when a filterpy filter is built or ``TrackingConfig.gate_threshold`` is read, so
  this module itself is light.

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

from __future__ import annotations

import functools
import logging
import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from enum import StrEnum
from types import MappingProxyType
from typing import Any, ClassVar, Final

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uav_agent.motion import (
    CT_DIM,
    CT_OMEGA_INDEX,
    CT_POSITION_INDEX,
    CT_VELOCITY_INDEX,
    CV_DIM,
    CV_POSITION_INDEX,
    CV_VELOCITY_INDEX,
    ct_jacobian,
    ct_process_noise,
    ct_transition,
    cv_process_noise,
    cv_transition,
    cv_transition_matrix,
    selection_matrix,
)

__all__ = [
    "BATCHED_FILTER_NAME",
    "COUNTER_KEYS",
    "FILTER_NAMES",
    "TRACKER_FILTER_NAMES",
    "UKF_ALPHA",
    "UKF_BETA",
    "UKF_KAPPA",
    "Kind",
    "Outcome",
    "Track",
    "TrackEstimate",
    "Tracker",
    "TrackingConfig",
    "VelocityFix",
]

logger = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]

FILTER_NAMES: Final = ("ukf", "ekf", "kf")
# A Tracker-only name: the same UKF as "ukf", all tracks in vectorised numpy steps
# (uav_agent.batched_ukf, no filterpy); there is no per-track Track for it.
BATCHED_FILTER_NAME: Final = "ukf-batched"
TRACKER_FILTER_NAMES: Final = (*FILTER_NAMES, BATCHED_FILTER_NAME)
UKF_ALPHA: Final = 1e-3
UKF_BETA: Final = 2.0
UKF_KAPPA: Final = 0.0
ICAO_MAX: Final = 0xFFFFFF


class Kind(StrEnum):
    """The kind of an ADS-B measurement."""

    POSITION = "position"
    VELOCITY = "velocity"


class Outcome(StrEnum):
    """What happened to one measurement; counters are keyed ``f"{kind}_{outcome}"``."""

    ACCEPTED = "accepted"
    CREATED = "created"  # position only: the fix started a new track
    REINITIALISED = "reinitialised"
    REJECTED_GATE = "rejected_gate"
    REJECTED_OUT_OF_ORDER = "rejected_out_of_order"
    REJECTED_INVALID = "rejected_invalid"
    NO_TRACK = "no_track"  # velocity only: no track yet, kept as the initial velocity


def _counter_keys() -> tuple[str, ...]:
    keys = [f"{kind}_{outcome}" for kind in Kind for outcome in Outcome]
    keys.remove(f"{Kind.VELOCITY}_{Outcome.CREATED}")
    keys.remove(f"{Kind.POSITION}_{Outcome.NO_TRACK}")
    return (*keys, "tracks_dropped")


COUNTER_KEYS: Final = _counter_keys()


def _check_positive(name: str, value: float) -> None:
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")


@dataclass(frozen=True)
class TrackingConfig:
    """Noise, initialisation and gating parameters of a track (see module docstring).

    Attributes:
        accel_psd_m2ps3: horizontal white-acceleration PSD per axis, m^2/s^3.
        vertical_accel_psd_m2ps3: vertical white-acceleration PSD, m^2/s^3.
        turn_rate_psd_rad2ps3: white turn-rate-acceleration PSD, rad^2/s^3 (CT only).
        position_sigma_m: 1-sigma horizontal position error per axis, m.
        altitude_sigma_m: 1-sigma altitude error, m.
        velocity_sigma_mps: 1-sigma horizontal velocity error per axis, m/s.
        vertical_rate_sigma_mps: 1-sigma vertical rate error, m/s.
        initial_speed_sigma_mps: 1-sigma of an unknown horizontal velocity per axis, m/s.
        initial_vertical_rate_sigma_mps: 1-sigma of an unknown vertical rate, m/s.
        initial_turn_rate_sigma_radps: 1-sigma of the initial turn rate, rad/s.
        gate_probability: chi-square gate probability, 0 < p <= 1 (1 disables gating).
        max_consecutive_rejections: rejections in a row before re-initialising, >= 1.
    """

    accel_psd_m2ps3: float = 1.0
    vertical_accel_psd_m2ps3: float = 0.5
    turn_rate_psd_rad2ps3: float = 1e-4
    position_sigma_m: float = 10.0
    altitude_sigma_m: float = 5.0
    velocity_sigma_mps: float = 0.5
    vertical_rate_sigma_mps: float = 0.5
    initial_speed_sigma_mps: float = 100.0
    initial_vertical_rate_sigma_mps: float = 10.0
    initial_turn_rate_sigma_radps: float = 0.1
    gate_probability: float = 0.999
    max_consecutive_rejections: int = 3

    def __post_init__(self) -> None:
        for name in (
            "accel_psd_m2ps3",
            "vertical_accel_psd_m2ps3",
            "turn_rate_psd_rad2ps3",
            "position_sigma_m",
            "altitude_sigma_m",
            "velocity_sigma_mps",
            "vertical_rate_sigma_mps",
            "initial_speed_sigma_mps",
            "initial_vertical_rate_sigma_mps",
            "initial_turn_rate_sigma_radps",
        ):
            _check_positive(name, getattr(self, name))
        if not (0.0 < self.gate_probability <= 1.0):
            raise ValueError(
                f"gate_probability must satisfy 0 < p <= 1, got {self.gate_probability!r}"
            )
        if isinstance(self.max_consecutive_rejections, bool) or not (
            isinstance(self.max_consecutive_rejections, int)
            and self.max_consecutive_rejections >= 1
        ):
            raise ValueError(
                "max_consecutive_rejections must be an int >= 1, "
                f"got {self.max_consecutive_rejections!r}"
            )

    @property
    def position_R(self) -> FloatArray:  # noqa: N802 (textbook letter)
        """Default position measurement noise R (3, 3), m^2."""
        return np.diag([self.position_sigma_m**2] * 2 + [self.altitude_sigma_m**2])

    @property
    def velocity_R(self) -> FloatArray:  # noqa: N802 (textbook letter)
        """Default velocity measurement noise R (3, 3), (m/s)^2."""
        return np.diag([self.velocity_sigma_mps**2] * 2 + [self.vertical_rate_sigma_mps**2])

    @property
    def initial_velocity_P(self) -> FloatArray:  # noqa: N802 (textbook letter)
        """Covariance (3, 3) of an unknown velocity, (m/s)^2."""
        return np.diag(
            [self.initial_speed_sigma_mps**2] * 2 + [self.initial_vertical_rate_sigma_mps**2]
        )

    @property
    def gate_threshold(self) -> float:
        """Squared-Mahalanobis gate for a 3-vector (inf when gating is disabled)."""
        if self.gate_probability >= 1.0:
            return math.inf
        from scipy.stats import chi2  # imported on use: scipy.stats costs ~0.3 s

        return float(chi2.ppf(self.gate_probability, df=3))


@dataclass(frozen=True)
class VelocityFix:
    """A decoded ADS-B velocity: time ``t_s`` (s), ``v_mps`` (3,) ENU m/s, optional R."""

    t_s: float
    v_mps: FloatArray
    R: FloatArray | None = None


def _readonly(a: ArrayLike) -> FloatArray:
    out = np.array(a, dtype=float)
    out.flags.writeable = False
    return out


@dataclass(frozen=True)
class TrackEstimate:
    """A track's state predicted to ``t_s``; arrays are read-only.

    Attributes:
        t_s: time of the estimate, s.
        p_m: position (3,) ENU, m.
        v_mps: velocity (3,) ENU, m/s.
        P: covariance (6, 6) of ``[x, y, z, vx, vy, vz]`` (position then velocity).
        track_rad: track angle clockwise from north in [0, 2 pi), rad.
        gs_mps: ground speed, m/s.
        turn_rate_radps: turn rate, rad/s (> 0 right turn; always 0 for "kf").
    """

    t_s: float
    p_m: FloatArray
    v_mps: FloatArray
    P: FloatArray
    track_rad: float
    gs_mps: float
    turn_rate_radps: float = 0.0

    def __post_init__(self) -> None:
        for name in ("p_m", "v_mps", "P"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))


# --------------------------------------------------------------------------- filters


def _filterpy_kalman() -> Any:
    """``filterpy.kalman``, imported when the first filterpy filter is built.

    Importing it pulls scipy (~0.6 s and ~70 MB per process), which an agent on the
    "ukf-batched" tracker never needs.
    """
    import filterpy.kalman

    return filterpy.kalman


_CT_POSITION_LIST: Final = list(CT_POSITION_INDEX)
_CT_VELOCITY_LIST: Final = list(CT_VELOCITY_INDEX)


def _ct_position_hx(x: FloatArray) -> FloatArray:
    return np.asarray(x)[..., _CT_POSITION_LIST]


def _ct_velocity_hx(x: FloatArray) -> FloatArray:
    return np.asarray(x)[..., _CT_VELOCITY_LIST]


class _MotionFilter(ABC):
    """One filterpy filter plus its model; the object behind a :class:`Track`."""

    name: ClassVar[str]
    dim_x: ClassVar[int]
    position_index: ClassVar[tuple[int, int, int]]
    velocity_index: ClassVar[tuple[int, int, int]]
    omega_index: ClassVar[int | None]

    def __init__(self, config: TrackingConfig) -> None:
        self.config = config
        self.H_position = selection_matrix(self.position_index, self.dim_x)
        self.H_velocity = selection_matrix(self.velocity_index, self.dim_x)
        # Index arrays built once: np.ix_ costs more than the rest of a KF update.
        pos, vel = list(self.position_index), list(self.velocity_index)
        self.state_index = {Kind.POSITION: pos, Kind.VELOCITY: vel}
        self.block_index = {Kind.POSITION: np.ix_(pos, pos), Kind.VELOCITY: np.ix_(vel, vel)}
        self.estimate_index = np.ix_(pos + vel, pos + vel)

    @property
    @abstractmethod
    def kf(self) -> Any:
        """The filterpy filter object (``x``, ``P``, ``Q``, ``R`` are its attributes)."""

    @property
    def x(self) -> FloatArray:
        return np.asarray(self.kf.x, dtype=float).reshape(self.dim_x)

    @property
    def P(self) -> FloatArray:  # noqa: N802 (textbook letter)
        return np.asarray(self.kf.P, dtype=float)

    def set_state(self, x: FloatArray, P: FloatArray) -> None:
        self.kf.x = np.array(x, dtype=float)
        self.kf.P = np.array(P, dtype=float)

    @abstractmethod
    def process_noise(self, dt_s: float) -> FloatArray:
        """Process noise over ``dt_s``."""

    @abstractmethod
    def predict(self, dt_s: float) -> None:
        """Advance the filter by ``dt_s`` (mutates)."""

    @abstractmethod
    def peek(self, dt_s: float) -> tuple[FloatArray, FloatArray]:
        """Return the prediction ``(x, P)`` ``dt_s`` ahead without mutating the filter."""

    @abstractmethod
    def update(self, z: FloatArray, R: FloatArray, kind: Kind) -> None:
        """Measurement update with a position or velocity ``z`` (3,)."""

    def measurement_matrix(self, kind: Kind) -> FloatArray:
        return self.H_position if kind is Kind.POSITION else self.H_velocity


def _ct_process_noise(config: TrackingConfig, dt_s: float) -> FloatArray:
    return ct_process_noise(
        dt_s,
        accel_psd_m2ps3=config.accel_psd_m2ps3,
        vertical_accel_psd_m2ps3=config.vertical_accel_psd_m2ps3,
        turn_rate_psd_rad2ps3=config.turn_rate_psd_rad2ps3,
    )


class _UkfTurnFilter(_MotionFilter):
    name = "ukf"
    dim_x = CT_DIM
    position_index = CT_POSITION_INDEX
    velocity_index = CT_VELOCITY_INDEX
    omega_index = CT_OMEGA_INDEX

    def __init__(self, config: TrackingConfig) -> None:
        super().__init__(config)
        fk = _filterpy_kalman()
        self._unscented_transform = fk.unscented_transform
        self.points = fk.MerweScaledSigmaPoints(
            n=CT_DIM, alpha=UKF_ALPHA, beta=UKF_BETA, kappa=UKF_KAPPA
        )
        self._ukf = fk.UnscentedKalmanFilter(
            dim_x=CT_DIM, dim_z=3, dt=1.0, hx=_ct_position_hx, fx=ct_transition, points=self.points
        )
        self._ukf.R = config.position_R

    @property
    def kf(self) -> Any:
        return self._ukf

    def process_noise(self, dt_s: float) -> FloatArray:
        return _ct_process_noise(self.config, dt_s)

    def predict(self, dt_s: float) -> None:
        # Always called before an update, even with dt = 0: filterpy's update uses the
        # sigma points regenerated by the last predict().
        self._ukf.Q = self.process_noise(dt_s)
        self._ukf.predict(dt=dt_s)

    def peek(self, dt_s: float) -> tuple[FloatArray, FloatArray]:
        # The same steps as UnscentedKalmanFilter.predict, on copies.
        sigmas = self.points.sigma_points(self.x, self.P)
        x, P = self._unscented_transform(
            ct_transition(sigmas, dt_s), self.points.Wm, self.points.Wc, self.process_noise(dt_s)
        )
        return np.asarray(x, dtype=float), np.asarray(P, dtype=float)

    def update(self, z: FloatArray, R: FloatArray, kind: Kind) -> None:
        hx = _ct_position_hx if kind is Kind.POSITION else _ct_velocity_hx
        self._ukf.update(z, R=R, hx=hx)


@functools.cache
def _turn_ekf_class() -> Any:
    """The filterpy EKF subclass below, defined on first use (filterpy is imported lazily)."""

    class _TurnEKF(_filterpy_kalman().ExtendedKalmanFilter):  # type: ignore[misc]
        """filterpy EKF whose state propagation is the exact CT transition, not ``F @ x``."""

        x: FloatArray

        def __init__(self) -> None:
            super().__init__(dim_x=CT_DIM, dim_z=3)
            self.dt_s = 0.0

        def predict_x(self, u: Any = 0) -> None:
            self.x = ct_transition(self.x, self.dt_s)

    return _TurnEKF


class _EkfTurnFilter(_MotionFilter):
    name = "ekf"
    dim_x = CT_DIM
    position_index = CT_POSITION_INDEX
    velocity_index = CT_VELOCITY_INDEX
    omega_index = CT_OMEGA_INDEX

    def __init__(self, config: TrackingConfig) -> None:
        super().__init__(config)
        self._ekf = _turn_ekf_class()()
        self._ekf.R = config.position_R

    @property
    def kf(self) -> Any:
        return self._ekf

    def process_noise(self, dt_s: float) -> FloatArray:
        return _ct_process_noise(self.config, dt_s)

    def predict(self, dt_s: float) -> None:
        self._ekf.F = ct_jacobian(self.x, dt_s)
        self._ekf.Q = self.process_noise(dt_s)
        self._ekf.dt_s = dt_s
        self._ekf.predict()

    def peek(self, dt_s: float) -> tuple[FloatArray, FloatArray]:
        F = ct_jacobian(self.x, dt_s)
        return ct_transition(self.x, dt_s), F @ self.P @ F.T + self.process_noise(dt_s)

    def update(self, z: FloatArray, R: FloatArray, kind: Kind) -> None:
        H = self.measurement_matrix(kind)
        self._ekf.update(z, HJacobian=lambda _x: H, Hx=lambda x: H @ x, R=R)


class _KfConstantVelocityFilter(_MotionFilter):
    name = "kf"
    dim_x = CV_DIM
    position_index = CV_POSITION_INDEX
    velocity_index = CV_VELOCITY_INDEX
    omega_index = None

    def __init__(self, config: TrackingConfig) -> None:
        super().__init__(config)
        self._kf = _filterpy_kalman().KalmanFilter(dim_x=CV_DIM, dim_z=3)
        self._kf.H = self.H_position
        self._kf.R = config.position_R

    @property
    def kf(self) -> Any:
        return self._kf

    def process_noise(self, dt_s: float) -> FloatArray:
        c = self.config
        return cv_process_noise(
            dt_s,
            accel_psd_m2ps3=c.accel_psd_m2ps3,
            vertical_accel_psd_m2ps3=c.vertical_accel_psd_m2ps3,
        )

    def predict(self, dt_s: float) -> None:
        self._kf.predict(F=cv_transition_matrix(dt_s), Q=self.process_noise(dt_s))

    def peek(self, dt_s: float) -> tuple[FloatArray, FloatArray]:
        F = cv_transition_matrix(dt_s)
        return cv_transition(self.x, dt_s), F @ self.P @ F.T + self.process_noise(dt_s)

    def update(self, z: FloatArray, R: FloatArray, kind: Kind) -> None:
        self._kf.update(z, R=R, H=self.measurement_matrix(kind))


_FILTERS: Final[dict[str, type[_MotionFilter]]] = {
    cls.name: cls for cls in (_UkfTurnFilter, _EkfTurnFilter, _KfConstantVelocityFilter)
}


def _check_filter_name(filter_name: str) -> None:
    if filter_name not in _FILTERS:
        raise ValueError(
            f"unknown filter_name {filter_name!r}; allowed: {', '.join(map(repr, FILTER_NAMES))}"
        )


# ----------------------------------------------------------------------------- track


def _vector3(name: str, value: ArrayLike) -> FloatArray:
    a = np.array(value, dtype=float)
    if a.shape != (3,):
        raise ValueError(f"{name} must have shape (3,), got shape {a.shape}")
    return a


def _covariance3(name: str, value: ArrayLike | None, default: FloatArray) -> FloatArray:
    if value is None:
        return default
    a = np.array(value, dtype=float)
    if a.shape != (3, 3):
        raise ValueError(f"{name} must have shape (3, 3), got shape {a.shape}")
    return a


def _is_finite(*values: ArrayLike) -> bool:
    return all(bool(np.all(np.isfinite(v))) for v in values)


class Track:
    """One aircraft's filtered track (see the module docstring for the life cycle).

    Args:
        t_s: time of the first position fix, s.
        p_m: the first position fix (3,) ENU, m.
        filter_name: "ukf" | "ekf" | "kf".
        config: noise and gating parameters; defaults to ``TrackingConfig()``.
        R: position noise (3, 3) of this fix, m^2; defaults to ``config.position_R``.
        velocity_hint: a velocity decoded before the first fix (``t_s`` <= the fix's).
        label: who this track is, for log messages (the Tracker passes owner and ICAO).

    Raises:
        ValueError: unknown ``filter_name`` (the message names the allowed names),
            wrong shapes, non-finite inputs, or a velocity hint newer than the fix.
    """

    def __init__(
        self,
        t_s: float,
        p_m: ArrayLike,
        *,
        filter_name: str = "ukf",
        config: TrackingConfig | None = None,
        R: ArrayLike | None = None,
        velocity_hint: VelocityFix | None = None,
        label: str = "",
    ) -> None:
        _check_filter_name(filter_name)
        self.config = config if config is not None else TrackingConfig()
        self._filter = _FILTERS[filter_name](self.config)
        self._gate_threshold = self.config.gate_threshold
        z = _vector3("p_m", p_m)
        R_z = _covariance3("R", R, self.config.position_R)
        if not _is_finite(t_s, z, R_z):
            raise ValueError(f"first fix must be finite, got t_s={t_s!r}, p_m={z!r}")
        v_mean = np.zeros(3)
        v_P = self.config.initial_velocity_P
        if velocity_hint is not None:
            age_s = t_s - velocity_hint.t_s
            if age_s < 0.0:
                raise ValueError(
                    f"velocity_hint at t_s={velocity_hint.t_s} is newer than the fix at {t_s}"
                )
            c = self.config
            v_mean = _vector3("velocity_hint.v_mps", velocity_hint.v_mps)
            v_P = _covariance3("velocity_hint.R", velocity_hint.R, c.velocity_R) + age_s * np.diag(
                [c.accel_psd_m2ps3, c.accel_psd_m2ps3, c.vertical_accel_psd_m2ps3]
            )
        self._t_s = float(t_s)
        self._last_data_t_s = float(t_s)
        self._consecutive_rejections = {Kind.POSITION: 0, Kind.VELOCITY: 0}
        self.label = label
        self.counts: dict[str, int] = dict.fromkeys(COUNTER_KEYS[:-1], 0)  # per measurement
        self.last_outcome = Outcome.CREATED
        self.last_mahalanobis2 = 0.0
        self._restart(z, R_z, v_mean, v_P)
        self.counts[f"{Kind.POSITION}_{Outcome.CREATED}"] += 1

    # ------------------------------------------------------------------ inspection

    @property
    def filter_name(self) -> str:
        return self._filter.name

    @property
    def filter(self) -> Any:
        """The underlying filterpy object, for inspection only (do not mutate it)."""
        return self._filter.kf

    @property
    def t_s(self) -> float:
        """Time of the filter state, s (the newest accepted measurement)."""
        return self._t_s

    @property
    def last_data_t_s(self) -> float:
        """Time of the newest accepted (or re-initialising) measurement, s."""
        return self._last_data_t_s

    @property
    def x(self) -> FloatArray:
        """A copy of the filter state at :attr:`t_s` (order: :mod:`uav_agent.motion`)."""
        return self._filter.x.copy()

    @property
    def P(self) -> FloatArray:  # noqa: N802 (textbook letter)
        """A copy of the state covariance at :attr:`t_s`."""
        return self._filter.P.copy()

    def predict_at(self, t_s: float) -> TrackEstimate:
        """Return the estimate at ``t_s`` without changing the filter.

        At :attr:`t_s` itself this is the filter's state. A time before :attr:`t_s` is
        extrapolated backwards along the motion model (the covariance is still
        inflated by the process noise over ``|dt|``). For the UKF the result is the
        unscented mean over the possible turn rates: over long coasts it lies inside
        the arc and below the speed of any one turn (about 19 m off after 20 s of a
        3 deg/s, 60 m/s turn with the default noise); the EKF and KF move the mean
        state along the model.
        """
        if t_s == self._t_s:
            return self._estimate(t_s, self._filter.x, self._filter.P)
        x, P = self._filter.peek(t_s - self._t_s)
        return self._estimate(t_s, x, P)

    def straight_at(
        self, t_s: float
    ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """Position (3,) and velocity (3,) at ``t_s``, extrapolated in a straight line.

        What conflict detection uses: the velocity-obstacle test assumes straight
        flight anyway, this is a handful of float operations per track (no sigma
        points), and it does not shrink toward the unscented mean over a coast.
        """
        x = self._filter.x
        pi, vi = (
            (CV_POSITION_INDEX, CV_VELOCITY_INDEX)
            if self.filter_name == "kf"
            else (
                CT_POSITION_INDEX,
                CT_VELOCITY_INDEX,
            )
        )
        dt = t_s - self._t_s
        v = (float(x[vi[0]]), float(x[vi[1]]), float(x[vi[2]]))
        p = (float(x[pi[0]]) + v[0] * dt, float(x[pi[1]]) + v[1] * dt, float(x[pi[2]]) + v[2] * dt)
        return p, v

    # --------------------------------------------------------------------- updates

    def update_position(self, t_s: float, p_m: ArrayLike, R: ArrayLike | None = None) -> bool:
        """Predict to ``t_s`` and update with a position fix ``p_m`` (3,) ENU m.

        Returns True when the fix was used (accepted or re-initialising); the outcome is
        in :attr:`last_outcome` and :attr:`counts`.
        """
        return self._update(
            Kind.POSITION, t_s, _vector3("p_m", p_m), _covariance3("R", R, self.config.position_R)
        )

    def update_velocity(self, t_s: float, v_mps: ArrayLike, R: ArrayLike | None = None) -> bool:
        """Predict to ``t_s`` and update with a velocity ``v_mps`` (3,) ENU m/s.

        Returns True when the velocity was used; see :meth:`update_position`.
        """
        return self._update(
            Kind.VELOCITY,
            t_s,
            _vector3("v_mps", v_mps),
            _covariance3("R", R, self.config.velocity_R),
        )

    # -------------------------------------------------------------------- internals

    def _record(self, kind: Kind, outcome: Outcome) -> None:
        self.last_outcome = outcome
        self.counts[f"{kind}_{outcome}"] += 1

    def _update(self, kind: Kind, t_s: float, z: FloatArray, R: FloatArray) -> bool:
        if not _is_finite(t_s, z, R):
            self._record(kind, Outcome.REJECTED_INVALID)
            logger.debug("%s: %s rejected, non-finite t_s=%r z=%r", self.label, kind, t_s, z)
            return False
        if t_s < self._t_s:
            self._record(kind, Outcome.REJECTED_OUT_OF_ORDER)
            logger.debug(
                "%s: %s rejected, t_s=%.3f is older than the track (%.3f)",
                self.label,
                kind,
                t_s,
                self._t_s,
            )
            return False
        f = self._filter
        before = (f.x.copy(), f.P.copy())
        f.predict(t_s - self._t_s)
        x_prior, P_prior = f.x, f.P
        y = z - x_prior[f.state_index[kind]]
        S = P_prior[f.block_index[kind]] + R
        d2 = float(y @ np.linalg.solve(S, y))
        self.last_mahalanobis2 = d2
        if d2 > self._gate_threshold:
            self._consecutive_rejections[kind] += 1
            if self._consecutive_rejections[kind] >= self.config.max_consecutive_rejections:
                self._reinitialise(kind, t_s, z, R)
                return True
            f.set_state(*before)  # a rejected measurement leaves the track as it was
            self._record(kind, Outcome.REJECTED_GATE)
            logger.debug(
                "%s: %s rejected by the gate at t_s=%.3f: d2=%.1f > %.1f",
                self.label,
                kind,
                t_s,
                d2,
                self._gate_threshold,
            )
            return False
        f.update(z, R, kind)
        self._t_s = float(t_s)
        self._last_data_t_s = float(t_s)
        self._consecutive_rejections[kind] = 0
        self._record(kind, Outcome.ACCEPTED)
        return True

    def _restart(
        self, p_m: FloatArray, R_p: FloatArray, v_mps: FloatArray, P_v: FloatArray
    ) -> None:
        f = self._filter
        x = np.zeros(f.dim_x)
        P = np.zeros((f.dim_x, f.dim_x))
        x[list(f.position_index)] = p_m
        x[list(f.velocity_index)] = v_mps
        P[np.ix_(f.position_index, f.position_index)] = R_p
        P[np.ix_(f.velocity_index, f.velocity_index)] = P_v
        if f.omega_index is not None:
            P[f.omega_index, f.omega_index] = self.config.initial_turn_rate_sigma_radps**2
        f.set_state(x, P)

    def _reinitialise(self, kind: Kind, t_s: float, z: FloatArray, R: FloatArray) -> None:
        """Restart from the measurement ``z``; the filter is already predicted to ``t_s``."""
        f = self._filter
        if kind is Kind.POSITION:
            v_mean = f.x[f.state_index[Kind.VELOCITY]]
            self._restart(z, R, v_mean, self.config.initial_velocity_P)
        else:
            x, P = f.x.copy(), f.P.copy()
            reset = list(f.velocity_index) + ([] if f.omega_index is None else [f.omega_index])
            P[reset, :] = 0.0
            P[:, reset] = 0.0
            x[list(f.velocity_index)] = z
            P[np.ix_(f.velocity_index, f.velocity_index)] = R
            if f.omega_index is not None:
                x[f.omega_index] = 0.0
                P[f.omega_index, f.omega_index] = self.config.initial_turn_rate_sigma_radps**2
            f.set_state(x, P)
        logger.info(
            "%s: track re-initialised from a %s fix at t_s=%.3f after %d rejections in a row",
            self.label,
            kind,
            t_s,
            self._consecutive_rejections[kind],
        )
        self._t_s = float(t_s)
        self._last_data_t_s = float(t_s)
        self._consecutive_rejections[kind] = 0
        self._record(kind, Outcome.REINITIALISED)

    def _estimate(self, t_s: float, x: FloatArray, P: FloatArray) -> TrackEstimate:
        f = self._filter
        v = x[f.state_index[Kind.VELOCITY]]
        return TrackEstimate(
            t_s=float(t_s),
            p_m=x[f.state_index[Kind.POSITION]],
            v_mps=v,
            P=P[f.estimate_index],
            track_rad=float(math.atan2(v[0], v[1]) % (2.0 * math.pi)),
            gs_mps=float(math.hypot(v[0], v[1])),
            turn_rate_radps=0.0 if f.omega_index is None else float(x[f.omega_index]),
        )


# --------------------------------------------------------------------------- tracker


def _check_icao(icao: int) -> int:
    if (
        isinstance(icao, bool)
        or not isinstance(icao, int | np.integer)
        or not (0 <= int(icao) <= ICAO_MAX)
    ):
        raise ValueError(f"icao must be an int with 0 <= icao <= 0xFFFFFF, got {icao!r}")
    return int(icao)


class Tracker:
    """Tracks of all aircraft heard over ADS-B, keyed by ICAO address (int).

    Fully usable as constructed. :attr:`counters` has one entry per
    ``f"{kind}_{outcome}"`` (see :class:`Outcome`) plus ``tracks_dropped``.

    Args:
        filter_name: "ukf" | "ekf" | "kf" for every track, or "ukf-batched":
            ``Tracker("ukf-batched", ...)`` returns a
            :class:`uav_agent.batched_ukf.BatchedTracker` (a subclass), the "ukf" filter
            run for all tracks at once in numpy; it buffers the updates of a tick (see
            its docstring for what the update methods return).
        track_timeout_s: a track is dropped by :meth:`drop_stale` after more than this
            many seconds without an accepted update, s (> 0).
        config: noise and gating parameters of every track; ``TrackingConfig()``.
        owner: who owns this tracker (e.g. the UAV id), shown in log messages.

    Raises:
        ValueError: unknown ``filter_name`` (naming the allowed names) or a
            non-positive ``track_timeout_s``.
    """

    def __new__(cls, filter_name: str = "ukf", *args: Any, **kwargs: Any) -> Tracker:
        # The backend hook: the batched tracker is chosen by name, so everything that
        # builds a Tracker from a config (AgentCore) can select it without a change.
        if cls is Tracker and filter_name == BATCHED_FILTER_NAME:
            from uav_agent.batched_ukf import BatchedTracker

            return super().__new__(BatchedTracker)
        return super().__new__(cls)

    def __init__(
        self,
        filter_name: str = "ukf",
        track_timeout_s: float = 10.0,
        *,
        config: TrackingConfig | None = None,
        owner: str = "",
    ) -> None:
        if filter_name not in _FILTERS:
            allowed = ", ".join(map(repr, TRACKER_FILTER_NAMES))
            raise ValueError(f"unknown filter_name {filter_name!r}; allowed: {allowed}")
        _check_positive("track_timeout_s", track_timeout_s)
        self._filter_name = filter_name
        self._track_timeout_s = float(track_timeout_s)
        self._config = config if config is not None else TrackingConfig()
        self._owner = owner
        self._tracks: dict[int, Track] = {}
        self._velocity_hints: dict[int, VelocityFix] = {}
        self._counters: dict[str, int] = dict.fromkeys(COUNTER_KEYS, 0)

    def __repr__(self) -> str:
        return (
            f"Tracker(filter_name={self._filter_name!r}, "
            f"track_timeout_s={self._track_timeout_s!r}, owner={self._owner!r}, "
            f"tracks={len(self._tracks)})"
        )

    @property
    def filter_name(self) -> str:
        return self._filter_name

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
    def tracks(self) -> Mapping[int, Track]:
        """Read-only view of the live tracks."""
        return MappingProxyType(self._tracks)

    @property
    def counters(self) -> dict[str, int]:
        """A copy of the update counters, summed over all tracks ever held."""
        return dict(self._counters)

    def __len__(self) -> int:
        return len(self._tracks)

    def __contains__(self, icao: object) -> bool:
        return icao in self._tracks

    def _count(self, kind: Kind, outcome: Outcome) -> None:
        self._counters[f"{kind}_{outcome}"] += 1

    def update_position(
        self, icao: int, t_s: float, p_m: ArrayLike, R: ArrayLike | None = None
    ) -> bool:
        """Feed a decoded position fix (3,) ENU m at ``t_s``; a new ICAO starts a track.

        Returns True when the fix was used (a new track counts as used).
        """
        icao = _check_icao(icao)
        track = self._tracks.get(icao)
        if track is not None:
            used = track.update_position(t_s, p_m, R)
            self._count(Kind.POSITION, track.last_outcome)
            return used
        z = _vector3("p_m", p_m)
        if not _is_finite(t_s, z) or (R is not None and not _is_finite(R)):
            self._count(Kind.POSITION, Outcome.REJECTED_INVALID)
            return False
        hint = self._velocity_hints.pop(icao, None)
        if hint is not None and abs(t_s - hint.t_s) > self._track_timeout_s:
            hint = None
        early_hint = hint if hint is not None and hint.t_s <= t_s else None
        track = Track(
            t_s,
            z,
            filter_name=self._filter_name,
            config=self._config,
            R=R,
            velocity_hint=early_hint,
            label=f"{self._owner} {icao:06X}".strip(),
        )
        self._tracks[icao] = track
        self._count(Kind.POSITION, Outcome.CREATED)
        logger.debug("%s: new %s track %06X at t_s=%.3f", self._owner, self._filter_name, icao, t_s)
        if hint is not None and early_hint is None:
            self.update_velocity(icao, hint.t_s, hint.v_mps, hint.R)
        return True

    def update_velocity(
        self, icao: int, t_s: float, v_mps: ArrayLike, R: ArrayLike | None = None
    ) -> bool:
        """Feed a decoded velocity (3,) ENU m/s at ``t_s``.

        Without a track yet the newest velocity is kept to initialise the track at its
        first position fix, and False is returned (counted as ``velocity_no_track``).
        """
        icao = _check_icao(icao)
        track = self._tracks.get(icao)
        if track is not None:
            used = track.update_velocity(t_s, v_mps, R)
            self._count(Kind.VELOCITY, track.last_outcome)
            return used
        v = _vector3("v_mps", v_mps)
        R_v = None if R is None else _covariance3("R", R, self._config.velocity_R)
        if not _is_finite(t_s, v) or (R_v is not None and not _is_finite(R_v)):
            self._count(Kind.VELOCITY, Outcome.REJECTED_INVALID)
            return False
        old = self._velocity_hints.get(icao)
        if old is None or t_s >= old.t_s:
            self._velocity_hints[icao] = VelocityFix(float(t_s), v, R_v)
        self._count(Kind.VELOCITY, Outcome.NO_TRACK)
        return False

    def drop_stale(self, t_s: float) -> list[int]:
        """Drop tracks silent for more than ``track_timeout_s`` at ``t_s``; return their ICAOs.

        Velocity frames of aircraft without a track are forgotten after the same time.
        """
        dropped = [
            icao
            for icao, track in self._tracks.items()
            if t_s - track.last_data_t_s > self._track_timeout_s
        ]
        for icao in dropped:
            del self._tracks[icao]
            logger.info("%s: track %06X dropped at t_s=%.3f (timeout)", self._owner, icao, t_s)
        self._counters["tracks_dropped"] += len(dropped)
        for icao in [
            i for i, h in self._velocity_hints.items() if t_s - h.t_s > self._track_timeout_s
        ]:
            del self._velocity_hints[icao]
        return dropped

    def straight_states(
        self, t_s: float
    ) -> dict[int, tuple[tuple[float, float, float], tuple[float, float, float]]]:
        """Every live track's (position, velocity) at ``t_s``, see :meth:`Track.straight_at`."""
        return {icao: track.straight_at(t_s) for icao, track in self._tracks.items()}

    def estimates(self, t_s: float) -> dict[int, TrackEstimate]:
        """Every live track predicted to ``t_s`` (the filters are not changed)."""
        return {icao: track.predict_at(t_s) for icao, track in self._tracks.items()}
