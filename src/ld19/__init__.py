"""ld19: a fast, sans-I/O driver library for the LDROBOT LD19 lidar and the sensors sharing its protocol.

Layers, each usable alone: bytes -> packets (:class:`Decoder`) -> scans (:class:`Stream`: bytes or packets in) ->
commands (the ``behaviours`` package). Only the adapters in ``ld19.io`` touch hardware (:func:`open`).
The subpackages ``ld19.io``, ``ld19.sim``, ``ld19.fleet`` and ``ld19.testing``, and ``ld19.aio`` (a lidar read in an
asyncio event loop), load on first use as attributes (``import ld19; ld19.io.read_log(path)``): ``import ld19``
imports neither numpy nor asyncio.

``ld19.__all__`` is the front door, what a program types: :func:`open`, :class:`Lidar`, :func:`read`,
:class:`Stream`, :class:`ScanConfig`, :class:`Scan`, :class:`LaserScan`... and the error root :class:`LD19Error`
with :class:`LidarError`, what a program reading a sensor catches. Every other error lives in ``ld19.errors``;
they, and the protocol's names (``ld19.protocol``), still load from ``ld19`` for code that uses them so.
"""

from typing import TYPE_CHECKING

from ._lazy import exports, lazy_module
from .errors import *  # noqa: F403  (errors.py is tiny and imports nothing: every error loads at once, unlisted)

if TYPE_CHECKING:
    from . import aio as aio
    from . import fleet as fleet
    from . import io as io
    from . import sim as sim
    from . import testing as testing
    from .crc import crc8 as crc8
    from .decoder import BACKEND as BACKEND
    from .decoder import BACKENDS as BACKENDS
    from .decoder import Decoder as Decoder
    from .decoder import DecoderStats as DecoderStats
    from .decoder import decode as decode
    from .io.reader import read as read
    from .io.serial import Lidar as Lidar
    from .io.serial import open as open
    from .protocol import MODELS as MODELS
    from .protocol import PACKET_DTYPE as PACKET_DTYPE
    from .protocol import PACKET_LEN as PACKET_LEN
    from .protocol import POINTS_PER_PACKET as POINTS_PER_PACKET
    from .protocol import DeviceInfo as DeviceInfo
    from .protocol import Health as Health
    from .protocol import Model as Model
    from .protocol import Plausibility as Plausibility
    from .protocol import encode_device_info as encode_device_info
    from .protocol import encode_health as encode_health
    from .protocol import encode_packet as encode_packet
    from .protocol import get_model as get_model
    from .scan import LaserScan as LaserScan
    from .scan import LaserScans as LaserScans
    from .scan import Scan as Scan
    from .scan_config import ScanConfig as ScanConfig
    from .stream import ScanAssembler as ScanAssembler
    from .stream import Stream as Stream
    from .stream import StreamStats as StreamStats
    from .stream import laserscans as laserscans
    from .stream import scans as scans

# Every export is loaded on first access (PEP 562), so ``import ld19`` costs a few milliseconds and pulls in
# neither numpy nor numba: a robot process pays for what it uses, when it first uses it. The table is the one list
# of exports, the front door: what a user types (``__all__`` derives from it); the imports above are for type
# checkers, and tests/project/test_package.py holds the two to each other.
_LAZY = exports(
    {
        "decoder": ("BACKEND", "Decoder", "decode"),
        "errors": ("LD19Error", "LidarError"),  # the root, and what a program reading a sensor catches
        "io.reader": ("read",),
        "io.serial": ("Lidar", "open"),
        "protocol": ("MODELS",),
        "scan": ("LaserScan", "LaserScans", "Scan"),
        "scan_config": ("ScanConfig",),
        "stream": ("Stream", "laserscans", "scans"),
    }
)
#: Names that still load from ``ld19`` for code that already uses them, without being listed (``__all__``,
#: ``dir``): each is documented in its module (``ld19.protocol``, ``ld19.stream``...). The other errors are
#: ``ld19.errors``' own, imported above at once.
_UNLISTED = exports(
    {
        "crc": ("crc8",),
        "decoder": ("BACKENDS", "DecoderStats"),
        "protocol": (
            "PACKET_DTYPE",
            "PACKET_LEN",
            "POINTS_PER_PACKET",
            "DeviceInfo",
            "Health",
            "Model",
            "Plausibility",
            "encode_device_info",
            "encode_health",
            "encode_packet",
            "get_model",
        ),
        "stream": ("ScanAssembler", "StreamStats"),
    }
)
#: The submodules read as attributes (``ld19.io``, ``ld19.aio``...), each imported on first access (not in
#: ``__all__``: a star import loads none; see ``_lazy.lazy_module``).
_SUBMODULES = ("aio", "fleet", "io", "sim", "testing")
__all__, __getattr__, __dir__ = lazy_module(__name__, globals(), _LAZY, submodules=_SUBMODULES, unlisted=_UNLISTED)

__version__ = "0.1.0"
