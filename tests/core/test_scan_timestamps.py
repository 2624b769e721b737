"""The device clock's 30000 ms wrap, checked exactly through the public API only.

Each packet's 16-bit timestamp is the device's millisecond counter modulo 30000 at the packet's first point, and
``ld19.scans`` unwraps it into device seconds, zero at the counter's zero before the first packet. So the first
point of every packet must sit at exactly ``T / 1000`` s, ``T`` being the true (unwrapped) millisecond count: the
expected values here are worked out by hand (a literal table) or by the test's own integer clock, never by ld19.
An unwrap that is off by even 1 ms per wrap (``% 30001``) fails these tests, whatever the kernels agree on.

Packets are the LD19's at 3600 deg/s and 4500 samples/s: 12 points 0.8 deg apart, the next packet 9.6 deg on,
8/3 ms later; the counter truncates, so the stamps step by 2 or 3 ms.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import ld19


def stream(stamps: list[int]) -> bytes:
    """Consecutive packets (no gap, no loss) carrying these 16-bit timestamps."""
    return b"".join(
        ld19.encode_packet(
            speed=3600,
            start_angle=(960 * k) % 36000,
            end_angle=(960 * k + 880) % 36000,
            timestamp=ts,
            distances=[1000] * 12,
            intensities=[200] * 12,
        )
        for k, ts in enumerate(stamps)
    )


def first_point_times_ms(data: bytes, n_packets: int) -> np.ndarray:
    """Device time (ms) of the first point of each packet, from every scan ``ld19.scans`` returns."""
    scans = ld19.scans(data, include_incomplete=True)
    assert all(s.lost_packets == 0 for s in scans)
    t = np.concatenate([s.time for s in scans])
    assert t.shape == (12 * n_packets,)  # every point once, in order
    return np.asarray(t[::12] * 1000.0)


def assert_exact_ms(got_ms: np.ndarray, expected_ms: list[int]) -> None:
    np.testing.assert_array_equal(np.rint(got_ms).astype(np.int64), expected_ms)
    np.testing.assert_allclose(got_ms, expected_ms, rtol=0, atol=1e-6)  # on the millisecond, not near it


def test_first_point_times_across_one_wrap_by_hand() -> None:
    stamps = [29990, 29992, 29995, 29998, 0, 3, 6, 8, 11, 14, 16, 19]
    expected = [29990, 29992, 29995, 29998, 30000, 30003, 30006, 30008, 30011, 30014, 30016, 30019]
    assert_exact_ms(first_point_times_ms(stream(stamps), len(stamps)), expected)


@pytest.mark.parametrize(
    ("stamps", "expected"),
    [
        ([29997, 0, 2, 5], [29997, 30000, 30002, 30005]),  # the wrap lands on 0
        ([29998, 1, 3, 6], [29998, 30001, 30003, 30006]),  # 29998 + 3 = 30001: stamp 1
        ([29999, 2, 4, 7], [29999, 30002, 30004, 30007]),  # the last stamp before the wrap
        ([29995, 29997, 29999, 2], [29995, 29997, 29999, 30002]),  # the wrap is the last step
    ],
)
def test_every_phase_of_the_wrap_by_hand(stamps: list[int], expected: list[int]) -> None:
    assert_exact_ms(first_point_times_ms(stream(stamps), len(stamps)), expected)


def test_two_wraps_every_packet_on_its_millisecond() -> None:
    # The test's own clock: packet k's first point is measured at T0 + floor(8k / 3) ms (integer arithmetic);
    # 11 330 packets run from 29.9 s to 60.1 s, so the counter wraps at 30 s and again at 60 s.
    t0 = 29_900
    true_ms = [t0 + (8 * k) // 3 for k in range(11_330)]
    assert true_ms[-1] > 60_000
    stamps = [t % 30_000 for t in true_ms]
    assert sum(b < a for a, b in itertools.pairwise(stamps)) == 2  # the counter wraps twice
    assert_exact_ms(first_point_times_ms(stream(stamps), len(stamps)), true_ms)
