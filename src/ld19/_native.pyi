"""Type stub for the C backend (src/ld19/_bind/ over src/ld19/_c/): same interfaces as ld19._py.frames.PureCore and
ld19._py.feed.ReferenceStream."""

from typing import Any

import numpy as np

from ._py.config import CoreConfig
from ._py.frames import Counters

class _Decoder(Counters):
    """What both types hold of their decoder: the counters and the frames (not a runtime class)."""

    last_health: bytes | None
    last_info: bytes | None
    pending: bytes

class NativeCore(_Decoder):
    """NativeCore(max_speed, samples_per_second): decoder state for one byte stream, in C (see ``ld19.Decoder``)."""

    def __init__(self, max_speed: int, samples_per_second: int, /) -> None: ...
    def feed(self, data: bytes | bytearray | memoryview, /) -> np.ndarray: ...

class NativeStream(_Decoder):
    """Decoder and scan assembler for one byte stream, in C (see ``ld19.stream``)."""

    assembled: int
    packets_rejected: int
    lost_packets: int
    scans: int
    partial_scans: int
    partial_dropped: int
    points_returned: int
    points_dropped: int
    pending_points: int
    clock_offset: float | None

    def __init__(self, config: CoreConfig, scan_type: Any, laserscans_type: Any, empty_laserscans: Any) -> None: ...
    def feed(self, data: bytes | bytearray | memoryview, host_time: float | None = None) -> list[Any]: ...
    def feed_laserscans(self, data: bytes | bytearray | memoryview, host_time: float | None = None) -> Any: ...
    def push(self, packets: np.ndarray, host_time: float | None = None) -> list[Any]: ...
    def push_laserscans(self, packets: np.ndarray, host_time: float | None = None) -> Any: ...
    def flush(self) -> list[Any]: ...

#: ``(name, kind)`` of each ``CoreConfig`` field the binding reads, in order (kinds: ``"L"``, ``"i"`` integers,
#: ``"d"`` floats, ``"p"`` truth values, ``"s"`` the masked sectors).
CONFIG_FIELDS: tuple[tuple[str, str], ...]

def bin_min(
    angle: np.ndarray, range: np.ndarray, intensity: np.ndarray, angle_min: float, bins: int, sign: float = 1.0, /
) -> tuple[np.ndarray, np.ndarray]: ...
