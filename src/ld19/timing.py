"""Device and host clocks: unwrapping the 16-bit millisecond timestamp and estimating the host-clock offset.

The device stamps each packet with a millisecond counter modulo 30000. This library takes that stamp as the time of
the packet's **first point** and unwraps it into a monotonic device time (seconds, zero at the device counter's zero
before the first packet seen). Host time is whatever clock the caller reads when a chunk of bytes arrives (seconds);
:class:`HostClock` maps device time onto it.
"""

from __future__ import annotations

from collections import deque
from typing import Final

import numpy as np
import numpy.typing as npt

from .protocol import TIMESTAMP_MODULO

__all__ = ["HALF_TIMESTAMP_MODULO", "HostClock", "timestamp_steps"]

#: A timestamp step of more than half the modulo (15 s) is read as the clock going backwards (a device reboot).
HALF_TIMESTAMP_MODULO: Final = TIMESTAMP_MODULO // 2


def timestamp_steps(ts: npt.NDArray[np.int64], prev_ts: int) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.bool_]]:
    """Milliseconds elapsed from each packet's predecessor (``prev_ts`` precedes ``ts[0]``), modulo 30000.

    Returns ``(steps, backwards)``: a step above 15000 ms means the counter went backwards (the device restarted);
    such steps are reported in ``backwards`` and counted as 0 ms so that the unwrapped time stays monotonic.
    """
    prev = np.empty_like(ts)
    prev[0] = prev_ts
    prev[1:] = ts[:-1]
    steps = (ts - prev) % TIMESTAMP_MODULO
    backwards = steps > HALF_TIMESTAMP_MODULO
    steps[backwards] = 0
    return steps, backwards


class HostClock:
    """Robust estimate of ``offset = host_time - device_time`` (seconds) from chunk arrival times.

    Each sample is ``host arrival time - device time of the newest point in the chunk``. Data always arrives *after*
    it was measured (by the transmission time plus a variable OS/USB delay), so every sample is the true offset plus a
    non-negative latency; late arrivals only make samples larger. The estimate is therefore the **minimum** sample
    over a sliding window of ``window`` seconds of device time (a monotonic deque, O(1) amortised per sample). The
    window bounds how long a stale minimum is trusted: with a relative clock drift ``r`` (typically < 1e-4) the
    estimate lags the true offset by at most ``r * window`` (1 ms for 100 ppm over 10 s), and a host clock step is
    followed within one window. The estimate includes the smallest latency seen (the offset of a stamp that is the
    earliest plausible arrival), which is the best any receive-side estimator can do.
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
