"""Regression tests of issue 14's validation gaps: every bad argument gets an error naming it."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import behaviours
import ld19


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"yaw_offset": True}, TypeError, "yaw_offset must be a real number .*got bool"),
        ({"yaw_offset": "0.5"}, TypeError, "yaw_offset must be a real number .*got str"),
        ({"body_radius": np.bool_(True)}, TypeError, "body_radius must be a real number"),
        ({"min_intensity": True}, TypeError, "min_intensity must be an integer 0..255, got bool"),
        ({"min_intensity": np.int64(300)}, ValueError, "min_intensity=300 is out of range"),
        ({"min_intensity": 5.0}, TypeError, "min_intensity must be an integer"),
    ],
)
def test_scan_options_are_checked(kwargs: dict[str, object], error: type[Exception], message: str) -> None:
    for backend in ld19.BACKENDS:
        with pytest.raises(error, match=message):
            ld19.ScanAssembler(backend=backend, **kwargs)  # type: ignore[arg-type]


@pytest.mark.parametrize("kwargs", [{"min_intensity": np.int64(5)}, {"yaw_offset": np.float32(0.5)}, {"yaw_offset": 1}])
def test_numpy_scalars_are_numbers(kwargs: dict[str, object]) -> None:
    for backend in ld19.BACKENDS:
        ld19.ScanAssembler(backend=backend, **kwargs)  # type: ignore[arg-type]


def test_host_time_names_the_field() -> None:
    for backend in ld19.BACKENDS:
        a = ld19.ScanAssembler(backend=backend)
        with pytest.raises(TypeError, match="host_time must be a real number of seconds or None, got str"):
            a.push(np.zeros(1, ld19.PACKET_DTYPE), host_time="now")


SCAN = SimpleNamespace(ranges=np.full(360, 2.0), angle_increment=np.pi / 180, angle_min=-np.pi)


@pytest.mark.parametrize("name", ["avoid", "follow", "guard"])
def test_a_wrong_state_is_a_type_error(name: str) -> None:
    step = getattr(behaviours, name)
    other = {"avoid": behaviours.GuardState(), "follow": behaviours.AvoidState(), "guard": behaviours.AvoidState()}
    with pytest.raises(TypeError, match=r"state must be a \w+State \(the state this behaviour returned\) or None"):
        step(SCAN, other[name], now=0.0)
    with pytest.raises(TypeError, match="got dict"):
        step(SCAN, {}, now=0.0)
    _, state = step(SCAN, None, now=0.0)
    step(SCAN, state, now=0.1)


@pytest.mark.parametrize("name", ["avoid", "follow", "guard"])
def test_two_dimensional_ranges_are_refused(name: str) -> None:
    flat = SimpleNamespace(ranges=np.full((2, 180), 2.0), angle_increment=np.pi / 180)
    with pytest.raises(ValueError, match=r"ranges must be 1-D .*got shape \(2, 180\)"):
        getattr(behaviours, name)(flat, None, now=0.0)
