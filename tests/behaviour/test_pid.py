"""The pure PID: the seed's semantics and both quirks, with numbers worked out by hand."""

from __future__ import annotations

import math

import pytest

from behaviours import pid
from behaviours.pid import FRESH, Gains, PIDState

YAW = Gains(1.6, 0.0, 0.16)


def test_first_update_has_dt_zero_so_no_derivative_and_no_integral() -> None:
    s = pid.update(FRESH, 0.5, now=100.0, gains=Gains(1.6, 1.0, 0.16))
    # error = -0.5; P = 1.6 * -0.5 = -0.8; I += -0.5 * 0 = 0; D = 0 (dt = 0)
    assert s == PIDState(
        last_time=100.0, last_error=-0.5, integral=0.0, p_term=-0.8, i_term=0.0, d_term=0.0, output=-0.8
    )


def test_second_update_p_plus_d() -> None:
    s = pid.update(FRESH, 0.5, now=0.0, gains=YAW)
    s = pid.update(s, 0.25, now=0.5, gains=YAW)
    # error -0.25; P = -0.4; D = (-0.25 - -0.5) / 0.5 = 0.5; output = -0.4 + 0.16 * 0.5 = -0.32
    assert s.p_term == -0.4
    assert s.d_term == 0.5
    assert s.output == pytest.approx(-0.32, abs=1e-15)
    assert s.last_time == 0.5


def test_integral_accumulates_and_is_clamped_to_20() -> None:
    g = Gains(0.0, 1.0, 0.0)
    s = pid.update(FRESH, -2.0, now=0.0, gains=g)  # error 2, dt 0: I = 0
    s = pid.update(s, -2.0, now=4.0, gains=g)  # I = 2 * 4 = 8
    assert s.integral == 8.0 and s.output == 8.0
    s = pid.update(s, -2.0, now=10.0, gains=g)  # I = 8 + 12 = 20
    assert s.integral == 20.0
    s = pid.update(s, -2.0, now=11.0, gains=g)  # 22 -> clamped to 20
    assert s.integral == 20.0 and s.output == 20.0
    s = pid.update(s, 5.0, now=20.0, gains=g)  # 20 - 45 = -25 -> -20
    assert s.integral == -20.0 and s.output == -20.0


def test_negative_dt_keeps_everything_including_the_previous_output() -> None:
    s = pid.update(FRESH, 0.5, now=10.0, gains=YAW)
    assert pid.update(s, 3.0, now=9.0, gains=YAW) is s
    assert pid.update(s, 3.0, now=math.nan, gains=YAW) is s


def test_equal_time_updates_with_zero_derivative() -> None:
    s = pid.update(FRESH, 0.5, now=10.0, gains=YAW)
    s = pid.update(s, 1.0, now=10.0, gains=YAW)
    assert s.d_term == 0.0 and s.output == -1.6


def test_clear_keeps_last_time_so_the_next_derivative_spans_the_gap() -> None:
    s = pid.update(FRESH, 0.5, now=1.0, gains=YAW)
    c = pid.clear(s)
    assert c == PIDState(last_time=1.0)
    s = pid.update(c, -0.2, now=1.5, gains=YAW)
    # error 0.2, last_error 0 after clear, dt = 0.5: D = 0.4; output = 1.6*0.2 + 0.16*0.4 = 0.32 + 0.064
    assert s.d_term == pytest.approx(0.4, abs=1e-15)
    assert s.output == pytest.approx(0.384, abs=1e-15)


def test_clamp() -> None:
    assert pid.clamp(2.0, -1.0, 1.0) == 1.0
    assert pid.clamp(-2.0, -1.0, 1.0) == -1.0
    assert pid.clamp(0.25, -1.0, 1.0) == 0.25
    assert pid.clamp(math.nan, -1.0, 1.0) == -1.0
    assert type(pid.clamp(1, -2, 2)) is float
