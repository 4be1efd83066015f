"""broadcaster.config: the one strict reader and the one writer of typed configs."""

from __future__ import annotations

import enum
import json
import math
from dataclasses import dataclass

import pytest

from broadcaster.channel import ChannelModel
from broadcaster.config import (
    ConfigError,
    FieldError,
    dump_json,
    field_docs,
    from_data,
    load_json,
    must,
    setting,
    to_data,
)
from broadcaster.geo import GeoOrigin


class Colour(enum.Enum):
    RED = "red"
    BLUE = "blue"


def _even(value: object) -> int:
    if not isinstance(value, int) or value % 2:
        raise must(value, "an even integer")
    return value


@dataclass(frozen=True)
class Inner:
    x_m: float = setting(default=1.0, ge=0.0, le=10.0, unit="m")
    label: str = setting(default="a", choices=("a", "b"))


@dataclass(frozen=True)
class Outer:
    name: str
    count: int = setting(ge=0, absent=0)
    ratio: float | None = setting(default=None, gt=0.0)
    colour: Colour = Colour.RED
    flag: bool = False
    inner: Inner = Inner()
    items: tuple[Inner, ...] = ()
    pair: tuple[float, float] = (0.0, 0.0)
    tags: tuple[str, ...] = ()
    even: int = setting(default=0, check=_even)
    note: str = setting(default="", data=False)

    def config_finish(self) -> Outer:
        if self.count > 5 and not self.flag:
            raise FieldError("must be true when count > 5", at="flag")
        return self


def read(data: object) -> Outer:
    return from_data(Outer, data, source="f.yaml")


def error(data: object) -> str:
    with pytest.raises(ConfigError) as err:
        read(data)
    message = str(err.value)
    assert "\n" not in message
    assert isinstance(err.value, ValueError)
    return message


def test_defaults_absent_values_and_conversion():
    o = read({"name": "n", "pair": [1, 2], "inner": {"x_m": 3}})
    assert o == Outer(name="n", count=0, pair=(1.0, 2.0), inner=Inner(x_m=3.0))
    assert isinstance(o.pair[0], float) and isinstance(o.inner.x_m, float)


def test_round_trip_through_the_writer_and_json():
    o = Outer(
        name="n",
        count=3,
        ratio=0.5,
        colour=Colour.BLUE,
        items=(Inner(2.0, "b"), Inner()),
        pair=(1.5, -2.0),
        tags=("x", "y"),
        even=4,
    )
    data = to_data(o)
    assert data["colour"] == "blue"
    assert data["items"][0] == {"x_m": 2.0, "label": "b"}
    assert data["pair"] == [1.5, -2.0]
    assert "note" not in data
    assert read(json.loads(json.dumps(data))) == o


def test_unknown_key_names_the_allowed_keys():
    msg = error({"name": "n", "inner": {"x_mm": 1}})
    assert msg == "f.yaml: inner.x_mm: unknown key; allowed: x_m, label"


@pytest.mark.parametrize(
    ("data", "expected"),
    [
        ({}, "f.yaml: name: required field missing"),
        ([1], "f.yaml: the top level must be a mapping, got a list [1]"),
        ({"name": 3}, "f.yaml: name: 3 must be a string"),
        ({"name": "n", "count": -1}, "f.yaml: count: -1 must be an integer >= 0"),
        ({"name": "n", "count": True}, "f.yaml: count: true must be an integer >= 0"),
        ({"name": "n", "ratio": 0}, "f.yaml: ratio: 0 must be a finite number > 0"),
        ({"name": "n", "colour": "green"}, "f.yaml: colour: 'green' must be one of red, blue"),
        ({"name": "n", "flag": 1}, "f.yaml: flag: 1 must be true or false"),
        ({"name": "n", "inner": 5}, "f.yaml: inner: this field must be a mapping, got a number 5"),
        (
            {"name": "n", "inner": {"x_m": 11}},
            "f.yaml: inner.x_m: 11 must be a finite number >= 0 and <= 10",
        ),
        (
            {"name": "n", "items": [{}, {"label": "c"}]},
            "f.yaml: items[1].label: 'c' must be one of a, b",
        ),
        ({"name": "n", "pair": [1]}, "f.yaml: pair: [1] must be a list of 2 items"),
        ({"name": "n", "tags": "x"}, "f.yaml: tags: 'x' must be a list"),
        ({"name": "n", "tags": ["x", 2]}, "f.yaml: tags[1]: 2 must be a string"),
        ({"name": "n", "even": 3}, "f.yaml: even: 3 must be an even integer"),
        ({"name": "n", "count": 6}, "f.yaml: flag: must be true when count > 5"),
        ({"name": "n", "note": "x"}, "f.yaml: note: unknown key; allowed: "),
    ],
)
def test_errors_are_one_line_naming_the_field_and_what_is_allowed(data, expected):
    assert error(data).startswith(expected)


def test_a_plain_float_may_be_infinite_a_bounded_one_may_not():
    # Plain type hints (no bounds) take any number, as core configs may hold inf.
    limits = from_data(Inner, {"x_m": 1}, source="s")
    assert limits.x_m == 1.0
    assert "finite" in error({"name": "n", "inner": {"x_m": math.inf}})


def test_constructor_checks_become_one_line_errors():
    # ChannelModel and GeoOrigin check themselves in __post_init__ (a ValueError).
    with pytest.raises(ConfigError, match=r"^c.json: ch: loss: 2"):
        from_data(ChannelModel, {"loss": 2.0}, source="c.json", path="ch")
    assert from_data(GeoOrigin, {"lat_deg": 52, "lon_deg": 4}, source="g") == GeoOrigin(52, 4)


def test_load_json_names_the_file(tmp_path):
    good = tmp_path / "o.json"
    good.write_text(dump_json(Outer(name="n", count=0)))
    assert load_json(Outer, good) == Outer(name="n", count=0)
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    with pytest.raises(ConfigError, match=r"bad.json: not JSON"):
        load_json(Outer, bad)
    with pytest.raises(ConfigError, match=r"missing.json: file not found"):
        load_json(Outer, tmp_path / "missing.json")


def test_field_docs_lists_every_data_field():
    lines = field_docs(Outer)
    names = [line.split(":")[0] for line in lines]
    assert names[:3] == ["name", "count", "ratio"]
    assert "inner.x_m" in names and "items[].label" in names
    assert "note" not in names
    assert any(line.startswith("inner.x_m: float >= 0 and <= 10 [1] (m)") for line in lines)
