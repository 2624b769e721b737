"""ld19: a fast, sans-I/O driver library for the LDROBOT LD19 lidar and the sensors sharing its protocol.

Layers, each usable alone: bytes -> packets (:class:`Decoder`) -> scans -> commands (the ``behaviours``
package). Only the adapters in ``ld19.io`` touch hardware.
"""

from importlib import import_module
from typing import TYPE_CHECKING, Any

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

if TYPE_CHECKING:
    from .scan import LaserScan, Scan, ScanAssembler, scans
    from .scan_config import ScanConfig

#: Exports loaded on first access (scan assembly costs ~20 ms of import time that decoding alone does not need).
_LAZY = {"LaserScan": "scan", "Scan": "scan", "ScanAssembler": "scan", "scans": "scan", "ScanConfig": "scan_config"}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'ld19' has no attribute {name!r}")
    return getattr(import_module(f".{module}", __name__), name)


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
    "scans",
]
