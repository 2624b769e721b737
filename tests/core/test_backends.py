"""Backend selection: which decoder cores are built, the default, and the choice by argument or environment."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys

import numpy as np
import pytest

import ld19
from ld19 import decoder as decoder_module
from ld19._py.frames import COUNTERS, PureCore

REQUIRE_C = os.environ.get("LD19_REQUIRE_C", "") not in ("", "0")
PURE_FORCED = os.environ.get("LD19_PURE_PYTHON", "") not in ("", "0")


def test_backends_listed() -> None:
    assert "python" in ld19.BACKENDS
    assert set(ld19.BACKENDS) <= {"c", "python"}
    assert ld19.BACKEND in ld19.BACKENDS


def test_c_extension_built_when_required() -> None:
    """CI sets LD19_REQUIRE_C=1: then the C core must have compiled and be the default."""
    if not REQUIRE_C:
        # Without the requirement, the default still follows the rule (C when built, unless forced off).
        expected = "c" if "c" in ld19.BACKENDS and not PURE_FORCED else "python"
        assert ld19.Decoder().backend == expected
        return
    assert "c" in ld19.BACKENDS, "LD19_REQUIRE_C=1 but ld19._native did not import: the C extension is not built"
    from ld19._native import NativeCore

    assert NativeCore.__module__ == "ld19._native"
    assert ld19.Decoder().backend == ("python" if PURE_FORCED else "c")


@pytest.mark.parametrize("name", ["c", "python"])
def test_backend_by_argument(name: str) -> None:
    if name not in ld19.BACKENDS:
        with pytest.raises(RuntimeError, match="not built"):
            ld19.Decoder(backend=name)  # type: ignore[arg-type]
        return
    dec = ld19.Decoder(backend=name)  # type: ignore[arg-type]
    assert dec.backend == name
    core = dec._core
    if name == "python":
        assert isinstance(core, PureCore)
    else:
        assert type(core).__module__ == "ld19._native"
    assert f"backend={name}" in repr(dec)
    out = ld19.decode(b"", backend=name)  # type: ignore[arg-type]
    assert out.dtype == ld19.PACKET_DTYPE
    assert out.shape == (0,)


@pytest.mark.parametrize("bad", ["C", "numba", "", "cython"])
def test_unknown_backend_is_a_clear_error(bad: str) -> None:
    with pytest.raises(ValueError, match=r"unknown backend .*expected 'c', 'python'"):
        ld19.Decoder(backend=bad)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"unknown backend .*expected 'c', 'python'"):
        ld19.Stream(backend=bad)  # type: ignore[arg-type]


def test_c_backend_missing_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(decoder_module, "NATIVE", None)
    with pytest.raises(RuntimeError, match=r"ld19\._native.*backend='python'"):
        decoder_module.backend_name("c")


@pytest.mark.parametrize(("env", "expected_c"), [("1", False), ("0", True), ("", True)])
def test_pure_python_environment_variable(env: str, expected_c: bool) -> None:
    """LD19_PURE_PYTHON=1 makes the pure core the default (read once, at import)."""
    environ = {**os.environ, "LD19_PURE_PYTHON": env}
    result = subprocess.run(
        [sys.executable, "-c", "import ld19; print(ld19.BACKEND, ld19.Decoder().backend, ','.join(ld19.BACKENDS))"],
        env=environ,
        capture_output=True,
        text=True,
        check=True,
    )
    backend, default, built = result.stdout.split()
    want = "c" if expected_c and "c" in built.split(",") else "python"
    assert backend == default == want
    assert built.split(",") == list(ld19.BACKENDS)


def test_backends_agree_on_reference_packet(backend: str) -> None:
    """The LD06 manual's packet decodes to the documented values on every backend."""
    pkt = bytes.fromhex(
        "542C6808AB7EE000E4DC00E2D900E5D500E3D300E4D000E9CD00E4CA00E2C700E9C500E5C200E5C000E5BE823A1A50"
    )
    out = ld19.decode(pkt, backend=backend)  # type: ignore[arg-type]
    assert len(out) == 1
    rec = out[0]
    assert (int(rec["speed"]), int(rec["start_angle"]), int(rec["end_angle"]), int(rec["timestamp"])) == (
        2152,
        32427,
        33470,
        6714,
    )
    assert rec["distance"].tolist() == [224, 220, 217, 213, 211, 208, 205, 202, 199, 197, 194, 192]
    assert rec["intensity"].tolist() == [228, 226, 229, 227, 228, 233, 228, 226, 233, 229, 229, 229]
    assert isinstance(out, np.ndarray)


@pytest.mark.parametrize("backend", ld19.BACKENDS)
def test_counters_named_once(backend: str) -> None:
    """COUNTERS is the list every stats type and every core follows: the fields of DecoderStats, in order, then
    the assembler's in StreamStats; each core holds each as an integer."""
    decoder_fields = tuple(f.name for f in dataclasses.fields(ld19.DecoderStats))
    assert decoder_fields == (*COUNTERS, "buffered")
    assert tuple(f.name for f in dataclasses.fields(ld19.StreamStats))[: len(decoder_fields)] == decoder_fields
    packet = ld19.encode_packet(
        speed=3600, start_angle=0, end_angle=800, timestamp=0, distances=[1000] * 12, intensities=[200] * 12
    )
    data = b"\x00\x54" + packet * 3
    for obj in (ld19.Decoder(backend=backend), ld19.Stream(backend=backend)):
        obj.feed(data)
        core = obj._core
        assert {name: type(getattr(core, name)) for name in COUNTERS} == dict.fromkeys(COUNTERS, int)
        stats = dataclasses.asdict(obj.stats)
        assert (stats["bytes_fed"], stats["packets"], stats["bytes_skipped"]) == (len(data), 3, 2)
