"""Checks for .ci/package: what the wheel and the sdist hold, and a smoke test of an installed ld19.

python package_check.py contents WHEEL SDIST   # the files a user's install needs are in them
python package_check.py smoke c|python         # run with the venv's python, outside the checkout
"""

from __future__ import annotations

import fnmatch
import subprocess
import sys
import tarfile
import zipfile

WHEEL_NEEDS = ["ld19/_native*.so", "ld19/py.typed", "ld19/_native.pyi", "behaviours/py.typed"]
WHEEL_NEEDS += ["behaviours/_kernels*.so", "behaviours/_kernels.pyi"]
SDIST_NEEDS = [
    "*/src/ld19/_c/frames.c",
    "*/src/ld19/_c/frames.h",
    "*/src/ld19/_c/assemble.c",
    "*/src/ld19/_c/assemble.h",
    "*/src/ld19/_c/bins.c",
    "*/src/ld19/_c/clock.c",
    "*/src/ld19/_c/near.c",
    "*/src/ld19/_bind/bind.h",
    "*/src/ld19/_bind/stream.h",
    "*/src/ld19/_bind/module.c",
    "*/src/ld19/_bind/convert.c",
    "*/src/ld19/_bind/core.c",
    "*/src/ld19/_bind/stream.c",
    "*/src/ld19/_bind/config.c",
    "*/src/ld19/_bind/collect.c",
    "*/src/ld19/_bind/feed.c",
    "*/src/ld19/_native.pyi",
    "*/src/ld19/py.typed",
    "*/src/behaviours/_c/kernels.c",
    "*/src/behaviours/_kernels.pyi",
    "*/setup.py",
    "*/pyproject.toml",
]
SMOKE = """
import math, sys, warnings
import ld19
stream = ld19.Stream()
packets = []
for k in range(3 * 38):  # three turns at 10 Hz: 3600 deg/s, 12 points 0.8 deg apart
    start = round(k * 12 * 0.8 * 100) % 36000
    packets.append(ld19.encode_packet(speed=3600, start_angle=start, end_angle=(start + 880) % 36000,
                                      timestamp=round(k * 12 / 4.5) % 30000, distances=[1000] * 12,
                                      intensities=[200] * 12))
scans = stream.feed_laserscans(b"".join(packets))
assert len(scans) == 2, scans
assert abs(scans.time_increment[0] + 0.1 / 360) < 1e-5, scans.time_increment
assert ld19.BACKEND == sys.argv[1], ld19.BACKEND
import behaviours.kernels, behaviours.improved as improved
assert (behaviours.kernels.KERNELS is not None) == (sys.argv[1] == "c"), behaviours.kernels.KERNELS
twist, state = improved.follow(scans[0], None, now=0.0)
print("smoke:", ld19.BACKEND, scans, "kernels:", behaviours.kernels.KERNELS is not None, twist)
"""


def contents(wheel: str, sdist: str) -> None:
    names = zipfile.ZipFile(wheel).namelist()
    missing = [p for p in WHEEL_NEEDS if not fnmatch.filter(names, p)]
    tar = tarfile.open(sdist).getnames()
    missing += [p for p in SDIST_NEEDS if not fnmatch.filter(tar, p)]
    if missing:
        sys.exit(f"missing from the wheel or sdist: {', '.join(missing)}")
    print(f"contents: {wheel.rsplit('/', 1)[-1]} ({len(names)} files) and {sdist.rsplit('/', 1)[-1]} ({len(tar)})")


def smoke(backend: str) -> None:
    run = subprocess.run([sys.executable, "-c", SMOKE, backend], capture_output=True, text=True)
    sys.stdout.write(run.stdout)
    warned = [line for line in run.stderr.splitlines() if "the C backend (ld19._native) is not built" in line]
    if run.returncode != 0 or len(warned) != (backend == "python"):
        sys.exit(f"smoke test failed ({backend}): exit {run.returncode}\n{run.stderr}")
    if warned:
        print("warning shown:", warned[0].split("RuntimeWarning: ", 1)[-1])


if __name__ == "__main__":
    if sys.argv[1] == "contents":
        contents(sys.argv[2], sys.argv[3])
    else:
        smoke(sys.argv[2])
