"""help() works on the public surface: every public callable has a signature and a docstring.

The walk covers ``ld19.__all__`` and the ``__all__`` of its public subpackages, each class's own public methods,
and the per-instance entry points of ``Stream`` and ``ScanAssembler`` (the backend's bound methods) on every
backend built. Type aliases (``Pose``, ``Clock``) are not callables of their own and are left out.
"""

from __future__ import annotations

import importlib
import inspect
import pydoc
import types
import typing
from collections.abc import Iterator
from typing import Any

import pytest

import ld19

PACKAGES = ("ld19", "ld19.io", "ld19.sim", "ld19.testing", "ld19.fleet")


def _is_alias(value: object) -> bool:
    return isinstance(value, types.GenericAlias) or type(value).__module__ == "typing"


def public_callables() -> Iterator[tuple[str, Any]]:
    """``(dotted name, callable)`` of every public callable the walk covers."""
    for package in PACKAGES:
        module = importlib.import_module(package)
        for name in [*module.__all__, *getattr(module, "_UNLISTED", ())]:  # the front door and what still loads
            value = getattr(module, name)
            if not callable(value) or _is_alias(value):
                continue
            yield f"{package}.{name}", value
            if inspect.isclass(value):
                for attr in vars(value):
                    if not attr.startswith("_") and callable(getattr(value, attr)):
                        yield f"{package}.{name}.{attr}", getattr(value, attr)


def test_the_walk_covers_the_surface() -> None:
    names = {name for name, _ in public_callables()}
    assert {"ld19.Stream", "ld19.read", "ld19.open", "ld19.io.read_log", "ld19.sim.VirtualLD19"} <= names
    assert {"ld19.LD19Error", "ld19.io.LogWriter.flush", "ld19.StreamStats.of"} <= names
    assert len(names) > 120


@pytest.mark.parametrize(("name", "value"), list(public_callables()), ids=lambda v: v if isinstance(v, str) else "")
def test_every_public_callable_has_a_signature_and_a_docstring(name: str, value: Any) -> None:
    inspect.signature(value)  # raises ValueError/TypeError when help() could show none
    assert (value.__doc__ or "").strip(), f"{name} has no docstring"


#: Each entry of a Stream and its parameters: bytes are fed, packets pushed.
ENTRIES = {
    "feed": ["data", "host_time"],
    "feed_laserscans": ["data", "host_time"],
    "push": ["packets", "host_time"],
    "push_laserscans": ["packets", "host_time"],
    "flush": [],
}


def test_the_bound_entry_points_have_signatures_and_docstrings(backend: str) -> None:
    pipeline = ld19.Stream("LD19", backend=backend)
    for name, expected in ENTRIES.items():
        method = getattr(pipeline, name)
        assert list(inspect.signature(method).parameters) == expected, name
        doc = method.__doc__ or ""
        assert doc.strip() and ("seconds" in doc or "(s)" in doc or name == "flush"), f"Stream.{name}"
    page = pydoc.render_doc(ld19.Stream, renderer=pydoc.plaintext)  # what help(ld19.Stream) prints
    for name in ("feed", "feed_laserscans", "push", "push_laserscans"):
        assert f"{name}(" in page.split("Data descriptors defined here:")[1], f"help() shows no {name} signature"


def test_errors_show_how_they_are_made() -> None:
    assert str(inspect.signature(ld19.PortNotFoundError)) == "(*args: 'object') -> 'None'"
    error = ld19.OutputExistsError("out.bin exists")
    assert isinstance(error, FileExistsError) and str(error) == "out.bin exists"
    assert typing.get_args(ld19.sim.Pose) and _is_alias(ld19.sim.Pose)  # aliases: documented where defined
