"""Imports run downward only: every module under src/ parsed, every import (lazy ones inside functions too)
checked against one table of layers.

A module may import its own layer and any layer of a lower rank, never one above it nor another layer of the same
rank. ``behaviours`` is independent: it imports nothing from ``ld19``, and nothing below the simulator imports it.

Imports under ``if TYPE_CHECKING:`` count too, except in ``ld19/__init__.py``: the package exports names from
every layer, loaded on first access (a table of module names read by ``importlib``, not import statements), and
its typing-only imports name them for mypy. The package's small
top-level modules not named in the table (``ld19.errors`` and the like) belong to the bottom layer, so they may
import nothing above the protocol; any module of a subpackage must be in the table.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path
from typing import NamedTuple

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"


class Layer(NamedTuple):
    rank: int
    name: str


PROTOCOL, DATA, PIPELINE = Layer(0, "protocol"), Layer(1, "data"), Layer(2, "pipeline")
BEHAVIOURS, SIM, ADAPTERS = Layer(2, "behaviours"), Layer(3, "simulator"), Layer(4, "adapters")
TESTING, APPS = Layer(5, "testing"), Layer(5, "applications")  # testing drives the adapters (io.pty)

#: Module (or package: it covers its submodules) -> layer; the longest matching name wins.
LAYERS: dict[str, Layer] = {
    "ld19": PROTOCOL,  # the package itself: __version__ and lazy exports
    "ld19.protocol": PROTOCOL,
    "ld19.crc": PROTOCOL,
    "ld19.commands": PROTOCOL,
    "ld19.decoder": PROTOCOL,
    "ld19._py.frames": PROTOCOL,  # the pure backend's frame scanner and decoder core (decoder.py uses it)
    "ld19._native": PROTOCOL,  # the C backend (frames, assembly, binning): below every user, as the C has no imports
    "ld19.filters": DATA,
    "ld19.scan": DATA,
    "ld19.scan_config": DATA,
    "ld19.stamp_clocks": DATA,  # the clock names of the log exporters (no imports: the CLI reads them)
    "ld19.clocks": DATA,  # the former name of stamp_clocks, kept importable
    "ld19._py": DATA,  # the rest of the pure backend (assembly, near filter, bins, host clock, the stream core):
    # below both its users, scan (LaserScan bins with _py.bins) and stream
    "ld19.stream": PIPELINE,
    "behaviours": BEHAVIOURS,
    "ld19.sim": SIM,
    "ld19.io": ADAPTERS,
    "ld19.aio": ADAPTERS,  # the serial adapter read by an asyncio event loop
    "ld19.fleet": ADAPTERS,
    "ld19.testing": TESTING,
    "ld19.apps": APPS,
    "ld19.__main__": APPS,
}
INDEPENDENT = {BEHAVIOURS}  #: layers that import no other layer


class Import(NamedTuple):
    module: str  # the importing module
    target: str  # the imported module (or package), absolute
    line: int


def layer_of(module: str) -> Layer | None:
    """The layer of ``module``: its longest prefix in :data:`LAYERS`; a top-level ``ld19.x`` not listed is in the
    bottom layer; None for anything else (a module of a subpackage missing from the table)."""
    parts = module.split(".")
    for k in range(len(parts), 0, -1):
        name = ".".join(parts[:k])
        if name == "ld19" and len(parts) > 1:
            break  # "ld19" is the package itself, not everything in it
        if name in LAYERS:
            return LAYERS[name]
    if len(parts) == 2 and parts[0] == "ld19":
        return PROTOCOL
    return None


def allowed(importer: Layer, target: Layer) -> bool:
    """Whether a module of layer ``importer`` may import one of layer ``target``."""
    if importer == target:
        return True
    return importer not in INDEPENDENT and target.rank < importer.rank


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _nodes(tree: ast.AST, typing_only: bool) -> Iterator[ast.AST]:
    """Every node of ``tree``; without those under ``if TYPE_CHECKING:`` unless ``typing_only``."""
    for node in ast.iter_child_nodes(tree):
        if not typing_only and isinstance(node, ast.If) and _is_type_checking(node.test):
            for child in node.orelse:
                yield child
                yield from _nodes(child, typing_only)
            continue
        yield node
        yield from _nodes(node, typing_only)


def imports_of(source: str, module: str, is_package: bool = False) -> list[Import]:
    """The ``ld19`` and ``behaviours`` imports of ``module`` (its ``source``), relative ones made absolute."""
    package = module if is_package else module.rpartition(".")[0]
    found = []
    for node in _nodes(ast.parse(source), typing_only=module != "ld19"):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*parent, *([base] if base else [])])
            # `from pkg import name`: the submodule pkg.name if there is one, else pkg itself
            targets = [_submodule(base, alias.name) for alias in node.names]
        else:
            continue
        found += [Import(module, t, node.lineno) for t in targets if t.split(".")[0] in ("ld19", "behaviours")]
    return found


def _submodule(base: str, name: str) -> str:
    path = SRC.joinpath(*base.split("."), name)
    return f"{base}.{name}" if path.with_suffix(".py").exists() or (path / "__init__.py").exists() else base


def modules() -> Iterator[tuple[str, Path, bool]]:
    """``(module name, path, is a package)`` of every Python module under src/."""
    for path in sorted(SRC.rglob("*.py")):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        yield ".".join(parts[:-1] if is_package else parts), path, is_package


def violations() -> list[str]:
    bad = []
    for module, path, is_package in modules():
        mine = layer_of(module)
        if mine is None:
            bad.append(f"{module} is in no layer: add it to LAYERS in tests/project/test_layers.py")
            continue
        for imp in imports_of(path.read_text(), module, is_package):
            theirs = layer_of(imp.target)
            if theirs is None or not allowed(mine, theirs):
                where = "no layer" if theirs is None else f"{theirs.name}, rank {theirs.rank}"
                bad.append(
                    f"{path.relative_to(SRC)}:{imp.line}: {module} ({mine.name}, rank {mine.rank}) imports "
                    f"{imp.target} ({where})"
                )
    return bad


def test_every_import_runs_downward() -> None:
    assert violations() == []


def test_every_module_is_parsed() -> None:
    names = {m for m, _, _ in modules()}
    assert {"ld19.apps.cli", "ld19.sim.loop", "ld19.io.serial", "behaviours.avoid", "ld19.protocol"} <= names
    assert len(names) > 60


@pytest.mark.parametrize(
    ("module", "source", "ok"),
    [
        ("ld19.sim.world", "def f():\n    from ..apps.plot import plot_run\n", False),  # lazy, upward
        ("ld19.apps.plot", "from ..sim.world import World\n", True),  # downward
        ("ld19.scan", "from .stream import Stream\n", False),  # data importing the pipeline
        ("ld19.stream", "import behaviours\n", False),  # same rank, another layer
        ("behaviours.avoid", "from ld19.protocol import MODELS\n", False),  # behaviours import no ld19
        ("ld19.sim.loop", "import behaviours.registry\n", True),
        ("ld19.io.view", "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from ..apps import cli\n", False),
        ("ld19", "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .io.serial import Lidar\n", True),
        ("ld19.errors", "from .io.serial import Lidar\n", False),  # an unlisted top-level module is the bottom
        ("ld19.aio", "from .io.serial import Lidar\n", True),  # an adapter over another
        ("ld19.stream", "def f():\n    from . import aio\n", False),  # the pipeline never reaches up to it
    ],
)
def test_the_checker_sees_what_it_must(module: str, source: str, ok: bool) -> None:
    mine = layer_of(module)
    assert mine is not None
    results = [(t := layer_of(i.target)) is not None and allowed(mine, t) for i in imports_of(source, module)]
    if ok:
        assert all(results)
    else:
        assert results and not all(results)
