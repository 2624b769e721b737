"""The progress bar of the long commands (``demo``, ``evaluate``, ``export``, ``convert``) on stderr."""

from __future__ import annotations

import sys

__all__ = ["ProgressBar"]


class ProgressBar:
    """A progress bar on stderr: redrawn in place on a terminal, one line per quarter otherwise (logs, CI).

    Call it with ``(done, total, label)`` in any one unit (simulated seconds, bytes, logs); ``width`` is the bar's
    length in characters.
    """

    def __init__(self, width: int = 30) -> None:
        self.width = width
        self.quarter: dict[str, int] = {}

    def __call__(self, done: float, total: float, label: str) -> None:
        frac = 0.0 if total <= 0 else min(1.0, done / total)
        if sys.stderr.isatty():
            filled = int(frac * self.width)
            # \x1b[K clears what a longer line drawn before left behind
            sys.stderr.write(f"\r{label} [{'#' * filled}{'.' * (self.width - filled)}] {100 * frac:5.1f}%\x1b[K")
            if frac >= 1.0:
                sys.stderr.write("\n")
        elif int(frac * 4) > self.quarter.get(label, 0):
            self.quarter[label] = int(frac * 4)
            sys.stderr.write(f"{label}: {25 * int(frac * 4)}%\n")
        sys.stderr.flush()
