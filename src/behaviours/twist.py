"""The velocity command the behaviours return."""

from __future__ import annotations

from typing import NamedTuple

__all__ = ["STOP", "Twist"]


class Twist(NamedTuple):
    """A planar velocity command in the robot's frame (x forward, z up).

    Attributes
    ----------
    linear_x
        forward speed (m/s), negative = backwards.
    angular_z
        yaw rate (rad/s), counter-clockwise (to the left) positive.
    """

    linear_x: float = 0.0
    angular_z: float = 0.0


STOP = Twist(0.0, 0.0)
"""The zero command: also the command a fresh state assumes the base is executing."""
