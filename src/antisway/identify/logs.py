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
  stopped.

``columns`` (``--columns``) and ``trolley`` (``--trolley``) name them explicitly. Rows are
read as a stream: memory grows with the samples kept, not with the columns of the file.
"""
from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass

import numpy as np

__all__ = ["LogError", "Log", "read_log", "TIME_UNITS", "TIME_NAMES", "ANGLE_NAMES", "TROLLEY_NAMES",
           "SPEED_NAMES"]

#: Header names (lower case, unit suffix removed) of each kind of column, in preference order.
TIME_NAMES = ("t", "time", "timestamp", "time_stamp", "zeit", "elapsed", "sec", "seconds")
ANGLE_NAMES = ("theta", "theta3", "angle", "sway", "sway_angle", "swing", "swing_angle",
               "rope_angle", "phi", "load_angle", "payload_angle")
TROLLEY_NAMES = ("trolley", "trolley_position", "trolley_pos", "position", "pos", "x",
                 "trolley_x")
SPEED_NAMES = ("speed", "trolley_speed", "velocity", "trolley_velocity", "v", "trolley_v")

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
        What was used: ``time``, ``angle`` and ``trolley`` column names, the time unit and
        the separator.
    """

    t: np.ndarray
    theta: np.ndarray
    trolley: np.ndarray | None
    trolley_kind: str | None
    dropped: int
    columns: dict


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


def read_log(text, columns: tuple[str, str] | None = None, trolley: str | None = None,
             time_unit: str | None = None) -> Log:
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

    Returns
    -------
    Log

    Raises
    ------
    LogError
        A ``ValueError``: not CSV, no header or data row, a column that cannot be found or
        is not numeric, or time that does not increase.
    """
    # utf-8-sig: a byte-order mark some loggers write is not part of the first column's name
    lines = io.TextIOWrapper(io.BytesIO(text), encoding="utf-8-sig", newline="") \
        if isinstance(text, (bytes, bytearray)) else io.StringIO(text.removeprefix("\ufeff"),
                                                                 newline="")
    try:
        return _read(lines, columns, trolley, time_unit)
    except UnicodeDecodeError:
        raise LogError("the log is not UTF-8 text") from None


def _read(lines, columns, trolley, time_unit) -> Log:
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
        header = [h.strip() for h in next(csv.reader([first], delimiter=sep))]
    except csv.Error as err:
        raise LogError(f"not readable as CSV: {err}") from None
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
    xi, kind = None, None
    if trolley is not None and trolley.lower() != "none":
        if trolley not in header:
            raise LogError(f"trolley column {trolley!r} not in the header (columns: "
                           f"{', '.join(header)})")
        xi = header.index(trolley)
    elif trolley is None:
        xi = _find(header, TROLLEY_NAMES)
        if xi is None:
            xi = _find(header, SPEED_NAMES)
    if xi is not None:
        kind = "speed" if _base(header[xi])[0] in SPEED_NAMES else "position"
        if xi in (ti, ai):
            xi, kind = None, None
    need = [ti, ai] + ([xi] if xi is not None else [])
    what = [("time", header[ti], False), ("angle", header[ai], True)] + \
        ([("trolley", header[xi], True)] if xi is not None else [])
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
    t, theta = np.concatenate(done[0]), np.concatenate(done[1])
    x = np.concatenate(done[2]) if xi is not None else None
    if t.size > 1 and np.any(np.diff(t) <= 0):
        n = int(np.argmax(np.diff(t) <= 0)) + 3
        raise LogError(f"time must increase strictly (row {n} does not)")
    if t.size > 2:
        _check_gaps(t, header[ti])
    unit = time_unit or _base(header[ti])[1]
    if unit not in _TIME_SCALE:
        spacing = float(np.median(np.diff(t))) if t.size > 1 else 0.0
        unit = "us" if spacing >= 1000 else "ms" if spacing >= 1 else "s"
    t = t * _TIME_SCALE[unit]
    if _base(header[ai])[1] == "deg":
        theta = np.radians(theta)
    wild = np.abs(theta) > np.pi  # NaN compares False: a lost sample stays lost
    if wild.any():
        k = int(np.argmax(wild))
        raise LogError(f"angle sample {k + 1} (column {header[ai]!r}) is {theta[k]:.6g} rad, beyond "
                       "+-pi: not a swing angle (a column in degrees is named *_deg)")
    keep = ~np.isnan(theta)
    if x is not None:
        # a gap in the trolley column: the last known value holds (a drive log's convention)
        bad = ~np.isfinite(x)
        if bad.all():
            x, kind, xi = None, None, None
        elif bad.any():
            idx = np.where(~bad, np.arange(x.size), 0)
            np.maximum.accumulate(idx, out=idx)
            x = x[idx]
            x[: int(np.argmax(~bad))] = x[int(np.argmax(~bad))]
    used = {"time": header[ti], "angle": header[ai], "trolley": header[xi] if xi is not None else None,
            "trolley_kind": kind, "time_unit": unit, "separator": sep}
    return Log(t[keep], theta[keep], None if x is None else x[keep], kind, int((~keep).sum()), used)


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
