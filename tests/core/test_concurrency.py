"""One decoder or stream is for one byte stream: the pure-Python backend refuses a second thread's call while a
call is running (the C backend does the same with a busy flag), with the same RuntimeError."""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import pytest

import ld19
from ld19._py.frames import PureCore

DEADLINE = 60.0  # s: generous, only reached when something hangs


def _blocking_feed_loop(entered: threading.Event, release: threading.Event) -> Callable[..., Any]:
    original = PureCore._feed_loop

    def feed_loop(self: PureCore, buf: bytes) -> Any:
        entered.set()
        assert release.wait(DEADLINE)
        return original(self, buf)

    return feed_loop


@pytest.mark.parametrize("kind", ["decoder", "stream"])
def test_second_thread_on_one_pure_object_gets_runtime_error(kind: str, monkeypatch: pytest.MonkeyPatch) -> None:
    entered, release = threading.Event(), threading.Event()
    monkeypatch.setattr(PureCore, "_feed_loop", _blocking_feed_loop(entered, release))
    obj: Any = ld19.Decoder(backend="python") if kind == "decoder" else ld19.Stream(backend="python")
    errors: list[BaseException] = []

    def first() -> None:
        try:
            obj.feed(b"\x54\x2c\x00")
        except BaseException as exc:  # reported by the main thread
            errors.append(exc)

    t = threading.Thread(target=first)
    t.start()
    try:
        assert entered.wait(DEADLINE), "the first feed() never started"
        with pytest.raises(RuntimeError, match=r"feed\(\) called while another call on the same object is running"):
            obj.feed(b"\x00")
    finally:
        release.set()
        t.join(DEADLINE)
    assert not t.is_alive() and errors == []
    obj.feed(b"\x00")  # usable again once the first call returned
    assert obj.stats.bytes_fed == 4
