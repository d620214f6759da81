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
import stat
import tempfile
from contextlib import contextmanager
from pathlib import Path

__all__ = ["MAX_CRANE_FILE", "MAX_LOG_FILE", "OUTPUT_MARK", "current_umask", "read_limited",
           "atomic_path", "write_text", "resolve_out", "check_target", "mark_output", "transactional_dir",
           "write_csv", "write_json"]

#: Largest input the product reads, by kind, bytes.
MAX_CRANE_FILE = 1 << 20
MAX_LOG_FILE = 1 << 30  # a 10 kHz log of a shift with a few columns
#: Bytes read at a time from a stream.
READ_CHUNK = 1 << 20

#: The file in every output directory antisway makes, listing what it wrote there:
#: ``--force`` replaces a directory only when this file lists everything it holds.
OUTPUT_MARK = ".antisway-output"


def current_umask() -> int:
    """The process's file-creation mask, read without changing it.

    Returns
    -------
    int
    """
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: The first bytes of a zip (an .xlsx workbook) and of an OLE file (an .xls workbook).
WORKBOOK_MAGIC = (b"PK\x03\x04", b"\xd0\xcf\x11\xe0")


def read_limited(path, limit: int, what: str) -> bytes:
    """The bytes of a file, read with a size limit.

    Parameters
    ----------
    path : str or Path
        File to read.
    limit : int
        Largest accepted size, bytes. A larger regular file is refused before it is read; a
        stream is read in pieces of :data:`READ_CHUNK`, at most ``limit + 1`` bytes, and
        refused at its first NUL byte (every file antisway reads is text); a device such
        as ``/dev/zero`` is refused unread.
    what : str
        What the file is, for the error message ("crane file", "log").

    Returns
    -------
    bytes

    Raises
    ------
    ValueError
        The file cannot be read, is a device, holds NUL bytes or is larger than ``limit``.
    """
    try:
        with open(path, "rb") as fh:
            mode = os.fstat(fh.fileno()).st_mode
            if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
                raise ValueError(f"{what} {str(path)!r} is a device, not a file: refused")
            if stat.S_ISREG(mode) and os.fstat(fh.fileno()).st_size > limit:
                raise ValueError(f"{what} {str(path)!r} is larger than {limit / 2**20:g} MiB: refused")
            chunks, size = [], 0
            while size <= limit:  # a pipe: in pieces, each looked at as it comes
                piece = fh.read(min(READ_CHUNK, limit + 1 - size))
                if not piece:
                    break
                if size == 0 and piece.startswith(WORKBOOK_MAGIC):
                    raise ValueError(f"{what} {str(path)!r} is a spreadsheet workbook (.xlsx or "
                                     ".xls), not text: export the sheet as CSV (comma "
                                     "separated) and give that")
                if b"\0" in piece:
                    raise ValueError(f"{what} {str(path)!r} holds NUL bytes: not a text file")
                chunks.append(piece)
                size += len(piece)
    except OSError as err:
        raise ValueError(f"cannot read {what} {str(path)!r}: {err.strerror or err}") from None
    if size > limit:
        raise ValueError(f"{what} {str(path)!r} is larger than {limit / 2**20:g} MiB: refused")
    return b"".join(chunks)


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
    OSError
        Writing failed (a full disk, say): it names ``path``, not the temporary file.
    """
    path = Path(path)
    if path.parent and not path.parent.exists():
        raise ValueError(f"output directory {str(path.parent)!r} does not exist")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix,
                                   dir=path.parent or ".")
    except OSError as err:
        raise OSError(err.errno, err.strerror, str(path)) from None
    os.close(fd)
    os.chmod(tmp, 0o666 & ~current_umask())  # mkstemp makes 0600; give a normal file's mode
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except OSError as err:
        if err.filename in (None, tmp, str(tmp)):  # a full disk names no file, or the temporary one
            raise OSError(err.errno, err.strerror, str(path)) from None
        raise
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


def resolve_out(path) -> Path:
    """``--out`` with a symbolic link followed: output goes where the link points (the
    link itself stays); a link to nowhere is refused.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        ``path`` is a dangling link.
    """
    path = Path(path)
    if path.is_symlink():
        if not path.exists():
            raise ValueError(f"--out {str(path)!r} is a symbolic link to a missing path "
                             f"({os.readlink(path)!r}): point it at a directory or choose another --out")
        return Path(os.path.realpath(path))
    return path


def _protected(path: Path) -> str | None:
    """What ``path`` is when it is ``/``, the home directory, the working directory or one
    above it (None otherwise)."""
    real = Path(os.path.realpath(path))
    here = Path(os.path.realpath(os.getcwd()))
    home = Path(os.path.realpath(os.path.expanduser("~")))
    if real == Path(real.anchor):
        return "the file system's root"
    if real == home:
        return "the home directory"
    if real == here:
        return "the working directory"
    if real in here.parents:
        return "above the working directory"
    return None


def _foreign(path: Path) -> list:
    """What ``path`` (a directory) holds that antisway's mark does not list: all of it
    without a mark."""
    names = sorted(p.name for p in path.iterdir())
    try:
        mark = json.loads((path / OUTPUT_MARK).read_text())
        listed = set(mark["entries"]) | {OUTPUT_MARK}
    except (OSError, ValueError, KeyError, TypeError):
        return names
    return [n for n in names if n not in listed]


def check_target(path, force: bool) -> Path:
    """Refuse an output target before any work is done.

    ``force`` replaces only what antisway wrote: a directory whose :data:`OUTPUT_MARK`
    lists everything in it, never one that holds anything else, nor ``/``, the home
    directory, the working directory or a directory above it.

    Parameters
    ----------
    path : str or Path
        ``--out``; a symbolic link to a directory is followed.
    force : bool
        Accept a non-empty directory that antisway wrote (it will be replaced).

    Returns
    -------
    Path
        Where the output goes (the link's target for a link).

    Raises
    ------
    ValueError
        ``path`` is a file or a dangling link, or a non-empty directory and ``force`` is
        false, or one that ``force`` may not replace.
    """
    path = resolve_out(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"--out {str(path)!r} exists and is not a directory")
    if path.is_dir() and any(path.iterdir()):
        if not force:
            raise ValueError(f"output directory {str(path)!r} is not empty; "
                             "use --force to replace it")
        what = _protected(path)
        if what:
            raise ValueError(f"--out {str(path)!r} is {what}: --force never replaces /, the "
                             "home directory, the working directory or one above it; choose "
                             "a new --out")
        foreign = _foreign(path)
        if foreign:
            shown = ", ".join(repr(n) for n in foreign[:3]) + (", ..." if len(foreign) > 3 else "")
            raise ValueError(f"--out {str(path)!r} holds what antisway did not write ({shown}): "
                             "--force replaces only antisway's own output; choose a new --out")
    return path


def mark_output(path, entries=None) -> None:
    """Write :data:`OUTPUT_MARK` into an output directory, listing its entries.

    Parameters
    ----------
    path : str or Path
        The directory.
    entries : iterable of str, optional
        The names to list (default: what it holds now).
    """
    path = Path(path)
    names = sorted(set(entries) if entries is not None else
                   {p.name for p in path.iterdir()} - {OUTPUT_MARK})
    write_json(path / OUTPUT_MARK, {"written_by": "antisway", "entries": names})


@contextmanager
def transactional_dir(path, force: bool = False):
    """A fresh temporary directory that replaces ``path`` only if the block succeeds.

    An interrupted or failed run leaves ``path`` exactly as it was, and no temporary
    directory behind. The target is checked again when the work is done: a directory that
    another run wrote meanwhile is not replaced (without ``force``, or with ``force`` when
    it holds what antisway did not write).

    Parameters
    ----------
    path : str or Path
    force : bool
        Replace a non-empty directory antisway wrote (see :func:`check_target`).

    Yields
    ------
    Path
        Write everything here.

    Raises
    ------
    ValueError
        See :func:`check_target`; or the target was filled while the run worked.
    """
    path = check_target(path, force)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.partial-", dir=path.parent))
    try:
        os.chmod(tmp, 0o777 & ~current_umask())  # mkdtemp makes 0700
        yield tmp
        mark_output(tmp)
        _commit(tmp, path, force)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _commit(tmp: Path, path: Path, force: bool) -> None:
    """Move the finished ``tmp`` to ``path``: atomically onto a missing or empty
    directory; over a full one only as :func:`check_target` allows, now."""
    try:
        os.rename(tmp, path)  # no target, or an empty directory: replaced atomically
        return
    except OSError as err:
        if not path.is_dir() or not any(path.iterdir()):
            raise OSError(err.errno, err.strerror, str(path)) from None
    if not force:
        raise ValueError(f"output directory {str(path)!r} was filled while this run worked "
                         "(another run wrote it): nothing replaced; use --force to replace it")
    check_target(path, force)
    old = Path(tempfile.mkdtemp(prefix=f".{path.name}.old-", dir=path.parent))
    os.rmdir(old)
    os.rename(path, old)
    try:
        os.rename(tmp, path)
    except OSError:
        os.rename(old, path)  # put it back: nothing is lost
        raise
    shutil.rmtree(old, ignore_errors=True)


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
