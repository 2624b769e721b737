"""Cost of `python -c "import ld19"` (a fresh interpreter each round), against a bare interpreter."""

from __future__ import annotations

import subprocess
import sys
from typing import Any


def _run(code: str) -> None:
    subprocess.run([sys.executable, "-c", code], check=True)


def test_bare_interpreter(benchmark: Any) -> None:
    benchmark.pedantic(_run, args=("pass",), rounds=15, iterations=1)


def test_import_ld19(benchmark: Any) -> None:
    benchmark.pedantic(_run, args=("import ld19",), rounds=15, iterations=1)


def test_import_ld19_and_decode(benchmark: Any) -> None:
    """What the first use costs: numpy and the decoder backend load on first access."""
    benchmark.pedantic(_run, args=("import ld19; ld19.decode(b'')",), rounds=15, iterations=1)
