"""A stateful test: packets in pieces, garbage, fake headers and other frames, checked after every step."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, invariant, precondition, rule

import ld19
from support.oracle import oracle_decode
from support.strategies import as_tuples, garbage, other_frame, packet_bytes


class DecoderMachine(RuleBasedStateMachine):
    backend: str = "python"

    def __init__(self) -> None:
        super().__init__()
        self.decoder = ld19.Decoder(backend=self.backend)  # type: ignore[arg-type]
        self.fed = bytearray()
        self.got: list[np.ndarray] = []
        self.held: bytes = b""  # the rest of a packet being delivered in pieces

    def _feed(self, data: bytes) -> None:
        self.fed += data
        self.got.append(self.decoder.feed(data))

    @rule(frame=packet_bytes, cut=st.integers(0, 47))
    def start_packet_in_pieces(self, frame: bytes, cut: int) -> None:
        self._feed(self.held + frame[:cut])
        self.held = frame[cut:]

    @precondition(lambda self: self.held)
    @rule(cut=st.integers(0, 47))
    def continue_packet(self, cut: int) -> None:
        self._feed(self.held[:cut])
        self.held = self.held[cut:]

    @rule(data=garbage)
    def feed_garbage(self, data: bytes) -> None:
        self._feed(data)

    @rule(tail=st.binary(max_size=50), kind=st.sampled_from([0x2C, 0xE0, 0x0F]))
    def feed_fake_header(self, tail: bytes, kind: int) -> None:
        self._feed(bytes((0x54, kind)) + tail)

    @rule(frame=other_frame)
    def feed_other_frame(self, frame: bytes) -> None:
        self._feed(frame)

    @invariant()
    def matches_oracle_and_stays_bounded(self) -> None:
        ref = oracle_decode(bytes(self.fed))
        stats = self.decoder.stats
        packets = np.concatenate(self.got) if self.got else np.empty(0, ld19.PACKET_DTYPE)
        assert as_tuples(packets) == ref.packets
        assert (stats.crc_errors, stats.bytes_skipped) == (ref.crc_errors, ref.bytes_skipped)
        assert self.decoder.pending == ref.pending
        assert stats.buffered < ld19.PACKET_LEN
        assert stats.bytes_fed == len(self.fed)
        assert stats.bytes_fed == (
            47 * stats.packets + 4 * stats.health_frames + 23 * stats.info_frames + stats.bytes_skipped + stats.buffered
        )


for _name in ld19.BACKENDS:
    _machine = type(f"DecoderMachine_{_name}", (DecoderMachine,), {"backend": _name})
    _machine.TestCase.pytestmark = [pytest.mark.slow]
    globals()[f"TestDecoderMachine_{_name}"] = _machine.TestCase
