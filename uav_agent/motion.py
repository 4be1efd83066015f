"""Motion models for tracking ADS-B targets: coordinated turn (CT) and constant velocity (CV).

Pure functions of a state vector and a time step; no clock, no I/O.

State order (written once, here; every other module refers to these index constants):

* CT state, 7 elements, used by the "ukf" and "ekf" filters::

      x = [x_m, y_m, vx_mps, vy_mps, omega_radps, z_m, vz_mps]
           0    1    2       3       4            5    6

* CV state, 6 elements (the CT state without ``omega``), used by the "kf" filter::

      x = [x_m, y_m, vx_mps, vy_mps, z_m, vz_mps]
           0    1    2       3       4    5

Frame: local ENU, x east, y north, z up (docs/ARCHITECTURE.md). ``omega_radps`` is the rate of
change of the track angle, and track angles are clockwise from north, so
**omega > 0 is a clockwise, right-hand turn** (a positive heading change is a right
turn, as everywhere else in uavsim). With ``v = gs * (sin trk, cos trk)``:

    dvx/dt = +omega * vy,    dvy/dt = -omega * vx.

Horizontal motion is an exact constant-rate turn over the step (a rotation of the
velocity by ``-omega*dt`` in the mathematical sense); vertical motion is constant
vertical speed. The ``omega -> 0`` limit is exact: ``sin(a)/omega`` and
``(1 - cos a)/omega`` (``a = omega*dt``) are written as sinc functions (``np.sinc`` for
stacks of states, ``sin(a)/a`` guarded at ``a == 0`` for one state), so the transition
degrades smoothly to the CV model; the Jacobian uses Taylor series below ``|a| < 1e-2``.

Process noise (``ct_process_noise`` / ``cv_process_noise``): continuous white
acceleration in each horizontal axis with power spectral density ``accel_psd_m2ps3``,
in the vertical axis with ``vertical_accel_psd_m2ps3``, and (CT only) a continuous
white turn-rate acceleration with PSD ``turn_rate_psd_rad2ps3``. Each position/velocity
pair gets the standard discretised block ``q * [[dt^3/3, dt^2/2], [dt^2/2, dt]]`` and
omega gets ``q_omega * dt``; the coupling of turn-rate noise into velocity is left to
the filter's propagation (a common CT approximation, Bar-Shalom et al. 2001, 11.7).
``|dt|`` is used, so a backward extrapolation still inflates the covariance.
"""

from __future__ import annotations

import math
from typing import Final

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "CT_DIM",
    "CT_OMEGA_INDEX",
    "CT_POSITION_INDEX",
    "CT_VELOCITY_INDEX",
    "CV_DIM",
    "CV_POSITION_INDEX",
    "CV_VELOCITY_INDEX",
    "ct_jacobian",
    "ct_process_noise",
    "ct_transition",
    "cv_process_noise",
    "cv_transition",
    "cv_transition_matrix",
    "selection_matrix",
]

FloatArray = NDArray[np.float64]

CT_DIM: Final = 7
CT_POSITION_INDEX: Final = (0, 1, 5)
CT_VELOCITY_INDEX: Final = (2, 3, 6)
CT_OMEGA_INDEX: Final = 4

CV_DIM: Final = 6
CV_POSITION_INDEX: Final = (0, 1, 4)
CV_VELOCITY_INDEX: Final = (2, 3, 5)

# Below this |omega*dt| the Jacobian terms use their Taylor series; the truncation
# error there is below 1e-13 relative.
_SMALL_TURN_RAD: Final = 1e-2


def _turn_factors(
    omega_radps: FloatArray, dt_s: float
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Return ``(sin a / omega, (1 - cos a) / omega, cos a, sin a)`` with ``a = omega*dt``.

    Both quotients are finite at ``omega = 0`` (limits ``dt`` and ``0``).
    """
    a = omega_radps * dt_s
    # np.sinc(t) = sin(pi t)/(pi t): sin(a)/omega = dt * sinc(a/pi) and
    # (1 - cos a)/omega = 2 sin^2(a/2)/omega = dt * (a/2) * sinc(a/(2 pi))^2.
    sin_over_omega = dt_s * np.sinc(a / np.pi)
    one_minus_cos_over_omega = dt_s * 0.5 * a * np.sinc(a / (2.0 * np.pi)) ** 2
    return sin_over_omega, one_minus_cos_over_omega, np.cos(a), np.sin(a)


def _turn_factors_scalar(omega_radps: float, dt_s: float) -> tuple[float, float, float, float]:
    """Scalar twin of :func:`_turn_factors` (filterpy calls ``fx`` once per sigma point)."""
    a = omega_radps * dt_s
    sin_a, cos_a = math.sin(a), math.cos(a)
    if a == 0.0:
        return dt_s, 0.0, cos_a, sin_a
    half = 0.5 * a
    sinc_half = math.sin(half) / half
    return dt_s * sin_a / a, dt_s * half * sinc_half * sinc_half, cos_a, sin_a


def ct_transition(x: FloatArray, dt_s: float) -> FloatArray:
    """Propagate CT state(s) by ``dt_s`` seconds (exact constant-rate turn).

    Args:
        x: CT state (7,) or a stack of states (N, 7), e.g. sigma points, in the
            module's state order (m, m/s, rad/s).
        dt_s: time step in seconds; may be zero or negative.

    Returns:
        The propagated state(s), same shape as ``x`` (a new array).
    """
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        px, py, vx, vy, omega, pz, vz = x.tolist()
        s, c, cos_a, sin_a = _turn_factors_scalar(omega, dt_s)
        return np.array(
            [
                px + s * vx + c * vy,
                py + s * vy - c * vx,
                cos_a * vx + sin_a * vy,
                -sin_a * vx + cos_a * vy,
                omega,
                pz + vz * dt_s,
                vz,
            ]
        )
    px, py, vx, vy, omega, pz, vz = (x[..., k] for k in range(CT_DIM))
    s_arr, c_arr, cos_arr, sin_arr = _turn_factors(omega, dt_s)
    out = np.empty_like(x)
    out[..., 0] = px + s_arr * vx + c_arr * vy
    out[..., 1] = py + s_arr * vy - c_arr * vx
    out[..., 2] = cos_arr * vx + sin_arr * vy
    out[..., 3] = -sin_arr * vx + cos_arr * vy
    out[..., 4] = omega
    out[..., 5] = pz + vz * dt_s
    out[..., 6] = vz
    return out


def ct_jacobian(x: FloatArray, dt_s: float) -> FloatArray:
    """Analytic Jacobian ``d ct_transition(x, dt) / dx`` at a single state ``x`` (7,).

    Args:
        x: CT state (7,) in the module's state order.
        dt_s: time step in seconds.

    Returns:
        The (7, 7) Jacobian, finite at ``omega = 0``.
    """
    x = np.asarray(x, dtype=float)
    vx, vy, omega = float(x[2]), float(x[3]), float(x[4])
    s, c, cos_a, sin_a = _turn_factors_scalar(omega, dt_s)
    a = omega * dt_s
    if abs(a) < _SMALL_TURN_RAD:
        a2 = a * a
        ds_da = -a / 3.0 + a * a2 / 30.0 - a * a2 * a2 / 840.0
        dc_da = 0.5 - a2 / 8.0 + a2 * a2 / 144.0
    else:
        ds_da = (a * cos_a - sin_a) / (a * a)
        dc_da = (a * sin_a - (1.0 - cos_a)) / (a * a)
    # d(sin a / omega)/d omega = dt^2 * d/da (sin a / a), likewise for (1 - cos a)/omega.
    ds_domega = dt_s * dt_s * ds_da
    dc_domega = dt_s * dt_s * dc_da
    vx_new = cos_a * vx + sin_a * vy
    vy_new = -sin_a * vx + cos_a * vy

    F = np.eye(CT_DIM)
    F[0, 2], F[0, 3], F[0, 4] = s, c, ds_domega * vx + dc_domega * vy
    F[1, 2], F[1, 3], F[1, 4] = -c, s, ds_domega * vy - dc_domega * vx
    F[2, 2], F[2, 3], F[2, 4] = cos_a, sin_a, dt_s * vy_new
    F[3, 2], F[3, 3], F[3, 4] = -sin_a, cos_a, -dt_s * vx_new
    F[5, 6] = dt_s
    return F


def _add_white_accel(Q: FloatArray, pos: int, vel: int, dt_s: float, psd: float) -> None:
    """Add the discretised white-acceleration noise of one (position, velocity) pair."""
    t = abs(dt_s)
    Q[pos, pos] = psd * t**3 / 3.0
    Q[pos, vel] = Q[vel, pos] = psd * t**2 / 2.0
    Q[vel, vel] = psd * t


def ct_process_noise(
    dt_s: float,
    *,
    accel_psd_m2ps3: float,
    vertical_accel_psd_m2ps3: float,
    turn_rate_psd_rad2ps3: float,
) -> FloatArray:
    """Process noise covariance Q (7, 7) of the CT model over ``dt_s`` (see module docstring).

    Args:
        dt_s: time step in seconds (its absolute value is used).
        accel_psd_m2ps3: horizontal white-acceleration PSD per axis, m^2/s^3.
        vertical_accel_psd_m2ps3: vertical white-acceleration PSD, m^2/s^3.
        turn_rate_psd_rad2ps3: white turn-rate-acceleration PSD, rad^2/s^3.
    """
    Q = np.zeros((CT_DIM, CT_DIM))
    _add_white_accel(Q, 0, 2, dt_s, accel_psd_m2ps3)
    _add_white_accel(Q, 1, 3, dt_s, accel_psd_m2ps3)
    _add_white_accel(Q, 5, 6, dt_s, vertical_accel_psd_m2ps3)
    Q[CT_OMEGA_INDEX, CT_OMEGA_INDEX] = turn_rate_psd_rad2ps3 * abs(dt_s)
    return Q


def cv_transition_matrix(dt_s: float) -> FloatArray:
    """Transition matrix F (6, 6) of the CV model over ``dt_s`` seconds."""
    F = np.eye(CV_DIM)
    for pos, vel in zip(CV_POSITION_INDEX, CV_VELOCITY_INDEX, strict=True):
        F[pos, vel] = dt_s
    return F


def cv_transition(x: FloatArray, dt_s: float) -> FloatArray:
    """Propagate CV state(s) (6,) or (N, 6) by ``dt_s`` seconds (usable as a UKF ``fx``)."""
    return np.asarray(x, dtype=float) @ cv_transition_matrix(dt_s).T


def cv_process_noise(
    dt_s: float, *, accel_psd_m2ps3: float, vertical_accel_psd_m2ps3: float
) -> FloatArray:
    """Process noise covariance Q (6, 6) of the CV model over ``dt_s`` (see module docstring)."""
    Q = np.zeros((CV_DIM, CV_DIM))
    psds = (accel_psd_m2ps3, accel_psd_m2ps3, vertical_accel_psd_m2ps3)
    for pos, vel, psd in zip(CV_POSITION_INDEX, CV_VELOCITY_INDEX, psds, strict=True):
        _add_white_accel(Q, pos, vel, dt_s, psd)
    return Q


def selection_matrix(index: tuple[int, ...], dim_x: int) -> FloatArray:
    """Measurement matrix H (len(index), dim_x) that picks the state elements ``index``."""
    H = np.zeros((len(index), dim_x))
    H[np.arange(len(index)), index] = 1.0
    return H
