"""Every public name is documented, and where a name carries a physical quantity its documentation says the unit.

Public: each name in ``__all__`` of a module under ``src/ld19`` or ``src/behaviours`` whose dotted path has no
``_``-prefixed part. Classes and functions need a docstring (read from the source, so a dataclass's generated
signature or an inherited docstring does not count); constants need a ``#:`` comment above (or after) the
assignment, or a docstring right after it, as Sphinx reads them.
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import inspect
import pkgutil
import re
from collections.abc import Iterator
from functools import cache
from pathlib import Path
from typing import Any

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"
PACKAGES = ("ld19", "behaviours")

#: Modules whose names carry physical quantities: each class and function there names its units (or says it is
#: unitless, or a count), in its docstring or its fields' ``#:`` comments.
UNIT_MODULES = ("ld19.scan", "ld19.scan_config", "ld19.stream", "ld19.sim", "behaviours")
UNIT = re.compile(
    r"(?<![\w'])(m|s|ms|Hz|mm|deg|rad|m/s|rad/s|m/s²|rad/s²|metres?|meters?|seconds?|radians?|degrees?"
    r"|(?i:unitless|counts?|the units? of))(?![\w'])"
)


def public_modules() -> list[str]:
    """The dotted names of the public modules of both packages (no ``_``-prefixed part)."""
    names = []
    for package in PACKAGES:
        names.append(package)
        for info in pkgutil.walk_packages([str(SRC / package)], f"{package}."):
            if not any(part.startswith("_") for part in info.name.split(".")[1:]):
                names.append(info.name)
    return names


@cache
def _tree(module: str) -> tuple[Path, ast.Module, tuple[str, ...]]:
    spec = importlib.util.find_spec(module)
    assert spec is not None and spec.origin is not None, module
    path = Path(spec.origin)
    text = path.read_text()
    return path, ast.parse(text), tuple(text.splitlines())


def _statements(body: list[ast.stmt]) -> Iterator[ast.stmt]:
    """The statements of a module or class body, with those inside ``if``/``try`` blocks (not inside functions)."""
    for node in body:
        yield node
        if isinstance(node, ast.If):
            yield from _statements(node.body + node.orelse)
        elif isinstance(node, ast.Try):
            handlers = [s for h in node.handlers for s in h.body]
            yield from _statements(node.body + node.orelse + node.finalbody + handlers)


def _sphinx_doc(statements: list[ast.stmt], index: int, lines: tuple[str, ...]) -> str | None:
    """The ``#:`` comment above or on the line of ``statements[index]``, or the string right after it."""
    node = statements[index]
    above = []
    line = node.lineno - 2
    while line >= 0 and lines[line].strip().startswith("#:"):
        above.insert(0, lines[line].strip()[2:].strip())
        line -= 1
    if above:
        return " ".join(above)
    own = lines[node.lineno - 1]
    if "#:" in own:
        return own.split("#:", 1)[1].strip()
    after = statements[index + 1] if index + 1 < len(statements) else None
    if isinstance(after, ast.Expr) and isinstance(after.value, ast.Constant) and isinstance(after.value.value, str):
        return after.value.value
    return None


def _assigned(node: ast.stmt, name: str) -> bool:
    targets = node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(node, ast.AnnAssign) else []
    return any(isinstance(t, ast.Name) and t.id == name for t in targets)


def constant_doc(module: str, name: str) -> tuple[str, str | None]:
    """``(defining module, its documentation)`` of the constant ``name`` reached from ``module``: followed through
    ``from ... import`` and through a package's lazy-export table ``_LAZY``."""
    path, tree, lines = _tree(module)
    statements = list(_statements(tree.body))
    for i, node in enumerate(statements):
        if _assigned(node, name):
            return module, _sphinx_doc(statements, i, lines)
        if isinstance(node, ast.ImportFrom):
            for alias in node.names:
                if (alias.asname or alias.name) == name:
                    base = module if path.name == "__init__.py" else module.rpartition(".")[0]
                    for _ in range(node.level - 1):
                        base = base.rpartition(".")[0]
                    target = node.module if not node.level else f"{base}.{node.module}" if node.module else base
                    return constant_doc(str(target), alias.name)
    lazy = getattr(importlib.import_module(module), "_LAZY", {})
    if name in lazy:
        return constant_doc(f"{module}.{lazy[name]}", name)
    return module, None


def definition_doc(obj: Any) -> tuple[str, str | None]:
    """``(defining module, docstring)`` of a class or function, from its source: the last definition of that name
    (an ``@overload``-ed function's implementation); a class's text includes its fields' ``#:`` comments."""
    obj = inspect.unwrap(obj)
    module = obj.__module__
    path, tree, lines = _tree(module)
    node: ast.AST = tree
    for part in obj.__qualname__.split("."):
        body = list(_statements(getattr(node, "body", [])))
        defs = [n for n in body if isinstance(n, ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef)]
        found = [n for n in defs if n.name == part]
        assert found, f"{module}.{obj.__qualname__}: no definition found in {path}"
        node = found[-1]
    assert isinstance(node, ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef)
    doc = ast.get_docstring(node)
    if doc and isinstance(node, ast.ClassDef):
        body = list(node.body)
        fields = [_sphinx_doc(body, i, lines) for i, n in enumerate(body) if isinstance(n, ast.AnnAssign | ast.Assign)]
        doc = "\n".join([doc, *(f for f in fields if f)])
    return module, doc


def public_names() -> Iterator[tuple[str, str, str, str | None, bool]]:
    """``(module, name, defining module, documentation, is a class or function)`` of every public name."""
    for module_name in public_modules():
        try:
            module = importlib.import_module(module_name)
        except ImportError:  # an optional extra that is not installed (its modules raise MissingExtraError)
            continue
        for name in getattr(module, "__all__", ()):
            value = getattr(module, name)
            if inspect.ismodule(value):
                continue
            if inspect.isclass(value) or inspect.isfunction(inspect.unwrap(value)):
                yield module_name, name, *definition_doc(value), True
            else:
                yield module_name, name, *constant_doc(module_name, name), False


NAMES = list(public_names())


def test_the_walk_sees_the_public_names() -> None:
    """The walk reaches re-exports to their definitions, constants included (so the tests below can fail)."""
    seen = {(module, name): (where, doc) for module, name, where, doc, _ in NAMES}
    assert seen["ld19", "Stream"][0] == "ld19.stream"
    assert seen["ld19", "BACKEND"][0] == "ld19.decoder"
    assert seen["ld19.sim", "ROOMS"][0] == "ld19.sim.world"
    assert not str(seen["ld19", "ScanConfig"][1]).startswith("ScanConfig(")  # the source's, not dataclass's
    assert str(seen["ld19.filters", "FLAG_NAMES"][1]).startswith("Each flag bit")  # a #: comment above
    assert seen["ld19.commands", "STOP"][1] == "stop scanning (motor off, no packets)"  # a #: comment after
    assert "(m)" in str(seen["behaviours.window", "Nearest"][1])  # a class's text
    assert len({where for where, _ in seen.values()}) > 40


def test_every_public_name_is_documented() -> None:
    lacking = sorted({f"{where}.{name}" for _, name, where, doc, _ in NAMES if not (doc and doc.strip())})
    assert lacking == [], "document these (a docstring, or a #: comment above a constant):\n" + "\n".join(lacking)


def _needs_units(module: str) -> bool:
    return any(module == m or module.startswith(f"{m}.") for m in UNIT_MODULES)


def test_every_quantity_names_its_unit() -> None:
    """Classes and functions of the modules of quantities name a unit (m, rad, s, Hz, ...) or say 'unitless'."""
    lacking = sorted(
        {
            f"{where}.{name}"
            for module, name, where, doc, defined in NAMES
            if defined and _needs_units(module) and not UNIT.search(doc or "")
        }
    )
    assert lacking == [], "say the units (or 'unitless', or 'count') in the docstrings of:\n" + "\n".join(lacking)


@pytest.mark.parametrize(
    ("text", "has_unit"),
    [
        ("the distance in m", True),
        ("rate (Hz)", True),
        ("a count of packets", True),
        ("returns the robot's state", False),
        ("it's the behaviour's memory", False),
    ],
)
def test_the_unit_rule(text: str, has_unit: bool) -> None:
    assert bool(UNIT.search(text)) is has_unit


#: The numpy docstring sections (https://numpydoc.readthedocs.io/en/latest/format.html), as the reference renders
#: them: a title, then a line of dashes as long as it.
SECTIONS = (
    "Parameters|Returns|Yields|Receives|Other Parameters|Raises|Warns|Warnings|See Also|Notes|References|Examples"
    "|Attributes|Methods"
)
GOOGLE = re.compile(rf"^\s*(?:{SECTIONS}|Args|Arguments|Keyword Args|Keyword Arguments|Example|Note|Todo):\s*$", re.M)
NUMPY = re.compile(rf"^(\s*)({SECTIONS})\n\1(-+)\s*$", re.M)
#: Files whose Google-style sections wait for a branch that edits them to land; convert them then.
PENDING_STYLE = ("behaviours/improved/avoid.py", "behaviours/window.py")


def docstrings() -> Iterator[tuple[str, int, str]]:
    """``(file, line, docstring)`` of every module, class and function under ``src``."""
    for path in sorted(SRC.rglob("*.py")):
        tree = ast.parse(path.read_text())
        for node in [tree, *ast.walk(tree)]:
            if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
                doc = ast.get_docstring(node, clean=True)
                if doc:
                    yield str(path.relative_to(SRC)), getattr(node, "lineno", 1), doc


def test_docstring_sections_are_in_the_numpy_style() -> None:
    """A docstring with sections writes them as numpy does (``Parameters`` over dashes), never Google's ``Args:``."""
    google = [f"{f}:{line}" for f, line, doc in docstrings() if GOOGLE.search(doc) and f not in PENDING_STYLE]
    assert google == [], "write these sections in the numpy style (a title over a line of dashes):\n" + "\n".join(
        google
    )
    short = [f"{f}:{line}" for f, line, doc in docstrings() for m in NUMPY.finditer(doc) if len(m[3]) != len(m[2])]
    assert short == [], "underline each section title with as many dashes as it has letters:\n" + "\n".join(short)


@pytest.mark.parametrize(
    ("doc", "google", "numpy"),
    [
        ("Do it.\n\nArgs:\n    x: a length (m).\n", True, False),
        ("Do it.\n\nAttributes:\n    x: a length (m).\n", True, False),
        ("Do it.\n\nParameters\n----------\nx : float\n    a length (m).\n", False, True),
        ("Do it: the arguments are named.\n", False, False),
    ],
)
def test_the_style_rule(doc: str, google: bool, numpy: bool) -> None:
    assert bool(GOOGLE.search(doc)) is google
    assert bool(NUMPY.search(doc)) is numpy
