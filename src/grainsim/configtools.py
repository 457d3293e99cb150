"""YAML to validated attrs objects, with errors that point into the file.

Generic machinery only; the schema itself is in :mod:`grainsim.config`.
Every error names the file, the key path, the line and column, and what was
expected; an unknown key or plugin name suggests the closest valid ones.
"""

from __future__ import annotations

import difflib
import functools
import math
import types
import typing
from pathlib import Path

import attrs
import yaml


class ConfigError(ValueError):
    """A config that cannot be used, with where and why."""

    def __init__(self, message: str, source: str = "<config>", path: tuple = (), mark=None):
        self.source, self.path, self.mark, self.message = source, path, mark, message
        where = source
        if mark is not None:
            where += f":{mark[0]}:{mark[1]}"
        key = ".".join(map(str, path)) or "(top level)"
        super().__init__(f"{where}: {key}: {message}")


class Marks:
    """Line and column (1-based) of every key path in a YAML document."""

    def __init__(self, source: str, table: dict | None = None):
        self.source = source
        self.table = table or {}

    @classmethod
    def of_text(cls, text: str, source: str) -> "Marks":
        table: dict[tuple, tuple[int, int]] = {}

        def walk(node, path):
            if isinstance(node, yaml.MappingNode):
                for key, value in node.value:
                    sub = path + (key.value,)
                    table[sub] = (key.start_mark.line + 1, key.start_mark.column + 1)
                    walk(value, sub)
            elif isinstance(node, yaml.SequenceNode):
                for i, value in enumerate(node.value):
                    table[path + (i,)] = (value.start_mark.line + 1, value.start_mark.column + 1)
                    walk(value, path + (i,))

        root = yaml.compose(text, Loader=yaml.SafeLoader)
        if root is not None:
            walk(root, ())
        return cls(source, table)

    def at(self, path: tuple):
        """The mark of ``path``, or of its closest marked ancestor."""
        while path:
            if path in self.table:
                return self.table[path]
            path = path[:-1]
        return None

    def error(self, path: tuple, message: str) -> ConfigError:
        return ConfigError(message, self.source, path, self.at(path))


def read_yaml(path: str | Path) -> tuple[dict, Marks]:
    """Parse a YAML file with the safe loader; a syntax error becomes a ConfigError."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError(f"cannot read the file ({exc.strerror})", str(path)) from None
    try:
        data = yaml.safe_load(text)
        marks = Marks.of_text(text, str(path))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = (mark.line + 1, mark.column + 1) if mark else None
        raise ConfigError(f"not valid YAML: {getattr(exc, 'problem', exc)}", str(path), (), where) from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError("the document must be a mapping of keys to values", str(path), (), (1, 1))
    return data, marks


def apply_override(data: dict, assignment: str) -> tuple:
    """Apply ``dotted.key=value`` (value parsed as YAML) to ``data``; returns the key path."""
    key, sep, raw = assignment.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"an override must look like dotted.key=value, got {assignment!r}", "--set")
    path = tuple(part for part in key.strip().split("."))
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError:
        value = raw
    node = data
    for depth, part in enumerate(path[:-1]):
        child = node.get(part)
        if child is None:
            child = node[part] = {}
        if not isinstance(child, dict):
            raise ConfigError(f"cannot set a key below {'.'.join(path[: depth + 1])}, which is not a mapping", "--set", path)
        node = child
    node[path[-1]] = value
    return path


def suggest(name: str, known) -> str:
    """' (did you mean ...?)' for the closest matches of ``name`` in ``known``."""
    close = difflib.get_close_matches(str(name), list(known), n=3, cutoff=0.5)
    return f"; did you mean {' or '.join(map(repr, close))}?" if close else ""


def describe(tp) -> str:
    """A short human name of a type annotation."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        return " or ".join(describe(a) for a in args) + " (or null)"
    if origin in (list, tuple):
        return "a list"
    if origin is dict:
        return "a mapping"
    return {float: "a number", int: "an integer", str: "a string", bool: "true or false"}.get(tp, getattr(tp, "__name__", str(tp)))


def convert(tp, value, path: tuple, marks: Marks):
    """``value`` converted to annotation ``tp``; ConfigError if it does not fit."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return convert(arg, value, path, marks)
            except ConfigError as exc:
                errors.append(exc)
        raise marks.error(path, f"expected {describe(tp)}, got {value!r}")
    if attrs.has(tp):
        return build(tp, value, path, marks)
    if origin in (list, tuple):
        (item,) = typing.get_args(tp)[:1] or (object,)
        if not isinstance(value, list):
            raise marks.error(path, f"expected a list, got {value!r}")
        items = [convert(item, v, path + (i,), marks) for i, v in enumerate(value)]
        return tuple(items) if origin is tuple else items
    if origin is dict:
        if not isinstance(value, dict):
            raise marks.error(path, f"expected a mapping, got {value!r}")
        return dict(value)
    if tp is float:
        if isinstance(value, bool):
            raise marks.error(path, f"expected a number, got {value!r}")
        if isinstance(value, str):
            try:
                value = float(value)
            except ValueError:
                raise marks.error(path, f"expected a number, got {value!r}") from None
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise marks.error(path, f"expected a finite number, got {value!r}")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                return int(value)
            raise marks.error(path, f"expected an integer, got {value!r}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise marks.error(path, f"expected true or false, got {value!r}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise marks.error(path, f"expected a string, got {value!r}")
        return value
    return value


@functools.cache
def _type_hints(cls) -> dict:
    # Resolving annotations is most of the cost of a build; sweeps build thousands.
    return typing.get_type_hints(cls)


def build(cls, data, path: tuple, marks: Marks):
    """An instance of attrs class ``cls`` from a mapping, validated field by field."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise marks.error(path, f"expected a mapping of {cls.__name__} settings, got {data!r}")
    fields = attrs.fields_dict(cls)
    hints = _type_hints(cls)
    for key in data:
        if key not in fields or not fields[key].init:
            allowed = ", ".join(k for k, f in fields.items() if f.init)
            raise marks.error(path + (key,), f"unknown key{suggest(key, fields)} (allowed: {allowed})")
    kwargs = {}
    for name, field in fields.items():
        if name not in data or not field.init:
            continue
        value = convert(hints.get(name, object), data[name], path + (name,), marks)
        if field.validator is not None:
            try:
                field.validator(None, field, value)
            except (ValueError, TypeError) as exc:
                raise marks.error(path + (name,), str(exc)) from None
        kwargs[name] = value
    try:
        return cls(**kwargs)
    except (ValueError, TypeError) as exc:
        raise marks.error(path, str(exc)) from None


ADDED_OPTION = "grainsim_added_option"
"""attrs metadata key of the fields made by :func:`added_option`."""


def added_option(default, validator=None):
    """An attrs field for an option added after sweep stores were first filled.

    At its default such an option stays out of a config's identity
    (``unstructure(..., identity=True)``, which names sweep points): a store
    made before the option existed still names its runs, which are the runs
    at the default. Any other value is part of the identity, like every field.
    """
    return attrs.field(default=default, validator=validator, metadata={ADDED_OPTION: True})


def unstructure(obj, identity: bool = False):
    """Plain data (for YAML) from attrs objects, with every default filled in.

    ``identity``: leave out the :func:`added_option` fields that are at their
    default (the data that names a sweep point).
    """
    if attrs.has(type(obj)):
        return {
            f.name: unstructure(getattr(obj, f.name), identity)
            for f in attrs.fields(type(obj))
            if f.init and not (identity and f.metadata.get(ADDED_OPTION) and getattr(obj, f.name) == f.default)
        }
    if isinstance(obj, dict):
        return {k: unstructure(v, identity) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [unstructure(v, identity) for v in obj]
    return obj
