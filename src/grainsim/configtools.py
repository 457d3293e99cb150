"""YAML to validated attrs objects, with errors that point into the file.

Generic machinery only; the schema itself is in :mod:`grainsim.config`, the
bounded reading of YAML in :mod:`grainsim.yamlfile`. Every error names the
file, the key path, the line and column, and what was expected; an unknown
key or plugin name suggests the closest valid ones.
"""

from __future__ import annotations

import difflib
import functools
import math
import types
import typing

import attrs

from grainsim.errors import ConfigError
from grainsim.yamlfile import Marks, parse_value, read_yaml


def apply_override(data: dict, assignment: str) -> tuple:
    """Apply ``dotted.key=value`` (value parsed as YAML) to ``data``; returns the key path."""
    key, sep, raw = assignment.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"an override must look like dotted.key=value, got {assignment!r}", "--set")
    path = tuple(part.strip() for part in key.strip().split("."))
    if not all(path):
        raise ConfigError(f"{key.strip()!r} is not a dotted key (an empty part)", "--set")
    value = parse_value(raw, f"--set {key.strip()}")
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


INT_LIMIT = 2**63
"""Integers must fit the 64-bit integers of numpy, numba and the sweep store."""


def _show(value) -> str:
    """A value for a message, cut short when long."""
    text = repr(value)
    return text if len(text) <= 80 else text[:60] + f"... ({len(text)} characters)"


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
        choices = [arg for arg in args if arg is not type(None)]
        if len(choices) == 1:
            return convert(choices[0], value, path, marks)
        for arg in args:
            if arg is type(None):
                continue
            try:
                return convert(arg, value, path, marks)
            except ConfigError:
                pass
        raise marks.error(path, f"expected {describe(tp)}, got {_show(value)}")
    if attrs.has(tp):
        return build(tp, value, path, marks)
    if origin in (list, tuple):
        (item,) = typing.get_args(tp)[:1] or (object,)
        if not isinstance(value, list):
            raise marks.error(path, f"expected a list, got {_show(value)}")
        items = [convert(item, v, path + (i,), marks) for i, v in enumerate(value)]
        return tuple(items) if origin is tuple else items
    if origin is dict:
        if not isinstance(value, dict):
            raise marks.error(path, f"expected a mapping, got {_show(value)}")
        return dict(value)
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise marks.error(path, f"expected a number, got {_show(value)}")
        try:
            number = float(value)
        except ValueError:
            raise marks.error(path, f"expected a number, got {_show(value)}") from None
        except OverflowError:
            raise marks.error(path, f"expected a finite number, got {_show(value)}") from None
        if not math.isfinite(number):
            raise marks.error(path, f"expected a finite number, got {_show(value)}")
        return number
    if tp is int:
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if isinstance(value, bool) or not isinstance(value, int):
            raise marks.error(path, f"expected an integer, got {_show(value)}")
        if not -INT_LIMIT <= value < INT_LIMIT:
            raise marks.error(path, f"expected an integer of at most 63 bits (|n| < 2^63), got {_show(value)}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise marks.error(path, f"expected true or false, got {_show(value)}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise marks.error(path, f"expected a string, got {_show(value)}")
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
        raise marks.error(path, f"expected a mapping of {cls.__name__} settings, got {_show(data)}")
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


NOT_IDENTITY = "grainsim_not_identity"
"""attrs metadata key of the fields that never change a run's numbers (``run.threads``):
never part of a config's identity, whatever their value."""


def unstructure(obj, identity: bool = False):
    """Plain data (for YAML) from attrs objects, with every default filled in.

    ``identity``: leave out the :func:`added_option` fields that are at their
    default and the :data:`NOT_IDENTITY` fields (the data that names a sweep point).
    """
    if attrs.has(type(obj)):
        return {
            f.name: unstructure(getattr(obj, f.name), identity)
            for f in attrs.fields(type(obj))
            if f.init and not (identity and (
                f.metadata.get(NOT_IDENTITY) or f.metadata.get(ADDED_OPTION) and getattr(obj, f.name) == f.default
            ))
        }
    if isinstance(obj, dict):
        return {k: unstructure(v, identity) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [unstructure(v, identity) for v in obj]
    return obj
