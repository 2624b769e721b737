"""Which reference entry documents each public name, and a check of a built site for them.

``python tests/reference_names.py site`` (after ``mkdocs build``) reads every built page and fails, naming them,
when a public name (each name in the ``__all__`` of ``ld19``, ``behaviours`` and their public modules) has no
anchor ``id="<defining module>.<name>"``.
"""

from __future__ import annotations

import importlib
import inspect
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent / "project"))
from test_docs import constant_doc, public_modules


def anchor(module: str, name: str) -> str:
    """The anchor of the reference entry of ``module.name``: its defining module and its own name there (an
    alias, ``FollowState = TargetState``, is documented under the class's name)."""
    value = getattr(importlib.import_module(module), name)
    if inspect.ismodule(value) and value.__name__ == f"{module}.{name}":  # a submodule (not a constant holding one)
        return value.__name__
    if inspect.isclass(value) or inspect.isfunction(inspect.unwrap(value)):
        value = inspect.unwrap(value)
        return f"{value.__module__}.{value.__qualname__}"
    return f"{constant_doc(module, name)[0]}.{name}"


def anchors() -> dict[str, str]:
    """``{public dotted name: the anchor of its reference entry}`` for every public name that imports here."""
    found = {}
    for module in public_modules():
        try:
            names = getattr(importlib.import_module(module), "__all__", ())
        except ImportError:  # an extra that is not installed
            continue
        for name in names:
            found[f"{module}.{name}"] = anchor(module, name)
    return found


def missing(site: Path) -> list[str]:
    """The public names whose anchor no page of the built ``site`` has."""
    ids = set()
    for page in site.rglob("*.html"):
        ids.update(re.findall(r'id="([\w.]+)"', page.read_text()))
    return sorted(f"{name} (#{anchor})" for name, anchor in anchors().items() if anchor not in ids)


if __name__ == "__main__":
    lacking = missing(Path(sys.argv[1]))
    print("\n".join(lacking) or f"every public name has a reference entry in {sys.argv[1]}")
    sys.exit(1 if lacking else 0)
