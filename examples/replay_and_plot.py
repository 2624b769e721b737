"""Replay a log (an ld19 log or a raw .bin capture) into scans, print a summary and draw the last scan.

python examples/replay_and_plot.py capture.bin --out scan.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import ld19
from ld19.apps.plot import plot_scans
from ld19.io import read_log


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("log")
    parser.add_argument("--out", default="scan.png")
    args = parser.parse_args()

    stream = ld19.Stream("LD19")
    complete: list[ld19.Scan] = []
    for chunk in read_log(args.log):  # as the reads arrived, with their host times when the log has them
        complete += stream.feed(chunk.data, host_time=chunk.host_time)
    if not complete:
        print(f"{args.log}: no complete scan ({stream.stats})")
        return 1
    nearest = [float(np.nanmin(s.range)) for s in complete]
    print(
        f"{len(complete)} complete scans at {np.median([s.frequency for s in complete]):.2f} Hz, "
        f"{stream.stats.lost_packets} packets lost, {stream.stats.crc_errors} CRC errors; "
        f"nearest obstacle {min(nearest):.2f}..{max(nearest):.2f} m"
    )
    plot_scans([complete[-1]], Path(args.out), title=f"{Path(args.log).name}: last scan")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
