"""File output that never leaves a half-written file behind."""
from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path


def current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; move it into place only on success."""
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
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)


#: Largest input the product reads, by kind, bytes.
MAX_CRANE_FILE = 1 << 20
MAX_LOG_FILE = 64 << 20


def read_limited(path, limit: int, what: str) -> bytes:
    """The bytes of ``path``, refusing (``ValueError``) a file larger than ``limit`` bytes
    (an endless one such as ``/dev/zero`` included) without reading more than that."""
    try:
        with open(path, "rb") as fh:
            raw = fh.read(limit + 1)
    except OSError as err:
        raise ValueError(f"cannot read {what} {str(path)!r}: {err.strerror or err}") from None
    if len(raw) > limit:
        raise ValueError(f"{what} {str(path)!r} is larger than {limit / 2**20:g} MiB: refused")
    return raw
