"""ld19: a fast, sans-I/O driver library for the LDROBOT LD19 lidar and the sensors sharing its protocol.

Layers, each usable alone: bytes -> packets (:class:`Decoder`) -> scans -> commands (the ``behaviours``
package). Only the adapters in ``ld19.io`` touch hardware.
"""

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
from .scan import LaserScan, Scan, ScanAssembler, scans
from .scan_config import ScanConfig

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
