"""ld19.testing: hypothesis strategies and pytest fixtures for property tests of code that consumes lidar data.

Requires hypothesis (``pip install hypothesis``, or ``pip install '.[test]'`` in an ld19 checkout); ``import ld19``
never imports this package. The names below load on first access and raise an ``ImportError`` saying what to install
when hypothesis is missing (the package itself stays importable so that its pytest plugin never breaks a test run).

Wire level (:mod:`ld19.testing.strategies`, damaged streams in :mod:`ld19.testing.damaged`):

- :func:`packets` -- consecutive valid packets as ``PACKET_DTYPE`` arrays, or wire bytes (``as_bytes=True``);
  :func:`packet_fields` -- keyword arguments of ``ld19.encode_packet``; :func:`to_bytes` -- array to wire bytes;
- :func:`edge_frames` -- CRC-valid packets at and one unit beyond each plausibility limit, with whether a decoder
  takes each (:func:`edge_packets` lists them); :func:`raw_packet` -- wire bytes of any header fields;
- :func:`streams` -- byte streams with parameterised damage and their exact ground truth (:class:`RecordedStream`,
  :class:`Damage`, :data:`DAMAGE_KINDS`); :func:`build_stream` builds one from your own frames and damage plan;
- :func:`chunkings` -- the ways a serial port may cut a stream into reads;
- :func:`garbage`, :func:`other_frames` -- sync-biased noise, health and device-info frames.

Scan level (:mod:`ld19.testing.scan_strategies`):

- :func:`scans` -- complete revolutions (:class:`ld19.Scan`) assembled by the real ``Stream.push`` from the
  virtual LD19 in random worlds or from synthetic geometry, with no-return points mixed in;
- :func:`laserscans` -- ``LaserScan`` objects in ld19's convention (``angle_min = -pi``), the seed robot's
  (index 0 ahead, ``angle_min = 0``, ``2*pi/N``) or the vendor driver's (``2*pi/(N-1)``), with NaN, 0 and inf.

pytest (:mod:`ld19.testing.plugin`, loaded automatically): fixtures ``virtual_lidar`` (a pty streaming the
virtual LD19), ``async_virtual_lidar`` (the same for :mod:`ld19.aio`: :class:`AsyncVirtualLidar`) and
``lidar_stream`` (a seeded damaged stream with truth); hypothesis profiles ``"ld19-ci"`` and
``"ld19-dev"`` (:func:`register_profiles`, :data:`PROFILES`); :func:`recorded_stream` makes the fixture's stream.
See docs/testing.md for examples and how each strategy shrinks.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING

from .._lazy import exports, lazy_module

if TYPE_CHECKING:
    from .aio import AsyncVirtualLidar as AsyncVirtualLidar
    from .damaged import DAMAGE_KINDS as DAMAGE_KINDS
    from .damaged import Damage as Damage
    from .damaged import RecordedStream as RecordedStream
    from .damaged import build_stream as build_stream
    from .damaged import streams as streams
    from .fixtures import recorded_stream as recorded_stream
    from .profiles import PROFILES as PROFILES
    from .profiles import register_profiles as register_profiles
    from .scan_strategies import CONVENTIONS as CONVENTIONS
    from .scan_strategies import SOURCES as SOURCES
    from .scan_strategies import laserscans as laserscans
    from .scan_strategies import scans as scans
    from .scan_strategies import to_convention as to_convention
    from .strategies import SYNC_BYTES as SYNC_BYTES
    from .strategies import chunkings as chunkings
    from .strategies import edge_frames as edge_frames
    from .strategies import edge_packets as edge_packets
    from .strategies import garbage as garbage
    from .strategies import other_frames as other_frames
    from .strategies import packet_fields as packet_fields
    from .strategies import packets as packets
    from .strategies import raw_packet as raw_packet
    from .strategies import to_bytes as to_bytes

# The one list of exports (``__all__`` derives from it; tests/project/test_package.py holds the imports above to it).
_LAZY = exports(
    {
        "strategies": (
            "SYNC_BYTES",
            "chunkings",
            "edge_frames",
            "edge_packets",
            "garbage",
            "other_frames",
            "packet_fields",
            "packets",
            "raw_packet",
            "to_bytes",
        ),
        "damaged": ("DAMAGE_KINDS", "Damage", "RecordedStream", "build_stream", "streams"),
        "scan_strategies": ("CONVENTIONS", "SOURCES", "laserscans", "scans", "to_convention"),
        "profiles": ("PROFILES", "register_profiles"),
        "fixtures": ("recorded_stream",),
        "aio": ("AsyncVirtualLidar",),
    }
)


#: The modules that import no hypothesis (loading them registers no profiles).
_NO_HYPOTHESIS = ("profiles", "aio")


def _register_profiles(module: str) -> None:
    """Register the ld19 hypothesis profiles once a strategy module is loaded (hypothesis is then importable)."""
    if module not in _NO_HYPOTHESIS:
        import_module(".profiles", __name__).register_profiles()


__all__, __getattr__, __dir__ = lazy_module(__name__, globals(), _LAZY, _register_profiles)
