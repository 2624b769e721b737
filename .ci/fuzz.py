"""Differential fuzzer: the C backend against the pure-Python one on mutated streams, for a fixed time: the decoders
(NativeCore against PureCore) and the whole streaming pipelines (ld19.Stream, backend "c" against "python").

Run by .ci/fuzz (under AddressSanitizer); can be run alone: ``python .ci/fuzz.py --seconds 10 --seed 1``.
Each case is a stream (frames, garbage biased toward the bytes the scanner looks at, then random mutations:
bit flips, special bytes written or inserted, deletions, duplicated ranges, truncation), cut into chunks in one of
several ways and wrapped as bytes, bytearray or memoryview. After every chunk both cores must return the same
packets and agree on counters, pending bytes and last health/info frames; the whole stream decoded at once must
give the same packets as the chunked feed. A failing case is written to --crash-dir as JSON for --replay.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

import ld19
from ld19._native import NativeCore
from ld19._py.frames import PureCore
from ld19.crc import crc8

SPECIAL = np.array([0x54, 0x2C, 0xE0, 0x0F], dtype=np.uint8)
COUNTERS = ("bytes_fed", "packets", "crc_errors", "rejected", "bytes_skipped", "health_frames", "info_frames")
RULE = ld19.get_model("LD19").plausibility
LIMITS = (RULE.max_speed, RULE.samples_per_second)
CONFIG = ld19.ScanConfig(include_incomplete=True, near_filter=True, masked_sectors=((3.0, -3.0),), body_radius=0.1)
WRAPPERS: dict[str, Callable[[bytes], bytes | bytearray | memoryview]] = {
    "bytes": bytes,
    "bytearray": bytearray,
    "memoryview": memoryview,
}
FIXED_SIZES = (1, 2, 3, 4, 5, 22, 23, 24, 46, 47, 48, 93, 94, 255, 375, 376, 377, 4096, 8191, 8192, 20000)


def frame(rng: np.random.Generator) -> bytes:
    kind = rng.integers(0, 10)
    if kind < 5:  # a plausible packet: taken by the decoder, assembled
        speed = int(rng.integers(0, RULE.max_speed + 1))
        start = int(rng.integers(0, 36000))
        span = int(
            rng.integers(0, min((3300 * speed + 200 * RULE.samples_per_second) // RULE.samples_per_second, 35999) + 1)
        )
        head = speed.to_bytes(2, "little") + start.to_bytes(2, "little")
        tail = ((start + span) % 36000).to_bytes(2, "little") + int(rng.integers(0, 30000)).to_bytes(2, "little")
        body = b"\x54\x2c" + head + rng.bytes(36) + tail
    elif kind < 7:  # any CRC-valid packet: mostly impossible fields, rejected
        body = b"\x54\x2c" + rng.bytes(44)
    elif kind < 9:
        body = bytes((0x54, 0xE0, int(rng.integers(0, 256))))
    else:
        body = b"\x54\x0f" + rng.bytes(20)
    return body + bytes((crc8(body),))


def special_garbage(rng: np.random.Generator, size: int) -> bytes:
    pick = rng.random(size) < 0.5
    return np.where(pick, rng.choice(SPECIAL, size=size), rng.integers(0, 256, size=size)).astype(np.uint8).tobytes()


def make_stream(rng: np.random.Generator) -> bytes:
    segments = int(rng.integers(300, 2000)) if rng.random() < 0.05 else int(rng.integers(0, 40))
    parts: list[bytes] = []
    for _ in range(segments):
        r = rng.random()
        if r < 0.6:
            parts.append(frame(rng))
        elif r < 0.8:
            parts.append(special_garbage(rng, int(rng.integers(1, 60))))
        elif r < 0.9:
            parts.append(rng.bytes(int(rng.integers(1, 100))))
        else:
            f = frame(rng)
            parts.append(f[: int(rng.integers(1, len(f)))])
    buf = bytearray(b"".join(parts))
    for _ in range(int(rng.integers(0, 8))):
        if not buf:
            break
        op = rng.integers(0, 6)
        i = int(rng.integers(0, len(buf)))
        if op == 0:
            buf[i] ^= 1 << int(rng.integers(0, 8))
        elif op == 1:
            buf[i] = int(rng.choice(SPECIAL))
        elif op == 2:
            buf[i:i] = special_garbage(rng, int(rng.integers(1, 4)))
        elif op == 3:
            del buf[i : i + int(rng.integers(1, 48))]
        elif op == 4:
            buf[i:i] = buf[i : i + int(rng.integers(1, 100))]
        else:
            del buf[i:]
    return bytes(buf)


def make_chunks(rng: np.random.Generator, n: int) -> list[int]:
    """Chunk sizes summing to n (zeros allowed)."""
    how = rng.integers(0, 5)
    if how == 0 or n == 0:
        sizes = [n]
    elif how == 1:
        k = int(rng.choice(FIXED_SIZES))
        sizes = [k] * (n // k) + ([n % k] if n % k else [])
    elif how == 2 and n < 3000:
        sizes = [1] * n
    else:
        cuts = np.sort(rng.integers(0, n + 1, size=int(rng.integers(1, 30))))
        sizes = np.diff(np.concatenate(([0], cuts, [n]))).tolist()
    if rng.random() < 0.3:
        sizes.insert(int(rng.integers(0, len(sizes) + 1)), 0)
    return [int(s) for s in sizes]


def same_scans(a: list[ld19.Scan], b: list[ld19.Scan]) -> str | None:
    if len(a) != len(b):
        return f"{len(a)} scans (C) != {len(b)} (pure)"
    for k, (x, y) in enumerate(zip(a, b, strict=True)):
        for name in ("angle", "range", "intensity", "time", "native_angle", "distance_mm", "flags"):
            if not np.array_equal(getattr(x, name), getattr(y, name), equal_nan=True):
                return f"scan {k}: {name} differs"
        for name in ("start_time", "duration", "frequency", "complete", "lost_packets", "clock_offset"):
            if getattr(x, name) != getattr(y, name):
                return f"scan {k}: {name} {getattr(x, name)} != {getattr(y, name)}"
    return None


def check(data: bytes, sizes: list[int], wrap: str) -> str | None:
    """Run one case; return a description of the first difference, or None."""
    c, p = NativeCore(*LIMITS), PureCore(*LIMITS)
    sc, sp = ld19.Stream(config=CONFIG, backend="c"), ld19.Stream(config=CONFIG, backend="python")
    to = WRAPPERS[wrap]
    pos = 0
    got = []
    for k, size in enumerate(sizes):
        chunk = data[pos : pos + size]
        pos += size
        oc, op = c.feed(to(chunk)), p.feed(to(chunk))
        if oc.dtype != op.dtype or not np.array_equal(oc, op):
            return f"chunk {k}: packets differ ({len(oc)} C, {len(op)} pure)"
        for name in COUNTERS:
            if getattr(c, name) != getattr(p, name):
                return f"chunk {k}: {name} {getattr(c, name)} (C) != {getattr(p, name)} (pure)"
        if c.pending != p.pending or c.last_health != p.last_health or c.last_info != p.last_info:
            return f"chunk {k}: pending/last_health/last_info differ"
        got.append(oc)
        problem = same_scans(sc.feed(to(chunk), float(k)), sp.feed(to(chunk), float(k)))
        if problem or sc.stats != sp.stats:
            return f"chunk {k}: streams differ: {problem or (sc.stats, sp.stats)}"
    problem = same_scans(sc.flush(), sp.flush())
    if problem:
        return f"flush: streams differ: {problem}"
    whole = NativeCore(*LIMITS).feed(data)
    if not np.array_equal(np.concatenate(got) if got else whole[:0], whole):
        return "chunked feed and whole-buffer decode differ"
    return None


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--crash-dir", type=Path, default=Path(".fuzz-crashes"))
    ap.add_argument("--replay", type=Path, help="re-run one saved failing case")
    args = ap.parse_args()

    if args.replay:
        case = json.loads(args.replay.read_text())
        problem = check(bytes.fromhex(case["data"]), case["sizes"], case["wrap"])
        print(problem or "replay: no difference")
        return 1 if problem else 0

    rng = np.random.default_rng(args.seed)
    deadline = time.monotonic() + args.seconds
    cases = total = 0
    while time.monotonic() < deadline:
        data = make_stream(rng)
        sizes = make_chunks(rng, len(data))
        wrap = str(rng.choice(sorted(WRAPPERS)))
        problem = check(data, sizes, wrap)
        cases += 1
        total += len(data)
        if problem:
            args.crash_dir.mkdir(parents=True, exist_ok=True)
            path = args.crash_dir / f"case-{args.seed}-{cases}.json"
            path.write_text(json.dumps({"data": data.hex(), "sizes": sizes, "wrap": wrap, "problem": problem}))
            print(f"fuzz: FAILED after {cases} cases (seed {args.seed}): {problem}\n  saved to {path}", file=sys.stderr)
            return 1
    print(f"fuzz: OK, {cases} cases, {total / 1e6:.1f} MB in {args.seconds:.0f} s (seed {args.seed})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
