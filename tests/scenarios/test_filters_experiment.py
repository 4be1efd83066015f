"""Tests of the section 5.1 experiment (few seeds, fast)."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from scenarios.experiments.filters import (
    PAPER_TABLE_1,
    adsb_fixes,
    main,
    paper_trajectory,
    rmse_m,
    run_experiment,
)

ROW = re.compile(r"^(filtered|1-s prediction)\s+(UKF|EKF|KF)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)$")


def _table(text: str) -> dict[tuple[str, str, str], tuple[float, float, float]]:
    """Rows of the printed report keyed by (path, estimate, filter)."""
    rows: dict[tuple[str, str, str], tuple[float, float, float]] = {}
    path = ""
    for line in text.splitlines():
        if line.startswith("path: "):
            path = line.split()[1]
        match = ROW.match(line)
        if match:
            est, name, x, y, xy = match.groups()
            rows[(path, est, name)] = (float(x), float(y), float(xy))
    return rows


def test_main_prints_every_row_and_the_ct_ukf_beats_the_cv_kf_on_the_turn(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["--seeds", "4", "--no-plots"]) == 0
    out = capsys.readouterr().out
    rows = _table(out)
    for path in ("plain", "adsb"):
        for est in ("filtered", "1-s prediction"):
            for name in ("UKF", "EKF", "KF"):
                assert (path, est, name) in rows, (path, est, name)
        for est in ("filtered", "1-s prediction"):
            ukf, kf = rows[(path, est, "UKF")], rows[(path, est, "KF")]
            assert ukf[2] < 0.6 * kf[2], (path, est, ukf, kf)
            # combined RMSE really is the root of the summed squares of its parts
            assert ukf[2] == pytest.approx(math.hypot(ukf[0], ukf[1]), abs=0.02)
    assert "UKF/EKF filtered: x " in out
    assert f"{PAPER_TABLE_1['ukf'][0]:.4f}" in out  # the paper's numbers are shown alongside


def test_filters_smooth_the_fixes_and_1s_prediction_is_worse_than_filtering() -> None:
    result = run_experiment(seeds=3, noise_m=30.0, paths=("plain",))
    res = result.paths["plain"]
    raw = rmse_m(res.fix_err_m)[2]
    for name in ("ukf", "ekf"):
        filtered = rmse_m(res.filtered_err_m[name])[2]
        predicted = rmse_m(res.predicted_err_m[name])[2]
        assert filtered < 0.8 * raw
        assert filtered < predicted


def test_main_draws_figure_8_for_each_path(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["--seeds", "2", "--out", str(tmp_path)]) == 0
    for path in ("plain", "adsb"):
        png = tmp_path / f"figure8_{path}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "figure:" in capsys.readouterr().out


def test_help_explains_the_options(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    text = " ".join(capsys.readouterr().out.split())  # undo argparse's line wrapping
    for option in ("--seeds", "--noise-m", "--out", "--no-plots", "--path"):
        assert option in text
    assert "(-100, -200)" in text


def test_bad_arguments_exit_with_code_2(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--seeds", "0"])
    assert exc.value.code == 2
    assert main(["--gate-probability", "2", "--no-plots", "--seeds", "1"]) == 2


def test_paper_trajectory_is_a_constant_speed_right_turn_from_the_papers_start() -> None:
    states = paper_trajectory()
    assert states.shape == (60, 7)
    assert states[0, :2].tolist() == [-100.0, -200.0]
    speeds = np.hypot(states[:, 2], states[:, 3])
    assert np.allclose(speeds, 50.0)
    track = np.degrees(np.arctan2(states[:, 2], states[:, 3])) % 360.0
    assert track[1] == pytest.approx(3.0)  # right turn: the track angle grows


def test_adsb_path_recovers_positions_to_cpr_accuracy() -> None:
    truth = paper_trajectory()[:, [0, 1, 5]]
    decoded = adsb_fixes(truth, origin=(52.0, 4.4, 0.0))
    assert np.all(np.isnan(decoded[0]))  # one frame alone cannot be resolved
    err = decoded[1:] - truth[1:]
    assert np.all(np.isfinite(err))
    assert np.max(np.abs(err[:, :2])) < 3.5  # half a CPR step (~2.6 m) plus ENU curvature
    assert np.max(np.abs(err[:, 2])) < 0.5 * 25 * 0.3048 + 0.5  # 25-ft altitude steps
    assert np.std(err[:, 0]) > 0.1  # really quantised, not passed through
