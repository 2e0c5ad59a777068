"""Generic machinery for nested, validated settings trees built from dataclasses.

A settings tree is a dataclass whose fields are plain values (float, int, str, bool,
lists of floats) or other settings dataclasses.  :func:`build` turns a nested ``dict``
(typically parsed YAML) into such a tree, rejecting unknown keys, wrong types and
values that a field's ``metadata`` forbids, with the dotted path of the bad entry in
the message.  :func:`as_dict` turns the tree back into plain data.

Field metadata understood by :func:`build`:

``choices``
    allowed values of a string field;
``min`` / ``max``
    inclusive bounds of a number;
``gt``
    exclusive lower bound of a number;
``length``
    required length of a list field.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from typing import Any


class SettingsError(ValueError):
    """A settings document is malformed; the message names the offending entry."""


def _check_number(path: str, value: Any, meta: dict, kind: type) -> Any:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SettingsError(f"{path}: expected a number, got {value!r}")
    if kind is int:
        if float(value) != int(value):
            raise SettingsError(f"{path}: expected an integer, got {value!r}")
        value = int(value)
    else:
        value = float(value)
        if not math.isfinite(value):
            raise SettingsError(f"{path}: must be finite, got {value!r}")
    if "min" in meta and value < meta["min"]:
        raise SettingsError(f"{path}: must be >= {meta['min']}, got {value!r}")
    if "max" in meta and value > meta["max"]:
        raise SettingsError(f"{path}: must be <= {meta['max']}, got {value!r}")
    if "gt" in meta and not value > meta["gt"]:
        raise SettingsError(f"{path}: must be > {meta['gt']}, got {value!r}")
    return value


def _convert(path: str, value: Any, tp: Any, meta: dict) -> Any:
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin is typing.Union:  # Optional[X]
        if value is None and type(None) in args:
            return None
        inner = [a for a in args if a is not type(None)]
        return _convert(path, value, inner[0], meta)
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, dict):
            raise SettingsError(f"{path}: expected a mapping, got {value!r}")
        return build(tp, value, path)
    if origin in (list, tuple):
        if not isinstance(value, (list, tuple)):
            raise SettingsError(f"{path}: expected a list, got {value!r}")
        if "length" in meta and len(value) != meta["length"]:
            raise SettingsError(f"{path}: expected {meta['length']} entries, got {len(value)}")
        item = args[0] if args else Any
        return [_convert(f"{path}[{i}]", v, item, {}) for i, v in enumerate(value)]
    if tp is float or tp is int:
        return _check_number(path, value, meta, tp)
    if tp is bool:
        if not isinstance(value, bool):
            raise SettingsError(f"{path}: expected true or false, got {value!r}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise SettingsError(f"{path}: expected a string, got {value!r}")
        if "choices" in meta and value not in meta["choices"]:
            raise SettingsError(f"{path}: must be one of {list(meta['choices'])}, got {value!r}")
        return value
    return value


def build(cls: type, data: dict | None, path: str = "") -> Any:
    """Build the settings dataclass ``cls`` from a nested mapping, validating every entry.

    Parameters
    ----------
    cls : type
        A dataclass whose fields all have defaults.
    data : dict or None
        Values overriding the defaults; ``None`` gives the defaults.
    path : str
        Dotted prefix used in error messages.

    Returns
    -------
    object
        An instance of ``cls``.

    Raises
    ------
    SettingsError
        On an unknown key, a wrong type or a value outside its documented range.
    """
    data = dict(data or {})
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        where = path or "top level"
        raise SettingsError(f"{where}: unknown key(s) {unknown}; known: {sorted(fields)}")
    kwargs = {}
    for name, field in fields.items():
        sub = f"{path}.{name}" if path else name
        if name in data:
            kwargs[name] = _convert(sub, data[name], hints[name], dict(field.metadata))
        # absent: the field's own default / default_factory applies
    obj = cls(**kwargs)
    check = getattr(obj, "validate", None)
    if check is not None:
        try:
            check()
        except SettingsError:
            raise
        except ValueError as exc:
            raise SettingsError(f"{path or cls.__name__}: {exc}") from None
    return obj


def as_dict(obj: Any) -> Any:
    """Plain-data (YAML-ready) copy of a settings tree."""
    return dataclasses.asdict(obj)


def deep_merge(base: dict, override: dict) -> dict:
    """Recursively merge ``override`` into a copy of ``base`` (mappings merge, the rest replaces)."""
    out = dict(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = value
    return out
