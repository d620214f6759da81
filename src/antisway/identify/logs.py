"""Measured logs as they come off a drive or PLC: columns found by name, units, separators.

A log is CSV text with a header row. :func:`read_log` finds

* the separator (``,``, ``;``, tab or ``|``) from the header line;
* the time column by name (``t``, ``time``, ``timestamp``, ...), its unit from a ``_s``,
  ``_ms`` or ``_us`` suffix or, where the name says nothing, from the sample spacing (a
  median spacing of 1 or more is milliseconds, of 1000 or more microseconds: no swing is
  measured usefully at 1 Hz or slower);
* the swing angle by name (``theta``, ``angle``, ``sway``, ``swing``, ``rope_angle``...),
  radians unless it ends in ``_deg``;
* a trolley position (``trolley``, ``position``, ``x``...) or speed (``speed``,
  ``velocity``...) column, when there is one, so that the fit can start where the drive
  stopped;
* a rope length (``rope``, ``cable_length``, ``hoist``...), when there is one, so that each
  stretch at one rope is identified on its own.

``columns`` (``--columns``), ``trolley`` (``--trolley``) and ``rope`` (``--rope-column``)
name them explicitly; ``angle_unit`` (``--angle-unit``) overrides the angle's suffix.

The angle is taken about its equilibrium: an encoder that reads pi hanging down, or any
other fixed reading, is measured from its circular mean. Only non-finite samples (a row
that is not a number, or infinite) and isolated spikes (a sample far from both of its
neighbours, which agree) are refused, by row. Rows are
read as a stream: memory grows with the samples kept, not with the columns of the file.
"""
from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass

import numpy as np

from ..files import WORKBOOK_MAGIC

__all__ = ["LogError", "Log", "DriveLog", "read_log", "read_drive_log", "SETPOINT_NAMES",
           "MEASURED_NAMES", "TIME_UNITS", "ANGLE_UNITS", "TIME_NAMES", "ANGLE_NAMES",
           "TROLLEY_NAMES", "SPEED_NAMES", "ROPE_NAMES", "SPIKE_RAD", "EQUILIBRIUM_RAD"]

#: Header names (lower case, unit suffix removed) of each kind of column, in preference order.
TIME_NAMES = ("t", "time", "timestamp", "time_stamp", "zeit", "elapsed", "sec", "seconds")
ANGLE_NAMES = ("theta", "theta3", "angle", "sway", "sway_angle", "swing", "swing_angle",
               "rope_angle", "phi", "load_angle", "payload_angle")
TROLLEY_NAMES = ("trolley", "trolley_position", "trolley_pos", "position", "pos", "x",
                 "trolley_x")
SPEED_NAMES = ("speed", "trolley_speed", "velocity", "trolley_velocity", "v", "trolley_v")
SETPOINT_NAMES = ("setpoint", "set_point", "speed_setpoint", "speed_ref", "v_ref", "reference",
                  "speed_cmd", "speed_command", "command", "cmd", "v_set", "v_cmd")
MEASURED_NAMES = ("speed_meas", "measured_speed", "speed_act", "actual_speed", "speed_actual",
                  "v_meas", "v_act", "v_actual", "v_measured") + SPEED_NAMES
ROPE_NAMES = ("rope", "rope_length", "rope_len", "cable", "cable_length", "hoist",
              "hoist_length", "hoist_position", "l_rope")
#: The units an angle column may be in.
ANGLE_UNITS = ("rad", "deg")
#: A sample this far from both neighbours (rad), and ten times further than they are from
#: each other, is a spike.
SPIKE_RAD = 0.05
#: An equilibrium reading further from zero than this (rad) is taken out of the angle.
EQUILIBRIUM_RAD = np.pi / 4

_UNIT = re.compile(r"^(.*?)(?:[_ \[(]+(s|ms|us|deg|rad|m|m_s|mm|m/s)[\])]?)?$")
_TIME_SCALE = {"s": 1.0, "ms": 1e-3, "us": 1e-6}
#: The time units a log's time column may be in.
TIME_UNITS = tuple(_TIME_SCALE)


class LogError(ValueError):
    """A log that cannot be used; the message says which row or column and why."""


@dataclass(frozen=True, eq=False)
class Log:
    """A swing log, read and checked.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Time, s, strictly increasing (rows whose angle is NaN dropped).
    theta : ndarray, shape (n,)
        Swing angle, rad.
    trolley : ndarray, shape (n,), or None
        Trolley position (m) or speed (m/s), as ``trolley_kind`` says.
    trolley_kind : str or None
        ``"position"`` or ``"speed"``.
    dropped : int
        NaN angle samples dropped.
    columns : dict
        What was used: ``time``, ``angle``, ``trolley`` and ``rope`` column names, the time
        and angle units, the separator, and ``equilibrium_rad``, the reading taken out of
        the angle (0 for an angle about zero).
    rope : ndarray, shape (n,), or None
        Rope length, m.
    """

    t: np.ndarray
    theta: np.ndarray
    trolley: np.ndarray | None
    trolley_kind: str | None
    dropped: int
    columns: dict
    rope: np.ndarray | None = None


def _base(name: str) -> tuple[str, str | None]:
    """(name without its unit suffix, the unit) of a header cell, lower case."""
    m = _UNIT.match(name.strip().lower())
    return m.group(1).strip(), m.group(2)


def _find(header, names):
    bases = [_base(h)[0] for h in header]
    for want in names:
        if want in bases:
            return bases.index(want)
    return None


def _separator(first_line: str) -> str:
    counts = {s: first_line.count(s) for s in (",", ";", "\t", "|")}
    sep = max(counts, key=counts.get)
    return sep if counts[sep] else ","


#: Longest header row read, characters, and most columns: a log has a few dozen.
MAX_HEADER = 64 * 1024
MAX_COLUMNS = 4096
#: A log's time span may hold at most this many median steps per row (its gaps marked, not
#: filled, beyond that the analysis would be sized by a wild time).
MAX_SPAN_STEPS = 100
#: Rows converted to numbers at a time (memory stays with the numbers, not the text).
CHUNK_ROWS = 100_000


def _text_lines(text):
    """The log's text as lines read as they are needed (bytes decoded as UTF-8 on the way);
    a spreadsheet workbook is refused with the way to a CSV."""
    head = bytes(text[:8]) if isinstance(text, (bytes, bytearray)) else b""
    if head.startswith(WORKBOOK_MAGIC):
        raise LogError("the log is a spreadsheet workbook (.xlsx or .xls), not CSV text: export "
                       "the sheet as CSV (comma separated) and give that")
    # utf-8-sig: a byte-order mark some loggers write is not part of the first column's name
    if isinstance(text, (bytes, bytearray)):
        return io.TextIOWrapper(io.BytesIO(text), encoding="utf-8-sig", newline="")
    return io.StringIO(text.removeprefix("\ufeff"), newline="")


def read_log(text, columns: tuple[str, str] | None = None, trolley: str | None = None,
             time_unit: str | None = None, angle_unit: str | None = None,
             rope: str | None = None) -> Log:
    """The time, angle and (if any) trolley samples of a CSV log with a header row.

    Parameters
    ----------
    text : str or bytes
        The CSV (bytes are decoded as UTF-8 while they are read, so a large log is never
        held twice).
    columns : (str, str), optional
        Names of the time and angle columns (default: found by name, see the module
        docstring; the first two columns of a two-column file).
    trolley : str, optional
        Name of a trolley position or speed column (default: found by name, if any);
        ``"none"`` ignores one.
    time_unit : {"s", "ms", "us"}, optional
        Overrides the unit found from the name or the spacing.
    angle_unit : {"rad", "deg"}, optional
        Overrides the angle column's suffix (default radians unless it ends in ``_deg``).
    rope : str, optional
        Name of a rope length column, m (default: found by name, if any); ``"none"``
        ignores one.

    Returns
    -------
    Log

    Raises
    ------
    LogError
        A ``ValueError``: not CSV, no header or data row, a column that cannot be found or
        is not numeric, or time that does not increase.
    """
    lines = _text_lines(text)
    try:
        return _read(lines, columns, trolley, time_unit, angle_unit, rope)
    except UnicodeDecodeError:
        raise LogError("the log is not UTF-8 text") from None


def _optional(header, name, names, what, taken):
    """The index of an optional column: named (``"none"``: no column), else found by name."""
    if name is not None and name.lower() == "none":
        return None
    if name is not None:
        if name not in header:
            raise LogError(f"{what} column {name!r} not in the header (columns: "
                           f"{', '.join(header)})")
        return header.index(name)
    found = None
    for group in names:
        found = _find(header, group)
        if found is not None:
            break
    return None if found in taken else found


def _header(lines) -> tuple[list, str]:
    """(cells, separator) of a log's header row, read with a size limit."""
    first = ""
    while not first.strip():
        first = lines.readline(MAX_HEADER + 1)
        if len(first) > MAX_HEADER:
            raise LogError(f"the header row is longer than {MAX_HEADER // 1024} KiB: not a log's "
                           "header")
        if not first:
            raise LogError("the log needs a header row and at least one data row")
    if first.count(_separator(first)) >= MAX_COLUMNS:
        raise LogError(f"the header row has more than {MAX_COLUMNS} columns: not a log's header")
    sep = _separator(first)
    try:
        return [h.strip() for h in next(csv.reader([first], delimiter=sep))], sep
    except csv.Error as err:
        raise LogError(f"not readable as CSV: {err}") from None


def _columns(lines, sep, need, what) -> list:
    """The columns ``need`` (indices) of the rows that follow, as floats; ``what`` holds
    (kind, name, NaN allowed) of each, for the errors. Rows are converted a chunk at a time."""
    width = max(need) + 1
    done = [[] for _ in need]   # converted chunks
    cells = [[] for _ in need]  # text of the chunk being read
    first_row = 2
    try:
        for n, row in enumerate(csv.reader(lines, delimiter=sep), start=2):
            if not row or not any(c.strip() for c in row):
                continue
            if len(row) < width:
                raise LogError(f"row {n} has {len(row)} fields; expected at least {width}")
            for store, k in zip(cells, need):
                store.append(row[k])
            if len(cells[0]) == CHUNK_ROWS:
                for d, c, (w, name, nan) in zip(done, cells, what):
                    d.append(_numbers(c, w, name, nan, first_row))
                    c.clear()
                first_row = n + 1
    except csv.Error as err:
        raise LogError(f"not readable as CSV: {err}") from None
    for d, c, (w, name, nan) in zip(done, cells, what):
        if c:
            d.append(_numbers(c, w, name, nan, first_row))
    if not done[0]:
        raise LogError("the log needs a header row and at least one data row")
    return [np.concatenate(d) for d in done]


def _seconds(t, name, time_unit) -> tuple[np.ndarray, str]:
    """A time column checked (strictly increasing, no wild jump) and in seconds, and its unit
    (``time_unit``, else the name's suffix, else the spacing)."""
    if t.size > 1 and np.any(np.diff(t) <= 0):
        n = int(np.argmax(np.diff(t) <= 0)) + 3
        raise LogError(f"time must increase strictly (row {n} does not)")
    if t.size > 2:
        _check_gaps(t, name)
    unit = time_unit or _base(name)[1]
    if unit not in _TIME_SCALE:
        spacing = float(np.median(np.diff(t))) if t.size > 1 else 0.0
        unit = "us" if spacing >= 1000 else "ms" if spacing >= 1 else "s"
    return t * _TIME_SCALE[unit], unit


def _read(lines, columns, trolley, time_unit, angle_unit, rope) -> Log:
    header, sep = _header(lines)
    if columns is not None:
        missing = [c for c in columns if c not in header]
        if missing:
            raise LogError(f"column {missing[0]!r} not in the header (columns: {', '.join(header)})")
        ti, ai = header.index(columns[0]), header.index(columns[1])
    else:
        ti, ai = _find(header, TIME_NAMES), _find(header, ANGLE_NAMES)
        if len(header) == 2 and (ti is None or ai is None):
            ti, ai = 0, 1
        if len(header) < 2:
            raise LogError("the log needs two columns: time and angle (found one; is the "
                           "separator , ; tab or |?)")
        if ti is None or ai is None or ti == ai:
            what = "time" if ti is None else "angle"
            raise LogError(f"no {what} column found by name among {', '.join(header)}: name "
                           "them with --columns TIME,ANGLE")
    if angle_unit is not None and angle_unit not in ANGLE_UNITS:
        raise LogError(f"angle_unit must be one of {', '.join(ANGLE_UNITS)} (got {angle_unit!r})")
    xi = _optional(header, trolley, (TROLLEY_NAMES, SPEED_NAMES), "trolley", (ti, ai))
    kind = None if xi is None else ("speed" if _base(header[xi])[0] in SPEED_NAMES else "position")
    ri = _optional(header, rope, (ROPE_NAMES,), "rope", (ti, ai, xi))
    optional = [(k, w) for k, w in ((xi, "trolley"), (ri, "rope")) if k is not None]
    need = [ti, ai] + [k for k, _ in optional]
    what = [("time", header[ti], False), ("angle", header[ai], True)] + \
        [(w, header[k], True) for k, w in optional]
    t, theta, *rest = _columns(lines, sep, need, what)
    extra = {w: v for (_, w), v in zip(optional, rest)}
    t, unit = _seconds(t, header[ti], time_unit)
    a_unit = angle_unit or ("deg" if _base(header[ai])[1] == "deg" else "rad")
    if a_unit == "deg":
        theta = np.radians(theta)
    keep = ~np.isnan(theta)
    _check_spikes(theta[keep], np.flatnonzero(keep), header[ai])
    theta, equilibrium = _about_equilibrium(theta)
    x = _held(extra.get("trolley"))
    r = _held(extra.get("rope"))
    if x is None:
        xi, kind = None, None
    if r is None:
        ri = None
    used = {"time": header[ti], "angle": header[ai], "trolley": header[xi] if xi is not None else None,
            "trolley_kind": kind, "rope": header[ri] if ri is not None else None,
            "time_unit": unit, "angle_unit": a_unit, "separator": sep,
            "equilibrium_rad": equilibrium}
    return Log(t[keep], theta[keep], None if x is None else x[keep], kind, int((~keep).sum()), used,
               None if r is None else r[keep])


@dataclass(frozen=True, eq=False)
class DriveLog:
    """A drive's log of speed set-points and measured trolley speed.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Time, s, strictly increasing (rows with a NaN dropped).
    setpoint, speed : ndarray, shape (n,)
        The speed set-point sent to the drive and the trolley speed measured, m/s.
    columns : dict
        The ``time``, ``setpoint`` and ``speed`` column names, the time unit and separator.
    """

    t: np.ndarray
    setpoint: np.ndarray
    speed: np.ndarray
    columns: dict


def read_drive_log(text, columns: tuple[str, str, str] | None = None,
                   time_unit: str | None = None) -> DriveLog:
    """The time, speed set-point and measured speed of a drive's CSV log.

    Parameters
    ----------
    text : str or bytes
        The CSV, with a header row.
    columns : (str, str, str), optional
        Names of the time, set-point and measured speed columns (default: found by name:
        :data:`TIME_NAMES`, :data:`SETPOINT_NAMES`, :data:`MEASURED_NAMES`).
    time_unit : {"s", "ms", "us"}, optional

    Returns
    -------
    DriveLog

    Raises
    ------
    LogError
    """
    lines = _text_lines(text)
    try:
        header, sep = _header(lines)
        if columns is not None:
            missing = [c for c in columns if c not in header]
            if missing:
                raise LogError(f"column {missing[0]!r} not in the header (columns: "
                               f"{', '.join(header)})")
            idx = [header.index(c) for c in columns]
        else:
            idx = [_find(header, TIME_NAMES), _find(header, SETPOINT_NAMES),
                   _find(header, MEASURED_NAMES)]
            for k, what in zip(idx, ("time", "set-point", "measured speed")):
                if k is None:
                    raise LogError(f"no {what} column found by name among {', '.join(header)}: "
                                   "name them with --columns TIME,SETPOINT,SPEED")
        if len(set(idx)) < 3:
            raise LogError("the time, set-point and speed columns must be three columns")
        names = [header[k] for k in idx]
        t, u, v = _columns(lines, sep, idx, [("time", names[0], False), ("set-point", names[1], True),
                                             ("speed", names[2], True)])
    except UnicodeDecodeError:
        raise LogError("the log is not UTF-8 text") from None
    t, unit = _seconds(t, names[0], time_unit)
    keep = ~(np.isnan(u) | np.isnan(v))
    return DriveLog(t[keep], u[keep], v[keep], {"time": names[0], "setpoint": names[1],
                                                "speed": names[2], "time_unit": unit,
                                                "separator": sep})


def _held(x):
    """An optional column with its gaps filled by the last known value (a drive log's
    convention); None when it holds no number at all."""
    if x is None:
        return None
    bad = ~np.isfinite(x)
    if bad.all():
        return None
    if bad.any():
        idx = np.where(~bad, np.arange(x.size), 0)
        np.maximum.accumulate(idx, out=idx)
        x = x[idx]
        x[: int(np.argmax(~bad))] = x[int(np.argmax(~bad))]
    return x


def _check_spikes(theta, rows, name) -> None:
    """Refuse an isolated spike: a sample far from both neighbours, which agree."""
    if theta.size < 3:
        return
    # each sample against the two nearest others (the ends against the next two)
    padded = np.concatenate([theta[2:3], theta, theta[-3:-2]])
    before, after = padded[:-2], padded[2:]
    gap = np.minimum(np.abs(theta - before), np.abs(theta - after))
    spread = np.abs(after - before)
    spread[0], spread[-1] = abs(theta[2] - theta[1]), abs(theta[-2] - theta[-3])
    spike = (gap > SPIKE_RAD) & (0.1 * gap > spread)
    if spike.any():
        k = int(np.argmax(spike))
        near = ", ".join(f"{v:.6g}" for v in (theta[max(k - 1, 0)], theta[min(k + 1, theta.size - 1)]))
        raise LogError(f"angle sample {rows[k] + 1} (column {name!r}) is a spike: {theta[k]:.6g} "
                       f"rad beside {near}; remove the row (or blank the cell) to identify the "
                       "rest")


def _about_equilibrium(theta) -> tuple[np.ndarray, float]:
    """The angle measured from its circular mean where that is far from zero (an encoder
    that reads pi hanging down), and the reading taken out, rad."""
    finite = theta[np.isfinite(theta)]
    if finite.size == 0:
        return theta, 0.0
    centre = float(np.angle(np.mean(np.exp(1j * finite))))
    if abs(centre) <= EQUILIBRIUM_RAD:
        wild = np.abs(theta) > np.pi  # NaN compares False: a lost sample stays lost
        if wild.any():
            k = int(np.argmax(wild))
            raise LogError(f"angle sample {k + 1} is {theta[k]:.6g} rad: more than pi from the "
                           "swing's equilibrium, not a swing angle (a column in degrees is "
                           "named *_deg, or give --angle-unit deg)")
        return theta, 0.0
    return np.angle(np.exp(1j * (theta - centre))), centre


def _check_gaps(t, name) -> None:
    """Refuse a time column whose span holds far more steady steps than the log has rows:
    one wild time (a clock reset, ``1e308``) would size the analysis by it."""
    step = np.diff(t)
    h = float(np.median(step))
    span = float(t[-1] - t[0])
    if np.isfinite(span) and span / h <= max(MAX_SPAN_STEPS * t.size, 1e6):
        return
    k = int(np.argmax(step))
    raise LogError(f"time jumps from {t[k]:.6g} to {t[k + 1]:.6g} at row {k + 3} (column {name!r}; "
                   f"the median step is {h:.6g}): the log spans {span / h:.3g} steps but holds "
                   f"{t.size} rows; cut the log at the jump")


def _numbers(cells, what, name, allow_nan, first_row=2):
    """A column of text cells as floats; one line naming the first bad row otherwise."""
    try:
        arr = np.array([c.strip() or "nan" for c in cells], dtype=float)
    except ValueError:
        for n, c in enumerate(cells, start=first_row):
            try:
                float(c.strip() or "nan")
            except ValueError:
                raise LogError(f"row {n}: {what} {c!r} (column {name!r}) is not a number") from None
        raise  # pragma: no cover - the loop finds the cell numpy refused
    if not allow_nan and not np.all(np.isfinite(arr)):
        n = int(np.argmax(~np.isfinite(arr))) + first_row
        raise LogError(f"row {n}: {what} must be finite (column {name!r})")
    if np.any(np.isinf(arr)):
        n = int(np.argmax(np.isinf(arr))) + first_row
        raise LogError(f"row {n}: {what} must be finite or NaN (column {name!r})")
    return arr
