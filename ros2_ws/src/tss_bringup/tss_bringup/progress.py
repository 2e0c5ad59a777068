"""A one-line progress display for long runs (stderr, rewritten in place on a TTY)."""

from __future__ import annotations

import sys
import time


class Progress:
    """Print ``label  42% | text`` at most every ``interval`` seconds of wall time
    (default: 0.5 s on a terminal, rewritten in place; 5 s into a log, a line each)."""

    def __init__(self, label: str, interval: float | None = None, stream=sys.stderr):
        self.label = label
        self.stream = stream
        self.tty = stream.isatty()
        self.interval = interval if interval is not None else (0.5 if self.tty else 5.0)
        self._last = 0.0
        self._start = time.monotonic()

    def due(self) -> bool:
        """Whether a call now would print (the interval since the last line is over)."""
        return time.monotonic() - self._last >= self.interval

    def __call__(self, fraction: float, text: str = "", force: bool = False) -> None:
        now = time.monotonic()
        if not force and now - self._last < self.interval:
            return
        self._last = now
        line = f"{self.label} {100.0 * min(max(fraction, 0.0), 1.0):5.1f}% | {text} | wall {now - self._start:6.1f} s"
        if self.tty:
            self.stream.write("\r" + line + "\x1b[K")
        else:
            self.stream.write(line + "\n")
        self.stream.flush()

    def done(self, text: str = "") -> None:
        self(1.0, text, force=True)
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()
