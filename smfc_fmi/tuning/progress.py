"""A progress bar on stderr (one line redrawn with ``\\r``; plain lines when not a terminal)."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Bar:
    """``label [#####.....] done/total  elapsed``; ``update(done, total)`` redraws it."""

    WIDTH = 30

    def __init__(self, label: str, stream: TextIO | None = None) -> None:
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.start = time.monotonic()
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._last = -1

    def line(self, done: int, total: int) -> str:
        fill = self.WIDTH * done // total if total else self.WIDTH
        return (f"{self.label} [{'#' * fill}{'.' * (self.WIDTH - fill)}] {done}/{total} "
                f"{time.monotonic() - self.start:.1f} s")

    def update(self, done: int, total: int) -> None:
        if self.tty:
            self.stream.write("\r" + self.line(done, total) + ("\n" if done >= total else ""))
        else:  # a log file: a line every tenth and at the end
            tenth = 10 * done // total if total else 10
            if tenth == self._last and done < total:
                return
            self._last = tenth
            self.stream.write(self.line(done, total) + "\n")
        self.stream.flush()


__all__ = ["Bar"]
