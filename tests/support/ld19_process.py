"""The ``ld19`` command in a child process, for tests that talk to it while it runs (a port, a server)."""

from __future__ import annotations

import queue
import subprocess
import sys
import threading


def start_ld19(args: list[str], deadline: float) -> tuple[subprocess.Popen[str], str]:
    """Start ``python -m ld19 ARGS``; return it and the first line it prints on stdout (a path, an address).

    The line is read in a thread so that a command that prints nothing fails the test after ``deadline`` seconds
    (the process is killed then) instead of hanging it."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "ld19", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    lines: queue.Queue[str] = queue.Queue()
    threading.Thread(target=lambda: lines.put(proc.stdout.readline() if proc.stdout else ""), daemon=True).start()
    try:
        return proc, lines.get(timeout=deadline).strip()
    except queue.Empty:
        proc.kill()
        raise AssertionError(f"ld19 {' '.join(args)} printed nothing within {deadline} s") from None
