"""The "ukf-batched" filter bank: the "ukf" maths for all tracks at once in numpy, no filterpy.

Pure core: no Zenoh, no clock, no I/O; every call takes the simulated time ``t_s``.

Why: one filterpy ``UnscentedKalmanFilter`` predict + update costs hundreds of
microseconds of Python per track (a Python call per sigma point, small-matrix numpy
calls), and importing filterpy pulls scipy into every process (BENCHMARKS.md has the
figures). Here one tick predicts and
updates every track that has a measurement in a handful of numpy calls over arrays of
shape (tracks, 15, 7), so the cost of an agent's tracking grows slowly with the number
of tracks. Importing this module imports numpy, :mod:`uav_agent.motion` and
:mod:`uav_agent.tracking.types`, never filterpy or scipy.

The filter is filterpy's, step by step (filterpy 2.0 ``UnscentedKalmanFilter`` with
``MerweScaledSigmaPoints(n=7, alpha=1e-3, beta=2, kappa=0)``), on the CT model of
:mod:`uav_agent.motion` (state ``[x, y, vx, vy, omega, z, vz]``):

* sigma points: ``lambda = alpha^2 (n + kappa) - n``; ``U`` the upper Cholesky factor
  of ``(n + lambda) P`` (scipy's ``cholesky``: LAPACK ``potrf`` on the upper triangle;
  here numpy's ``cholesky(upper=True)``, the same routine);
  ``chi_0 = x``, ``chi_{1+k} = x + U[k]``, ``chi_{1+n+k} = x - U[k]``; weights
  ``Wm_0 = lambda / (n + lambda)``, ``Wc_0 = Wm_0 + 1 - alpha^2 + beta``, all others
  ``1 / (2 (n + lambda))``.
* predict over ``dt`` (per track): ``chi_f = f(chi, dt)`` (the exact CT turn, the same
  formulas as ``ct_transition`` on one state), ``x = sum Wm chi_f``,
  ``P = sum Wc (chi_f - x)(chi_f - x)^T + Q(dt)`` (``ct_process_noise``).
* update with ``z`` (3,) of one kind (position selects ``x, y, z``; velocity selects
  ``vx, vy, vz``): filterpy regenerates the sigma points from the predicted ``(x, P)``
  at the end of ``predict`` and its ``update`` uses those, so here ``chi`` are the sigma
  points of the predicted state; ``chi_h = h(chi)``, ``zp = sum Wm chi_h``,
  ``S = sum Wc (chi_h - zp)(chi_h - zp)^T + R``, ``Pxz = sum Wc (chi - x)(chi_h - zp)^T``,
  ``K = Pxz S^-1`` (``inv``, as filterpy), ``x += K (z - zp)``, ``P -= K S K^T``.
* gating, re-initialisation, out-of-order and timeout rules: exactly those of
  :class:`uav_agent.tracking.Track` (read the package docstring): the gate compares
  ``y^T S^-1 y`` with ``y = z - H x_prior``, ``S = H P_prior H^T + R`` against the
  chi-square 3-dof quantile; a rejection leaves the track as it was; the
  ``max_consecutive_rejections``-th rejection in a row re-initialises from the fix.

Every track is predicted before each of its updates, also when ``dt = 0``, because
filterpy does that too and a zero-``dt`` unscented transform is not bit-for-bit a no-op.
Each step keeps filterpy's order of floating-point operations (the same LAPACK routine
for the Cholesky factor, BLAS on C-ordered arrays for the weighted means, the cross
variance summed point by point, ``Q`` from Python's ``**``), and on the machine of
BENCHMARKS.md (numpy 2.4, OpenBLAS 0.3.31) the states equal filterpy's to the last bit
over long runs. The tests require ``np.allclose`` only: another BLAS build may sum in
another order, and with ``alpha = 1e-3`` the centre weight (about ``-1e6``) amplifies
such rounding to ~1e-10 relative.

API:

* :func:`sigma_points`, :func:`unscented_transform`, :func:`ct_transition_per_track`,
  :func:`ct_process_noise_per_track`, :func:`ukf_predict`, :func:`ukf_update`: the maths
  on stacks ``x (m, 7)``, ``P (m, 7, 7)`` with a per-track ``dt (m,)``.
* :class:`BatchedUkf`: the state of many tracks in arrays ``x (cap, 7)``,
  ``P (cap, 7, 7)``, ``t_s (cap,)`` indexed by slot; :meth:`BatchedUkf.predict_to` and
  :meth:`BatchedUkf.update` are filterpy's ``predict`` and ``update`` for the tracks in
  ``slots``; :meth:`BatchedUkf.step` is :class:`~uav_agent.tracking.Track`'s gated update.
  It is a :class:`~uav_agent.tracking.bank.FilterBank`: ``make_tracker("ukf-batched")``
  (or the agent's ``filter_name = "ukf-batched"``) puts a
  :class:`~uav_agent.tracking.tracker.Tracker` over one.
"""

from __future__ import annotations

import functools
import logging
import math
from collections.abc import Sequence
from contextlib import nullcontext
from typing import Final, Literal, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uav_agent.motion import CT_DIM, CT_OMEGA_INDEX, CT_POSITION_INDEX, CT_VELOCITY_INDEX
from uav_agent.tracking.types import (
    UKF_ALPHA,
    UKF_BETA,
    UKF_KAPPA,
    FilterName,
    Kind,
    Outcome,
    StraightState,
    TrackEstimate,
    TrackingConfig,
)

__all__ = [
    "N_SIGMAS",
    "STEP_OUTCOMES",
    "WC",
    "WM",
    "BatchedUkf",
    "chi2_3dof_quantile",
    "ct_process_noise_per_track",
    "ct_transition_per_track",
    "merwe_weights",
    "sigma_points",
    "ukf_predict",
    "ukf_update",
    "unscented_transform",
]

logger = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

N_SIGMAS: Final = 2 * CT_DIM + 1

_POSITION: Final = np.array(CT_POSITION_INDEX, dtype=np.intp)
_VELOCITY: Final = np.array(CT_VELOCITY_INDEX, dtype=np.intp)
_SELECT: Final = {Kind.POSITION: _POSITION, Kind.VELOCITY: _VELOCITY}
_KIND_COLUMN: Final = {Kind.POSITION: 0, Kind.VELOCITY: 1}
# Per kind column (0 position, 1 velocity): the three states it measures.
_SELECT_BY_COLUMN: Final = np.stack([_POSITION, _VELOCITY])
_KIND_BY_COLUMN: Final = (Kind.POSITION, Kind.VELOCITY)
# Position then velocity: the order of TrackEstimate.P.
_ESTIMATE: Final = np.concatenate([_POSITION, _VELOCITY])

# What BatchedUkf.step returns per measurement, as indices into this tuple.
STEP_OUTCOMES: Final = (
    Outcome.ACCEPTED,
    Outcome.REINITIALISED,
    Outcome.REJECTED_GATE,
    Outcome.REJECTED_OUT_OF_ORDER,
)
_ACCEPTED, _REINITIALISED, _REJECTED_GATE, _REJECTED_OUT_OF_ORDER = range(4)


def merwe_weights(
    n: int, alpha: float, beta: float, kappa: float
) -> tuple[float, FloatArray, FloatArray]:
    """Return ``(lambda, Wm, Wc)`` of Van der Merwe's scaled sigma points.

    The same float operations as filterpy's ``MerweScaledSigmaPoints._compute_weights``.
    """
    lambda_ = alpha**2 * (n + kappa) - n
    c = 0.5 / (n + lambda_)
    Wc = np.full(2 * n + 1, c)
    Wm = np.full(2 * n + 1, c)
    Wc[0] = lambda_ / (n + lambda_) + (1 - alpha**2 + beta)
    Wm[0] = lambda_ / (n + lambda_)
    Wm.flags.writeable = False
    Wc.flags.writeable = False
    return lambda_, Wm, Wc


_LAMBDA, WM, WC = merwe_weights(CT_DIM, UKF_ALPHA, UKF_BETA, UKF_KAPPA)
_WC_COLUMN: Final = WC[:, np.newaxis]
_WC_OUTER: Final = WC[:, np.newaxis, np.newaxis]
_SIGMA_AXIS: Final = np.arange(N_SIGMAS)[np.newaxis, :, np.newaxis]


def chi2_3dof_quantile(probability: float) -> float:
    """Quantile of the chi-square distribution with 3 degrees of freedom (no scipy).

    ``TrackingConfig.gate_threshold`` uses ``scipy.stats.chi2.ppf``; this agrees with it
    to a few ulp (the tests check it), so a gate decision can differ only for a squared
    distance within ~1e-15 relative of the threshold.

    Args:
        probability: ``0 < p <= 1``; 1 returns ``inf`` (gating disabled).
    """
    if not (0.0 < probability <= 1.0):
        raise ValueError(f"probability must satisfy 0 < p <= 1, got {probability!r}")
    if probability == 1.0:
        return math.inf
    # With s = sqrt(x/2): cdf = erf(s) - sqrt(2x/pi) e^{-x/2}, sf = erfc(s) + sqrt(2x/pi) e^{-x/2},
    # pdf = sqrt(x/(2 pi)) e^{-x/2}. Newton on the smaller tail (no cancellation there
    # except the cdf at tiny x, where the series of the lower incomplete gamma is used).
    upper = probability > 0.5
    target = 1.0 - probability if upper else probability

    def tail(x: float) -> float:
        if upper:
            return math.erfc(math.sqrt(0.5 * x)) + math.sqrt(2.0 * x / math.pi) * math.exp(-0.5 * x)
        y = 0.5 * x
        if y < 2.5:  # P(3/2, y) = y^{3/2} e^{-y} / Gamma(5/2) * sum y^k / ((5/2)...(3/2+k))
            term, total, k = 1.0, 1.0, 0
            while term > 1e-17 * total:
                k += 1
                term *= y / (1.5 + k)
                total += term
            return float(y**1.5 * math.exp(-y) / math.gamma(2.5) * total)
        return math.erf(math.sqrt(y)) - math.sqrt(2.0 * x / math.pi) * math.exp(-y)

    # Wilson-Hilferty start, then Newton steps on the tail (tail' = -+ pdf).
    z = math.sqrt(2.0) * _normal_quantile_over_sqrt2(probability)
    x = max(3.0 * (1.0 - 2.0 / 27.0 + z * math.sqrt(2.0 / 27.0)) ** 3, 1e-8)
    for _ in range(100):
        pdf = math.sqrt(x / (2.0 * math.pi)) * math.exp(-0.5 * x)
        step = (tail(x) - target) / pdf * (1.0 if upper else -1.0)
        x_new = max(x + step, 0.5 * x)
        if abs(x_new - x) <= 4e-16 * x:
            return x_new
        x = x_new
    return x


def _normal_quantile_over_sqrt2(p: float) -> float:
    """A start value for Newton: the standard normal quantile of p over sqrt(2), by bisection."""
    lo, hi = -10.0, 10.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if 0.5 * math.erfc(-mid) < p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


# ------------------------------------------------------------------- the maths


def _upper_cholesky(A: FloatArray) -> FloatArray:
    """Upper Cholesky factors ``U`` (``U^T U = A``) of a stack ``A``, from its upper triangle.

    filterpy's sigma points use ``scipy.linalg.cholesky`` (LAPACK ``potrf`` with
    ``uplo='U'``); numpy >= 2.0 runs the same routine with ``upper=True`` and gives the
    same bits. Older numpy: the transpose of the lower factor of ``A^T`` (same triangle,
    a different summation order, so equal to ~1 ulp).
    """
    if _NUMPY_HAS_UPPER_CHOLESKY:
        U = np.linalg.cholesky(A, upper=True)  # type: ignore[call-arg,unused-ignore]
        return cast(FloatArray, U)
    return np.swapaxes(np.linalg.cholesky(np.swapaxes(A, -1, -2)), -1, -2)


_NUMPY_HAS_UPPER_CHOLESKY: Final = int(np.__version__.split(".")[0]) >= 2


def sigma_points(x: FloatArray, P: FloatArray) -> FloatArray:
    """Merwe scaled sigma points (m, 15, 7) of states ``x`` (m, 7), covariances ``P`` (m, 7, 7).

    Raises:
        numpy.linalg.LinAlgError: a covariance is not positive definite (filterpy's
            scipy Cholesky fails on the same matrices).
    """
    U = _upper_cholesky((_LAMBDA + CT_DIM) * P)
    m = x.shape[0]
    sigmas = np.empty((m, N_SIGMAS, CT_DIM))
    sigmas[:, 0] = x
    sigmas[:, 1 : CT_DIM + 1] = x[:, np.newaxis, :] + U
    sigmas[:, CT_DIM + 1 :] = x[:, np.newaxis, :] - U
    return sigmas


def unscented_transform(
    sigmas: FloatArray, noise_cov: FloatArray | None = None
) -> tuple[FloatArray, FloatArray]:
    """Weighted mean (m, d) and covariance (m, d, d) of sigma points (m, 15, d), + noise."""
    mean = WM @ sigmas
    y = sigmas - mean[:, np.newaxis, :]
    cov = np.swapaxes(y, -1, -2) @ (_WC_COLUMN * y)
    if noise_cov is not None:
        cov += noise_cov
    return mean, cov


def ct_transition_per_track(
    x: FloatArray, dt_s: FloatArray, *, formula: Literal["point", "stack"] = "point"
) -> FloatArray:
    """Propagate CT states (m, k, 7) by a time step per track ``dt_s`` (m,), s.

    :func:`uav_agent.motion.ct_transition` has two spellings of the same turn, equal to
    the last few bits: on one state ``sin(a)/a`` guarded at ``a == 0`` (``"point"``:
    filterpy's ``predict`` calls it once per sigma point), on a stack ``np.sinc``
    (``"stack"``: ``Track.predict_at`` propagates all sigma points in one call). Both are
    applied here elementwise, ``dt`` broadcast over the ``k`` states of each track.
    """
    dt = np.asarray(dt_s, dtype=float)[:, np.newaxis]
    px, py, vx, vy, omega, pz, vz = (x[..., k] for k in range(CT_DIM))
    a = omega * dt
    if formula == "point":
        sin_a, cos_a = np.sin(a), np.cos(a)
        half = 0.5 * a
        straight = a == 0.0
        # the guard only where a sigma point flies straight (a step nearly never meets one)
        any_straight = bool(straight.any())
        with np.errstate(invalid="ignore", divide="ignore") if any_straight else nullcontext():
            sinc_half = np.sin(half) / half
            s = dt * sin_a / a
            c = dt * half * sinc_half * sinc_half
        if any_straight:
            s = np.where(straight, dt, s)
            c = np.where(straight, 0.0, c)
    else:
        s = dt * np.sinc(a / np.pi)
        c = dt * 0.5 * a * np.sinc(a / (2.0 * np.pi)) ** 2
        cos_a, sin_a = np.cos(a), np.sin(a)
    out = np.empty_like(x)
    out[..., 0] = px + s * vx + c * vy
    out[..., 1] = py + s * vy - c * vx
    out[..., 2] = cos_a * vx + sin_a * vy
    out[..., 3] = -sin_a * vx + cos_a * vy
    out[..., 4] = omega
    out[..., 5] = pz + vz * dt
    out[..., 6] = vz
    return out


def _flat(pairs: Sequence[tuple[int, int]]) -> IntArray:
    return np.array([i * CT_DIM + j for i, j in pairs], dtype=np.intp)


# Where each term of ct_process_noise goes in a flattened Q (7*7), per power of |dt|.
_Q_T3: Final = _flat([(0, 0), (1, 1), (5, 5)])
_Q_T2: Final = _flat([(0, 2), (2, 0), (1, 3), (3, 1), (5, 6), (6, 5)])
_Q_T1: Final = _flat([(2, 2), (3, 3), (6, 6), (CT_OMEGA_INDEX, CT_OMEGA_INDEX)])


@functools.cache
def _q_psds(config: TrackingConfig) -> tuple[FloatArray, FloatArray, FloatArray]:
    a, v = config.accel_psd_m2ps3, config.vertical_accel_psd_m2ps3
    return (
        np.array([a, a, v]),
        np.array([a, a, a, a, v, v]),
        np.array([a, a, v, config.turn_rate_psd_rad2ps3]),
    )


def ct_process_noise_per_track(dt_s: FloatArray, config: TrackingConfig) -> FloatArray:
    """Process noise Q (m, 7, 7) over ``dt_s`` (m,): ``ct_process_noise`` per track."""
    t = np.abs(np.asarray(dt_s, dtype=float))
    # Python's float ** k (C pow, as in ct_process_noise) and numpy's t ** k differ in
    # the last bit for a few % of values; two lists of m floats cost a few us.
    t_list = t.tolist()
    t2 = np.array([v**2 for v in t_list])[:, np.newaxis]
    t3 = np.array([v**3 for v in t_list])[:, np.newaxis]
    psd3, psd2, psd1 = _q_psds(config)
    Q = np.zeros((t.shape[0], CT_DIM * CT_DIM))
    # The same operations as ct_process_noise: psd * t**3 / 3.0, psd * t**2 / 2.0, psd * t.
    Q[:, _Q_T3] = psd3 * t3 / 3.0
    Q[:, _Q_T2] = psd2 * t2 / 2.0
    Q[:, _Q_T1] = psd1 * t[:, np.newaxis]
    return Q.reshape(-1, CT_DIM, CT_DIM)


def ukf_predict(
    x: FloatArray,
    P: FloatArray,
    dt_s: FloatArray,
    config: TrackingConfig,
    *,
    formula: Literal["point", "stack"] = "point",
) -> tuple[FloatArray, FloatArray]:
    """filterpy's ``predict(dt)`` for every track: the prior ``(x (m, 7), P (m, 7, 7))``.

    ``formula="stack"`` is ``Track.predict_at`` instead (see :func:`ct_transition_per_track`).
    """
    sigmas_f = ct_transition_per_track(sigma_points(x, P), dt_s, formula=formula)
    return unscented_transform(sigmas_f, ct_process_noise_per_track(dt_s, config))


def ukf_update(
    x: FloatArray, P: FloatArray, z: FloatArray, R: FloatArray, kind: Kind
) -> tuple[FloatArray, FloatArray]:
    """filterpy's ``update(z, R, hx)`` after a ``predict``: the posterior ``(x, P)``.

    Args:
        x, P: the predicted states (m, 7) and covariances (m, 7, 7).
        z: measurements (m, 3) of ``kind`` (position m or velocity m/s, ENU).
        R: their noise covariances (m, 3, 3).
        kind: which three states ``z`` measures.
    """
    return _ukf_update_rows(x, P, z, R, np.broadcast_to(_SELECT[kind], (x.shape[0], 3)))


def _ukf_update_rows(
    x: FloatArray, P: FloatArray, z: FloatArray, R: FloatArray, select: IntArray
) -> tuple[FloatArray, FloatArray]:
    """:func:`ukf_update` with the measured states chosen per row: ``select`` (m, 3)."""
    m = x.shape[0]
    sigmas_f = sigma_points(x, P)  # what filterpy's predict leaves in sigmas_f
    # A new C-ordered array: BLAS then sums in filterpy's order (the ~-1e6 centre weight
    # makes the weighted mean of ~1e3 m positions sensitive to it at the 1e-7 m level).
    rows = np.arange(m)[:, np.newaxis, np.newaxis]
    sigmas_h = sigmas_f[rows, _SIGMA_AXIS, select[:, np.newaxis, :]]
    zp, S = unscented_transform(sigmas_h, R)
    SI = np.linalg.inv(S)
    dx = sigmas_f - x[:, np.newaxis, :]
    dz = sigmas_h - zp[:, np.newaxis, :]
    # filterpy's cross_variance: Pxz += Wc[i] * outer(dx_i, dz_i), in order of i; a sum
    # over a non-innermost axis adds in that order too (no pairwise summation).
    Pxz = (_WC_OUTER * (dx[:, :, :, np.newaxis] * dz[:, :, np.newaxis, :])).sum(axis=1)
    K = Pxz @ SI
    y = z - zp
    x_new = x + (K @ y[..., np.newaxis])[..., 0]
    P_new = P - K @ (S @ np.swapaxes(K, -1, -2))
    return x_new, P_new


# ------------------------------------------------------------------- the filter bank


class BatchedUkf:
    """CT-UKF states of many tracks in arrays indexed by slot (see the module docstring).

    Attributes (one row per slot; rows of free slots are meaningless):
        x: states (capacity, 7), order of :mod:`uav_agent.motion`.
        P: covariances (capacity, 7, 7).
        t_s: time of each state, s.
        last_data_t_s: time of the newest accepted or re-initialising measurement, s.
        rejections: gate rejections in a row (capacity, 2), column 0 position, 1 velocity.
        last_mahalanobis2: squared Mahalanobis distance of the last gated measurement.

    Methods taking ``slots`` act on those tracks together; a slot may appear only once
    per call (its measurements in one call are independent of each other).

    Args:
        config: noise and gating parameters; ``TrackingConfig()`` by default.
        capacity: initial number of rows (grows by doubling).
    """

    def __init__(self, config: TrackingConfig | None = None, *, capacity: int = 16) -> None:
        self.config = config if config is not None else TrackingConfig()
        self.gate_threshold = chi2_3dof_quantile(self.config.gate_probability)
        c = self.config
        self._initial_velocity_P = c.initial_velocity_P
        self._initial_omega_var = c.initial_turn_rate_sigma_radps**2
        capacity = max(int(capacity), 1)
        self.x = np.zeros((capacity, CT_DIM))
        self.P = np.zeros((capacity, CT_DIM, CT_DIM))
        self.t_s = np.zeros(capacity)
        self.last_data_t_s = np.zeros(capacity)
        self.rejections = np.zeros((capacity, 2), dtype=np.intp)
        self.last_mahalanobis2 = np.zeros(capacity)
        self._free = list(range(capacity - 1, -1, -1))
        self._live = np.zeros(capacity, dtype=bool)

    def __len__(self) -> int:
        return int(self._live.sum())

    @property
    def live_slots(self) -> IntArray:
        """The slots in use, ascending."""
        return np.flatnonzero(self._live)

    def _grow(self) -> None:
        old = self.x.shape[0]
        new = 2 * old
        for name in ("x", "P", "t_s", "last_data_t_s", "rejections", "last_mahalanobis2"):
            a = getattr(self, name)
            b = np.zeros((new, *a.shape[1:]), dtype=a.dtype)
            b[:old] = a
            setattr(self, name, b)
        live = np.zeros(new, dtype=bool)
        live[:old] = self._live
        self._live = live
        self._free.extend(range(new - 1, old - 1, -1))

    def add(self, x: ArrayLike, P: ArrayLike, t_s: float) -> int:
        """Start a track with state ``x`` (7,), covariance ``P`` (7, 7) at ``t_s``; its slot."""
        if not self._free:
            self._grow()
        slot = self._free.pop()
        self.x[slot] = x
        self.P[slot] = P
        self.t_s[slot] = self.last_data_t_s[slot] = t_s
        self.rejections[slot] = 0
        self.last_mahalanobis2[slot] = 0.0
        self._live[slot] = True
        return slot

    def add_from_fix(
        self, t_s: float, p_m: FloatArray, R: FloatArray, v_mps: FloatArray, P_v: FloatArray
    ) -> int:
        """Start a track from a position fix, as ``Track`` does; return its slot.

        Args:
            t_s: time of the fix, s.
            p_m: position (3,) ENU m, with noise ``R`` (3, 3) m^2.
            v_mps: initial velocity (3,) m/s (zeros if unknown), covariance ``P_v`` (3, 3).
        """
        x = np.zeros(CT_DIM)
        P = np.zeros((CT_DIM, CT_DIM))
        x[_POSITION] = p_m
        x[_VELOCITY] = v_mps
        P[np.ix_(_POSITION, _POSITION)] = R
        P[np.ix_(_VELOCITY, _VELOCITY)] = P_v
        P[CT_OMEGA_INDEX, CT_OMEGA_INDEX] = self._initial_omega_var
        return self.add(x, P, t_s)

    def remove(self, slots: Sequence[int] | IntArray) -> None:
        """Free the slots (their tracks are dropped)."""
        for slot in np.asarray(slots, dtype=np.intp).tolist():
            if not self._live[slot]:
                raise ValueError(f"slot {slot} is not in use")
            self._live[slot] = False
            self._free.append(slot)

    def _slots(self, slots: Sequence[int] | IntArray) -> IntArray:
        s = np.asarray(slots, dtype=np.intp).reshape(-1)
        if not self._live[s].all():
            raise ValueError(f"slots not in use: {s[~self._live[s]].tolist()}")
        if np.unique(s).size != s.size:
            raise ValueError("a slot may appear only once per call")
        return s

    # ------------------------------------------------------------ filterpy's steps

    def predict_to(self, slots: Sequence[int] | IntArray, t_s: ArrayLike) -> None:
        """filterpy ``predict`` of each track in ``slots`` to its time ``t_s`` (mutates)."""
        s = self._slots(slots)
        t = np.broadcast_to(np.asarray(t_s, dtype=float), s.shape)
        self.x[s], self.P[s] = ukf_predict(self.x[s], self.P[s], t - self.t_s[s], self.config)
        self.t_s[s] = t

    def update(
        self, slots: Sequence[int] | IntArray, z: ArrayLike, R: ArrayLike, kind: Kind
    ) -> None:
        """filterpy ``update`` (no gate) of each track in ``slots``; call :meth:`predict_to` first.

        Args:
            z: measurements (m, 3) of ``kind``.
            R: noise (3, 3) for all or (m, 3, 3) per measurement.
        """
        s = self._slots(slots)
        z_arr = np.asarray(z, dtype=float).reshape(s.size, 3)
        R_arr = np.broadcast_to(np.asarray(R, dtype=float), (s.size, 3, 3))
        self.x[s], self.P[s] = ukf_update(self.x[s], self.P[s], z_arr, R_arr, kind)

    def peek(self, slots: Sequence[int] | IntArray, t_s: float) -> tuple[FloatArray, FloatArray]:
        """The tracks' ``(x, P)`` at ``t_s`` without mutating (``Track.predict_at``'s rule).

        A track whose state is at ``t_s`` already is returned as it is; the others are
        predicted by ``t_s - t`` (no regeneration of the sigma points afterwards).
        """
        s = np.asarray(slots, dtype=np.intp).reshape(-1)
        x, P = self.x[s], self.P[s]
        moved = self.t_s[s] != t_s
        if moved.any():
            x[moved], P[moved] = ukf_predict(
                x[moved], P[moved], t_s - self.t_s[s[moved]], self.config, formula="stack"
            )
        return x, P

    # ---------------------------------------------------------- Track's gated update

    def step(
        self,
        slots: Sequence[int] | IntArray,
        t_s: ArrayLike,
        z: ArrayLike,
        R: ArrayLike,
        kind: Kind,
    ) -> IntArray:
        """Gated update of each track in ``slots`` by one measurement, as ``Track._update``.

        Predict to the measurement's time (also for ``dt = 0``), test the gate against
        the prediction, then accept (update), reject (the track stays as it was) or
        re-initialise. Measurements older than the track are rejected as out of order.
        Non-finite inputs are the caller's to refuse.

        Args:
            slots: tracks (m,), each at most once.
            t_s: measurement times (m,) or one time, s.
            z: measurements (m, 3) of ``kind``.
            R: noise (3, 3) for all or (m, 3, 3) per measurement.
            kind: position or velocity.

        Returns:
            Per measurement an index into :data:`STEP_OUTCOMES`.
        """
        s_all = self._slots(slots)
        m = s_all.size
        t_all = np.broadcast_to(np.asarray(t_s, dtype=float), (m,))
        z_all = np.asarray(z, dtype=float).reshape(m, 3)
        R_all = np.broadcast_to(np.asarray(R, dtype=float), (m, 3, 3))
        return self._step(s_all, t_all, z_all, R_all, np.full(m, _KIND_COLUMN[kind], np.intp))

    def _step(
        self,
        s_all: IntArray,
        t_all: FloatArray,
        z_all: FloatArray,
        R_all: FloatArray,
        columns: IntArray,
    ) -> IntArray:
        """:meth:`step` on checked arrays: slots (m,) unique, t (m,), z (m, 3), R (m, 3, 3),
        and per measurement its kind as a column (m,): 0 position, 1 velocity.

        Positions and velocities go through one predict and one update together: every
        operation acts on each track's own rows, so a track's result is the one a call
        with its kind alone gives.
        """
        m = s_all.size
        in_order = t_all >= self.t_s[s_all]
        if not in_order.all():
            codes = np.full(m, _REJECTED_OUT_OF_ORDER, dtype=np.intp)
            codes[in_order] = self._step(
                s_all[in_order], t_all[in_order], z_all[in_order], R_all[in_order],
                columns[in_order],
            )  # fmt: skip
            return codes
        if m == 0:
            return np.zeros(0, dtype=np.intp)
        select = _SELECT_BY_COLUMN[columns]
        rows = np.arange(m)[:, np.newaxis]
        x_prior, P_prior = ukf_predict(
            self.x[s_all], self.P[s_all], t_all - self.t_s[s_all], self.config
        )
        y = z_all - x_prior[rows, select]
        S = P_prior[rows[:, :, np.newaxis], select[:, :, np.newaxis], select[:, np.newaxis, :]]
        S = S + R_all
        d2 = np.einsum("mi,mi->m", y, np.linalg.solve(S, y[..., np.newaxis])[..., 0])
        self.last_mahalanobis2[s_all] = d2
        rejected = d2 > self.gate_threshold
        result = np.full(m, _ACCEPTED, dtype=np.intp)
        if rejected.any():
            rej_slots, rej_columns = s_all[rejected], columns[rejected]
            self.rejections[rej_slots, rej_columns] += 1
            reinit = np.zeros_like(rejected)
            reinit[rejected] = (
                self.rejections[rej_slots, rej_columns] >= self.config.max_consecutive_rejections
            )
            result[rejected] = _REJECTED_GATE  # the track is left as it was
            for column, kind in enumerate(_KIND_BY_COLUMN):
                again = reinit & (columns == column)
                if again.any():
                    result[again] = _REINITIALISED
                    self._reinitialise(
                        s_all[again],
                        t_all[again],
                        z_all[again],
                        R_all[again],
                        kind,
                        x_prior[again],
                        P_prior[again],
                    )
            accepted = ~rejected
            if accepted.any():
                self._accept(
                    s_all[accepted],
                    t_all[accepted],
                    x_prior[accepted],
                    P_prior[accepted],
                    z_all[accepted],
                    R_all[accepted],
                    select[accepted],
                    columns[accepted],
                )
            return result
        self._accept(s_all, t_all, x_prior, P_prior, z_all, R_all, select, columns)
        return result

    def _accept(
        self,
        s: IntArray,
        t: FloatArray,
        x_prior: FloatArray,
        P_prior: FloatArray,
        z: FloatArray,
        R: FloatArray,
        select: IntArray,
        columns: IntArray,
    ) -> None:
        """The update of the tracks ``s`` whose measurements passed the gate."""
        self.x[s], self.P[s] = _ukf_update_rows(x_prior, P_prior, z, R, select)
        self.t_s[s] = self.last_data_t_s[s] = t
        self.rejections[s, columns] = 0

    def _reinitialise(
        self,
        s: IntArray,
        t: FloatArray,
        z: FloatArray,
        R: FloatArray,
        kind: Kind,
        x_prior: FloatArray,
        P_prior: FloatArray,
    ) -> None:
        """``Track._reinitialise`` for the tracks ``s``, predicted to ``t`` already."""
        m = s.size
        if kind is Kind.POSITION:
            x = np.zeros((m, CT_DIM))
            P = np.zeros((m, CT_DIM, CT_DIM))
            x[:, _POSITION] = z
            x[:, _VELOCITY] = x_prior[:, _VELOCITY]
            P[:, _POSITION[:, np.newaxis], _POSITION] = R
            P[:, _VELOCITY[:, np.newaxis], _VELOCITY] = self._initial_velocity_P
        else:
            x, P = x_prior.copy(), P_prior.copy()
            reset = [*CT_VELOCITY_INDEX, CT_OMEGA_INDEX]
            P[:, reset, :] = 0.0
            P[:, :, reset] = 0.0
            x[:, _VELOCITY] = z
            P[:, _VELOCITY[:, np.newaxis], _VELOCITY] = R
            x[:, CT_OMEGA_INDEX] = 0.0
        P[:, CT_OMEGA_INDEX, CT_OMEGA_INDEX] = self._initial_omega_var
        self.x[s], self.P[s] = x, P
        self.t_s[s] = self.last_data_t_s[s] = t
        self.rejections[s, _KIND_COLUMN[kind]] = 0

    # ------------------------------------------------------- the FilterBank protocol

    @property
    def filter_name(self) -> FilterName:
        """Always ``FilterName.UKF_BATCHED``."""
        return FilterName.UKF_BATCHED

    def add_track(
        self, t_s: float, p_m: FloatArray, R: FloatArray, v_mps: FloatArray, P_v: FloatArray
    ) -> int:
        """:meth:`add_from_fix` (the ``FilterBank`` name)."""
        return self.add_from_fix(t_s, p_m, R, v_mps, P_v)

    def remove_tracks(self, slots: Sequence[int]) -> None:
        """:meth:`remove` (the ``FilterBank`` name)."""
        self.remove(slots)

    def step_tracks(
        self,
        slots: IntArray,
        t_s: FloatArray,
        z: FloatArray,
        R: FloatArray,
        kinds: Sequence[Kind],
    ) -> list[Outcome]:
        """:meth:`step` on checked arrays, a kind per measurement, as outcomes."""
        columns = np.array([_KIND_COLUMN[k] for k in kinds], dtype=np.intp)
        return [STEP_OUTCOMES[code] for code in self._step(slots, t_s, z, R, columns).tolist()]

    def time_of(self, slot: int) -> float:
        return float(self.t_s[slot])

    def data_times(self, slots: Sequence[int]) -> FloatArray:
        return self.last_data_t_s[np.asarray(slots, dtype=np.intp)]

    def state_of(self, slot: int) -> tuple[FloatArray, FloatArray]:
        return self.x[slot].copy(), self.P[slot].copy()

    def mahalanobis2_of(self, slot: int) -> float:
        return float(self.last_mahalanobis2[slot])

    def straight_states(self, slots: Sequence[int], t_s: float) -> list[StraightState]:
        """Each track's (position, velocity) at ``t_s`` along its velocity (no sigma points)."""
        if not slots:
            return []
        s = np.asarray(slots, dtype=np.intp)
        x = self.x[s]
        v = x[:, _VELOCITY]
        p = x[:, _POSITION] + v * (t_s - self.t_s[s])[:, np.newaxis]
        return [
            (
                cast(tuple[float, float, float], tuple(pi)),
                cast(tuple[float, float, float], tuple(vi)),
            )
            for pi, vi in zip(p.tolist(), v.tolist(), strict=True)
        ]

    def estimates(self, slots: Sequence[int], t_s: float) -> list[TrackEstimate]:
        """Each track predicted to ``t_s`` (:meth:`peek`), as estimates."""
        if not slots:
            return []
        x, P = self.peek(np.asarray(slots, dtype=np.intp), t_s)
        P6 = P[:, _ESTIMATE[:, np.newaxis], _ESTIMATE]
        out: list[TrackEstimate] = []
        for i in range(len(slots)):
            v = x[i, _VELOCITY]
            out.append(
                TrackEstimate(
                    t_s=float(t_s),
                    p_m=x[i, _POSITION],
                    v_mps=v,
                    P=P6[i],
                    track_rad=float(math.atan2(v[0], v[1]) % (2.0 * math.pi)),
                    gs_mps=float(math.hypot(v[0], v[1])),
                    turn_rate_radps=float(x[i, CT_OMEGA_INDEX]),
                )
            )
        return out
