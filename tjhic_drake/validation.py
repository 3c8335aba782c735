"""The checks a scenario's fields go through when it is loaded, as one small set of
helpers. Each returns the checked value (as a float or a numpy array) or raises
:class:`~tjhic_drake.errors.ConfigurationError` naming the field.

They are used by the ``validate(field)`` methods of the config dataclasses, which the
scenario loader calls once (tjhic_drake.run.scenario); systems' constructors trust their
validated configs.
"""

from __future__ import annotations

import math
import typing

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


def _in(unit: str) -> str:
    return f" ({unit})" if unit else ""


def _eg(example) -> str:
    return f", e.g. {example}" if example is not None else ""
