"""Side-effect-free robot behaviours (avoid, follow, guard, and goto to a goal) driven by lidar scans.

Each behaviour is a pure function ``twist, state = behaviour(scan, state, now=t, params=Params(...))``: ``scan`` is
LaserScan-shaped (``ranges`` in m and ``angle_increment`` in rad, optionally ``angle_min``: ld19's ``LaserScan``,
ROS ``sensor_msgs/LaserScan``) or point-shaped (``angle`` in rad and ``range`` in m: ld19's ``Scan``), recognised by
duck typing (see :mod:`behaviours.inputs`; a point scan is windowed by angle, see :mod:`behaviours.window`);
``state`` is ``None`` on entering the behaviour, else the immutable state the previous call returned; ``now`` is in
seconds on any monotonic clock (nothing reads a clock). The returned :class:`Twist` is the command to execute now.
They reproduce the seed robot's ``lidar_controller`` modes 1-3 exactly (both sides of each threshold are pinned
in ld19's ``tests/behaviour/test_behaviours_edges.py``), except for the deliberate deviations below; :func:`goto`
(which also takes ``goal=(x, y)``, m in the robot frame) is built from their parts, the seed having no such mode.
:mod:`behaviours.improved` holds a second family of the same shape, designed without the seed's limits; :data:`FAMILIES`
(:mod:`behaviours.registry`) names both.

Deliberate deviations from the original node (all of them):

* Negative readings are no return, like NaN, 0 and +-inf (the node counts them as valid, so ``follow`` backed off
  at full speed on ranges of -0.1 m).
* A non-finite ``now`` raises :class:`ValueError` before any state changes (the node reads a wall clock, which is
  always finite; a NaN or inf here would poison every later ``dt``).
* Time is an argument and the PID clocks start at the first call's ``now`` (the node starts them when it starts).
* Point scans (which the node never sees) are windowed by their true angles, without the vendor driver's
  one-increment bias of right-half bearings.

A robot loop::

    import time
    from behaviours import Params, avoid

    params = Params(threshold=0.5, speed=0.2)   # validated; ValueError names the bad field
    state = None                                # None = just entered the behaviour
    for scan in scans():                        # any source: ld19 LaserScan, ROS LaserScan, a simulator
        twist, state = avoid(scan, state, now=time.monotonic(), params=params)
        if state.published:                     # False while turning / on too little data: twist is then the
            base.drive(twist.linear_x, twist.angular_z)  # command already running, so sending it anyway is fine
    base.drive(0.0, 0.0)
"""

from importlib import import_module
from typing import TYPE_CHECKING, Any

from . import inputs, pid, window
from .avoid import AvoidState, avoid
from .follow import FollowState, follow
from .goto import GotoState, goto
from .guard import GuardState, guard
from .params import Params
from .pid import Gains, PIDState
from .twist import STOP, Twist
from .window import LaserScanLike, PointScanLike, ScanLike, SeedScan, seed_view

if TYPE_CHECKING:
    from . import improved as improved
    from . import registry as registry
    from .registry import FAMILIES as FAMILIES

# The improved family and the registry of both load on first use: a robot program that drives the seed family
# (``from behaviours import avoid``) does not pay for the other family at its start.
_LATER = {"improved": None, "registry": None, "FAMILIES": "registry"}


def __getattr__(name: str) -> Any:
    """The improved family, the registry and ``FAMILIES``, imported on first access."""
    if name not in _LATER:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    module = import_module(f".{_LATER[name] or name}", __name__)
    value = module if _LATER[name] is None else getattr(module, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """The public names (``__all__``) and the module's dunders, not what this ``__init__`` imports to work."""
    return sorted({*__all__, *(n for n in globals() if n.startswith("__") and n.endswith("__"))})


__all__ = [
    "FAMILIES",
    "STOP",
    "AvoidState",
    "FollowState",
    "Gains",
    "GotoState",
    "GuardState",
    "LaserScanLike",
    "PIDState",
    "Params",
    "PointScanLike",
    "ScanLike",
    "SeedScan",
    "Twist",
    "avoid",
    "follow",
    "goto",
    "guard",
    "improved",
    "inputs",
    "pid",
    "registry",
    "seed_view",
    "window",
]
