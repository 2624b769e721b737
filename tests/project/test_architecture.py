"""docs/architecture.md against the tree: every path its "Where do I add..." table names exists, and its folder
table gives each folder of ``src/`` the layers its modules have in ``tests/project/test_layers.py`` and the imports that
table allows them."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from test_layers import INDEPENDENT, LAYERS, Layer, allowed, layer_of, modules

ROOT = Path(__file__).resolve().parents[2]
PAGE = (ROOT / "docs" / "architecture.md").read_text()
LAYER_NAMES = {layer.name: layer for layer in LAYERS.values()}


def _table(heading: str) -> list[list[str]]:
    """The rows (cells, stripped) of the first table under ``heading``, without its header and rule lines."""
    section = PAGE.split(f"\n## {heading}\n", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("|")]
    return [[cell.strip() for cell in row.strip("|").split("|")] for row in rows[2:]]


def _paths(cell: str) -> list[str]:
    """The repository paths a cell names in backticks (a name with a ``/`` in it)."""
    return [p for p in re.findall(r"`([^`\s]+)`", cell) if "/" in p]


ADD = {row[0]: _paths(row[1]) for row in _table("Where do I add...")}
FOLDERS = {row[0].strip("`"): row for row in _table("Folders: what lives there, and what it may import")}


def test_the_tables_are_read() -> None:
    assert set(ADD) == {"a model", "a behaviour", "a command", "an output format"}
    assert all(len(paths) >= 2 for paths in ADD.values()), ADD
    assert {"src/ld19/io/", "src/behaviours/", "src/ld19/_py/", "tests/"} <= set(FOLDERS)


@pytest.mark.parametrize("what", sorted(ADD))
def test_every_path_of_where_do_i_add_exists(what: str) -> None:
    """A ``<name>`` is the newcomer's own: its folder must exist (``tests/behaviour/test_<name>.py``: its folder)."""
    for path in ADD[what]:
        target = ROOT / path.split("<", 1)[0] if "<" in path else ROOT / path
        assert target.exists() if "<" not in path else target.parent.is_dir(), f"{what}: {path} is not in the tree"


def _layers_under(folder: str) -> set[str]:
    """The layers of the Python modules in ``folder`` (``src/ld19/``: its own files only; others: the subtree)."""
    found = set()
    for module, path, _ in modules():
        rel = path.relative_to(ROOT).as_posix()
        inside = path.parent == ROOT / folder if folder == "src/ld19/" else rel.startswith(folder)
        if inside:
            layer = layer_of(module)
            assert layer is not None, module
            found.add(layer.name)
    return found


def _named_layers(cell: str) -> set[str]:
    return {name for name in LAYER_NAMES if re.search(rf"\b{name}\b", cell)}


def test_every_python_folder_of_src_has_a_row() -> None:
    folders = {path.parent.relative_to(ROOT).as_posix() + "/" for _, path, _ in modules()}
    rowless = {f for f in folders if not any(f == row or (f.startswith(row) and row != "src/ld19/") for row in FOLDERS)}
    assert rowless == set(), "docs/architecture.md: add a folder row for these"


@pytest.mark.parametrize("folder", sorted(f for f in FOLDERS if f.startswith("src/") and FOLDERS[f][1] != "C"))
def test_each_folders_layers_and_imports_agree_with_the_layer_table(folder: str) -> None:
    _, layers, may_import, _ = FOLDERS[folder]
    assert _named_layers(layers) == _layers_under(folder), f"{folder}: the layers of its modules"
    if len(_named_layers(layers)) == 1:  # one layer: exactly what test_layers allows it, its own excepted
        mine: Layer = LAYER_NAMES[layers]
        below = {t.name for t in LAYER_NAMES.values() if t != mine and allowed(mine, t)}
        assert _named_layers(may_import) == below, f"{folder}: what it may import"
        assert (mine in INDEPENDENT) == ("nothing" in may_import)
