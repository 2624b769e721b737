"""Generated fleet logs for tests/adapters/test_fleet.py: 20 small logs of 5 robots, some damaged, one cut, one not
a log.

Every log is a few seconds of the virtual LD19 in its own room (built-in and seeded random rooms). Robot ``r0``
has a clean ld19 log that crosses a UTC midnight (host times are Unix times), ``r1`` a log cut short in the middle
of a record, ``r2`` a text file that is not a log at all; the others mix ld19 logs and raw captures, clean and with
bit errors or lost packets.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ld19 import PACKET_LEN
from ld19.io import LogWriter
from ld19.sim import VirtualLD19, random_room, room

ROBOTS = 5
PER_ROBOT = 4
SECONDS = 2.5
READ = 10 * PACKET_LEN  # bytes per logged read, as bench_export and `ld19 record` at 20 ms
MIDNIGHT = 1_765_843_200.0  # 2025-12-16 00:00:00 UTC
BYTES_PER_S = 375 * PACKET_LEN  # an LD19 sends 375 packets a second


@dataclass(frozen=True)
class FleetLog:
    path: Path
    robot: str
    log: str
    kind: str  # "log", "raw", "cut" or "text"


def _world(k: int):  # type: ignore[no-untyped-def]
    names = ["default", "corridor", "table_legs", "open"]
    return room(names[k % 4]) if k % 2 == 0 else random_room(k)


def _sensor_bytes(k: int) -> bytes:
    damaged = k % 3 == 1
    sensor = VirtualLD19(
        _world(k),
        seed=k,
        keep_truth=False,
        bit_error_rate=3e-4 if damaged else 0.0,
        packet_loss=0.01 if damaged else 0.0,
        start_angle_deg=37.0 * k,
    )
    return sensor.advance(SECONDS)


def _write_log(path: Path, data: bytes, t0: float) -> None:
    with LogWriter(path) as log:
        for i in range(0, len(data), READ):
            piece = data[i : i + READ]
            log.write(piece, t0 + (i + len(piece)) / BYTES_PER_S + 0.002)  # its last byte, plus 2 ms


def make_fleet(root: Path) -> list[FleetLog]:
    """Write the 20 logs under ``root/<robot>/`` and describe them, in a fixed order."""
    out: list[FleetLog] = []
    for r in range(ROBOTS):
        folder = root / f"r{r}"
        folder.mkdir(parents=True)
        for j in range(PER_ROBOT):
            k = r * PER_ROBOT + j
            kind = "text" if (r, j) == (2, 3) else "cut" if (r, j) == (1, 2) else "raw" if j == 1 else "log"
            path = folder / f"log{j}.{'bin' if kind == 'raw' else 'txt' if kind == 'text' else 'ld19'}"
            if kind == "text":
                path.write_text("robot 2, shift notes: nothing to report\n" * 20)
            elif kind == "raw":
                path.write_bytes(_sensor_bytes(k))
            else:
                t0 = MIDNIGHT - 1.0 if (r, j) == (0, 0) else MIDNIGHT + 3600.0 * k
                _write_log(path, _sensor_bytes(k), t0)
                if kind == "cut":
                    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2 + 5])
            out.append(FleetLog(path, f"r{r}", f"log{j}", kind))
    return out
