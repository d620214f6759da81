"""What every crane-file section checks with: the one error, numbers in ranges, tables and
their keys, and the ranges shared by several sections."""
from __future__ import annotations

import math
from dataclasses import fields

from ...constants import LENGTH_RANGE

__all__ = ["ConfigError", "number", "table", "no_unknown", "speed", "accel", "whole", "choice",
           "given", "field_names", "choices_and_numbers", "MAX_LENGTH", "SPEED_RANGE", "ACCEL_RANGE", "JERK_RANGE",
           "MIN_TOLERANCE_DEG", "MAX_TRAVEL"]

MAX_LENGTH = LENGTH_RANGE[1]
#: Drive speeds (m/s) and accelerations (m/s^2) a crane file accepts, trolley, bridge and
#: hoist: beyond them no crane drive exists, and their squares and ratios stay far inside
#: floating point.
SPEED_RANGE = (1e-3, 20.0)
ACCEL_RANGE = (1e-3, 20.0)
#: A jerk limit, of the drive or of a plan, m/s^3.
JERK_RANGE = (1e-3, 1e4)
#: The smallest residual swing a plan may be asked for, deg: a tenth of a milliradian's
#: hundredth, below which the programme's constraints are rounding noise.
MIN_TOLERANCE_DEG = 1e-3
#: Longest move a crane file may give, m.
MAX_TRAVEL = 1e4


class ConfigError(ValueError):
    """A crane file that cannot be used; the message names the key and what is allowed."""


def number(key, value, lo=None, hi=None, lo_open=True, hi_open=False, unit=""):
    """A crane-file number checked against its range.

    Parameters
    ----------
    key : str
        The key's dotted name, for the message.
    value : object
        What the file holds there.
    lo, hi : float, optional
        Range ends (None: unbounded).
    lo_open, hi_open : bool
        Whether each end is excluded.
    unit : str
        The file's unit of the number, for the message.

    Returns
    -------
    float

    Raises
    ------
    ConfigError
        Not a number, not finite, or out of range (the message names key, value, range).
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{key} must be a number (got {type(value).__name__} {value!r})")
    v = float(value)
    bad = not math.isfinite(v) or (lo is not None and (v <= lo if lo_open else v < lo)) or \
        (hi is not None and (v >= hi if hi_open else v > hi))
    if bad:
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        rng = f"{left}{lo if lo is not None else '-inf'}, {hi if hi is not None else 'inf'}{right}"
        raise ConfigError(f"{key} must lie in {rng}{' ' + unit if unit else ''} (got {value!r})")
    return v


def whole(key, value, lo, hi):
    """A crane-file integer in ``[lo, hi]``.

    Parameters
    ----------
    key : str
        The key's dotted name, for the message.
    value : object
        What the file holds there.
    lo, hi : int
        The range's ends, both allowed.

    Returns
    -------
    int

    Raises
    ------
    ConfigError
        Not an integer (a bool is not), or out of range.
    """
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise ConfigError(f"{key} must be an integer in [{lo}, {hi}] (got {value!r})")
    return value


def choice(key, value, allowed):
    """A crane-file string from fixed choices.

    Parameters
    ----------
    key : str
        The key's dotted name, for the message.
    value : object
        What the file holds there.
    allowed : tuple of str

    Returns
    -------
    str

    Raises
    ------
    ConfigError
        Not one of ``allowed`` (the message lists them).
    """
    if value not in allowed:
        raise ConfigError(f"{key} must be one of {', '.join(repr(c) for c in allowed)} "
                          f"(got {value!r})")
    return value


def table(key, value) -> dict:
    """A TOML table, checked.

    Parameters
    ----------
    key : str
        The table's dotted name, for the message.
    value : object
        What the file holds there.

    Returns
    -------
    dict
        ``value``.

    Raises
    ------
    ConfigError
        ``value`` is not a table.
    """
    if not isinstance(value, dict):
        raise ConfigError(f"{key} must be a table (got {type(value).__name__} {value!r})")
    return value


def no_unknown(section, table, allowed):
    """Refuse a key that is not allowed.

    Parameters
    ----------
    section : str
        The table's dotted name, for the message.
    table : dict
    allowed : tuple of str

    Raises
    ------
    ConfigError
        A key of ``table`` not in ``allowed`` (the message lists them).
    """
    for k in table:
        if k not in allowed:
            raise ConfigError(f"unknown key {section}.{k} (allowed: {', '.join(allowed)})")


def speed(key, value):
    """A drive speed.

    Parameters
    ----------
    key : str
        The key's dotted name, for the message.
    value : object
        What the file holds there.

    Returns
    -------
    float
        m/s, in :data:`SPEED_RANGE`.
    """
    return number(key, value, *SPEED_RANGE, lo_open=False, unit="m/s")


def accel(key, value):
    """A drive acceleration.

    Parameters
    ----------
    key : str
        The key's dotted name, for the message.
    value : object
        What the file holds there.

    Returns
    -------
    float
        m/s^2, in :data:`ACCEL_RANGE`.
    """
    return number(key, value, *ACCEL_RANGE, lo_open=False, unit="m/s^2")


def field_names(section_type) -> tuple:
    """The keys a typed section takes: its fields.

    Parameters
    ----------
    section_type : type
        A section dataclass.

    Returns
    -------
    tuple of str
    """
    return tuple(f.name for f in fields(section_type))


def given(section) -> dict:
    """The fields of ``section`` that are not None, as keyword arguments.

    Parameters
    ----------
    section : a section dataclass

    Returns
    -------
    dict
        Field name to value.
    """
    return {f.name: getattr(section, f.name) for f in fields(section)
            if getattr(section, f.name) is not None}


def choices_and_numbers(section, table, ranges, choices, integers=()) -> dict:
    """A section of strings from fixed choices and numbers in ranges (its keys already
    checked), as keyword arguments of its type.

    Parameters
    ----------
    section : str
        The section's name, for the messages.
    table : dict
        What the file gives.
    ranges : dict
        Key to (low, high, low end open, unit) of each number.
    choices : dict
        Key to the allowed strings.
    integers : tuple of str
        The keys among ``ranges`` that take whole numbers.

    Returns
    -------
    dict

    Raises
    ------
    ConfigError
    """
    out = {}
    for key, value in table.items():
        if key in choices:
            out[key] = choice(f"{section}.{key}", value, choices[key])
            continue
        lo, hi, lo_open, unit = ranges[key]
        if key in integers and (isinstance(value, bool) or not isinstance(value, int)):
            raise ConfigError(f"{section}.{key} must be an integer in [{lo}, {hi}] (got {value!r})")
        checked = number(f"{section}.{key}", value, lo, hi, lo_open=lo_open, unit=unit)
        out[key] = int(checked) if key in integers else checked
    return out
