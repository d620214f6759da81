"""A plain progress bar on stderr (a line per step when stderr is not a terminal)."""
from __future__ import annotations

import sys
import time


class Progress:
    """``with Progress("calibrate", total) as bar: bar.update(done)``."""

    def __init__(self, label: str, total: int = 1, stream=None, enabled: bool = True):
        self.label, self.total = label, max(1, int(total))
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.tty = getattr(self.stream, "isatty", lambda: False)()
        self._next_mark = 0  # non-terminal output: a line at 0, 25, 50, 75 and 100 %
        self._t0 = time.perf_counter()

    def __enter__(self):
        self.update(0)
        return self

    def update(self, done: int, total: int | None = None) -> None:
        if total is not None:
            self.total = max(1, int(total))
        if not self.enabled:
            return
        pct = int(100 * min(done, self.total) / self.total)
        if self.tty:
            bar = "#" * (pct // 4)
            self.stream.write(f"\r{self.label:<14} [{bar:<25}] {pct:3d}%")
            self.stream.flush()
        elif pct >= self._next_mark:
            self.stream.write(f"{self.label}: {pct}%\n")
            self.stream.flush()
            self._next_mark = (pct // 25 + 1) * 25

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.update(self.total)
        if self.enabled:
            how = f"done in {time.perf_counter() - self._t0:.1f} s" if exc_type is None \
                else "interrupted"
            self.stream.write(f" {how}\n" if self.tty else f"{self.label}: {how}\n")
            self.stream.flush()
        return False
