"""Reading and writing the product's files: size-limited reads, atomic writes, and output
directories that appear whole or not at all.

Every command that writes goes through here, so a failed or interrupted run never leaves
a half-written file or directory behind.
"""
from __future__ import annotations

import csv
import dataclasses
import io
import json
import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

__all__ = ["MAX_CRANE_FILE", "MAX_LOG_FILE", "current_umask", "read_limited", "atomic_path",
           "write_text", "check_target", "transactional_dir", "write_csv", "write_json"]

#: Largest input the product reads, by kind, bytes.
MAX_CRANE_FILE = 1 << 20
MAX_LOG_FILE = 1 << 30  # a 10 kHz log of a shift with a few columns


def current_umask() -> int:
    """The process's file-creation mask, read without changing it.

    Returns
    -------
    int
    """
    mask = os.umask(0)
    os.umask(mask)
    return mask


def read_limited(path, limit: int, what: str) -> bytes:
    """The bytes of a file, read with a size limit.

    Parameters
    ----------
    path : str or Path
        File to read.
    limit : int
        Largest accepted size, bytes. At most ``limit + 1`` bytes are ever read, so an
        endless file such as ``/dev/zero`` is refused in bounded memory.
    what : str
        What the file is, for the error message ("crane file", "log").

    Returns
    -------
    bytes

    Raises
    ------
    ValueError
        The file cannot be read, or is larger than ``limit``.
    """
    try:
        with open(path, "rb") as fh:
            raw = fh.read(limit + 1)
    except OSError as err:
        raise ValueError(f"cannot read {what} {str(path)!r}: {err.strerror or err}") from None
    if len(raw) > limit:
        raise ValueError(f"{what} {str(path)!r} is larger than {limit / 2**20:g} MiB: refused")
    return raw


@contextmanager
def atomic_path(path):
    """A temporary path beside ``path``, moved into place only if the block succeeds.

    Parameters
    ----------
    path : str or Path
        The final file.

    Yields
    ------
    Path
        Write here.

    Raises
    ------
    ValueError
        The directory of ``path`` does not exist.
    """
    path = Path(path)
    if path.parent and not path.parent.exists():
        raise ValueError(f"output directory {str(path.parent)!r} does not exist")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent or ".")
    os.close(fd)
    os.chmod(tmp, 0o666 & ~current_umask())  # mkstemp makes 0600; give a normal file's mode
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def write_text(path, text: str) -> None:
    """Write text to a file atomically.

    Parameters
    ----------
    path : str or Path
    text : str
    """
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def check_target(path, force: bool) -> Path:
    """Refuse an output target before any work is done.

    Parameters
    ----------
    path : str or Path
    force : bool
        Accept a non-empty directory (it will be replaced).

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        ``path`` is a file, or a non-empty directory and ``force`` is false.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"--out {str(path)!r} exists and is not a directory")
    if path.is_dir() and any(path.iterdir()) and not force:
        raise ValueError(f"output directory {str(path)!r} is not empty; "
                         "use --force to replace it")
    return path


@contextmanager
def transactional_dir(path, force: bool = False):
    """A fresh temporary directory that replaces ``path`` only if the block succeeds.

    An interrupted or failed run leaves ``path`` exactly as it was.

    Parameters
    ----------
    path : str or Path
    force : bool
        Replace a non-empty directory.

    Yields
    ------
    Path
        Write everything here.

    Raises
    ------
    ValueError
        See :func:`check_target`.
    """
    path = check_target(path, force)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.partial-", dir=path.parent))
    os.chmod(tmp, 0o777 & ~current_umask())  # mkdtemp makes 0700
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if path.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{path.name}.old-", dir=path.parent))
        os.rmdir(old)
        os.rename(path, old)
        os.rename(tmp, path)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.rename(tmp, path)


def _fmt(v):
    return repr(v) if isinstance(v, float) else v


def _as_dict(row) -> dict:
    return dataclasses.asdict(row) if dataclasses.is_dataclass(row) else row


def write_csv(path, rows: list, columns: list | None = None) -> None:
    """Rows (dicts or dataclasses) as CSV, floats at full precision (``repr``).

    Parameters
    ----------
    path : str or Path
    rows : list of dict or dataclass
    columns : list of str, optional
        Column order; by default the first row's field order.
    """
    rows = [_as_dict(r) for r in rows]
    columns = columns or list(rows[0])
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([_fmt(r[c]) for c in columns])
    write_text(path, buf.getvalue())


def write_json(path, obj) -> None:
    """An object as indented JSON with sorted keys (numpy scalars as floats), atomically.

    Parameters
    ----------
    path : str or Path
    obj : object
    """
    write_text(path, json.dumps(obj, indent=2, sort_keys=True, default=float) + "\n")
