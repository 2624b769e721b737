"""A virtual LD19: simulated worlds, ray casting and the exact sensor byte stream, as a library without I/O.

The pseudo-terminal that streams it at the real baud rate is an adapter: ``ld19.io.pty.PtyLidar``.

Not imported by ``import ld19`` (it pulls in numba lazily on first ray cast): use ``import ld19.sim``.

- :mod:`ld19.sim.world`: 2-D worlds of segments and circles (REP-103 frame, metres), built-in, random and thin-pole
  rooms.
- :mod:`ld19.sim.raycast`: distance and incidence of many rays (``caster="numba"`` kernel or ``"numpy"``).
- :mod:`ld19.sim.sensor`: :class:`VirtualLD19`, a sans-I/O generator of the sensor's bytes in device time,
  configured by one :class:`SensorConfig` (:mod:`ld19.sim.sensor_config`); its ground truth is a :class:`Truth`.
- :mod:`ld19.sim.encode`: vectorised packet encoding, byte-identical to ``ld19.encode_packet``.
- :mod:`ld19.sim.robot`: :class:`Robot`, a differential-drive or mecanum base with limits and footprint collisions.
- :mod:`ld19.sim.loop`: :func:`run`, the closed loop sensor bytes -> decoder -> scans -> behaviour -> base.
- :mod:`ld19.sim.drive`: :class:`DrivenLD19`, a virtual LD19 on a robot that moves (``ld19 emulate --drive``).
- :mod:`ld19.sim.scenarios` / :mod:`ld19.sim.metrics` / :mod:`ld19.sim.tables`: the evaluation's named cases,
  what it measures and how its report shows each behaviour.
- :mod:`ld19.sim.registry`: the behaviours by name (:class:`~ld19.sim.registry.BehaviourEntry`; the library's in
  :mod:`ld19.sim.library`, users' by the entry points of ``ld19.behaviours``): what every command resolves.

The applications built on it (the demo, the evaluation and its report, the pictures, the soak test) are in
:mod:`ld19.apps`.
"""

from __future__ import annotations

from .encode import crc8_rows, encode_packets
from .loop import RunResult, TargetMotion, run
from .raycast import Hits, cast_rays
from .robot import Collision, Robot, RobotConfig
from .rooms import pole_room, random_room
from .sensor import VirtualLD19
from .sensor_config import SensorConfig
from .truth import Truth
from .world import ROOMS, Pose, Target, World, circular_room, room

__all__ = [
    "ROOMS",
    "Collision",
    "Hits",
    "Pose",
    "Robot",
    "RobotConfig",
    "RunResult",
    "SensorConfig",
    "Target",
    "TargetMotion",
    "Truth",
    "VirtualLD19",
    "World",
    "cast_rays",
    "circular_room",
    "crc8_rows",
    "encode_packets",
    "pole_room",
    "random_room",
    "room",
    "run",
]
