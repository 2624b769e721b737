"""ld19.aio on real ttys: the virtual LD19 behind pseudo-terminals, read by an asyncio event loop.

Every wait is on a count or an event with a generous deadline (``until``), never on a span of time; each test runs
its coroutine with plain ``asyncio.run`` (or the plugin's ``async_virtual_lidar.run``).
"""

from __future__ import annotations

import asyncio
import os
import threading
import time
import tracemalloc
from collections.abc import Awaitable, Callable, Iterator
from typing import Any

import numpy as np
import pytest

import ld19
import ld19.aio
from ld19.aio import AsyncLidar
from ld19.commands import encode_scan_hz, encode_start
from ld19.errors import (
    LD19StateError,
    LD19TimeoutError,
    LidarDisconnectedError,
    LidarError,
    NoDataError,
    NoPacketsError,
    PortBusyError,
    PortNotFoundError,
)
from ld19.io.pty import PtyLidar
from ld19.sim import VirtualLD19, circular_room
from ld19.testing import AsyncVirtualLidar
from support.raw_pty import raw_pty

READERS = ["fd", "thread"]


async def until(condition: Callable[[], bool], what: str, timeout: float = 20.0) -> None:
    """Await ``condition`` (a count or an event, never a span of time), polling the loop, with a generous deadline."""
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"{what} within {timeout} s"
        await asyncio.sleep(0.005)


@pytest.fixture
def round_room() -> Iterator[PtyLidar]:
    """A virtual LD19 in the middle of a round room of radius 1.5 m: every return is 1.5 m away."""
    with PtyLidar(VirtualLD19(circular_room(1.5))) as device:
        yield device


@pytest.mark.parametrize("reader", READERS)
def test_async_for_yields_complete_revolutions(async_virtual_lidar: AsyncVirtualLidar, reader: str) -> None:
    threads = threading.active_count()

    async def main(lidar: AsyncLidar) -> list[ld19.Scan]:
        scans = []
        async for scan in lidar:
            scans.append(scan)
            if len(scans) == 3:
                break
        assert threading.active_count() == threads + (reader == "thread")  # no thread per sensor on POSIX
        return scans

    scans = async_virtual_lidar.run(main, reader=reader)
    for scan in scans:
        assert scan.complete
        assert 9.5 < scan.frequency < 10.5
        assert 420 < len(scan) < 480  # 4500 samples/s at 10 Hz
        assert scan.clock_offset is not None  # stamped with the host clock
    assert np.round(np.diff([s.start_time for s in scans]) % 30.0, 2).tolist() == [0.1, 0.1]


@pytest.mark.parametrize("reader", READERS)
def test_next_scan_waits_and_times_out_with_an_ld19_error(async_virtual_lidar: AsyncVirtualLidar, reader: str) -> None:
    async def main(lidar: AsyncLidar) -> None:
        assert (await lidar.next_scan(timeout=10.0)).complete
        async_virtual_lidar.device.set_mode("silent")
        await until(lambda: lidar.latest() is None, "the scans already read taken")
        with pytest.raises(LD19TimeoutError, match=r"no scan from .* within 0\.2 s"):
            await lidar.next_scan(timeout=0.2)
        async_virtual_lidar.device.set_mode("stream")
        assert (await lidar.next_scan(timeout=10.0)).complete  # a timeout ends the wait, not the reader

    async_virtual_lidar.run(main, reader=reader, no_data_timeout=60.0)


@pytest.mark.slow
def test_latest_under_a_slow_consumer_skips_counted_scans_and_memory_stays_flat() -> None:
    """60 s of device time at 20 times real time: 600 revolutions, the consumer taking one now and then."""
    taken: list[float] = []  # the start times of the scans taken (the scans themselves are let go, as a robot does)
    sizes: dict[str, int] = {}

    async def main(lidar: AsyncLidar) -> None:
        while lidar.stats.scans < 600:
            await asyncio.sleep(0.05)  # the consumer's slow work; the loop keeps reading meanwhile
            scan = lidar.latest()
            if scan is not None:
                taken.append(scan.start_time)
            # Nothing waits after latest(): every scan read was either taken or counted as skipped.
            assert len(taken) + lidar.stats.dropped_scans == lidar.stats.scans
            if lidar.stats.scans >= 100 and "early" not in sizes:
                sizes["early"] = tracemalloc.get_traced_memory()[0]
        sizes["late"] = tracemalloc.get_traced_memory()[0]

    with PtyLidar(VirtualLD19(circular_room(1.5)), speed=20.0) as device:
        tracemalloc.start()
        try:
            asyncio.run(_session(device, main, no_data_timeout=10.0))
        finally:
            tracemalloc.stop()
    assert len(taken) >= 10
    gaps = np.diff(taken) % 30.0  # the LD19's device clock wraps at 30 s
    assert np.all(gaps > 0.05)  # each one newer than the last
    assert np.sum(gaps > 0.15) > len(gaps) // 2  # mostly not the next in line: the newest, the rest skipped
    assert sizes["late"] - sizes["early"] < 1_000_000  # 500 more revolutions read: nothing grows with them


async def _session(device: PtyLidar, main: Callable[[AsyncLidar], Awaitable[None]], **options: Any) -> None:
    async with ld19.aio.open(device.path, "LD19", **options) as lidar:
        await main(lidar)


@pytest.mark.parametrize("reader", READERS)
def test_cancelling_a_read_closes_nothing_and_loses_no_bytes(
    async_virtual_lidar: AsyncVirtualLidar, reader: str
) -> None:
    async def attempt(lidar: AsyncLidar) -> bool:
        """Cancel a read that has started its revolution; True if it was caught mid-read."""
        before = await lidar.next_scan(timeout=10.0)
        packets = lidar.stream.stats.packets
        task = asyncio.create_task(lidar.next_scan())
        await until(lambda: lidar.stream.stats.packets >= packets + 5 or task.done(), "bytes of the next turn")
        mid_read = not task.done()
        task.cancel()
        await asyncio.gather(task, return_exceptions=True)
        after = task.result() if not task.cancelled() else await lidar.next_scan(timeout=10.0)
        assert not lidar.closed
        # The very next revolution, whole: the bytes read before the cancel were kept.
        assert after.complete and after.lost_packets == 0
        assert round((after.start_time - before.start_time) % 30.0, 2) == 0.1  # device time wraps at 30 s
        return mid_read

    async def main(lidar: AsyncLidar) -> None:
        caught = [await attempt(lidar) for _ in range(5)]
        assert any(caught)
        # Cancelling the task that iterates, too: the next iteration starts where it left off.
        with pytest.raises(TimeoutError):
            async with asyncio.timeout(0.25):
                async for _ in lidar:
                    pass
        assert not lidar.closed and (await lidar.next_scan(timeout=10.0)).complete
        assert lidar.stream.stats.lost_packets == 0 and lidar.stats.reconnects == 0
        assert lidar.stats.dropped_scans == 0

    # Room for scans to wait: on a busy machine this coroutine can be kept from running for longer than a turn, and
    # with the default (one waiting scan) the turn it expects next would then be dropped for the newer one.
    async_virtual_lidar.run(main, reader=reader, keep=100)


@pytest.mark.parametrize("reader", READERS)
def test_unplug_and_reconnect(async_virtual_lidar: AsyncVirtualLidar, reader: str) -> None:
    device = async_virtual_lidar.device

    async def main(lidar: AsyncLidar) -> None:
        assert (await lidar.next_scan(timeout=10.0)).complete
        device.disappear()
        try:
            await until(lambda: lidar.lidar.closed, "the reader noticing the port gone")
        finally:
            device.reappear()  # the port comes back while the reader retries opening it
        scans = [await lidar.next_scan(timeout=20.0) for _ in range(2)]
        assert all(s.complete for s in scans)
        assert lidar.stats.reconnects == 1 and not lidar.closed

    async_virtual_lidar.run(main, reader=reader, reconnect_timeout=20.0)


@pytest.mark.parametrize("reader", READERS)
def test_a_port_that_stays_away_raises_the_blocking_readers_errors(
    async_virtual_lidar: AsyncVirtualLidar, reader: str
) -> None:
    device = async_virtual_lidar.device

    async def gone(lidar: AsyncLidar) -> None:
        assert (await lidar.next_scan(timeout=10.0)).complete
        device.disappear()
        with pytest.raises(LidarDisconnectedError, match=r"did not come back within 0\.3 s"):
            while True:
                await lidar.next_scan(timeout=20.0)
        assert lidar.closed
        with pytest.raises(LidarError, match="is closed"):
            await lidar.next_scan()
        async for _ in lidar:  # iterating a reader that is done ends, as the blocking one does
            raise AssertionError("no scan after the port went for good")

    async_virtual_lidar.run(gone, reader=reader, reconnect_timeout=0.3)
    device.reappear()

    async def off(lidar: AsyncLidar) -> None:
        assert (await lidar.next_scan(timeout=10.0)).complete
        device.disappear()
        with pytest.raises(LidarDisconnectedError, match="reconnect is off"):
            while True:
                await lidar.next_scan(timeout=20.0)

    async_virtual_lidar.run(off, reader=reader, reconnect=False)


@pytest.mark.parametrize("reader", READERS)
def test_silence_and_noise_are_reported_once_and_reading_goes_on(
    async_virtual_lidar: AsyncVirtualLidar, reader: str
) -> None:
    device = async_virtual_lidar.device

    async def main(lidar: AsyncLidar) -> None:
        device.set_mode("silent")
        with pytest.raises(NoDataError, match=r"no bytes from .* in 0.4 s: is the lidar powered"):
            while True:
                await lidar.next_scan(timeout=20.0)
        device.set_mode("garbage")
        with pytest.raises(NoPacketsError, match=r"at 230400 baud but none formed a valid LD19 packet"):
            while True:
                await lidar.next_scan(timeout=20.0)
        device.set_mode("stream")
        assert (await lidar.next_scan(timeout=20.0)).complete

    async_virtual_lidar.run(main, reader=reader, no_data_timeout=0.4)


def test_two_sensors_in_one_loop_each_at_full_rate() -> None:
    threads = threading.active_count()

    async def collect(lidar: AsyncLidar, n: int) -> list[ld19.Scan]:
        scans = []
        async for scan in lidar:
            scans.append(scan)
            if len(scans) == n:
                return scans
        raise AssertionError("the reader ended")

    async def main(near: str, far: str) -> tuple[list[ld19.Scan], list[ld19.Scan]]:
        async with ld19.aio.open(near, keep=8) as a, ld19.aio.open(far, keep=8) as b:
            async with asyncio.TaskGroup() as group:
                first, second = group.create_task(collect(a, 10)), group.create_task(collect(b, 10))
            assert threading.active_count() == threads + 2  # the two ptys' writers: no thread per sensor
            assert a.stats.dropped_scans == b.stats.dropped_scans == 0  # each read at its full rate
            return first.result(), second.result()

    with (
        PtyLidar(VirtualLD19(circular_room(1.0))) as near,
        PtyLidar(VirtualLD19(circular_room(2.5))) as far,
    ):
        got_near, got_far = asyncio.run(main(near.path, far.path))
    for scans, radius in ((got_near, 1.0), (got_far, 2.5)):
        assert len(scans) == 10 and all(s.complete and 9.5 < s.frequency < 10.5 for s in scans)
        assert np.round(np.diff([s.start_time for s in scans]) % 30.0, 2).tolist() == [0.1] * 9
        assert all(abs(float(np.median(s.range[s.valid])) - radius) < 0.05 for s in scans)  # each its own room


def test_a_second_reader_is_refused(round_room: PtyLidar) -> None:
    async def main() -> None:
        async with ld19.aio.open(round_room.path) as first:
            assert (await first.next_scan(timeout=10.0)).complete
            with pytest.raises(PortBusyError, match="already open by another reader"):
                ld19.aio.open(round_room.path)
            with pytest.raises(PortBusyError, match="already open by another reader"):
                ld19.open(round_room.path)
            assert not first.closed and (await first.next_scan(timeout=10.0)).complete
        with ld19.open(round_room.path) as blocking:
            with pytest.raises(PortBusyError):
                ld19.aio.open(round_room.path, reader="thread")
            assert next(iter(blocking)).complete
        async with ld19.aio.open(round_room.path) as again:  # free once the others closed it
            assert (await again.next_scan(timeout=10.0)).complete

    asyncio.run(main())


def test_send_writes_command_frames() -> None:
    async def main(path: str) -> None:
        async with ld19.aio.open(path, "LD14P", no_data_timeout=60.0) as lidar:
            await lidar.send(encode_start())
            await lidar.send(encode_scan_hz(6))

    with raw_pty() as (path, read):
        asyncio.run(main(path))
        assert read(0.3) == bytes.fromhex("54 A0 04 00 00 00 00 5E 54 A2 04 70 08 00 00 A1")


def test_options_and_the_loop_are_checked(round_room: PtyLidar, tmp_path: object) -> None:
    with pytest.raises(LD19StateError, match=r"needs a running event loop"):
        ld19.aio.open(round_room.path)

    async def main() -> None:
        with pytest.raises(ValueError, match="keep=0 is out of range"):
            ld19.aio.open(round_room.path, keep=0)
        with pytest.raises(ValueError, match=r"reader='epoll': expected one of auto, fd, thread"):
            ld19.aio.open(round_room.path, reader="epoll")  # type: ignore[arg-type]
        with pytest.raises(PortNotFoundError, match="does not exist"):
            ld19.aio.open(f"{tmp_path}/ttyNONE")
        async with ld19.aio.open(round_room.path) as lidar:  # the refusals above left the port free
            with pytest.raises(ValueError, match=r"timeout=-1 is out of range"):
                await lidar.next_scan(timeout=-1)
        await lidar.aclose()  # twice is fine
        with pytest.raises(LidarError, match="is closed"):
            lidar.latest()

    asyncio.run(main())


def test_read_ready_takes_what_waits_and_reports_a_port_gone() -> None:
    """The one read of a readable port: the bytes waiting, nothing when none wait, a pyserial error at end of file."""
    import serial

    from ld19.io.port import port_errors, read_ready

    r, w = os.pipe()
    os.set_blocking(r, False)
    try:
        assert read_ready(r) == b""  # a spurious wake-up: nothing waits, nothing is wrong
        os.write(w, b"\x54\x2c" * 100)
        assert read_ready(r, limit=150) == b"\x54\x2c" * 75
        assert read_ready(r) == b"\x54\x2c" * 25
        os.close(w)
        with pytest.raises(serial.SerialException, match="readiness to read but returned no data"):
            read_ready(r)
        assert serial.SerialException in port_errors()  # what makes the reader reconnect
    finally:
        os.close(r)
