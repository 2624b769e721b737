"""ld19: a fast, sans-I/O driver library for the LDROBOT LD19 lidar and the sensors sharing its protocol.

Layers, each usable alone: bytes -> packets (:class:`Decoder`) -> scans -> commands (the ``behaviours``
package). Only the adapters in ``ld19.io`` touch hardware.
"""

from importlib import import_module
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .decoder import BACKEND, BACKENDS, Decoder, DecoderStats, decode
    from .protocol import (
        MODELS,
        PACKET_DTYPE,
        PACKET_LEN,
        POINTS_PER_PACKET,
        DeviceInfo,
        Health,
        Model,
        crc8,
        encode_device_info,
        encode_health,
        encode_packet,
        get_model,
    )
    from .scan import LaserScan, LaserScans, Scan, ScanAssembler, laserscans, scans
    from .scan_config import ScanConfig

# Every export is loaded on first access (PEP 562), so ``import ld19`` costs a few milliseconds and pulls in
# neither numpy nor numba: a robot process pays for what it uses, when it first uses it.
_DECODER = ("BACKEND", "BACKENDS", "Decoder", "DecoderStats", "decode")
_PROTOCOL = (
    "MODELS",
    "PACKET_DTYPE",
    "PACKET_LEN",
    "POINTS_PER_PACKET",
    "DeviceInfo",
    "Health",
    "Model",
    "crc8",
    "encode_device_info",
    "encode_health",
    "encode_packet",
    "get_model",
)
_SCAN = ("LaserScan", "LaserScans", "Scan", "ScanAssembler", "laserscans", "scans")
_LAZY = {
    **dict.fromkeys(_DECODER, "decoder"),
    **dict.fromkeys(_PROTOCOL, "protocol"),
    **dict.fromkeys(_SCAN, "scan"),
    "ScanConfig": "scan_config",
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
    "Decoder",
    "DecoderStats",
    "DeviceInfo",
    "Health",
    "LaserScan",
    "LaserScans",
    "Model",
    "Scan",
    "ScanAssembler",
    "ScanConfig",
    "crc8",
    "decode",
    "encode_device_info",
    "encode_health",
    "encode_packet",
    "get_model",
    "laserscans",
    "scans",
]
