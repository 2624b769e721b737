"""The ld19 pytest plugin (entry point ``ld19``): lidar fixtures and the hypothesis profiles.

Loaded automatically by pytest when ld19 is installed. It costs nothing when unused: hypothesis and the simulator
are imported only when a test asks for a fixture, or when ``--hypothesis-profile`` names an ``ld19-*`` profile.

Fixtures:

- ``virtual_lidar``: a started :class:`ld19.io.pty.PtyLidar` (open ``virtual_lidar.path`` with pyserial as the real
  port) streaming the virtual LD19 in a world; stopped and removed after the test. The world is ``room("default")``
  unless the test is marked ``@pytest.mark.ld19_world("corridor")`` (a name of ``ld19.sim.ROOMS``, or a
  ``World``), or parametrized indirectly (``@pytest.mark.parametrize("virtual_lidar", ["corridor"],
  indirect=True)``).
- ``async_virtual_lidar``: an :class:`ld19.testing.AsyncVirtualLidar` over the same started pty (same world
  marker): ``async_virtual_lidar.run(main)`` runs ``main(lidar)`` with an :mod:`ld19.aio` lidar open, in a fresh
  event loop (no asyncio plugin needed), or open ``async_virtual_lidar.open()`` in your own ``asyncio.run``.
- ``lidar_stream``: an :class:`ld19.testing.RecordedStream`: 2 s of the virtual LD19 in ``room("default")`` with
  seeded damage (a few bit flips, a garbage burst, a dropped byte) and its exact ground truth; mark a test
  ``@pytest.mark.ld19_stream(seconds=..., seed=..., damage=True)`` to change it.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

import pytest

if TYPE_CHECKING:
    from ld19.io.pty import PtyLidar

    from .aio import AsyncVirtualLidar
    from .damaged import RecordedStream


@pytest.hookimpl(tryfirst=True)  # before hypothesis' own plugin loads the profile named on the command line
def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "ld19_world(world): the world the virtual_lidar fixture streams")
    config.addinivalue_line("markers", "ld19_stream(seconds=2.0, seed=0, damage=True): the lidar_stream fixture")
    named = str(config.getoption("hypothesis_profile", None) or "")
    if named.startswith("ld19-") or "hypothesis" in sys.modules:
        from .profiles import register_profiles

        register_profiles()


def _world(spec: Any) -> Any:
    from ld19.sim import World, room

    if spec is None:
        return room("default")
    if isinstance(spec, World):
        return spec
    return room(str(spec))


def _pty(request: pytest.FixtureRequest) -> PtyLidar:
    from ld19.io.pty import PtyLidar
    from ld19.sim import VirtualLD19

    marker = request.node.get_closest_marker("ld19_world")
    spec = getattr(request, "param", marker.args[0] if marker is not None and marker.args else None)
    return PtyLidar(VirtualLD19(_world(spec)))


@pytest.fixture
def virtual_lidar(request: pytest.FixtureRequest) -> Iterator[PtyLidar]:
    """A started ``ld19.io.pty.PtyLidar`` streaming the virtual LD19 (see the module docstring); stopped afterwards."""
    with _pty(request) as lidar:
        yield lidar


@pytest.fixture
def async_virtual_lidar(request: pytest.FixtureRequest) -> Iterator[AsyncVirtualLidar]:
    """An ``ld19.testing.AsyncVirtualLidar``: the virtual LD19 on a started pty, for ``ld19.aio`` (see the module
    docstring); stopped afterwards."""
    from .aio import AsyncVirtualLidar

    with _pty(request) as device:
        yield AsyncVirtualLidar(device)


@pytest.fixture
def lidar_stream(request: pytest.FixtureRequest) -> RecordedStream:
    """A seeded, damaged stream of the virtual LD19 with its exact ground truth (see the module docstring)."""
    from .fixtures import recorded_stream

    marker = request.node.get_closest_marker("ld19_stream")
    return recorded_stream(**(marker.kwargs if marker is not None else {}))
