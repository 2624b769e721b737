"""Side-effect-free robot behaviours (avoid, follow, guard) driven by lidar scans.

Each behaviour is a pure function ``twist, state = behaviour(scan, state, now=t, params=Params(...))``: ``scan`` is
any object with ``ranges`` (m) and ``angle_increment`` (rad), optionally ``angle_min`` (rad, default 0); ``state``
is ``None`` on entering the behaviour, else the immutable state the previous call returned; ``now`` is in seconds
on any monotonic clock (nothing reads a clock). The returned :class:`Twist` is the command to execute now.
They reproduce the seed robot's ``lidar_controller`` modes 1-3 exactly (see ``shared/reference/behaviours.md``).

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

from . import pid, window
from .avoid import AvoidState, avoid
from .follow import FollowState, follow
from .guard import GuardState, guard
from .params import Params
from .pid import Gains, PIDState
from .twist import STOP, Twist
from .window import ScanLike, SeedScan, seed_view

__all__ = [
    "STOP",
    "AvoidState",
    "FollowState",
    "Gains",
    "GuardState",
    "PIDState",
    "Params",
    "ScanLike",
    "SeedScan",
    "Twist",
    "avoid",
    "follow",
    "guard",
    "pid",
    "seed_view",
    "window",
]
