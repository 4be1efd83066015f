"""Typed configuration: frozen dataclasses read strictly from plain data and written back.

A configuration is a frozen dataclass. Its fields are the keys of the plain
(YAML or JSON) mapping it is read from; their type hints say what a value may
be, and optional metadata made by :func:`setting` narrows that (bounds, allowed
values, a custom check) and documents it (unit, description). Supported types:
``bool``, ``int``, ``float``, ``str``, enums (read from their values),
``X | None``, nested dataclasses, ``tuple[X, ...]`` and fixed ``tuple[X, Y]``.

:func:`from_data` is the one reader: an unknown key is an error naming the
allowed keys, a missing required field, a wrong type or an out-of-range value
is an error naming the field path and what is allowed. Every error is a
:class:`ConfigError` (a ``ValueError``) with a one-line message
``<source>: <field.path>: <what>``. :func:`to_data` is the one writer: plain
data again (tuples as lists, enums as their values), so that
``from_data(type(c), to_data(c), source=...) == c``.

A dataclass may define ``config_finish(self) -> Self``: called after its
fields are read, it completes derived fields and checks rules that span
fields, raising :class:`FieldError` (with ``at`` a sub-path) when one is broken.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import types
import typing
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, TypeVar, Union

__all__ = [
    "ConfigError",
    "FieldError",
    "dump_json",
    "field_docs",
    "from_data",
    "load_json",
    "must",
    "read_value",
    "setting",
    "show",
    "to_data",
]

_T = TypeVar("_T")

_META = "uavsim.config"


class _Unset:
    """The type of :data:`_UNSET`: no value given."""

    def __repr__(self) -> str:
        return "<unset>"


_UNSET: Any = _Unset()


class ConfigError(ValueError):
    """A configuration is invalid. The message is one line:
    ``<source>: <field path>: <what is wrong and what is allowed>``."""


class FieldError(ValueError):
    """Raised by a custom check or ``config_finish``: ``message`` about the value at
    ``at`` (a path relative to the field or object being checked, e.g. ``"[2]"``
    or ``"goal_m"``)."""

    def __init__(self, message: str, *, at: str = "") -> None:
        super().__init__(message)
        self.message = message
        self.at = at


def show(value: object) -> str:
    """A value as the user wrote it, on one short line."""
    if value is True:
        text = "true"
    elif value is False:
        text = "false"
    elif value is None:
        text = "null"
    elif isinstance(value, enum.Enum):
        text = repr(value.value)
    elif isinstance(value, str):
        text = repr(value)
    elif isinstance(value, float) and value.is_integer():
        text = str(int(value))
    elif isinstance(value, list | tuple):
        text = "[" + ", ".join(show(v) for v in value) + "]"
    else:
        text = str(value)
    text = " ".join(text.split())
    return text if len(text) <= 60 else text[:57] + "..."


def must(value: object, allowed: str) -> FieldError:
    """The usual complaint: ``<value> must be <allowed>``."""
    return FieldError(f"{show(value)} must be {allowed}")


def kind_of(value: object) -> str:
    """What a value is, in words, for 'must be a mapping, got ...'."""
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, list | tuple):
        return "a list"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, int | float):
        return "a number"
    if value is None:
        return "nothing:"
    return type(value).__name__


@dataclasses.dataclass(frozen=True)
class _Meta:
    unit: str = ""
    doc: str = ""
    ge: float | None = None
    gt: float | None = None
    le: float | None = None
    lt: float | None = None
    choices: tuple[str, ...] | None = None
    check: Callable[[Any], Any] | None = None
    allowed: str = ""
    absent: Any = _UNSET
    data: bool = True


def setting(
    *,
    default: Any = dataclasses.MISSING,
    default_factory: Any = dataclasses.MISSING,
    unit: str = "",
    doc: str = "",
    ge: float | None = None,
    gt: float | None = None,
    le: float | None = None,
    lt: float | None = None,
    choices: tuple[str, ...] | None = None,
    check: Callable[[Any], Any] | None = None,
    allowed: str = "",
    absent: Any = _UNSET,
    data: bool = True,
    compare: bool = True,
) -> Any:
    """A dataclass field with configuration metadata.

    ``ge``/``gt``/``le``/``lt`` bound a number (and make it finite); ``choices``
    lists the allowed strings; ``check(value) -> value`` replaces the type's own
    reading (it raises :class:`FieldError`; ``allowed`` describes it for the docs).
    ``absent`` is the value taken when the key is missing from the data although
    the dataclass field itself has no default (e.g. a field derived later by
    ``config_finish``). ``data=False`` keeps the field out of reading and writing.
    """
    meta = _Meta(unit, doc, ge, gt, le, lt, choices, check, allowed, absent, data)
    kwargs: dict[str, Any] = {"metadata": {_META: meta}, "compare": compare}
    if default is not dataclasses.MISSING:
        kwargs["default"] = default
    if default_factory is not dataclasses.MISSING:
        kwargs["default_factory"] = default_factory
    return dataclasses.field(**kwargs)


def _meta(f: dataclasses.Field[Any]) -> _Meta:
    m = f.metadata.get(_META)
    return m if isinstance(m, _Meta) else _Meta()


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _bounds_text(m: _Meta, noun: str) -> str:
    parts = []
    if m.ge is not None:
        parts.append(f">= {m.ge:g}")
    elif m.gt is not None:
        parts.append(f"> {m.gt:g}")
    if m.le is not None:
        parts.append(f"<= {m.le:g}")
    elif m.lt is not None:
        parts.append(f"< {m.lt:g}")
    return " ".join([noun, " and ".join(parts)]) if parts else noun


def _bounded(m: _Meta) -> bool:
    return any(b is not None for b in (m.ge, m.gt, m.le, m.lt))


def _in_bounds(m: _Meta, x: float) -> bool:
    return not (
        (m.ge is not None and x < m.ge)
        or (m.gt is not None and x <= m.gt)
        or (m.le is not None and x > m.le)
        or (m.lt is not None and x >= m.lt)
    )


def _join(path: str, key: str) -> str:
    if not path:
        return key
    return f"{path}{key}" if key.startswith("[") else f"{path}.{key}"


class _Reader:
    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, path: str, message: str) -> ConfigError:
        where = f"{self.source}: {path}: " if path else f"{self.source}: "
        return ConfigError(" ".join((where + message).split()))

    def invalid(self, path: str, exc: FieldError) -> ConfigError:
        return self.fail(_join(path, exc.at) if exc.at else path, exc.message)

    def dataclass(self, cls: type[_T], data: object, path: str) -> _T:
        if not isinstance(data, Mapping):
            what = "the top level" if not path else "this field"
            raise self.fail(path, f"{what} must be a mapping, got {kind_of(data)} {show(data)}")
        fields = [f for f in dataclasses.fields(cls) if _meta(f).data]  # type: ignore[arg-type]
        allowed = [f.name for f in fields]
        for key in data:
            if not isinstance(key, str):
                raise self.fail(path, f"key {show(key)} must be a string")
            if key not in allowed:
                raise self.fail(_join(path, key), f"unknown key; allowed: {', '.join(allowed)}")
        hints = typing.get_type_hints(cls)
        values: dict[str, Any] = {}
        for f in fields:
            m = _meta(f)
            fpath = _join(path, f.name)
            if f.name in data:
                values[f.name] = self.value(hints[f.name], m, data[f.name], fpath)
            elif m.absent is not _UNSET:
                values[f.name] = m.absent
            elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise self.fail(fpath, "required field missing")
        try:
            obj = cls(**values)
        except FieldError as exc:
            raise self.invalid(path, exc) from None
        except (ValueError, TypeError) as exc:
            raise self.fail(path, str(exc)) from None
        finish = getattr(obj, "config_finish", None)
        if finish is not None:
            try:
                obj = finish()
            except FieldError as exc:
                raise self.invalid(path, exc) from None
        return obj

    def value(self, tp: Any, m: _Meta, value: object, path: str) -> Any:
        if m.check is not None:
            try:
                return m.check(value)
            except FieldError as exc:
                raise self.invalid(path, exc) from None
        origin = typing.get_origin(tp)
        args = typing.get_args(tp)
        if origin in (Union, types.UnionType):
            if value is None and type(None) in args:
                return None
            rest = [a for a in args if a is not type(None)]
            if len(rest) == 1:
                return self.value(rest[0], m, value, path)
            raise self.fail(path, f"unsupported type {tp!r}")
        if origin is tuple:
            if not isinstance(value, list | tuple):
                raise self.fail(path, f"{show(value)} must be a list")
            if len(args) == 2 and args[1] is Ellipsis:
                item_meta = _Meta(ge=m.ge, gt=m.gt, le=m.le, lt=m.lt, choices=m.choices)
                return tuple(
                    self.value(args[0], item_meta, v, f"{path}[{i}]") for i, v in enumerate(value)
                )
            if len(value) != len(args):
                raise self.fail(path, f"{show(value)} must be a list of {len(args)} items")
            return tuple(
                self.value(a, _Meta(), v, f"{path}[{i}]")
                for i, (a, v) in enumerate(zip(args, value, strict=True))
            )
        if dataclasses.is_dataclass(tp) and isinstance(tp, type):
            return self.dataclass(tp, value, path)
        if isinstance(tp, type) and issubclass(tp, enum.Enum):
            allowed = ", ".join(str(e.value) for e in tp)
            for e in tp:
                if value == e.value and type(value) is type(e.value):
                    return e
            raise self.fail(path, f"{show(value)} must be one of {allowed}")
        if tp is bool:
            if not isinstance(value, bool):
                raise self.fail(path, f"{show(value)} must be true or false")
            return value
        if tp is int:
            if isinstance(value, bool) or not isinstance(value, int) or not _in_bounds(m, value):
                raise self.fail(path, f"{show(value)} must be {_bounds_text(m, 'an integer')}")
            return value
        if tp is float:
            finite = _bounded(m)
            ok = _is_number(value) and (not finite or math.isfinite(value))  # type: ignore[arg-type]
            if not ok or not _in_bounds(m, float(value)):  # type: ignore[arg-type]
                noun = "a finite number" if finite else "a number"
                raise self.fail(path, f"{show(value)} must be {_bounds_text(m, noun)}")
            return float(value)  # type: ignore[arg-type]
        if tp is str:
            if m.choices is not None:
                if not isinstance(value, str) or value not in m.choices:
                    raise self.fail(path, f"{show(value)} must be one of {', '.join(m.choices)}")
                return value
            if not isinstance(value, str):
                raise self.fail(path, f"{show(value)} must be a string")
            return value
        if tp is Any or tp is object:
            return value
        raise self.fail(path, f"unsupported type {tp!r}")


def from_data(cls: type[_T], data: object, *, source: str, path: str = "") -> _T:
    """Read plain data into the dataclass ``cls``, strictly (see the module docstring).

    ``source`` names where the data came from (usually a file) and ``path`` where
    in it the mapping sits; both lead every error message.
    """
    return _Reader(source).dataclass(cls, data, path)


def read_value(tp: Any, data: object, *, source: str, path: str) -> Any:
    """Read one value of type ``tp`` (a dataclass, a tuple type, a scalar) strictly."""
    return _Reader(source).value(tp, _Meta(), data, path)


def load_json(cls: type[_T], path: str | Path) -> _T:
    """Read a JSON file (as written from :func:`to_data`) into ``cls``, strictly.

    Any problem -- missing or unreadable file, not JSON, a wrong field -- is a
    :class:`ConfigError` whose one-line message starts with the path.
    """
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{source}: file not found") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{source}: not UTF-8 text ({exc.reason})") from None
    except OSError as exc:
        raise ConfigError(f"{source}: cannot read: {exc.strerror}") from None
    try:
        data = json.loads(text)
    except ValueError as exc:
        raise ConfigError(" ".join(f"{source}: not JSON: {exc}".split())) from None
    return from_data(cls, data, source=source)


def dump_json(obj: object) -> str:
    """The JSON text of :func:`to_data` of ``obj`` (sorted keys, indented, newline-ended)."""
    return json.dumps(to_data(obj), indent=2, sort_keys=True) + "\n"


def to_data(obj: object) -> Any:
    """Plain data for a configuration: dataclasses as dicts of their data fields (in
    field order), tuples as lists, enums as their values; other values unchanged."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {
            f.name: to_data(getattr(obj, f.name)) for f in dataclasses.fields(obj) if _meta(f).data
        }
    if isinstance(obj, enum.Enum):
        return obj.value
    if isinstance(obj, list | tuple):
        return [to_data(v) for v in obj]
    if isinstance(obj, Mapping):
        return {k: to_data(v) for k, v in obj.items()}
    return obj


def _type_text(tp: Any) -> str:
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin in (Union, types.UnionType):
        return " or ".join(_type_text(a) for a in args)
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return f"list of {_type_text(args[0])}"
        return "[" + ", ".join(_type_text(a) for a in args) + "]"
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        return " | ".join(str(e.value) for e in tp)
    if tp is type(None):
        return "null"
    return getattr(tp, "__name__", str(tp))


def field_docs(cls: type[Any], prefix: str = "") -> list[str]:
    """One line per data field of ``cls`` (nested sections flattened with dots):
    ``path: type and bounds [default] (unit) description``, for a ``--fields`` listing."""
    lines: list[str] = []
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        m = _meta(f)
        if not m.data:
            continue
        name = f"{prefix}{f.name}"
        tp = hints[f.name]
        if m.allowed:
            what = m.allowed
        elif m.choices is not None:
            what = " | ".join(m.choices)
        elif _bounded(m):
            what = _bounds_text(m, _type_text(tp))
        else:
            what = _type_text(tp)
        given = f.default if f.default is not dataclasses.MISSING else m.absent
        if given is _UNSET and f.default_factory is dataclasses.MISSING:
            dflt = " (required)"
        elif given is _UNSET or dataclasses.is_dataclass(given):
            dflt = ""  # a section: its fields' defaults follow
        elif given == "" and m.check is not None:
            dflt = " [derived]"
        else:
            dflt = f" [{show(to_data(given))}]"
        unit = f" ({m.unit})" if m.unit else ""
        doc = f" {m.doc}" if m.doc else ""
        lines.append(f"{name}: {what}{dflt}{unit}{doc}")
        inner = tp
        for a in typing.get_args(tp) or ():
            if dataclasses.is_dataclass(a):
                inner = a
        if dataclasses.is_dataclass(inner) and isinstance(inner, type):
            sub = f"{name}[]." if typing.get_origin(tp) is tuple else f"{name}."
            lines += field_docs(inner, sub)
    return lines
