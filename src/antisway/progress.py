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
        Number of work items; it stays fixed for the stage (a callback that counts in
        other units, chunks of the items, is shown as its share).
    quiet : bool
        No output at all.
    stream : file-like, optional
        Where to write (default ``sys.stderr``). On a terminal the bar is redrawn in
        place; otherwise a plain line is written at the start, every ``LOG_INTERVAL``
        seconds and at the end.

    Yields
    ------
    callable
        ``progress(done, of=None)``: ``done`` items are finished, or ``done`` of ``of``
        units of the same work.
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

    def update(done: int, of: int | None = None) -> None:
        # the stage's total stays fixed: work counted in other units (chunks of it) is
        # shown as its share of the stage's items
        if of is not None and int(of) != bar.total:
            done = round(int(done) * bar.total / max(1, int(of)))
        bar.update(max(0, min(int(done), bar.total) - bar.n))

    try:
        yield update
        update(bar.total)
    finally:
        bar.close()
