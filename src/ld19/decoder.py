"""The sans-I/O packet decoder and the choice of its backend (C extension or pure Python).

``Decoder.feed(data)`` takes whatever bytes arrived (any chunking) and returns the complete, CRC-checked
measurement packets they finish, as a ``PACKET_DTYPE`` array. It never reads a port or a clock and keeps at most
one partial frame between calls.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Final, Literal, Protocol

import numpy as np

from ._pure import PureCore
from .protocol import DeviceInfo, Health, Model, get_model

__all__ = ["BACKEND", "BACKENDS", "Decoder", "DecoderStats", "decode"]

BackendName = Literal["c", "python"]


class _Core(Protocol):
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


def _load_native() -> type[_Core] | None:
    try:
        from ._native import NativeCore
    except ImportError:
        return None
    return NativeCore


_NATIVE: Final = _load_native()

#: The backends importable in this installation.
BACKENDS: Final[tuple[BackendName, ...]] = ("c", "python") if _NATIVE is not None else ("python",)

#: The backend a ``Decoder`` uses by default: ``"c"`` when the extension was built, unless the environment sets
#: ``LD19_PURE_PYTHON=1``; otherwise ``"python"``.
BACKEND: Final[BackendName] = (
    "c" if _NATIVE is not None and os.environ.get("LD19_PURE_PYTHON", "") in ("", "0") else "python"
)


def _make_core(backend: str | None) -> tuple[BackendName, _Core]:
    name = BACKEND if backend is None else backend
    if name == "python":
        return "python", PureCore()
    if name == "c":
        if _NATIVE is None:
            raise RuntimeError(
                "the C decoder (ld19._native) is not built in this installation; reinstall with a C compiler "
                "available (pip install --force-reinstall --no-binary ld19 ld19), or use backend='python'"
            )
        return "c", _NATIVE()
    raise ValueError(f"unknown decoder backend {backend!r}: expected 'c', 'python' or None (the default)")


@dataclass(frozen=True, slots=True)
class DecoderStats:
    """Counters of a decoder since it was created, in bytes and frames.

    Every byte fed is accounted for: ``bytes_fed == 47 * packets + 4 * health_frames + 23 * info_frames
    + bytes_skipped + buffered``. ``crc_errors`` counts candidate frames (a 0x54 header followed by a known type
    byte) that were complete but failed the CRC; their bytes are among ``bytes_skipped``.
    """

    bytes_fed: int
    packets: int
    crc_errors: int
    bytes_skipped: int
    health_frames: int
    info_frames: int
    buffered: int


class Decoder:
    """Sans-I/O decoder for one LD19-family byte stream.

    >>> dec = Decoder()
    >>> packets = dec.feed(serial_bytes)          # doctest: +SKIP
    >>> packets["distance"]                       # doctest: +SKIP

    ``model`` names the sensor (``ld19.MODELS``); ``backend`` forces ``"c"`` or ``"python"`` for this decoder
    (default ``ld19.BACKEND``). Each decoder owns its state: any number can run side by side.
    """

    __slots__ = ("_core", "backend", "model")

    def __init__(self, model: str | Model = "LD19", *, backend: BackendName | None = None) -> None:
        self.model: Model = get_model(model)
        self.backend: BackendName
        self.backend, self._core = _make_core(backend)

    def feed(self, data: bytes | bytearray | memoryview) -> np.ndarray:
        """Add ``data`` (any number of bytes) and return the packets it completes, oldest first.

        The result is a ``PACKET_DTYPE`` array, possibly empty, in raw units (deg/s, 0.01 deg native clockwise,
        ms modulo 30000, mm, intensity 0..255).
        """
        return self._core.feed(data)

    @property
    def stats(self) -> DecoderStats:
        """A snapshot of the counters (see :class:`DecoderStats`)."""
        c = self._core
        return DecoderStats(
            bytes_fed=c.bytes_fed,
            packets=c.packets,
            crc_errors=c.crc_errors,
            bytes_skipped=c.bytes_skipped,
            health_frames=c.health_frames,
            info_frames=c.info_frames,
            buffered=len(c.pending),
        )

    @property
    def pending(self) -> bytes:
        """The bytes held back for the next ``feed``: a possible partial frame, always fewer than 47."""
        return self._core.pending

    @property
    def health(self) -> Health | None:
        """The most recent health frame received (newer firmware only), or ``None``."""
        frame = self._core.last_health
        return None if frame is None else Health.from_bytes(frame)

    @property
    def device_info(self) -> DeviceInfo | None:
        """The most recent device-info frame received (newer firmware only), or ``None``."""
        frame = self._core.last_info
        return None if frame is None else DeviceInfo.from_bytes(frame)

    def __repr__(self) -> str:
        s = self.stats
        return (
            f"<Decoder {self.model.name} backend={self.backend} packets={s.packets} "
            f"crc_errors={s.crc_errors} skipped={s.bytes_skipped}>"
        )


def decode(
    data: bytes | bytearray | memoryview, model: str | Model = "LD19", *, backend: BackendName | None = None
) -> np.ndarray:
    """Decode a whole buffer (a capture, a log) into a ``PACKET_DTYPE`` array; a trailing partial frame is ignored."""
    return Decoder(model, backend=backend).feed(data)
