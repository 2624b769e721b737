"""One error family: every error ld19 raises on purpose derives from ld19.LD19Error and keeps its standard base."""

from __future__ import annotations

import ast
import builtins
import importlib
import inspect
import os
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

import ld19
import ld19.errors

SRC = Path(__file__).resolve().parent.parent / "src" / "ld19"

#: Modules whose deliberate errors are not yet LD19Error (each is another part of the work's file, or stands for
#: a protocol Python defines: ``AttributeError`` from a module ``__getattr__``, ``KeyboardInterrupt`` from a signal
#: handler, ``SystemExit``/``argparse.ArgumentTypeError`` in the command line, ``AssertionError`` for a bug).
#: Shrink it, never grow it.
PENDING = {
    "apps/cli/hardware.py",
    "apps/cli/logs.py",
    "apps/cli/options.py",
    "apps/cli/safety.py",
    "apps/convert.py",
    "apps/evaluate.py",
    "apps/plot.py",  # matplotlib missing: should be MissingExtraError
    "apps/soak.py",
    "_lazy.py",  # AttributeError from a module __getattr__
    "testing/damaged.py",
    "__init__.py",
    "testing/__init__.py",
    "testing/_hypothesis.py",
    "testing/scan_strategies.py",
    "testing/strategies.py",
    "io/ros.py",  # the behaviour name check (its registry is another part's line)
    "io/view.py",  # the same
    "sim/world.py",  # the rooms (their registry and start poses are other parts' lines)
}
PLAIN = {name for name, value in vars(builtins).items() if isinstance(value, type) and issubclass(value, BaseException)}


def _plain_raises(path: Path) -> list[str]:
    """``raise ValueError(...)`` and the like: a built-in exception raised directly, with its line."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Raise) and node.exc is not None:
            exc = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
            if isinstance(exc, ast.Name) and exc.id in PLAIN:
                found.append(f"{path.relative_to(SRC)}:{node.lineno} raises {exc.id}")
    return found


def test_every_deliberate_error_is_an_ld19_error() -> None:
    plain = [
        hit
        for path in sorted(SRC.rglob("*.py"))
        if path.relative_to(SRC).as_posix() not in PENDING
        for hit in _plain_raises(path)
    ]
    assert plain == [], "raise an ld19.errors class (LD19ValueError, LD19TypeError, ...) instead:\n" + "\n".join(plain)


def test_the_family_keeps_the_standard_bases() -> None:
    e = ld19.errors
    assert issubclass(e.LD19ValueError, ValueError) and issubclass(e.LD19TypeError, TypeError)
    assert issubclass(e.LogFormatError, ValueError) and issubclass(e.CommandNotSupportedError, ValueError)
    assert issubclass(e.MissingExtraError, ImportError)
    assert issubclass(e.LidarError, RuntimeError) and issubclass(e.PortBusyError, e.LidarError)
    assert issubclass(e.OutputExistsError, FileExistsError)
    assert issubclass(e.BackendUnavailableError, RuntimeError) and issubclass(e.LD19StateError, RuntimeError)


def _public_modules() -> list[str]:
    names = ["ld19"]
    for info in pkgutil.walk_packages([str(SRC)], "ld19."):
        if not any(part.startswith("_") for part in info.name.split(".")[1:]):
            names.append(info.name)
    return names


def test_every_public_error_class_is_an_ld19_error() -> None:
    """Every exception class a public ld19 module exports (``__all__``) derives from LD19Error."""
    seen = set()
    for name in _public_modules():
        try:
            module = importlib.import_module(name)
        except ImportError:  # an optional extra that is not installed: its error is MissingExtraError
            continue
        for attr in getattr(module, "__all__", ()):
            value = getattr(module, attr)
            if inspect.isclass(value) and issubclass(value, BaseException):
                seen.add(value)
                assert issubclass(value, ld19.LD19Error), f"{name}.{attr} is not an ld19.LD19Error"
    assert {ld19.errors.PortBusyError, ld19.errors.LogFormatError, ld19.errors.MissingExtraError} <= seen


def test_the_family_is_exported_at_the_top_level() -> None:
    for name in ld19.errors.__all__:
        assert getattr(ld19, name) is getattr(ld19.errors, name)
        assert name in ld19.__all__


def test_bad_config_is_an_ld19_error_naming_the_field() -> None:
    with pytest.raises(ld19.LD19ValueError, match="body_radius=-1"):
        ld19.ScanConfig(body_radius=-1)
    with pytest.raises(ld19.LD19TypeError, match="near_filter must be a bool"):
        ld19.ScanConfig(near_filter="yes")  # type: ignore[arg-type]
    with pytest.raises(ld19.LD19ValueError, match="unknown lidar model"):
        ld19.Stream("LD99")
    with pytest.raises(ld19.LD19TypeError, match="speed must be an integer"):
        ld19.encode_packet(speed=1.5, start_angle=0, end_angle=0, timestamp=0, distances=[0] * 12, intensities=[0] * 12)  # type: ignore[arg-type]


def test_bad_sensor_config_is_an_ld19_error() -> None:
    from ld19.sim import SensorConfig, VirtualLD19, room

    with pytest.raises(ld19.LD19ValueError, match=r"dropout=1.5 is out of range: expected \[0, 1\] \(a probability\)"):
        SensorConfig(dropout=1.5)
    with pytest.raises(ld19.LD19TypeError, match="caster must be a str"):
        SensorConfig(caster=None)  # type: ignore[arg-type]
    with pytest.raises(ld19.LD19TypeError, match=r"unknown sensor option.*noise: expected some of"):
        VirtualLD19(room("default"), noise=0.1)
    with pytest.raises(ld19.LD19TypeError, match="pass either config=SensorConfig"):
        VirtualLD19(room("default"), config=SensorConfig(), seed=1)


def test_a_bad_log_is_an_ld19_error(tmp_path: Path) -> None:
    from ld19.io import LogWriter, read_log

    path = tmp_path / "cut.ld19"
    with LogWriter(path) as log:
        log.write(b"\x54" * 100, host_time=1.0)
    path.write_bytes(path.read_bytes()[:-10])
    with pytest.raises(ld19.LD19Error, match="holds 90 of 100 bytes") as caught:
        list(read_log(path))
    assert isinstance(caught.value, ValueError) and isinstance(caught.value, ld19.LogFormatError)


def test_a_missing_extra_is_an_ld19_error(tmp_path: Path) -> None:
    """With rosbags hidden, importing the bag exporter raises MissingExtraError: an ImportError and an LD19Error."""
    (tmp_path / "rosbags").mkdir()
    (tmp_path / "rosbags" / "__init__.py").write_text("raise ImportError('hidden by a test')\n")
    code = (
        "import ld19\n"
        "try:\n    import ld19.io.ros\n"
        "except ld19.LD19Error as exc:\n    print(type(exc).__name__, isinstance(exc, ImportError), exc)\n"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), *sys.path])}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True).stdout
    assert out.startswith("MissingExtraError True ROS 2 bag export needs the optional package 'rosbags'")


def test_the_decoder_backend_error_is_an_ld19_error(monkeypatch: pytest.MonkeyPatch) -> None:
    import ld19.decoder

    monkeypatch.setattr(ld19.decoder, "NATIVE", None)
    with pytest.raises(ld19.BackendUnavailableError, match="not built") as caught:
        ld19.decoder.backend_name("c")
    assert isinstance(caught.value, RuntimeError)


def test_a_pty_used_before_start_is_an_ld19_error() -> None:
    from ld19.io.pty import PtyLidar
    from ld19.sim import VirtualLD19, room

    with pytest.raises(ld19.LD19StateError, match="not started"):
        _ = PtyLidar(VirtualLD19(room("default"))).path


@pytest.mark.parametrize("backend", ld19.BACKENDS)
def test_both_backends_raise_the_library_errors(backend: str) -> None:
    """The C binding raises the same ld19.errors classes as the pure twin: wrong data, a bad host_time, busy."""
    stream = ld19.Stream(backend=backend)
    with pytest.raises(ld19.LD19TypeError, match="bytes-like"):
        stream.feed(1.5)  # type: ignore[arg-type]
    with pytest.raises(ld19.LD19TypeError, match="host_time"):
        stream.feed(b"", host_time="now")  # type: ignore[arg-type]
    with pytest.raises(ld19.LD19ValueError, match="finite"):
        stream.feed(b"", host_time=float("nan"))
    with pytest.raises(ld19.LD19TypeError, match="PACKET_DTYPE"):
        ld19.ScanAssembler(backend=backend).push(b"\x00" * 44)  # type: ignore[arg-type]
    with pytest.raises(ld19.LD19ValueError, match="unknown backend"):
        ld19.Stream(backend="fortran")  # type: ignore[arg-type]
