"""Outputs of one run: summary.json, CSV/JSONL/AVR logs, two PNGs, the terminal table.

:func:`write_outputs` writes a run directory::

    summary.json       scenarios.metrics.summarise(...), sorted keys, indent 2
    trajectories.csv   truth, see scenarios.record
    tracks.csv         every agent's track estimates (for replay and RMSE)
    events.jsonl       agent events
    adsb.log           every frame as timestamped AVR
    trajectories.png   top-down x/y (km), in the spirit of the paper's Figs. 9a-12a
    separation.png     separation against time per pair, as in Figs. 9b-12b
    report.html        one self-contained page: an animated replay, the table, the
                       plots (scenarios.html_report)

Plots draw on a :class:`matplotlib.figure.Figure` with an explicit Agg canvas:
no pyplot, no global backend switch, so importing this module (or plotting
from a runner thread) changes nothing for anyone else in the process.
matplotlib is imported inside the plotting functions to keep the import of
this module cheap for processes that only want :func:`format_table`.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from scenarios.metrics import TruthGrid, separation_series, truth_grid
from scenarios.record import (
    Record,
    jsonable,
    write_adsb_log,
    write_events_jsonl,
    write_tracks_csv,
    write_trajectories_csv,
)
from scenarios.summary_table import format_table

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "MAX_CIRCLE_PAIRS",
    "MAX_SEPARATION_PAIRS",
    "format_table",
    "plot_separation",
    "plot_trajectories",
    "write_outputs",
    "write_summary_json",
]

DPI = 120
MAX_SEPARATION_PAIRS = 12  # separation.png shows the closest pairs only, and says so
MAX_CIRCLE_PAIRS = 6  # protected circles for the closest pairs within 2 R
_CIRCLE_RANGE_R = 2.0
_BEST_LEGEND_POINTS = 50_000


def write_summary_json(path: str | Path, summary: Mapping[str, Any]) -> None:
    """Write ``summary`` as JSON with sorted keys and indent 2 (byte-stable for equal input)."""
    text = json.dumps(jsonable(dict(summary), 3), sort_keys=True, indent=2, allow_nan=False)
    Path(path).write_text(text + "\n", encoding="utf-8")


# --------------------------------------------------------------------------- plotting helpers


def _new_figure(width_in: float, height_in: float) -> Figure:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, path: str | Path) -> None:
    fig.savefig(path, dpi=DPI, metadata={"Software": None})


def _colours(n: int) -> list[Any]:
    from matplotlib import colormaps

    cmap = colormaps["tab10" if n <= 10 else "tab20"]
    return [cmap(i % cmap.N) for i in range(max(n, 1))]


def _grid(record: Record, grid: TruthGrid | None) -> TruthGrid:
    return grid if grid is not None else truth_grid(record.truth)


def _horizontal_m(scenario_dict: Mapping[str, Any], summary: Mapping[str, Any]) -> float:
    sep = summary.get("separation") or scenario_dict.get("separation") or {}
    return float(sep["horizontal_m"])


def _vertical_m(scenario_dict: Mapping[str, Any], summary: Mapping[str, Any]) -> float:
    sep = summary.get("separation") or scenario_dict.get("separation") or {}
    value = sep.get("vertical_m")
    return np.inf if value is None else float(value)


def _goal_xy(scenario_dict: Mapping[str, Any], aircraft_id: str) -> tuple[float, float] | None:
    for entry in scenario_dict.get("uavs") or []:
        if isinstance(entry, Mapping) and str(entry.get("id")) == aircraft_id:
            goal = entry.get("goal_m")
            if goal is not None and len(goal) >= 2:
                return float(goal[0]), float(goal[1])
    return None


def _position_at(grid: TruthGrid, column: int, t_s: float) -> tuple[float, float] | None:
    """Position (m) of aircraft ``column`` at ``t_s``, linear between recorded steps."""
    xy = grid.pos_m[:, column, 0:2]
    ok = np.isfinite(xy).all(axis=1)
    if not ok.any():
        return None
    t = grid.times_s[ok]
    return float(np.interp(t_s, t, xy[ok, 0])), float(np.interp(t_s, t, xy[ok, 1]))


def _legend_loc(points: int) -> Literal["best", "upper right"]:
    """``"best"`` costs time proportional to the points drawn (seconds for 600k);
    past that a fixed corner is good enough."""
    return "best" if points <= _BEST_LEGEND_POINTS else "upper right"


def _empty_axes(ax: Axes, message: str) -> None:
    ax.text(0.5, 0.5, message, ha="center", va="center", transform=ax.transAxes)
    ax.set_xticks([])
    ax.set_yticks([])


def _title(scenario_dict: Mapping[str, Any], summary: Mapping[str, Any], what: str) -> str:
    name = summary.get("scenario") or scenario_dict.get("name") or "scenario"
    min_sep = summary.get("min_separation_m")
    sep_text = "n/a" if min_sep is None else f"{min_sep / 1000.0:.3f} km"
    return f"{name}: {what}\nmin separation {sep_text}, LoS pairs {summary.get('los_count', 0)}"


# --------------------------------------------------------------------------- trajectories


def plot_trajectories(
    path: str | Path,
    scenario_dict: Mapping[str, Any],
    record: Record,
    summary: Mapping[str, Any],
    *,
    grid: TruthGrid | None = None,
) -> None:
    """Top-down trajectories in km, as in the paper's Figures 9a-12a.

    One line per aircraft (UAVs solid, intruders dashed), a circle at the start,
    a star at a UAV's goal (a square at an intruder's last position), a triangle
    where a resolution was commanded, and the protected circles (radius R) around
    both aircraft of the closest counted pair, and of up to
    :data:`MAX_CIRCLE_PAIRS` counted pairs that came within 2 R, at their time of
    closest approach, joined by a dotted line labelled with the distance.
    ``grid`` may pass the already built truth grid.
    """
    g = _grid(record, grid)
    r_m = _horizontal_m(scenario_dict, summary)
    fig = _new_figure(8.0, 8.0)
    ax = fig.add_subplot()
    ax.set_title(_title(scenario_dict, summary, "trajectories"))
    if not g.ids:
        _empty_axes(ax, "no truth recorded")
        _save(fig, path)
        return

    colours = _colours(len(g.ids))
    colour_of = dict(zip(g.ids, colours, strict=False))
    for j, aircraft_id in enumerate(g.ids):
        xy = g.pos_m[:, j, 0:2] / 1000.0
        xy = xy[np.isfinite(xy).all(axis=1)]
        if not len(xy):
            continue
        kind = g.kinds[j]
        c = colour_of[aircraft_id]
        style = "-" if kind == "uav" else "--"
        ax.plot(
            xy[:, 0],
            xy[:, 1],
            style,
            color=c,
            lw=1.6 if kind == "uav" else 1.2,
            label=f"{aircraft_id} ({kind})",
        )
        ax.plot(xy[0, 0], xy[0, 1], "o", color=c, ms=7, mec="black", mew=0.6)
        goal = _goal_xy(scenario_dict, aircraft_id) if kind == "uav" else None
        if goal is not None:
            ax.plot(goal[0] / 1000.0, goal[1] / 1000.0, "*", color=c, ms=14, mec="black", mew=0.6)
        else:
            ax.plot(xy[-1, 0], xy[-1, 1], "s", color=c, ms=6, mec="black", mew=0.6)

    # resolution points
    resolutions = [
        (aircraft_id, res)
        for aircraft_id, entry in sorted((summary.get("aircraft") or {}).items())
        for res in entry.get("resolutions") or []
        if aircraft_id in g.ids
    ]
    label_them = len(resolutions) <= 12
    first = True
    for aircraft_id, res in resolutions:
        pos = _position_at(g, g.index_of(aircraft_id), float(res["t_s"]))
        if pos is None:
            continue
        x_km, y_km = pos[0] / 1000.0, pos[1] / 1000.0
        ax.plot(
            x_km,
            y_km,
            "^",
            color=colour_of[aircraft_id],
            ms=10,
            mec="black",
            mew=1.0,
            label="resolution" if first else None,
        )
        first = False
        if label_them:
            ax.annotate(
                _resolution_text(res),
                (x_km, y_km),
                textcoords="offset points",
                xytext=(6, -12),
                fontsize=7,
            )

    # protected circles at closest approach
    from matplotlib.colors import to_rgba
    from matplotlib.patches import Circle

    counted = [
        p
        for p in summary.get("pairs") or []
        if p.get("counted")
        and p.get("min_separation_m") is not None
        and p.get("t_min_s") is not None
    ]
    counted.sort(key=lambda p: (p["min_separation_m"], p["a"], p["b"]))
    chosen = [p for p in counted if p["min_separation_m"] < _CIRCLE_RANGE_R * r_m]
    chosen = chosen[:MAX_CIRCLE_PAIRS] or counted[:1]
    for n, pair in enumerate(chosen):
        ends = []
        for aircraft_id in (pair["a"], pair["b"]):
            if aircraft_id not in g.ids:
                continue
            pos = _position_at(g, g.index_of(aircraft_id), float(pair["t_min_s"]))
            if pos is None:
                continue
            ends.append(pos)
            ax.add_patch(
                Circle(
                    (pos[0] / 1000.0, pos[1] / 1000.0),
                    r_m / 1000.0,
                    facecolor=to_rgba(colour_of[aircraft_id], 0.12),
                    edgecolor=to_rgba(colour_of[aircraft_id], 1.0),
                    lw=1.2,
                    ls="--",
                    label=f"protected zone R = {r_m / 1000.0:g} km"
                    if n == 0 and not ends[1:]
                    else None,
                )
            )
            ax.plot(pos[0] / 1000.0, pos[1] / 1000.0, ".", color=colour_of[aircraft_id], ms=6)
        if len(ends) == 2:
            (xa, ya), (xb, yb) = ends
            ax.plot(
                [xa / 1000.0, xb / 1000.0], [ya / 1000.0, yb / 1000.0], ":", color="black", lw=1.0
            )
            ax.annotate(
                f"{pair['a']}-{pair['b']}: {pair['min_separation_m'] / 1000.0:.2f} km"
                f"\nat t = {pair['t_min_s']:.1f} s",
                ((xa + xb) / 2000.0, (ya + yb) / 2000.0),
                textcoords="offset points",
                xytext=(8, 8),
                fontsize=8,
                bbox={"boxstyle": "round", "fc": "white", "alpha": 0.8, "lw": 0.5},
            )

    ax.set_xlabel("x east (km)")
    ax.set_ylabel("y north (km)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(
        fontsize=7 if len(g.ids) > 8 else 8,
        ncol=2 if len(g.ids) > 10 else 1,
        loc=_legend_loc(g.pos_m.shape[0] * g.pos_m.shape[1]),
    )
    _save(fig, path)


def _resolution_text(res: Mapping[str, Any]) -> str:
    strategy = res.get("strategy") or "?"
    parts = [str(strategy)]
    dv = res.get("dv_mps")
    dh = res.get("dheading_deg")
    if dv:
        parts.append(f"{dv:+.1f} m/s")
    if dh:
        parts.append(f"{dh:+.1f} deg")
    return " ".join(parts)


# --------------------------------------------------------------------------- separation


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges [start, stop) of the True runs of a 1-D bool array."""
    padded = np.concatenate([[False], mask.astype(bool), [False]])
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def plot_separation(
    path: str | Path,
    scenario_dict: Mapping[str, Any],
    record: Record,
    summary: Mapping[str, Any],
    *,
    grid: TruthGrid | None = None,
) -> None:
    """Horizontal separation against time for the UAV pairs, as in Figs. 9b-12b.

    One line per counted pair (uav-uav and uav-intruder; intruder-intruder pairs
    are not drawn), at most :data:`MAX_SEPARATION_PAIRS` -- the closest ones, and
    the title says how many were left out. R is a red dashed line; the time a
    pair spends in loss of separation (horizontal < R and vertical < V) is shaded
    in its colour; each pair's minimum is a dot. The y axis is logarithmic when
    the separations span more than a factor 30 (a run that starts 300 km apart
    and closes to a few km), linear otherwise.
    """
    g = _grid(record, grid)
    r_m = _horizontal_m(scenario_dict, summary)
    v_m = _vertical_m(scenario_dict, summary)
    fig = _new_figure(10.0, 5.5)
    ax = fig.add_subplot()
    pairs = [
        p
        for p in summary.get("pairs") or []
        if p.get("counted") and p.get("a") in g.ids and p.get("b") in g.ids
    ]
    pairs.sort(
        key=lambda p: (
            np.inf if p["min_separation_m"] is None else p["min_separation_m"],
            p["a"],
            p["b"],
        )
    )
    shown = pairs[:MAX_SEPARATION_PAIRS]
    what = "separation"
    if len(pairs) > len(shown):
        what += f" (closest {len(shown)} of {len(pairs)} pairs)"
    ax.set_title(_title(scenario_dict, summary, what))
    if not shown:
        _empty_axes(ax, "no pair with a UAV to show")
        _save(fig, path)
        return

    colours = _colours(len(shown))
    lows: list[float] = []
    highs: list[float] = []
    for pair, c in zip(shown, colours, strict=False):
        h_m, v_sep_m = separation_series(g, pair["a"], pair["b"])
        ok = np.isfinite(h_m)
        if not ok.any():
            continue
        t = g.times_s
        h_km = h_m / 1000.0
        ax.plot(t[ok], h_km[ok], "-", color=c, lw=1.4, label=f"{pair['a']} - {pair['b']}")
        lows.append(float(np.min(h_km[ok])))
        highs.append(float(np.max(h_km[ok])))
        los = ok & (h_m < r_m) & (v_sep_m < v_m)
        for a, b in _runs(los):
            t0 = t[a - 1] if a > 0 else t[a]
            t1 = t[b] if b < len(t) else t[b - 1]
            ax.axvspan(t0, t1, color=c, alpha=0.18, lw=0)
        if pair.get("min_separation_m") is not None and pair.get("t_min_s") is not None:
            ax.plot(
                pair["t_min_s"],
                pair["min_separation_m"] / 1000.0,
                "o",
                color=c,
                ms=5,
                mec="black",
                mew=0.5,
            )
            lows.append(pair["min_separation_m"] / 1000.0)

    resolution_times = sorted(
        {
            float(res["t_s"])
            for entry in (summary.get("aircraft") or {}).values()
            for res in entry.get("resolutions") or []
        }
    )
    if len(resolution_times) <= 50:
        for n, t_res in enumerate(resolution_times):
            ax.axvline(t_res, color="grey", ls=":", lw=0.9, label="resolution" if n == 0 else None)
    r_km = r_m / 1000.0
    ax.axhline(r_km, color="red", ls="--", lw=1.2, label=f"R = {r_km:g} km")
    if any(lo < r_km for lo in lows):
        from matplotlib.patches import Patch

        ax.legend(
            handles=[
                *ax.get_legend_handles_labels()[0],
                Patch(color="grey", alpha=0.3, label="loss of separation"),
            ],
            fontsize=8,
            loc=_legend_loc(len(g.times_s) * len(shown)),
        )
    else:
        ax.legend(fontsize=8, loc=_legend_loc(len(g.times_s) * len(shown)))
    low = min([*lows, r_km])
    high = max([*highs, r_km])
    if low > 0 and high / low > 30.0:
        from matplotlib.ticker import FuncFormatter

        ax.set_yscale("log")
        ax.set_ylim(low / 1.5, high * 1.5)
        ax.yaxis.set_major_formatter(FuncFormatter(lambda value, _pos: f"{value:g}"))
    else:
        ax.set_ylim(0.0, high * 1.08)
    ax.set_xlabel("simulated time (s)")
    ax.set_ylabel("horizontal separation (km)")
    ax.grid(True, which="both", lw=0.4, alpha=0.5)
    _save(fig, path)


# --------------------------------------------------------------------------- everything


def write_outputs(
    out_dir: str | Path,
    scenario_dict: Mapping[str, Any],
    record: Record,
    summary: Mapping[str, Any],
) -> dict[str, Path]:
    """Write every output of a run into ``out_dir`` (created); returns name -> path.

    Each file is written whole or not at all (to a hidden partial file, then renamed):
    when the disk fills up or a write fails, the files written before stay, the one
    being written is removed, and the ``OSError`` raised names its path.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {
        name: out / name
        for name in (
            "summary.json",
            "trajectories.csv",
            "tracks.csv",
            "events.jsonl",
            "adsb.log",
            "trajectories.png",
            "separation.png",
            "report.html",
        )
    }
    _whole(paths["summary.json"], lambda p: write_summary_json(p, summary))
    _whole(paths["trajectories.csv"], lambda p: write_trajectories_csv(p, record.truth))
    _whole(paths["tracks.csv"], lambda p: write_tracks_csv(p, record.tracks))
    _whole(paths["events.jsonl"], lambda p: write_events_jsonl(p, record.events))
    _whole(paths["adsb.log"], lambda p: write_adsb_log(p, record.adsb_log))
    grid = truth_grid(record.truth)
    _whole(
        paths["trajectories.png"],
        lambda p: plot_trajectories(p, scenario_dict, record, summary, grid=grid),
    )
    _whole(
        paths["separation.png"],
        lambda p: plot_separation(p, scenario_dict, record, summary, grid=grid),
    )
    from scenarios.html_report import write_report_html

    try:
        write_report_html(out, scenario_dict, record, summary, grid=grid)
    except OSError as exc:
        paths["report.html"].unlink(missing_ok=True)
        raise OSError(exc.errno, exc.strerror, str(paths["report.html"])) from exc
    return paths


def _whole(path: Path, write: Callable[[Path], object]) -> None:
    """``write(partial)`` into a hidden file beside ``path``, then rename it to ``path``;
    on an OSError remove the partial file and raise one that names ``path``."""
    partial = path.with_name(f".{path.stem}.partial{path.suffix}")
    try:
        write(partial)
        os.replace(partial, path)
    except OSError as exc:
        partial.unlink(missing_ok=True)
        raise OSError(exc.errno, exc.strerror, str(path)) from exc
