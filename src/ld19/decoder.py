"""The sans-I/O packet decoder and the choice of its backend (C extension or pure Python).

``Decoder.feed(data)`` takes whatever bytes arrived (any chunking) and returns the complete, CRC-checked,
plausible measurement packets they finish, as a ``PACKET_DTYPE`` array. It never reads a port or a clock and keeps
at most one partial frame between calls.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass
from types import ModuleType
from typing import Any, Final, Literal, Protocol

import numpy as np

from ._py.frames import COUNTERS, PureCore
from .errors import BackendUnavailableError, LD19ValueError
from .protocol import LOG_MAGIC, DeviceInfo, Health, Model, get_model

__all__ = ["BACKEND", "BACKENDS", "Decoder", "DecoderStats", "decode"]

BackendName = Literal["c", "python"]


class FrameCore(Protocol):
    """What ``Decoder`` and ``Stream`` cores both hold besides the integer :data:`COUNTERS`."""

    @property
    def last_health(self) -> bytes | None: ...

    @property
    def last_info(self) -> bytes | None: ...

    @property
    def pending(self) -> bytes: ...


class _Core(FrameCore, Protocol):
    def feed(self, data: bytes | bytearray | memoryview, /) -> np.ndarray: ...


#: The one-line warning when the C extension is missing (an install without a C compiler).
NO_NATIVE_WARNING: Final = (
    "ld19: the C backend (ld19._native) is not built in this installation: using the pure-Python backend "
    "(same results, slower); reinstall with a C compiler to get it, or set LD19_PURE_PYTHON=1 to silence this"
)


def _load_native() -> ModuleType | None:
    try:
        from . import _native
    except ImportError:
        if os.environ.get("LD19_PURE_PYTHON", "") in ("", "0"):
            warnings.warn(NO_NATIVE_WARNING, RuntimeWarning, stacklevel=2)
        return None
    return _native


#: The C extension module, or ``None`` where it was not built.
NATIVE: Final = _load_native()

#: The backends importable in this installation.
BACKENDS: Final[tuple[BackendName, ...]] = ("c", "python") if NATIVE is not None else ("python",)

#: The backend decoders and streams use by default: ``"c"`` when the extension was built, unless the environment
#: sets ``LD19_PURE_PYTHON=1``; otherwise ``"python"``.
BACKEND: Final[BackendName] = (
    "c" if NATIVE is not None and os.environ.get("LD19_PURE_PYTHON", "") in ("", "0") else "python"
)


def backend_name(backend: str | None) -> BackendName:
    """The backend to use for ``backend`` (``None``: :data:`BACKEND`); raises when it is unknown or not built."""
    name = BACKEND if backend is None else backend
    if name == "python":
        return "python"
    if name == "c":
        if NATIVE is None:
            raise BackendUnavailableError(
                "the C backend (ld19._native) is not built in this installation; reinstall with a C compiler "
                "available (pip install --force-reinstall --no-binary ld19 ld19), or use backend='python'"
            )
        return "c"
    raise LD19ValueError(f"unknown backend {backend!r}: expected 'c', 'python' or None (the default)")


def refuse_log(data: object) -> None:
    """Raise when raw-byte input is an ld19 log file, whose record framing would be decoded as garbage."""
    if isinstance(data, bytes | bytearray) and data[: len(LOG_MAGIC)] == LOG_MAGIC:
        raise LD19ValueError(
            "these bytes are an ld19 log (they start with the ld19 log header), not a raw byte stream: read it with "
            "ld19.read(path) (its scans, on the host clock), ld19.io.read_log(path) (reads with host times) or "
            "ld19.io.read_log_bytes(path) (the stream's bytes)"
        )


@dataclass(frozen=True, slots=True)
class DecoderStats:
    """Counters of a decoder since it was created, in bytes and frames.

    Every byte fed is accounted for: ``bytes_fed == 47 * packets + 4 * health_frames + 23 * info_frames
    + bytes_skipped + buffered``. ``crc_errors`` counts candidate frames (a 0x54 header followed by a known type
    byte) that were complete but failed the CRC; ``rejected`` counts CRC-valid packets whose fields are impossible
    for the model (``ld19.Plausibility``). The first byte of each is among ``bytes_skipped``.
    """

    bytes_fed: int
    packets: int
    crc_errors: int
    rejected: int
    bytes_skipped: int
    health_frames: int
    info_frames: int
    buffered: int

    @classmethod
    def of(cls, core: FrameCore) -> DecoderStats:
        """The counters of a decoder core (a ``Decoder``'s or a ``Stream``'s)."""
        return cls(**{name: getattr(core, name) for name in COUNTERS}, buffered=len(core.pending))


class FrameState:
    """What a byte-fed object (:class:`Decoder`, :class:`ld19.Stream`) tells of the frames it was fed."""

    __slots__ = ()
    _core: Any  # a decoder core, or a stream core (which holds the same counters and frames)

    @property
    def pending(self) -> bytes:
        """The bytes held back for the next ``feed``: a possible partial frame, always fewer than 47."""
        return bytes(self._core.pending)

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


class Decoder(FrameState):
    """Sans-I/O decoder for one LD19-family byte stream.

    >>> dec = Decoder()
    >>> packets = dec.feed(open("capture.bin", "rb").read())   # any bytes: a serial read, a file, in any chunks
    >>> distance = packets["distance"]                          # mm, 12 points a packet
    >>> distance.shape[1], distance.dtype
    (12, dtype('uint16'))

    ``model`` names the sensor (``ld19.MODELS``; its :class:`ld19.Plausibility` rule rejects impossible packets);
    ``backend`` forces ``"c"`` or ``"python"`` for this decoder (default ``ld19.BACKEND``). Each decoder owns its
    state: any number can run side by side, each fed from one thread at a time.
    """

    __slots__ = ("_core", "backend", "model")

    def __init__(self, model: str | Model = "LD19", *, backend: BackendName | None = None) -> None:
        self.model: Model = get_model(model)
        self.backend: BackendName = backend_name(backend)
        rule = self.model.plausibility
        core_type = PureCore if self.backend == "python" else NATIVE.NativeCore  # type: ignore[union-attr]
        self._core: _Core = core_type(rule.max_speed, rule.samples_per_second)

    def feed(self, data: bytes | bytearray | memoryview) -> np.ndarray:
        """Add ``data`` (any number of bytes) and return the packets it completes, oldest first.

        The result is a ``PACKET_DTYPE`` array, possibly empty, in raw units (deg/s, 0.01 deg native clockwise,
        ms modulo 30000, mm, intensity 0..255). ``data`` is any C-contiguous bytes-like object (a ``TypeError``
        otherwise).
        """
        return self._core.feed(data)

    @property
    def stats(self) -> DecoderStats:
        """A snapshot of the counters (see :class:`DecoderStats`)."""
        return DecoderStats.of(self._core)

    def __repr__(self) -> str:
        s = self.stats
        return (
            f"<Decoder {self.model.name} backend={self.backend} packets={s.packets} "
            f"crc_errors={s.crc_errors} rejected={s.rejected} skipped={s.bytes_skipped}>"
        )


def decode(
    data: bytes | bytearray | memoryview, model: str | Model = "LD19", *, backend: BackendName | None = None
) -> np.ndarray:
    """Decode a whole raw capture into a ``PACKET_DTYPE`` array; a trailing partial frame is ignored.

    An ld19 log (``ld19 record``) is refused with a ``ValueError`` naming the functions that read it.
    """
    refuse_log(data)
    return Decoder(model, backend=backend).feed(data)
