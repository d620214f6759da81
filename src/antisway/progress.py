"""Progress bars for long runs (tqdm): a live bar on a terminal, a few plain lines in a log.

Every long computation takes an optional ``progress(done, total)`` callable; this module
turns a tqdm bar into one.
"""
from __future__ import annotations

import sys
from contextlib import contextmanager

from tqdm import tqdm

__all__ = ["LOG_INTERVAL", "progress_bar"]

#: Seconds between lines when the output is not a terminal (a log file, CI).
LOG_INTERVAL = 10.0


class _Lines:
    """A stream for tqdm that writes each refresh as its own line (no carriage returns)."""

    def __init__(self, stream):
        self.stream = stream

    def write(self, s: str) -> None:
        s = s.replace("\r", "").strip()
        if s:
            self.stream.write(s + "\n")

    def flush(self) -> None:
        self.stream.flush()


@contextmanager
def progress_bar(label: str, total: int, quiet: bool = False, stream=None):
    """A progress bar as a ``progress(done, total)`` callable.

    Parameters
    ----------
    label : str
        Shown before the bar ("calibrate").
    total : int
        Number of work items; a callback may change it.
    quiet : bool
        No output at all.
    stream : file-like, optional
        Where to write (default ``sys.stderr``). On a terminal the bar is redrawn in
        place; otherwise a plain line is written at the start, every ``LOG_INTERVAL``
        seconds and at the end.

    Yields
    ------
    callable
        ``progress(done, total=None)``: ``done`` items of ``total`` are finished.
    """

    stream = sys.stderr if stream is None else stream
    tty = getattr(stream, "isatty", lambda: False)()
    options = {} if tty else {"file": _Lines(stream), "mininterval": LOG_INTERVAL,
                              "maxinterval": LOG_INTERVAL, "ascii": True}
    bar = tqdm(total=max(1, int(total)), desc=label, disable=quiet, leave=True,
               file=options.pop("file", stream), dynamic_ncols=tty,
               bar_format="{desc}: {percentage:3.0f}%|{bar:25}| {n_fmt}/{total_fmt} "
                          "[{elapsed}<{remaining}]" if tty else
                          "{desc}: {n_fmt}/{total_fmt} ({percentage:.0f} %) {elapsed}",
               **options)

    def update(done: int, new_total: int | None = None) -> None:
        if new_total is not None and new_total != bar.total:
            bar.total = max(1, int(new_total))
        bar.update(max(0, int(done) - bar.n))

    try:
        yield update
        update(bar.total)
    finally:
        bar.close()
