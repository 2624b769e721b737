"""ld19: a fast, sans-I/O driver library for the LDROBOT LD19 lidar and the sensors sharing its protocol.

Layers, each usable alone: bytes -> packets (:class:`Decoder`) -> scans (:class:`Stream`, :class:`ScanAssembler`)
-> commands (the ``behaviours`` package). Only the adapters in ``ld19.io`` touch hardware (:func:`open`).
"""

from importlib import import_module
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .decoder import BACKEND, BACKENDS, Decoder, DecoderStats, decode
    from .errors import (
        BackendUnavailableError,
        CommandNotSupportedError,
        LD19Error,
        LD19StateError,
        LD19TypeError,
        LD19ValueError,
        LidarDisconnectedError,
        LidarError,
        LogFormatError,
        MissingExtraError,
        NoDataError,
        NoPacketsError,
        OutputExistsError,
        PortBusyError,
        PortNotFoundError,
        PortPermissionError,
    )
    from .io.serial import Lidar, open
    from .protocol import (
        MODELS,
        PACKET_DTYPE,
        PACKET_LEN,
        POINTS_PER_PACKET,
        DeviceInfo,
        Health,
        Model,
        Plausibility,
        crc8,
        encode_device_info,
        encode_health,
        encode_packet,
        get_model,
    )
    from .scan import LaserScan, LaserScans, Scan
    from .scan_config import ScanConfig
    from .stream import ScanAssembler, Stream, StreamStats, laserscans, scans

# Every export is loaded on first access (PEP 562), so ``import ld19`` costs a few milliseconds and pulls in
# neither numpy nor numba: a robot process pays for what it uses, when it first uses it. ``__all__`` lists the same
# names (tests/test_package.py holds the two to each other).
_LAZY = {
    **dict.fromkeys(("BACKEND", "BACKENDS", "Decoder", "DecoderStats", "decode"), "decoder"),
    **dict.fromkeys(
        (
            "BackendUnavailableError",
            "CommandNotSupportedError",
            "LD19Error",
            "LD19StateError",
            "LD19TypeError",
            "LD19ValueError",
            "LidarDisconnectedError",
            "LidarError",
            "LogFormatError",
            "MissingExtraError",
            "NoDataError",
            "NoPacketsError",
            "OutputExistsError",
            "PortBusyError",
            "PortNotFoundError",
            "PortPermissionError",
        ),
        "errors",
    ),
    **dict.fromkeys(("Lidar", "open"), "io.serial"),
    **dict.fromkeys(
        (
            "MODELS",
            "PACKET_DTYPE",
            "PACKET_LEN",
            "POINTS_PER_PACKET",
            "DeviceInfo",
            "Health",
            "Model",
            "Plausibility",
            "crc8",
            "encode_device_info",
            "encode_health",
            "encode_packet",
            "get_model",
        ),
        "protocol",
    ),
    **dict.fromkeys(("LaserScan", "LaserScans", "Scan"), "scan"),
    "ScanConfig": "scan_config",
    **dict.fromkeys(("ScanAssembler", "Stream", "StreamStats", "laserscans", "scans"), "stream"),
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'ld19' has no attribute {name!r}")
    value = getattr(import_module(f".{module}", __name__), name)
    globals()[name] = value  # later lookups are plain attribute reads, as after an eager import
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_LAZY])


__version__ = "0.1.0"

__all__ = [
    "BACKEND",
    "BACKENDS",
    "MODELS",
    "PACKET_DTYPE",
    "PACKET_LEN",
    "POINTS_PER_PACKET",
    "BackendUnavailableError",
    "CommandNotSupportedError",
    "Decoder",
    "DecoderStats",
    "DeviceInfo",
    "Health",
    "LD19Error",
    "LD19StateError",
    "LD19TypeError",
    "LD19ValueError",
    "LaserScan",
    "LaserScans",
    "Lidar",
    "LidarDisconnectedError",
    "LidarError",
    "LogFormatError",
    "MissingExtraError",
    "Model",
    "NoDataError",
    "NoPacketsError",
    "OutputExistsError",
    "Plausibility",
    "PortBusyError",
    "PortNotFoundError",
    "PortPermissionError",
    "Scan",
    "ScanAssembler",
    "ScanConfig",
    "Stream",
    "StreamStats",
    "crc8",
    "decode",
    "encode_device_info",
    "encode_health",
    "encode_packet",
    "get_model",
    "laserscans",
    "open",
    "scans",
]
