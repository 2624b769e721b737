"""Fixtures shared by the command tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from ld19.io.logs import LogWriter
from ld19.sim import VirtualLD19, room


@pytest.fixture(scope="module")
def good_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """3 s of the virtual LD19 as an ld19 log of 470-byte reads."""
    data = VirtualLD19(room("default"), seed=5).advance(3.0)
    path = tmp_path_factory.mktemp("log") / "good.ld19"
    with LogWriter(path) as w:
        for k in range(0, len(data), 470):
            w.write(data[k : k + 470], 1000.0 + k / 17625, 1.7e9 + k / 17625)
    return path
