"""The improved behaviours: ``avoid``, ``follow`` and ``guard`` of exactly the seed family's shape, without its limits,
and ``goto`` (the same with a ``goal`` argument, x and y in m in the robot frame).

``twist, state = behaviour(scan, state, now=t, params=Params(...))``: ``scan`` of either shape
(:mod:`behaviours.inputs`; ``range_min``/``range_max`` honoured), ``state`` ``None`` on entering, ``now`` in seconds
(a finite number; nothing reads a clock), frozen states, validated :class:`Params`. They are designed from reactive
lidar control rather than from the seed: the whole field of view, the robot's footprint, a target tracker, and
smooth, rate-limited commands. Each function's docstring states its algorithm and guarantees.
"""

from .avoid import AvoidState, avoid
from .follow import FollowState, follow
from .goto import GotoState, goto
from .guard import GuardState, guard
from .params import Params
from .track import TargetState, Track

__all__ = [
    "AvoidState",
    "FollowState",
    "GotoState",
    "GuardState",
    "Params",
    "TargetState",
    "Track",
    "avoid",
    "follow",
    "goto",
    "guard",
]
