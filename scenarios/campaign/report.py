"""A campaign's results: metrics per group with confidence intervals, a table, plots.

A *group* is every case of one family entry at one sweep point flown by one method on
one channel (``label``, ``point``, ``method``, ``channel``). Per group
:func:`scenarios.campaign.stats.aggregate` gives the rates and means with their 95 %
intervals; the intrusion prevention rate (IPR) and the domino effect parameter (DEP)
compare the group with the ``none`` group of the same geometries and channel, case by
case (paired), and are absent when the campaign did not fly ``none``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from scenarios.campaign.runner import METRIC_COLUMNS
from scenarios.campaign.stats import CaseMetrics, aggregate, dep_ci, ipr_ci

__all__ = ["Group", "build_groups", "format_table", "write_report"]


@dataclass(frozen=True)
class Group:
    """One group's cases and figures."""

    label: str
    point: str
    method: str
    channel: str
    geometry_ids: tuple[str, ...]
    cases: tuple[CaseMetrics, ...]
    errors: int
    metrics: dict[str, Any]

    @property
    def name(self) -> str:
        return f"{self.label} {self.point}".strip()


def _metrics_of(row: dict[str, str]) -> CaseMetrics:
    import dataclasses
    import typing

    hints = typing.get_type_hints(CaseMetrics)
    values: dict[str, Any] = {}
    for f in dataclasses.fields(CaseMetrics):
        text = row.get(f.name, "")
        tp = hints[f.name]
        if text == "":
            values[f.name] = None
        elif tp is int or tp == int | None:
            values[f.name] = int(text)
        else:
            values[f.name] = float(text)
    return CaseMetrics(**values)


def build_groups(
    rows: Sequence[dict[str, str]],
    *,
    seed: int,
    geometries: Sequence[tuple[str, str]] = (),
    methods: Sequence[str] = (),
    channels: Sequence[str] = (),
) -> list[Group]:
    """The groups of a cases table (rows as read from ``cases.csv``), ordered by
    ``(label, point)``, method and channel in the orders given (the spec's plan), anything
    not in them after, in table order."""
    keyed: dict[tuple[str, str, str, str], list[dict[str, str]]] = {}
    for r in rows:
        keyed.setdefault((r["label"], r["point"], r["method"], r["channel"]), []).append(r)
    groups: list[Group] = []
    for (label, point, method, channel), members in keyed.items():
        ok = sorted((r for r in members if r["status"] == "ok"), key=lambda r: r["geometry_id"])
        cases = tuple(_metrics_of(r) for r in ok)
        groups.append(
            Group(
                label=label,
                point=point,
                method=method,
                channel=channel,
                geometry_ids=tuple(r["geometry_id"] for r in ok),
                cases=cases,
                errors=len(members) - len(ok),
                metrics=aggregate(cases, seed=seed).to_dict() if cases else {"n_cases": 0},
            )
        )
    by_key = {(g.label, g.point, g.method, g.channel): g for g in groups}
    out: list[Group] = []
    for g in groups:
        base = by_key.get((g.label, g.point, "none", g.channel))
        metrics = dict(g.metrics)
        if base is not None and g.method != "none" and g.cases:
            common = sorted(set(g.geometry_ids) & set(base.geometry_ids))
            mine = dict(zip(g.geometry_ids, g.cases, strict=True))
            theirs = dict(zip(base.geometry_ids, base.cases, strict=True))
            los_m = [mine[k].los_pairs for k in common]
            los_n = [theirs[k].los_pairs for k in common]
            con_m = [mine[k].conflicts for k in common]
            con_n = [theirs[k].conflicts for k in common]
            metrics["ipr"] = _triple(ipr_ci(los_m, los_n, seed=seed))
            metrics["dep"] = _triple(dep_ci(con_m, con_n, seed=seed))
        out.append(
            Group(g.label, g.point, g.method, g.channel, g.geometry_ids, g.cases, g.errors, metrics)
        )
    geometry_order = list(dict.fromkeys([*geometries, *((g.label, g.point) for g in out)]))

    def rank(order: Sequence[str], name: str) -> int:
        return order.index(name) if name in order else len(order)

    out.sort(
        key=lambda g: (
            geometry_order.index((g.label, g.point)),
            rank(methods, g.method),
            rank(channels, g.channel),
        )
    )
    return out


def _triple(value: tuple[float, float, float] | None) -> dict[str, float | None] | None:
    """A (value, lo, hi) triple as campaign.json holds it (None for NaN)."""
    if value is None:
        return None
    return {
        k: (float(x) if math.isfinite(x) else None)
        for k, x in zip(("value", "lo", "hi"), value, strict=True)
    }


def _unpack(value: Any) -> tuple[float, float, float] | None:
    """(m, lo, hi) of a Rate, Estimate or triple dict; None when undefined."""
    if not isinstance(value, dict):
        return None
    m = value.get("value", value.get("mean"))
    lo, hi = value.get("lo"), value.get("hi")
    if m is None:
        return None
    return float(m), float(m if lo is None else lo), float(m if hi is None else hi)


def _ci(value: Any, digits: int = 2, pct: bool = False) -> str:
    """``m [lo, hi]`` of a Rate, Estimate or triple, '-' when undefined."""
    t = _unpack(value)
    if t is None:
        return "-"
    m, lo, hi = t
    f = 100.0 if pct else 1.0
    return f"{m * f:.{digits}f} [{lo * f:.{digits}f}, {hi * f:.{digits}f}]"


def format_table(groups: Sequence[Group]) -> str:
    """The terminal table: one line per group, each group's whole name (its sweep
    point tells groups of one family apart)."""
    width = max([22, *(len(g.name) for g in groups)])
    head = (
        f"{'group':<{width}} {'method':<12} {'channel':<10} {'n':>5} {'LoS rate %':>20} "
        f"{'IPR':>20} {'DEP':>20} {'extra path %':>20} {'track err m':>20} {'NMAC':>5} "
        f"{'err':>4}"
    )
    lines = [head, "-" * len(head)]
    for g in groups:
        m = g.metrics
        lines.append(
            f"{g.name:<{width}} {g.method:<12} {g.channel[:10]:<10} {m.get('n_cases', 0):>5} "
            f"{_ci(m.get('los_rate'), 1, pct=True):>20} {_ci(m.get('ipr')):>20} "
            f"{_ci(m.get('dep')):>20} {_ci(m.get('extra_path_pct'), 1):>20} "
            f"{_ci(m.get('track_rmse_m'), 1):>20} "
            f"{(m.get('nmac_rate') or {}).get('successes', 0):>5} {g.errors:>4}"
        )
    return "\n".join(lines)


def write_report(groups: Sequence[Group], out_dir: Path, *, extra: dict[str, Any]) -> Path:
    """``campaign.json`` and the plots in ``out_dir``; returns the json path."""
    doc = {
        **extra,
        "metrics": list(METRIC_COLUMNS),
        "groups": [
            {
                "label": g.label,
                "point": g.point,
                "method": g.method,
                "channel": g.channel,
                "errors": g.errors,
                **g.metrics,
            }
            for g in groups
        ],
    }
    path = out_dir / "campaign.json"
    path.write_text(json.dumps(doc, indent=2, sort_keys=True, allow_nan=False) + "\n")
    _plots(groups, out_dir)
    return path


def _plots(groups: Sequence[Group], out_dir: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not groups:
        return
    methods = list(dict.fromkeys(g.method for g in groups))  # the spec's order
    channels = list(dict.fromkeys(g.channel for g in groups))
    colour = {m: f"C{k}" for k, m in enumerate(methods)}  # one colour per method everywhere
    names = list(dict.fromkeys(g.name for g in groups))
    panels = [
        ("los_rate", "LoS rate (cases with a LoS), %", 100.0),
        ("ipr", "intrusion prevention rate IPR", 1.0),
        ("dep", "domino effect parameter DEP", 1.0),
        ("extra_path_pct", "extra path, %", 1.0),
    ]
    fig, axes = plt.subplots(
        len(panels),
        len(channels),
        figsize=(max(7, 0.6 * len(names) * len(methods) / 2), 3.2 * len(panels)),
        squeeze=False,
    )
    width = 0.8 / max(len(methods), 1)
    for col, channel in enumerate(channels):
        for row, (key, title, scale) in enumerate(panels):
            ax = axes[row][col]
            for k, method in enumerate(methods):
                xs, ys, lo, hi = [], [], [], []
                for i, name in enumerate(names):
                    g = next(
                        (
                            g
                            for g in groups
                            if g.name == name and g.method == method and g.channel == channel
                        ),
                        None,
                    )
                    v = None if g is None else _unpack(g.metrics.get(key))
                    if v is None:
                        continue
                    xs.append(i + (k - (len(methods) - 1) / 2) * width)
                    ys.append(v[0] * scale)
                    lo.append((v[0] - v[1]) * scale)
                    hi.append((v[2] - v[0]) * scale)
                if xs:
                    ax.bar(xs, ys, width, yerr=[lo, hi], capsize=2, color=colour[method])
            ax.set_xticks(range(len(names)))
            ax.set_xticklabels(names, rotation=30, ha="right", fontsize=7)
            ax.set_title(f"{title} ({channel})", fontsize=9)
            ax.grid(axis="y", alpha=0.3)
    handles = [plt.Rectangle((0, 0), 1, 1, color=colour[m]) for m in methods]
    fig.legend(handles, methods, loc="upper center", ncol=len(methods), fontsize=8)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 0.97))
    fig.savefig(out_dir / "metrics.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4))
    for method in methods:
        sev = [
            c.los_severity_max
            for g in groups
            if g.method == method
            for c in g.cases
            if c.los_pairs and c.los_severity_max is not None
        ]
        if sev:
            ax.hist(
                sev,
                bins=20,
                range=(0.0, 1.0),
                histtype="step",
                color=colour[method],
                label=f"{method} ({len(sev)})",
            )
    ax.set_xlabel("LoS severity 1 - min separation / R (cases with a LoS)")
    ax.set_ylabel("cases")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out_dir / "severity.png", dpi=110)
    plt.close(fig)
