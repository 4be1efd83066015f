"""The vocabulary of tracking: names, outcomes, parameters, estimates and input checks.

The bottom module of :mod:`uav_agent.tracking`: it imports numpy only (scipy on use, for
:attr:`TrackingConfig.gate_threshold`), and every other module of the package imports
from here. The input checks are public functions so that the filter banks and the
tracker share them without reaching into each other's privates.

ICAO addresses are ``int`` (24 bits, ``0 <= icao <= 0xFFFFFF``); convert a pyModeS hex
string with ``int(icao_hex, 16)``.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from enum import StrEnum
from typing import Final

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "BATCHED_FILTER_NAME",
    "COUNTER_KEYS",
    "FILTER_NAMES",
    "ICAO_MAX",
    "TRACKER_FILTER_NAMES",
    "UKF_ALPHA",
    "UKF_BETA",
    "UKF_KAPPA",
    "FilterName",
    "Kind",
    "Outcome",
    "StraightState",
    "TrackEstimate",
    "TrackingConfig",
    "VelocityFix",
    "check_icao",
    "check_positive",
    "covariance3",
    "initial_velocity",
    "is_finite",
    "log_outcome",
    "parse_filter_name",
    "vector3",
]

FloatArray = NDArray[np.float64]

# (position, velocity) of a track at a time, extrapolated in a straight line.
StraightState = tuple[tuple[float, float, float], tuple[float, float, float]]


class FilterName(StrEnum):
    """The filter of a tracker; the values are the names used in scenario files.

    ``UKF``, ``EKF`` and ``KF`` run one filterpy filter per track; ``UKF_BATCHED`` runs
    the ``UKF`` maths for all tracks at once in numpy (no filterpy).
    """

    UKF = "ukf"
    EKF = "ekf"
    KF = "kf"
    UKF_BATCHED = "ukf-batched"


# The per-track (filterpy) filters, in this order in error messages.
FILTER_NAMES: Final = (FilterName.UKF, FilterName.EKF, FilterName.KF)
BATCHED_FILTER_NAME: Final = FilterName.UKF_BATCHED
TRACKER_FILTER_NAMES: Final = (*FILTER_NAMES, BATCHED_FILTER_NAME)
UKF_ALPHA: Final = 1e-3
UKF_BETA: Final = 2.0
UKF_KAPPA: Final = 0.0
ICAO_MAX: Final = 0xFFFFFF


def parse_filter_name(value: str, allowed: tuple[FilterName, ...]) -> FilterName:
    """Return ``value`` as a :class:`FilterName` among ``allowed``.

    Raises:
        ValueError: ``value`` is not one of ``allowed`` (the message names them).
    """
    if isinstance(value, str) and value in allowed:
        return FilterName(value)
    names = ", ".join(repr(str(n)) for n in allowed)
    raise ValueError(f"unknown filter_name {value!r}; allowed: {names}")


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


# ------------------------------------------------------------------ input checks


def check_positive(name: str, value: float) -> None:
    """Raise ValueError naming ``name`` unless ``value`` is finite and > 0."""
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")


def check_icao(icao: int) -> int:
    """Return ``icao`` as an int; raise ValueError unless ``0 <= icao <= 0xFFFFFF``."""
    if (
        isinstance(icao, bool)
        or not isinstance(icao, int | np.integer)
        or not (0 <= int(icao) <= ICAO_MAX)
    ):
        raise ValueError(f"icao must be an int with 0 <= icao <= 0xFFFFFF, got {icao!r}")
    return int(icao)


def vector3(name: str, value: ArrayLike) -> FloatArray:
    """``value`` as a new float array of shape (3,); ValueError naming ``name`` otherwise."""
    a = np.array(value, dtype=float)
    if a.shape != (3,):
        raise ValueError(f"{name} must have shape (3,), got shape {a.shape}")
    return a


def covariance3(name: str, value: ArrayLike | None, default: FloatArray) -> FloatArray:
    """``value`` as a float (3, 3) array, ``default`` itself when None; else ValueError."""
    if value is None:
        return default
    a = np.array(value, dtype=float)
    if a.shape != (3, 3):
        raise ValueError(f"{name} must have shape (3, 3), got shape {a.shape}")
    return a


def is_finite(*values: ArrayLike) -> bool:
    """True when every element of every value is finite."""
    return all(bool(np.all(np.isfinite(v))) for v in values)


# -------------------------------------------------------------------- parameters


@dataclass(frozen=True)
class TrackingConfig:
    """Noise, initialisation and gating parameters of a track (see :mod:`uav_agent.tracking`).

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
            check_positive(name, getattr(self, name))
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
    def accel_diag(self) -> FloatArray:
        """Diagonal (3, 3) of the white-acceleration PSDs (x, y, z), m^2/s^3."""
        return np.diag([self.accel_psd_m2ps3, self.accel_psd_m2ps3, self.vertical_accel_psd_m2ps3])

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


def initial_velocity(
    config: TrackingConfig, t_s: float, hint: VelocityFix | None
) -> tuple[FloatArray, FloatArray]:
    """Mean (3,) and covariance (3, 3) of the velocity of a track started at ``t_s``.

    Without a hint: zero mean, ``config.initial_velocity_P``. With a velocity decoded
    before the fix: its value, with its R (or ``config.velocity_R``) inflated by the
    white acceleration over its age.

    Raises:
        ValueError: the hint is newer than ``t_s`` or has the wrong shapes.
    """
    if hint is None:
        return np.zeros(3), config.initial_velocity_P
    age_s = t_s - hint.t_s
    if age_s < 0.0:
        raise ValueError(f"velocity_hint at t_s={hint.t_s} is newer than the fix at {t_s}")
    v_mean = vector3("velocity_hint.v_mps", hint.v_mps)
    R_v = covariance3("velocity_hint.R", hint.R, config.velocity_R)
    return v_mean, R_v + age_s * config.accel_diag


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


def log_outcome(
    log: logging.Logger,
    label: str,
    kind: Kind,
    outcome: Outcome,
    t_s: float,
    *,
    z: FloatArray | None = None,
    track_t_s: float = math.nan,
    d2: float = math.nan,
    gate_threshold: float = math.inf,
    rejections: int = 0,
) -> None:
    """Log what happened to a measurement that was not simply accepted.

    ``label`` names the track (owner and ICAO); ``z`` is shown for a non-finite value,
    ``track_t_s`` for one out of order, ``d2`` and ``gate_threshold`` for a gate
    rejection, ``rejections`` (in a row) for a re-initialisation (logged at INFO, the
    rejections at DEBUG).
    """
    if outcome is Outcome.REINITIALISED:
        log.info(
            "%s: track re-initialised from a %s fix at t_s=%.3f after %d rejections in a row",
            label,
            kind,
            t_s,
            rejections,
        )
    elif not log.isEnabledFor(logging.DEBUG):
        return
    elif outcome is Outcome.REJECTED_INVALID:
        log.debug("%s: %s rejected, non-finite t_s=%r z=%r", label, kind, t_s, z)
    elif outcome is Outcome.REJECTED_OUT_OF_ORDER:
        log.debug(
            "%s: %s rejected, t_s=%.3f is older than the track (%.3f)", label, kind, t_s, track_t_s
        )
    elif outcome is Outcome.REJECTED_GATE:
        log.debug(
            "%s: %s rejected by the gate at t_s=%.3f: d2=%.1f > %.1f",
            label,
            kind,
            t_s,
            d2,
            gate_threshold,
        )
