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

SRC = Path(__file__).resolve().parents[2] / "src" / "ld19"

PLAIN = {name for name, value in vars(builtins).items() if isinstance(value, type) and issubclass(value, BaseException)}
#: Built-in exceptions that are Python's own protocols, not ld19's errors: the exit of a program, a bug, the end of
#: an iterator. They are allowed anywhere.
PROTOCOL = {"SystemExit", "AssertionError", "StopIteration"}
#: Standard exceptions named through their module, each the protocol of that module (argparse's for option types).
QUALIFIED = {"argparse.ArgumentTypeError"}


def _exempt(name: str, function: ast.FunctionDef | ast.AsyncFunctionDef | None) -> bool:
    """Whether raising ``name`` inside ``function`` is a protocol Python defines rather than an ld19 error."""
    if name in PROTOCOL or name in QUALIFIED:
        return True
    if function is None:
        return False
    if name == "AttributeError":  # PEP 562: a module __getattr__ reports a missing name with AttributeError
        return function.name == "__getattr__"
    if name == "KeyboardInterrupt":  # a signal handler (signum, frame) turning SIGTERM into Ctrl-C's unwinding
        return [a.arg for a in function.args.args] == ["signum", "frame"]
    return False


def _plain_raises(path: Path, source: str | None = None) -> list[str]:
    """``raise ValueError(...)`` and the like in ``path`` (or in ``source``, named ``path``): a standard exception
    raised directly, with its line, unless :func:`_exempt`."""
    found = []

    def visit(node: ast.AST, function: ast.FunctionDef | ast.AsyncFunctionDef | None) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.Raise) and child.exc is not None:
                exc = child.exc.func if isinstance(child.exc, ast.Call) else child.exc
                name = ast.unparse(exc)
                stdlib = isinstance(exc, ast.Attribute) and name.split(".")[0] in sys.stdlib_module_names
                plain = stdlib or (isinstance(exc, ast.Name) and name in PLAIN)
                if plain and not _exempt(name, function):
                    found.append(f"{path.relative_to(SRC)}:{child.lineno} raises {name}")
            inner = child if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef) else function
            visit(child, inner)

    visit(ast.parse(path.read_text() if source is None else source), None)
    return found


def test_every_deliberate_error_is_an_ld19_error() -> None:
    plain = [hit for path in sorted(SRC.rglob("*.py")) for hit in _plain_raises(path)]
    assert plain == [], "raise an ld19.errors class (LD19ValueError, LD19TypeError, ...) instead:\n" + "\n".join(plain)


def test_the_raise_check_finds_plain_errors_and_spares_the_protocols() -> None:
    """The check above can fail: it flags plain and module-qualified built-in raises, not the protocols."""
    code = """
import argparse, signal
def f(x):
    if x:
        raise ValueError("plain")
    raise os.error("qualified")
def __getattr__(name):
    raise AttributeError(name)
def handler(signum, frame):
    raise KeyboardInterrupt
def g():
    raise AttributeError("not a module __getattr__")
def option(text):
    raise argparse.ArgumentTypeError(text)
raise SystemExit(0)
"""
    found = [hit.split(":", 1)[1] for hit in _plain_raises(SRC / "probe.py", code)]  # parsed only, never written
    assert found == ["5 raises ValueError", "6 raises os.error", "12 raises AttributeError"]


def test_the_family_keeps_the_standard_bases() -> None:
    e = ld19.errors
    assert issubclass(e.LD19ValueError, ValueError) and issubclass(e.LD19TypeError, TypeError)
    assert issubclass(e.LogFormatError, ValueError) and issubclass(e.CommandNotSupportedError, ValueError)
    assert issubclass(e.MissingExtraError, ImportError)
    assert issubclass(e.LidarError, RuntimeError) and issubclass(e.PortBusyError, e.LidarError)
    assert issubclass(e.OutputExistsError, FileExistsError) and issubclass(e.LD19TimeoutError, TimeoutError)
    assert issubclass(e.OutputIsDirectoryError, IsADirectoryError) and issubclass(e.OutputIsDirectoryError, OSError)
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


def test_the_family_loads_from_the_top_level_and_the_root_is_listed() -> None:
    for name in ld19.errors.__all__:
        assert getattr(ld19, name) is getattr(ld19.errors, name)
    assert {"LD19Error", "LidarError"} <= set(ld19.__all__)  # the root, and what a program reading a sensor catches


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


def test_missing_matplotlib_is_a_missing_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    from ld19.apps import plot

    monkeypatch.setitem(sys.modules, "matplotlib", None)  # None in sys.modules: the import raises ImportError
    with pytest.raises(ld19.MissingExtraError, match=r"pip install matplotlib .*pip install '\.\[plot\]'"):
        plot.plot_scans([], Path("never.png"))


def test_an_output_that_exists_is_an_ld19_error(tmp_path: Path) -> None:
    from ld19.apps.cli.safety import safe_output

    with pytest.raises(ld19.OutputIsDirectoryError, match="is a directory") as caught, safe_output(tmp_path):
        pass
    assert isinstance(caught.value, IsADirectoryError) and isinstance(caught.value, ld19.OutputExistsError)
    (tmp_path / "taken").write_bytes(b"")
    with pytest.raises(ld19.OutputExistsError, match="pass --force") as exists, safe_output(tmp_path / "taken"):
        pass
    assert isinstance(exists.value, FileExistsError)
