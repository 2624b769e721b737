"""The host clock of the pure-Python backend: the windowed-minimum offset estimate and ``host_time`` checking.

The twin of ``ld_host_update`` in ``_c/clock.c`` and ``parse_host_time`` in the C binding.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Final

from ..errors import LD19TypeError, LD19ValueError

__all__ = ["HOST_SAMPLES", "HostClock", "check_host_time"]

#: The host-clock window keeps at most this many samples (the oldest goes first); ``LD_HOST_SAMPLES`` in C.
HOST_SAMPLES: Final = 1024


class HostClock:
    """Robust estimate of ``offset = host_time - device_time`` (seconds) from chunk arrival times.

    Each sample is ``host arrival time - device time of the newest point in the chunk``. Data always arrives *after*
    it was measured (by the transmission time plus a variable OS/USB delay), so every sample is the true offset plus
    a non-negative latency; late arrivals only make samples larger. The estimate is therefore the **minimum** sample
    over a sliding window of ``window`` seconds of device time (a monotonic deque of at most :data:`HOST_SAMPLES`,
    O(1) amortised per sample). With a relative clock drift ``r`` (typically < 1e-4) the estimate lags the true
    offset by at most ``r * window``, and a host clock step is followed within one window.
    """

    __slots__ = ("_samples", "window")

    def __init__(self, window: float = 10.0) -> None:
        self.window = float(window)
        self._samples: deque[tuple[float, float]] = deque()

    def update(self, device_time: float, host_time: float) -> float:
        """Add the sample (``device_time`` of the newest point, ``host_time`` of its arrival); return the estimate."""
        sample = host_time - device_time
        samples = self._samples
        while samples and samples[-1][1] >= sample:
            samples.pop()
        if len(samples) == HOST_SAMPLES:
            samples.popleft()
        samples.append((device_time, sample))
        horizon = device_time - self.window
        while samples[0][0] < horizon:
            samples.popleft()
        return samples[0][1]

    @property
    def offset(self) -> float | None:
        """The current estimate of ``host_time - device_time`` in seconds, ``None`` before the first sample."""
        return self._samples[0][1] if self._samples else None

    def reset(self) -> None:
        """Forget every sample (after the device clock restarted)."""
        self._samples.clear()


def check_host_time(host_time: object) -> float | None:
    """``host_time`` as a float: ``None``, or a finite real number of seconds (the errors both backends raise)."""
    if host_time is None:
        return None
    kind = type(host_time)
    if isinstance(host_time, bool) or not (hasattr(kind, "__float__") or hasattr(kind, "__index__")):
        raise LD19TypeError(f"host_time must be a real number of seconds or None, got {kind.__name__}")
    try:
        value = float(host_time)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise LD19TypeError(f"host_time must be a real number of seconds or None, got {kind.__name__}") from None
    if not math.isfinite(value):
        raise LD19ValueError(f"host_time={host_time!r} must be a finite time in seconds (or None)")
    return value
