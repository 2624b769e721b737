"""Type stub for the C decoder core (src/ld19/_native.c); same interface as ld19._pure.PureCore."""

import numpy as np

class NativeCore:
    """Decoder state for one byte stream, in C. See ``ld19.Decoder`` for the public interface."""

    bytes_fed: int
    packets: int
    crc_errors: int
    bytes_skipped: int
    health_frames: int
    info_frames: int
    last_health: bytes | None
    last_info: bytes | None

    def __init__(self) -> None: ...
    @property
    def pending(self) -> bytes:
        """Bytes kept for the next call: at most one partial frame (< 47 bytes)."""

    def feed(self, data: bytes | bytearray | memoryview, /) -> np.ndarray:
        """Add ``data`` (any contiguous buffer) and return the packets it completes as a ``PACKET_DTYPE`` array."""
