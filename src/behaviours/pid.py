"""A pure PID controller: state in, state out, explicit time.

A faithful reimplementation of the seed robot's small textbook PID (``pid.py``), with its two quirks kept:

* :func:`clear` zeroes the integral, the terms, ``last_error`` and ``output`` but **keeps** ``last_time``, so the
  first update after a clear sees ``D = error / (now - last_time)`` (the derivative of a jump from 0).
* When ``dt = now - last_time`` is negative nothing changes: the previous output stands.

The clock at entry: the seed creates both PIDs with ``last_time`` = the time its node starts, and entering a mode
clears them (keeping that time), so the first real update after entering sees ``dt = now - t_entry`` and
``D = error / dt``. The behaviours reproduce this by starting a fresh state's (``None``) PID clocks at the ``now``
of their first call (:func:`start`); an update at that same ``now`` has ``dt = 0``, so ``D = 0``.
A :data:`FRESH` controller (``last_time is None``, one never started) treats its first update as ``dt = 0``.
The setpoint is 0 (the seed never changes it), so ``error = -feedback``.

Units are the caller's: ``now`` in seconds on any monotonic clock; the output has the units of ``kp * feedback``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

__all__ = ["FRESH", "INTEGRAL_LIMIT", "Gains", "PIDState", "clamp", "clear", "start", "update"]

INTEGRAL_LIMIT = 20.0
"""The seed's windup guard: the integral of the error is clamped to +-20 (error units times seconds)."""


class Gains(NamedTuple):
    """PID gains: ``output = kp*error + ki*integral + kd*derivative``, the error in its loop's unit (m for distance,
    rad for bearing), the integral in that unit times s, the derivative in that unit per s."""

    kp: float
    ki: float
    kd: float


@dataclass(frozen=True, slots=True)
class PIDState:
    """Immutable PID memory. ``PIDState()`` is a controller that has never been updated.

    Attributes
    ----------
    last_time
        ``now`` of the last effective update (s), ``None`` before the first one.
    last_error
        error of the last effective update (0 after a clear).
    integral
        clamped running integral of the error (error units * s).
        p_term, i_term, d_term: the last P term (``kp*error``), the integral and the raw derivative (error units / s),
        as the original stores them (``i_term`` is the integral itself, ``d_term`` is not yet multiplied by kd).
    output
        ``p_term + ki*i_term + kd*d_term`` of the last effective update (0 after a clear).
    """

    last_time: float | None = None
    last_error: float = 0.0
    integral: float = 0.0
    p_term: float = 0.0
    i_term: float = 0.0
    d_term: float = 0.0
    output: float = 0.0


FRESH = PIDState()
"""A PID that has never been updated nor started (its first update has ``dt = 0``)."""


def start(now: float) -> PIDState:
    """A cleared PID whose clock starts at ``now`` (s): the seed's PIDs at the moment a mode is entered."""
    return PIDState(last_time=float(now))


def update(
    state: PIDState,
    feedback: float,
    now: float,
    gains: Gains,
    integral_limit: float = INTEGRAL_LIMIT,
) -> PIDState:
    """Return the state after one update with ``feedback`` at time ``now`` (seconds).

    ``error = 0 - feedback``; ``dt = now - last_time`` (0 on the first update); ``P = kp*error``;
    ``I = clamp(I + error*dt, -integral_limit, +integral_limit)``; ``D = (error - last_error)/dt`` if ``dt > 0`` else 0;
    ``output = P + ki*I + kd*D``. If ``dt < 0`` (or not a number) the state is returned unchanged.
    """
    feedback = float(feedback)
    now = float(now)
    error = 0.0 - feedback
    dt = 0.0 if state.last_time is None else now - state.last_time
    if not dt >= 0.0:
        return state
    p_term = gains.kp * error
    integral = state.integral + error * dt
    if integral < -integral_limit:
        integral = -integral_limit
    elif integral > integral_limit:
        integral = integral_limit
    d_term = (error - state.last_error) / dt if dt > 0.0 else 0.0
    output = p_term + gains.ki * integral + gains.kd * d_term
    return PIDState(
        last_time=now,
        last_error=error,
        integral=integral,
        p_term=p_term,
        i_term=integral,
        d_term=d_term,
        output=output,
    )


def clear(state: PIDState) -> PIDState:
    """Zero the integral, the terms, ``last_error`` and ``output``; keep ``last_time`` (s, the seed's quirk)."""
    return PIDState(last_time=state.last_time)  # FRESH but the clock (dataclasses.replace, spelt out)


def clamp(x: float, lo: float, hi: float) -> float:
    """``x`` limited to ``[lo, hi]`` (all three in the units of the clamped quantity); like the seed's
    ``set_range``, NaN gives ``lo``."""
    x = float(x)
    if math.isnan(x) or x < lo:
        return float(lo)
    if x > hi:
        return float(hi)
    return x
