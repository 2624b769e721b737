import numpy as np

class NativeCore:
    """The C decoder core; same interface and semantics as ``ld19._pure.PureCore``."""

    bytes_fed: int
    packets: int
    crc_errors: int
    bytes_skipped: int
    health_frames: int
    info_frames: int
    last_health: bytes | None
    last_info: bytes | None
    @property
    def pending(self) -> bytes: ...
    def feed(self, data: bytes | bytearray | memoryview, /) -> np.ndarray: ...
