"""The checks a scenario's fields go through when it is loaded, as one small set of
helpers. Each returns the checked value (as a float or a numpy array) or raises
:class:`~tjhic_drake.errors.ConfigurationError` naming the field.

They are used by the ``validate(field)`` methods of the config dataclasses, which the
scenario loader calls once (tjhic_drake.run.scenario); systems' constructors trust their
validated configs.
"""

from __future__ import annotations

import dataclasses as dc
import errno
import math
import os
import typing
from pathlib import Path

import numpy as np

from tjhic_drake.errors import config_error


def require_finite(field: str, value, unit: str = "") -> float:
    """A finite number."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise config_error(field, value, f"must be a number{_in(unit)}") from None
    if not math.isfinite(number):
        raise config_error(field, value, f"must be a finite number{_in(unit)}")
    return number


def require_positive(field: str, value, unit: str = "", example=None) -> float:
    """A finite number > 0."""
    number = require_finite(field, value, unit)
    if not number > 0:
        raise config_error(field, value, f"must be positive{_in(unit)}{_eg(example)}")
    return number


def require_nonnegative(field: str, value, unit: str = "", note: str = "") -> float:
    """A finite number >= 0."""
    number = require_finite(field, value, unit)
    if number < 0:
        raise config_error(field, value, f"must be >= 0{_in(unit)}{note}")
    return number


def require_range(field: str, value, low: float, high: float, unit: str = "") -> float:
    """A finite number in [low, high]."""
    number = require_finite(field, value, unit)
    if not low <= number <= high:
        raise config_error(field, value, f"must lie within [{low}, {high}]{_in(unit)}")
    return number


def require_vector(field: str, value, size: "int | None" = None, *, positive=False,
                   nonnegative=False, what: str = "numbers") -> np.ndarray:
    """A list of ``size`` finite numbers (any length when ``size`` is None), optionally
    all > 0 or all >= 0."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        array = None
    count = f"{size} " if size is not None else ""
    sign = " positive" if positive else (" non-negative" if nonnegative else "")
    expected = f"must be {count}{sign.strip() + ' ' if sign else ''}finite {what}"
    if array is None or array.ndim != 1 or (size is not None and array.size != size):
        raise config_error(field, value, expected)
    if not np.all(np.isfinite(array)) or (positive and np.any(array <= 0)) \
            or (nonnegative and np.any(array < 0)):
        raise config_error(field, value, expected)
    return array


def require_unit_vector(field: str, value, meaning: str) -> np.ndarray:
    """A 3-vector of norm 1."""
    array = require_vector(field, value, 3)
    if not abs(np.linalg.norm(array) - 1.0) <= 1e-9:
        raise config_error(field, value, f"must be a unit 3-vector ({meaning})")
    return array


def require_one_of(field: str, value, choices: typing.Sequence[str]) -> str:
    """One of ``choices``."""
    if value not in choices:
        raise config_error(field, value, "must be one of " +
                           ", ".join(repr(c) for c in choices))
    return value


def require_increasing(field: str, values: typing.Sequence[float], start: float = 0.0,
                       unit: str = "s") -> np.ndarray:
    """Finite values that start at ``start`` and increase strictly."""
    array = require_vector(field, values)
    if array.size == 0 or array[0] != start:
        raise config_error(field, list(values), f"must start at {start} {unit}")
    if np.any(np.diff(array) <= 0):
        raise config_error(field, list(values), "must increase strictly")
    return array


def require_multiple(field: str, value, step: float, step_field: str) -> int:
    """A positive whole multiple of ``step``; returns the multiple."""
    number = require_positive(field, value, "s")
    ratio = number / step
    steps = int(round(ratio))
    if steps < 1 or abs(ratio - steps) > 1e-9 * max(1.0, ratio):
        raise config_error(field, value, f"must be a whole multiple of {step_field} = "
                           f"{step} s (e.g. {step}, {2 * step}, {4 * step})")
    return steps


def require_at_least(field: str, value, minimum: float, minimum_field: str,
                     unit: str = "s") -> float:
    """A finite number >= ``minimum`` (the value of the field ``minimum_field``)."""
    number = require_finite(field, value, unit)
    if number < minimum:
        raise config_error(field, value, f"must be at least {minimum_field} = {minimum} "
                           f"{unit}: nothing happens between the plant's steps")
    return number


def require_all_finite(value, field: str = "") -> None:
    """Every number anywhere in ``value`` is finite: a walk over dataclasses, Drake's
    serializable types (their ``__fields__``), lists, tuples, dicts and numpy arrays,
    naming the first NaN or infinity by its field path, e.g. ``task.waypoints[1].time``.
    Run once on a loaded scenario, before its own checks, so that no field (figure
    limits, model directives' poses, ...) can let a non-finite number through."""
    def child(name):
        return f"{field}.{name}" if field else name

    if isinstance(value, bool) or value is None or isinstance(value, (str, int)):
        return
    if isinstance(value, float):
        if not math.isfinite(value):
            raise config_error(field or "scenario", value, "must be a finite number, "
                               "not NaN or infinite")
    elif isinstance(value, np.ndarray):
        if value.dtype.kind in "fc" and not np.all(np.isfinite(value)):
            raise config_error(field or "scenario", value.tolist(), "must hold finite "
                               "numbers only, not NaN or infinite")
    elif isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            require_all_finite(item, f"{field}[{i}]")
    elif isinstance(value, dict):
        for key, item in value.items():
            require_all_finite(item, child(key))
    elif dc.is_dataclass(value):
        for f in dc.fields(value):
            require_all_finite(getattr(value, f.name), child(f.name))
    elif hasattr(type(value), "__fields__"):
        for f in type(value).__fields__:
            require_all_finite(getattr(value, f.name), child(f.name))


def require_known_fields(schema: type, data, field: str = "") -> None:
    """Every key of ``data`` (untyped YAML, as Drake's yaml_load reads it: a tagged
    mapping carries ``_tag``) is a field of ``schema`` (a dataclass, or a Drake schema
    class with ``__fields__``), nested sections and list items included; otherwise a
    ConfigurationError on the first unknown one, by its whole path, with the section's
    valid names and the closest of them."""
    import difflib

    fields = _schema_fields(schema)
    if fields is None or not isinstance(data, dict):
        return
    for key, value in data.items():
        if key == "_tag":
            continue
        path = f"{field}.{key}" if field else str(key)
        if key not in fields:
            close = difflib.get_close_matches(str(key), list(fields), n=1)
            where = f"of {field}" if field else "of a scenario"
            raise config_error(path, value, (
                f"is not a field {where}" + (f" (did you mean {close[0]}?)" if close else "")
                + f"; its fields are: {', '.join(fields)}"))
        _require_known_in(fields[key], value, path)


def _schema_fields(schema) -> "dict | None":
    """name → type of a dataclass's or Drake schema class's fields; None for others."""
    if dc.is_dataclass(schema) and isinstance(schema, type):
        hints = typing.get_type_hints(schema)
        return {f.name: hints.get(f.name, f.type) for f in dc.fields(schema)}
    fields = getattr(schema, "__fields__", None)
    if isinstance(fields, tuple) and all(hasattr(f, "name") for f in fields):
        return {f.name: f.type for f in fields}
    return None


def _require_known_in(kind, value, path: str) -> None:
    """require_known_fields for a value of the annotated type ``kind``; a value of the
    wrong shape for it (a word for a number, a number or a word for a list or a
    section) is refused here too, by its path (Drake's reader names no field)."""
    origin, args = typing.get_origin(kind), typing.get_args(kind)
    _require_shape(kind, origin, value, path)
    if origin is typing.Union:
        options = [a for a in args if a is not type(None)]
        tag = value.get("_tag", "").lstrip("!") if isinstance(value, dict) else ""
        chosen = [a for a in options if getattr(a, "__name__", "") == tag] if tag else []
        candidates = [a for a in (chosen or options) if _schema_fields(a) is not None]
        if candidates and (len(candidates) == 1 or chosen):
            _require_known_in(candidates[0], value, path)
        return
    if origin in (list, typing.List) and isinstance(value, list) and args:
        for i, item in enumerate(value):
            _require_known_in(args[0], item, f"{path}[{i}]")
        return
    if _schema_fields(kind) is not None:
        require_known_fields(kind, value, path)


def _require_shape(kind, origin, value, path: str) -> None:
    """A ConfigurationError on ``path`` when ``value`` cannot be a ``kind``: a float or
    int field given a word (or a list, or a section), a list field given a scalar or a
    section, a section (a dataclass) given a scalar or a list."""
    if kind in (float, int) and not isinstance(value, bool):
        if isinstance(value, (int, float)):
            return
        if isinstance(value, str):
            try:
                float(value)
                return
            except ValueError:
                pass
        raise config_error(path, value, f"must be a number{', a whole one' if kind is int else ''}"
                           f", not {_shape_name(value)}")
    if origin in (list, typing.List) and not isinstance(value, list):
        raise config_error(path, value, f"must be a list, [a, b, ...], not "
                           f"{_shape_name(value)}")
    if dc.is_dataclass(kind) and isinstance(kind, type) and not isinstance(value, dict):
        raise config_error(path, value, "must be a section of fields, {name: value, ...} "
                           f"(its fields: {', '.join(_schema_fields(kind))}), not "
                           f"{_shape_name(value)}")


def _shape_name(value) -> str:
    if value is None:
        return "nothing (null)"
    if isinstance(value, dict):
        return "a section"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, str):
        return "a word"
    if isinstance(value, bool):
        return "true or false"
    return "a number"


def _in(unit: str) -> str:
    return f" ({unit})" if unit else ""


def _eg(example) -> str:
    return f", e.g. {example}" if example is not None else ""


def path_problem(path: "str | Path", want: str = "file") -> "str | None":
    """Why ``path`` is not an existing ``want`` ("file" or "folder"), in the words of one
    error line, or None when it is one. A loop of symbolic links, a link to nothing and
    a path through a file each get their own words (a loop was "no such file", or a raw
    RuntimeError from Path.resolve naming another field)."""
    path = Path(path)
    try:
        os.stat(path)
    except OSError as e:
        if e.errno == errno.ELOOP:
            return "is, or passes through, a loop of symbolic links (one pointing back at " \
                   "another)"
        if os.path.islink(path):
            return f"is a symbolic link to '{os.readlink(path)}', which does not exist"
        if e.errno == errno.ENOTDIR:
            return "has a file where its path needs a folder"
        if e.errno == errno.EACCES:
            return "cannot be reached (permission denied on a folder of its path)"
        if e.errno == errno.ENOENT:
            return "no such file" if want == "file" else "no such folder"
        return f"cannot be read ({e.strerror or e})"
    if want == "file" and os.path.isdir(path):
        return "is a folder, not a file"
    if want == "folder" and not os.path.isdir(path):
        return "is a file, not a folder"
    return None

