"""Campaign specs: which encounters, which methods, which channels, and the cases they make.

A campaign spec is one YAML mapping, read strictly by :func:`load_spec` (an unknown
key, a bad value, an unknown family parameter is a :class:`SpecError` naming the
file and the field)::

    name: pairwise-1000             # [A-Za-z0-9_-]+
    seed: 1                         # every case's geometry is drawn from (seed, index)
    families:                       # non-empty list
      - family: pairwise            # pairwise | converging | super | traffic
        count: 1000                 # cases per sweep point
        params: {partner: uav}      # the family's parameters (`uavsim generate --help`)
        label: pairwise             # [the family's name] names the cases
      - family: super
        sweep: {n: [2, 4, 8, 16]}   # one sweep point per value (product over names)
    methods: [none, paper, mvp, orca, cooperative]   # [all]
    channels:                       # [one perfect channel]
      - {name: perfect}
      - {name: lossy, loss: 0.3, latency_s: 0.5}
      - {name: crowd200, channel: {model: 1090, background: [{count: 200, radius_m: 5000}]}}

A channel's ``channel`` is a scenario's ``adsb.channel`` section (the channel model and
the 1090 model's parameters, scenarios.schema.ChannelConfig); absent, each case keeps
its own. Channels that differ only in the background population sweep it: the report's
groups then give LoS rate and track error against the number of ADS-B UAVs sharing the
airspace (docs/channel-1090.md).

The campaign is the product: every geometry (family entry x sweep point x index) is
flown with every method on every channel. A case is named
``<label>[-<name><value>...]-<index:04d>__<method>__<channel>`` (``_`` between a name
ending in a digit and its value); the part before the
first ``__`` names its geometry, which is the same for every method and channel (so a
method is compared with ``none`` on the same encounters).
"""

from __future__ import annotations

import itertools
import json
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from broadcaster.config import ConfigError, FieldError, from_data, must, setting, show, to_data
from scenarios.families import Family, params_from
from scenarios.schema import ChannelConfig
from uav_agent.resolution import ResolutionMethod

__all__ = [
    "CampaignSpec",
    "CaseTask",
    "ChannelSpec",
    "FamilySpec",
    "SpecError",
    "dump_spec",
    "load_spec",
    "parse_spec",
    "plan",
]

_NAME = re.compile(r"[A-Za-z0-9_-]+\Z")
_FAMILIES = tuple(f.value for f in Family)
_METHODS = tuple(m.value for m in ResolutionMethod)


class SpecError(ConfigError):
    """A campaign spec that cannot be used; the message is one line naming file and field."""


def _name(value: Any) -> str:
    if not isinstance(value, str) or not _NAME.match(value):
        raise must(value, "a non-empty string of letters, digits, '_' and '-'")
    return value


def _mapping(value: Any) -> dict[str, Any]:
    if not isinstance(value, Mapping) or not all(isinstance(k, str) for k in value):
        raise must(value, "a mapping of parameter names to values")
    return dict(value)


def _sweep(value: Any) -> dict[str, tuple[Any, ...]]:
    out: dict[str, tuple[Any, ...]] = {}
    for name, values in _mapping(value).items():
        if not isinstance(values, list) or not values:
            raise FieldError(f"{show(values)} must be a non-empty list of values", at=name)
        out[name] = tuple(values)
    return out


def _methods(value: Any) -> tuple[str, ...]:
    if not isinstance(value, list) or not value:
        raise must(value, f"a non-empty list of distinct names from {', '.join(_METHODS)}")
    for i, m in enumerate(value):
        if m not in _METHODS:
            raise FieldError(f"{show(m)} must be one of {', '.join(_METHODS)}", at=f"[{i}]")
    if len(set(value)) != len(value):
        raise must(value, "a list of distinct method names")
    return tuple(value)


@dataclass(frozen=True)
class ChannelSpec:
    """An ADS-B channel the cases are flown on: the scenario's ``adsb`` loss and latency,
    and, if given, its ``adsb.channel`` section (the model: ideal, loss, 1090)."""

    name: str = setting(check=_name, allowed="letters, digits, '_' and '-'")
    loss: float = setting(default=0.0, ge=0.0, lt=1.0, doc="frame loss probability")
    latency_s: float = setting(default=0.0, ge=0.0, unit="s")
    channel: ChannelConfig | None = setting(  # noqa: RUF009 (frozen)
        default=None, doc="the scenario's adsb.channel; null: each case's own"
    )

    def config_finish(self) -> ChannelSpec:
        if self.channel is not None and self.channel.model == "ideal":
            for name in ("loss", "latency_s"):
                if getattr(self, name) != 0.0:
                    raise FieldError(
                        f"{show(getattr(self, name))} must be 0 with channel.model ideal",
                        at=name,
                    )
        return self


@dataclass(frozen=True)
class FamilySpec:
    """One family entry: ``count`` cases at every sweep point of its parameters."""

    family: str = setting(choices=_FAMILIES)
    count: int = setting(default=1, ge=1, doc="cases per sweep point")
    params: Mapping[str, Any] = setting(
        default_factory=dict, check=_mapping, allowed="a mapping of the family's parameters"
    )
    sweep: Mapping[str, tuple[Any, ...]] = setting(
        default_factory=dict, check=_sweep, allowed="a mapping of parameter names to lists"
    )
    label: str = setting(default="", check=_name, allowed="letters, digits, '_' and '-'")

    def config_finish(self) -> FamilySpec:
        for name in self.sweep:
            if name in self.params:
                raise FieldError("is also in params; give it in one place", at=f"sweep.{name}")
        for point in self.points():
            try:
                params_from(Family(self.family), {**self.params, **point})
            except ValueError as exc:
                # "<family>: <name>: <what>" -> at params.<name> (or sweep.<name>)
                text = str(exc).removeprefix(f"{self.family}: ")
                name, _, what = text.partition(": ")
                if not what:
                    raise FieldError(text, at="params") from None
                section = "sweep" if name in point else "params"
                raise FieldError(what, at=f"{section}.{name}") from None
        if not self.label:
            return FamilySpec(self.family, self.count, self.params, self.sweep, self.family)
        return self

    def points(self) -> list[dict[str, Any]]:
        """The sweep points, in order (the product over the names, sorted by name)."""
        names = sorted(self.sweep)
        return [
            dict(zip(names, vals, strict=True))
            for vals in itertools.product(*(self.sweep[n] for n in names))
        ]


def _default_methods() -> tuple[str, ...]:
    return _METHODS


def _default_channels() -> tuple[ChannelSpec, ...]:
    return (ChannelSpec("perfect"),)


@dataclass(frozen=True)
class CampaignSpec:
    """A campaign: the product of its families' geometries, methods and channels."""

    name: str = setting(check=_name, allowed="letters, digits, '_' and '-'")
    families: tuple[FamilySpec, ...] = setting()
    seed: int = setting(default=0, ge=0)
    methods: tuple[str, ...] = setting(
        default_factory=_default_methods, check=_methods, allowed="distinct method names"
    )
    channels: tuple[ChannelSpec, ...] = setting(default_factory=_default_channels)

    def config_finish(self) -> CampaignSpec:
        if not self.families:
            raise FieldError("must be a non-empty list", at="families")
        if not self.channels:
            raise FieldError("must be a non-empty list", at="channels")
        names = [c.name for c in self.channels]
        if len(set(names)) != len(names):
            raise FieldError(f"names {names} must be distinct", at="channels")
        seen: dict[str, int] = {}
        for i, f in enumerate(self.families):
            for point in f.points():
                tag = _geometry_prefix(f.label, point)
                if tag in seen:
                    raise FieldError(
                        f"makes the cases of families[{seen[tag]}] again; give it another label",
                        at=f"families[{i}].label",
                    )
                seen[tag] = i
        return self


@dataclass(frozen=True)
class CaseTask:
    """One case: everything a worker needs to fly it (plain, picklable values)."""

    case_id: str
    geometry_id: str
    label: str
    family: str
    point: tuple[tuple[str, Any], ...]  # the sweep point, (name, value) sorted by name
    params: tuple[tuple[str, Any], ...]  # the family's parameters (params + point)
    seed: int
    index: int
    method: str
    channel: ChannelSpec

    @property
    def point_text(self) -> str:
        """The sweep point as the results table writes it: ``name=value ...``."""
        return " ".join(f"{k}={v}" for k, v in self.point)


def _value_tag(value: Any) -> str:
    text = json.dumps(value, separators=(",", ""))
    return re.sub(r"[^A-Za-z0-9_.]", "", text.replace(",", "_"))


def _geometry_prefix(label: str, point: Mapping[str, Any]) -> str:
    tags = [f"{n}{'_' if n[-1].isdigit() else ''}{_value_tag(point[n])}" for n in sorted(point)]
    return "-".join([label, *tags])


def plan(spec: CampaignSpec) -> list[CaseTask]:
    """Every case of the campaign, in a fixed order (family entry, sweep point, index,
    method, channel)."""
    tasks: list[CaseTask] = []
    for f in spec.families:
        for point in f.points():
            prefix = _geometry_prefix(f.label, point)
            params = {**f.params, **point}
            for index in range(f.count):
                geometry_id = f"{prefix}-{index:04d}"
                for method in spec.methods:
                    for channel in spec.channels:
                        tasks.append(
                            CaseTask(
                                case_id=f"{geometry_id}__{method}__{channel.name}",
                                geometry_id=geometry_id,
                                label=f.label,
                                family=f.family,
                                point=tuple(sorted(point.items())),
                                params=tuple(sorted(params.items())),
                                seed=spec.seed,
                                index=index,
                                method=method,
                                channel=channel,
                            )
                        )
    return tasks


def parse_spec(data: object, *, source: str) -> CampaignSpec:
    """A spec from plain data; :class:`SpecError` naming ``source`` and the field."""
    try:
        return from_data(CampaignSpec, data, source=source)
    except ConfigError as exc:
        raise SpecError(str(exc)) from None


def load_spec(path: str | Path) -> CampaignSpec:
    """Read and check a campaign spec file."""
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise SpecError(f"{p}: cannot read: {exc.strerror or exc}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark is not None else ""
        raise SpecError(f"{p}: not valid YAML{where}: {getattr(exc, 'problem', exc)}") from None
    return parse_spec(data, source=str(p))


def dump_spec(spec: CampaignSpec) -> str:
    """The spec as YAML (what ``load_spec`` reads back to an equal spec)."""
    return yaml.safe_dump(to_data(spec), sort_keys=False)
