"""The paper's section 5.1 track-prediction experiment (UKF vs EKF), made honest.

Tong et al. (2023), section 5.1: "the initial position of the UAV is (-100, -200) m,
the sampling time is 1 s, a total of 60 samples", Gaussian process and measurement
noise, UKF and EKF compared in Figure 8 (trajectory, x/y error, combined error) and
Table 1. The paper does not state the trajectory, its speed, the noise levels, the
motion model or the number of runs, and its Table 1 reports an "integrated error"
(3.5 m / 7.0 m) smaller than both of its components (166 / 102 m and 362 / 142 m),
so it cannot be a combined RMSE. What is done here instead, all of it stated:

* Truth: a constant-speed, constant-rate turn from (-100, -200) m, northbound at
  ``--speed-mps`` (default 50 m/s), turning right at ``--turn-rate-dps`` (default
  3 deg/s, a standard-rate turn: 177 deg in 59 s), level at 1000 m, noise free; the
  choice is ours because the paper's is not given.
* Measurements at 1 s, 60 samples, Gaussian position noise ``--noise-m`` (default 30 m,
  1 sigma per horizontal axis; 5 m vertically), over ``--seeds`` Monte Carlo runs (seed
  ``s`` uses ``numpy.random.default_rng(s)``); every filter sees the same fixes.
* Two measurement paths:

  - ``plain``: the noisy ENU positions go straight to the filters.
  - ``adsb``: the noisy positions go through the agents' own ADS-B path: DF17
    airborne position frames, alternately even and odd, encoded by the transmitter's
    codec (``broadcaster.frames.encode_frame``: the origin's tangent plane around
    ``--origin`` -> WGS-84, feet), received by a :class:`uav_agent.reception.Receiver`
    (CRC, pyModeS 3 decode, CPR resolution: a global even/odd pair first, then local
    decoding against the previous fix; plausibility checks), its position reports
    back in the tangent plane. CPR (~5 m steps) and the 25-ft altitude code quantise
    the fixes; the first frame alone cannot be resolved, so tracks start at the second
    sample. The height is encoded as the barometric altitude.

* Filters: :func:`uav_agent.tracking.make_tracker` with "ukf", "ekf" and "kf" (one
  tracker per filter, fed the same fixes or reports), the default
  process noise of :class:`uav_agent.tracking.TrackingConfig`, measurement noise set to
  the simulated one (plus the CPR quantisation variance on the ADS-B path), gating off
  unless ``--gate-probability`` is given (so that the comparison is of filters, not gates).
* Errors: "filtered" is the estimate after the fix at each sample, "1-s prediction" the
  estimate predicted to the sample before its fix is used (from the second fix on);
  RMSE over all seeds and all samples that have an estimate; x is east (the paper's
  "longitude error"), y is north ("latitude error"), xy is ``sqrt(mean(ex^2 + ey^2))``.

Run ``uavsim filters --help`` (or ``python -m scenarios.experiments.filters --help``).
"""

from __future__ import annotations

import argparse
import logging
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Final

import numpy as np
from numpy.typing import NDArray

from broadcaster.frames import TransmittedState, encode_frame
from broadcaster.geo import GeoOrigin
from broadcaster.schedule import FrameKind
from uav_agent.motion import CT_POSITION_INDEX, ct_transition
from uav_agent.reception import PositionReport, Receiver
from uav_agent.tracking import FILTER_NAMES, TrackingConfig, make_tracker

__all__ = [
    "PAPER_TABLE_1",
    "PATHS",
    "ExperimentResult",
    "PathResult",
    "adsb_fixes",
    "format_report",
    "main",
    "paper_trajectory",
    "plot_figure_8",
    "run_experiment",
]

logger = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]

PATHS: Final = ("plain", "adsb")
NAMES: Final = tuple(name.value for name in FILTER_NAMES)  # "ukf", "ekf", "kf"
EXPERIMENT_ICAO: Final = 0x4840D6
EXPERIMENT_CALLSIGN: Final = "EXP51"
ALTITUDE_SIGMA_M: Final = 5.0
# Airborne CPR: latitude steps of 360/60/2^17 deg (even) are ~5.1 m; a decoded
# position lies within half a step, i.e. uniform with variance step^2/12 per axis.
CPR_QUANTISATION_VAR_M2: Final = (360.0 / 60.0 / 2**17 * 111_320.0) ** 2 / 12.0
ALTITUDE_QUANTISATION_VAR_M2: Final = (25.0 * 0.3048) ** 2 / 12.0

# Tong et al. 2023, Table 1 ("Error size (m)"): (latitude, longitude, integrated).
PAPER_TABLE_1: Final = {
    "ukf": (166.4777, 101.9416, 3.5274),
    "ekf": (362.3431, 141.5749, 6.9972),
}


def paper_trajectory(
    n_samples: int = 60,
    *,
    dt_s: float = 1.0,
    start_m: tuple[float, float] = (-100.0, -200.0),
    speed_mps: float = 50.0,
    turn_rate_radps: float = math.radians(3.0),
    initial_track_rad: float = 0.0,
    altitude_m: float = 1000.0,
) -> FloatArray:
    """True CT states (n_samples, 7) of a constant-speed turn, sampled every ``dt_s``.

    Args:
        n_samples: number of samples (>= 2).
        dt_s: sampling interval, s.
        start_m: initial (x east, y north), m.
        speed_mps: ground speed, m/s.
        turn_rate_radps: turn rate, rad/s, > 0 turns right.
        initial_track_rad: initial track clockwise from north, rad.
        altitude_m: constant height (z up), m.
    """
    x = np.array(
        [
            start_m[0],
            start_m[1],
            speed_mps * math.sin(initial_track_rad),
            speed_mps * math.cos(initial_track_rad),
            turn_rate_radps,
            altitude_m,
            0.0,
        ]
    )
    states = np.empty((n_samples, 7))
    for k in range(n_samples):
        states[k] = x
        x = ct_transition(x, dt_s)
    return states


def adsb_fixes(
    positions_m: FloatArray,
    *,
    origin: tuple[float, float, float],
    icao: int = EXPERIMENT_ICAO,
    dt_s: float = 1.0,
) -> FloatArray:
    """Send positions (n, 3) through DF17 frames and a Receiver; return the reports (n, 3).

    Frame ``k`` is even for even ``k`` and odd otherwise, heard at ``k * dt_s``. A row is
    NaN where the receiver gave no position report (the first frame waits for its CPR
    partner; a frame it rejects).

    Args:
        positions_m: (x east, y north) in the origin's tangent plane and altitude (n, 3), m.
        origin: (lat_deg, lon_deg, h_m) of the tangent plane.
        icao: the 24-bit address put in the frames.
        dt_s: time between frames, s.
    """
    geo = GeoOrigin(*origin)
    receiver = Receiver(geo)
    decoded = np.full(positions_m.shape, np.nan)
    for k, (x_m, y_m, alt_m) in enumerate(positions_m.tolist()):
        kind = FrameKind.POSITION_ODD if k % 2 == 1 else FrameKind.POSITION_EVEN
        state = TransmittedState(x_m, y_m, alt_m, 0.0, 0.0, 0.0)
        frame = encode_frame(kind, icao, EXPERIMENT_CALLSIGN, state, geo)
        report = receiver.receive(frame, k * dt_s)
        if isinstance(report, PositionReport):
            decoded[k] = (report.x_m, report.y_m, report.alt_m)
    rejected = receiver.stats.rejected
    if rejected:
        logger.warning("the receiver rejected %d frames: %s", sum(rejected.values()), rejected)
    return decoded


@dataclass(frozen=True)
class PathResult:
    """Errors of every filter on one measurement path.

    Attributes:
        path: "plain" or "adsb".
        times_s: sample times (n,), s.
        truth_m: true horizontal positions of seed 0 (n, 2), m.
        fixes_m: horizontal fixes of seed 0 (n, 2), m (NaN where none).
        estimates_m: per filter, filtered horizontal positions of seed 0 (n, 2), m.
        fix_err_m: fix minus truth (seeds, n, 2), m.
        filtered_err_m: per filter, filtered estimate minus truth (seeds, n, 2), m.
        predicted_err_m: per filter, 1-s prediction minus truth (seeds, n, 2), m.
        rejected: per filter, measurements refused by the gate, summed over seeds.
    """

    path: str
    times_s: FloatArray
    truth_m: FloatArray
    fixes_m: FloatArray
    estimates_m: dict[str, FloatArray]
    fix_err_m: FloatArray
    filtered_err_m: dict[str, FloatArray]
    predicted_err_m: dict[str, FloatArray]
    rejected: dict[str, int]


@dataclass(frozen=True)
class ExperimentResult:
    """All paths of one run, with its settings."""

    seeds: int
    noise_m: float
    speed_mps: float
    turn_rate_radps: float
    paths: dict[str, PathResult]
    elapsed_s: float


def rmse_m(err_m: FloatArray) -> tuple[float, float, float]:
    """RMSE ``(x, y, xy)`` of errors (..., 2), m, over the entries that are not NaN."""
    ex, ey = err_m[..., 0], err_m[..., 1]
    ok = np.isfinite(ex) & np.isfinite(ey)
    if not ok.any():
        return (math.nan, math.nan, math.nan)
    mx, my = float(np.mean(ex[ok] ** 2)), float(np.mean(ey[ok] ** 2))
    return (math.sqrt(mx), math.sqrt(my), math.sqrt(mx + my))


def _run_filter(
    filter_name: str, times_s: FloatArray, fixes_m: FloatArray, cfg: TrackingConfig
) -> tuple[FloatArray, FloatArray, int]:
    """Filtered and 1-s-predicted horizontal positions (n, 2) and the gate rejections.

    One tracker per run; a row of ``fixes_m`` that is not finite is a sample without a
    fix (the tracker coasts).
    """
    n = len(times_s)
    filtered = np.full((n, 2), np.nan)
    predicted = np.full((n, 2), np.nan)
    tracker = make_tracker(filter_name, config=cfg)
    icao = EXPERIMENT_ICAO
    rejected = 0
    for k in range(n):
        t_s = float(times_s[k])
        fix = fixes_m[k]
        if icao in tracker:
            predicted[k] = tracker.tracks[icao].predict_at(t_s).p_m[:2]
        if np.all(np.isfinite(fix)) and not tracker.update_position(icao, t_s, fix):
            rejected += 1
        if icao in tracker:
            filtered[k] = tracker.tracks[icao].predict_at(t_s).p_m[:2]
    return filtered, predicted, rejected


def run_experiment(
    *,
    seeds: int = 100,
    noise_m: float = 30.0,
    paths: Sequence[str] = PATHS,
    n_samples: int = 60,
    dt_s: float = 1.0,
    speed_mps: float = 50.0,
    turn_rate_radps: float = math.radians(3.0),
    origin: tuple[float, float, float] = (52.0, 4.4, 0.0),
    gate_probability: float = 1.0,
    config: TrackingConfig | None = None,
) -> ExperimentResult:
    """Run the Monte Carlo experiment (see the module docstring); pure apart from CPU time.

    Args:
        seeds: number of Monte Carlo runs (seeds 0 .. seeds-1).
        noise_m: 1-sigma horizontal position noise per axis, m.
        paths: any of "plain", "adsb".
        n_samples: samples per run.
        dt_s: sampling interval, s.
        speed_mps: ground speed of the turn, m/s.
        turn_rate_radps: turn rate, rad/s (> 0 right).
        origin: ENU origin (lat_deg, lon_deg, h_m) of the ADS-B path.
        gate_probability: innovation gate of the tracks (1 disables it).
        config: base tracking parameters; its measurement noise is overridden.
    """
    if seeds < 1:
        raise ValueError(f"seeds must be >= 1, got {seeds}")
    if not (math.isfinite(noise_m) and noise_m > 0):
        raise ValueError(f"noise_m must be finite and > 0, got {noise_m}")
    if n_samples < 2:
        raise ValueError(f"n_samples must be >= 2, got {n_samples}")
    for path in paths:
        if path not in PATHS:
            raise ValueError(f"unknown path {path!r}; allowed: {', '.join(PATHS)}")
    started = time.perf_counter()
    base = config if config is not None else TrackingConfig()
    truth = paper_trajectory(
        n_samples, dt_s=dt_s, speed_mps=speed_mps, turn_rate_radps=turn_rate_radps
    )
    truth_p = truth[:, list(CT_POSITION_INDEX)]
    times_s: FloatArray = np.arange(n_samples, dtype=np.float64) * dt_s
    sigma = np.array([noise_m, noise_m, ALTITUDE_SIGMA_M])

    results: dict[str, PathResult] = {}
    for path in paths:
        if path == "plain":
            h_var, v_var = noise_m**2, ALTITUDE_SIGMA_M**2
        else:
            h_var = noise_m**2 + CPR_QUANTISATION_VAR_M2
            v_var = ALTITUDE_SIGMA_M**2 + ALTITUDE_QUANTISATION_VAR_M2
        cfg = replace(
            base,
            position_sigma_m=math.sqrt(h_var),
            altitude_sigma_m=math.sqrt(v_var),
            gate_probability=gate_probability,
        )
        fix_err = np.empty((seeds, n_samples, 2))
        filtered_err = {name: np.empty((seeds, n_samples, 2)) for name in NAMES}
        predicted_err = {name: np.empty((seeds, n_samples, 2)) for name in NAMES}
        rejected = dict.fromkeys(NAMES, 0)
        estimates0: dict[str, FloatArray] = {}
        fixes0 = np.empty((n_samples, 2))
        for seed in range(seeds):
            rng = np.random.default_rng(seed)
            noisy = truth_p + rng.normal(0.0, 1.0, truth_p.shape) * sigma
            fixes = noisy if path == "plain" else adsb_fixes(noisy, origin=origin, dt_s=dt_s)
            fix_err[seed] = fixes[:, :2] - truth_p[:, :2]
            if seed == 0:
                fixes0 = fixes[:, :2].copy()
            for name in NAMES:
                filtered, predicted, n_rejected = _run_filter(name, times_s, fixes, cfg)
                filtered_err[name][seed] = filtered - truth_p[:, :2]
                predicted_err[name][seed] = predicted - truth_p[:, :2]
                rejected[name] += n_rejected
                if seed == 0:
                    estimates0[name] = filtered
        results[path] = PathResult(
            path=path,
            times_s=times_s,
            truth_m=truth_p[:, :2].copy(),
            fixes_m=fixes0,
            estimates_m=estimates0,
            fix_err_m=fix_err,
            filtered_err_m=filtered_err,
            predicted_err_m=predicted_err,
            rejected=rejected,
        )
    return ExperimentResult(
        seeds=seeds,
        noise_m=noise_m,
        speed_mps=speed_mps,
        turn_rate_radps=turn_rate_radps,
        paths=results,
        elapsed_s=time.perf_counter() - started,
    )


def _per_seed_xy_rmse(err_m: FloatArray) -> FloatArray:
    sq = err_m[..., 0] ** 2 + err_m[..., 1] ** 2
    out: FloatArray = np.sqrt(np.nanmean(sq, axis=1))
    return out


def format_report(result: ExperimentResult) -> str:
    """The RMSE tables, the UKF/EKF ratios and the paper's Table 1, as text."""
    lines = [
        "Tong et al. 2023, section 5.1, re-run: start (-100, -200) m, "
        f"{len(next(iter(result.paths.values())).times_s)} samples at 1 s, "
        f"constant turn {math.degrees(result.turn_rate_radps):.1f} deg/s right at "
        f"{result.speed_mps:.0f} m/s, position noise {result.noise_m:g} m (1 sigma/axis), "
        f"{result.seeds} seeds.",
        "x = east (paper: longitude error), y = north (paper: latitude error), "
        "xy = sqrt(mean(ex^2 + ey^2)).",
    ]
    for path, res in result.paths.items():
        lines += [
            "",
            f"path: {path}"
            + (" (ENU -> DF17 -> Receiver: pyModeS, CPR -> ENU)" if path == "adsb" else ""),
            f"{'estimate':<16}{'filter':<8}{'RMSE x (m)':>12}{'RMSE y (m)':>12}{'RMSE xy (m)':>13}",
        ]
        rx, ry, rxy = rmse_m(res.fix_err_m)
        lines.append(f"{'raw fixes':<16}{'-':<8}{rx:>12.2f}{ry:>12.2f}{rxy:>13.2f}")
        for label, errs in (
            ("filtered", res.filtered_err_m),
            ("1-s prediction", res.predicted_err_m),
        ):
            for name in NAMES:
                rx, ry, rxy = rmse_m(errs[name])
                lines.append(f"{label:<16}{name.upper():<8}{rx:>12.2f}{ry:>12.2f}{rxy:>13.2f}")
        for label, errs in (
            ("filtered", res.filtered_err_m),
            ("1-s prediction", res.predicted_err_m),
        ):
            u, e = rmse_m(errs["ukf"]), rmse_m(errs["ekf"])
            wins = int(np.sum(_per_seed_xy_rmse(errs["ukf"]) < _per_seed_xy_rmse(errs["ekf"])))
            lines.append(
                f"UKF/EKF {label}: x {u[0] / e[0]:.3f}, y {u[1] / e[1]:.3f}, "
                f"xy {u[2] / e[2]:.3f}; UKF better in {wins}/{result.seeds} seeds"
            )
        if any(res.rejected.values()):
            lines.append(f"gate rejections: {res.rejected}")
    (u_lat, u_lon, u_int), (e_lat, e_lon, e_int) = PAPER_TABLE_1["ukf"], PAPER_TABLE_1["ekf"]
    lines += [
        "",
        "paper Table 1 (m): latitude / longitude / integrated error",
        f"  UKF {u_lat:.4f} / {u_lon:.4f} / {u_int:.4f}",
        f"  EKF {e_lat:.4f} / {e_lon:.4f} / {e_int:.4f}",
        f"  UKF/EKF {u_lat / e_lat:.3f} / {u_lon / e_lon:.3f} / {u_int / e_int:.3f} "
        "(the paper says 46 %, 72 %, 50 %; its integrated error is below both components)",
        f"elapsed: {result.elapsed_s:.1f} s",
    ]
    return "\n".join(lines)


def _rms_over_seeds(err_m: FloatArray) -> FloatArray:
    """RMS over axis 0 of (seeds, n) errors, ignoring NaN; NaN where a column has none."""
    ok = np.isfinite(err_m)
    count = ok.sum(axis=0)
    total = np.where(ok, err_m, 0.0) ** 2
    with np.errstate(invalid="ignore", divide="ignore"):
        out: FloatArray = np.sqrt(total.sum(axis=0) / count)
    return out


def plot_figure_8(result: PathResult, out_dir: Path, *, noise_m: float) -> Path:
    """Draw the paper's Figure 8 for one path: (a) trajectories of seed 0, (b) RMS x and
    y error over time across seeds, (c) RMS combined error over time; return the PNG."""
    from matplotlib.figure import Figure

    colours = {"ukf": "tab:blue", "ekf": "tab:red", "kf": "tab:green"}
    fig = Figure(figsize=(15, 4.8), layout="constrained")
    ax_a, ax_b, ax_c = fig.subplots(1, 3)
    ax_a.plot(*result.truth_m.T, "k-", lw=2, label="truth")
    ax_a.plot(*result.fixes_m.T, ".", color="0.6", ms=4, label="fixes (seed 0)")
    for name, est in result.estimates_m.items():
        ax_a.plot(*est.T, "-", color=colours[name], lw=1.2, label=name.upper())
    ax_a.set(title="(a) trajectory, seed 0", xlabel="x east (m)", ylabel="y north (m)")
    ax_a.set_aspect("equal", adjustable="datalim")
    ax_a.legend(fontsize=8)
    t = result.times_s
    for name in ("ukf", "ekf", "kf"):
        err = result.filtered_err_m[name]
        rms_x, rms_y = _rms_over_seeds(err[..., 0]), _rms_over_seeds(err[..., 1])
        rms_xy = np.sqrt(rms_x**2 + rms_y**2)
        style = "-" if name != "kf" else ":"
        ax_b.plot(t, rms_x, style, color=colours[name], label=f"{name.upper()} x (east)")
        ax_b.plot(t, rms_y, "--", color=colours[name], label=f"{name.upper()} y (north)")
        ax_c.plot(t, rms_xy, style, color=colours[name], label=name.upper())
    seeds = len(result.fix_err_m)
    ax_b.set(
        title=f"(b) RMS x / y error over {seeds} seeds",
        xlabel="time (s)",
        ylabel="error (m)",
    )
    ax_c.set(
        title=f"(c) RMS combined error over {seeds} seeds",
        xlabel="time (s)",
        ylabel="error (m)",
    )
    for ax in (ax_b, ax_c):
        ax.axhline(noise_m, color="0.6", lw=0.8, ls="-.", label=f"noise {noise_m:g} m/axis")
        ax.set_ylim(bottom=0.0)
        ax.legend(fontsize=7, ncol=2)
    fig.suptitle(f"Section 5.1 re-run, path: {result.path}")
    out_dir.mkdir(parents=True, exist_ok=True)
    png = out_dir / f"figure8_{result.path}.png"
    fig.savefig(png, dpi=110)
    return png


def _origin(text: str) -> tuple[float, float, float]:
    try:
        parts = [float(p) for p in text.split(",")]
    except ValueError:
        parts = []
    if len(parts) not in (2, 3) or not (-90 <= parts[0] <= 90 and -180 <= parts[1] <= 180):
        raise argparse.ArgumentTypeError(
            f"--origin must be LAT,LON[,H] with -90 <= LAT <= 90, -180 <= LON <= 180; got {text!r}"
        )
    return (parts[0], parts[1], parts[2] if len(parts) == 3 else 0.0)


def _positive(kind: type[int] | type[float]) -> Callable[[str], float]:
    def parse(text: str) -> float:
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}") from None
        if not (math.isfinite(value) and value > 0):
            raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
        return value

    return parse


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="uavsim filters",
        description=(
            "Re-run the paper's section 5.1 experiment honestly: a UAV starting at "
            "(-100, -200) m flies a constant-speed turn, sampled every 1 s for 60 samples "
            "with Gaussian position noise; a coordinated-turn UKF (Merwe sigma points, "
            "alpha=1e-3, beta=2, kappa=0), a coordinated-turn EKF and a constant-velocity "
            "linear KF track it over many seeds. Prints RMSE in x, y and combined for each "
            "filter, the UKF/EKF ratios and the paper's Table 1, and draws Figure 8. Path "
            "'plain' feeds the noisy positions directly, path 'adsb' sends them through "
            "DF17 airborne position frames, pyModeS and CPR decoding first."
        ),
        epilog="The paper does not give its trajectory; the turn used here is our choice.",
    )
    parser.add_argument(
        "--seeds", type=_positive(int), default=100, help="Monte Carlo runs (default 100)"
    )
    parser.add_argument(
        "--noise-m",
        type=_positive(float),
        default=30.0,
        help="1-sigma horizontal position noise per axis, m (default 30)",
    )
    parser.add_argument(
        "--path",
        choices=(*PATHS, "both"),
        default="both",
        help="measurement path: plain fixes, the ADS-B frame path, or both (default both)",
    )
    parser.add_argument(
        "--speed-mps", type=_positive(float), default=50.0, help="ground speed (default 50)"
    )
    parser.add_argument(
        "--turn-rate-dps",
        type=float,
        default=3.0,
        help="turn rate in deg/s, > 0 turns right (default 3, a standard-rate turn)",
    )
    parser.add_argument(
        "--origin",
        type=_origin,
        default=(52.0, 4.4, 0.0),
        help="ENU origin LAT,LON[,H] for the ADS-B path (default 52.0,4.4,0)",
    )
    parser.add_argument(
        "--gate-probability",
        type=float,
        default=1.0,
        help="innovation gate probability of the tracks, 0 < p <= 1 (default 1 = off)",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("runs/filters_experiment"),
        help="directory for the Figure 8 PNGs (default runs/filters_experiment)",
    )
    parser.add_argument("--no-plots", action="store_true", help="do not draw the figures")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the experiment, print the report, draw the figures; return the exit code."""
    args = _parser().parse_args(argv)
    if not (0.0 < args.gate_probability <= 1.0):
        print(f"error: --gate-probability must satisfy 0 < p <= 1, got {args.gate_probability}")
        return 2
    paths = PATHS if args.path == "both" else (args.path,)
    result = run_experiment(
        seeds=int(args.seeds),
        noise_m=float(args.noise_m),
        paths=paths,
        speed_mps=float(args.speed_mps),
        turn_rate_radps=math.radians(args.turn_rate_dps),
        origin=args.origin,
        gate_probability=float(args.gate_probability),
    )
    print(format_report(result))
    if not args.no_plots:
        for res in result.paths.values():
            print(f"figure: {plot_figure_8(res, args.out, noise_m=result.noise_m)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
