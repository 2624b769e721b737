"""The reference's pages, one per public module, made when the site is built (a mkdocs hook, named in mkdocs.yml).

A public module is ``ld19``, ``behaviours`` or any module or package under them whose dotted name has no
``_``-prefixed part (``public_modules``; ``tests/project/test_docs.py`` documents the same modules). Each gets the
page ``docs/reference/<module>.md``: the hand-written one where it exists (``ld19.md`` and ``ld19.testing.md`` list
their lazy names; ``index.md`` is the section's own page), else one made here (``generated_page``: its name as the
heading, then ``::: <module>``). The pages go under the navigation's "Reference", after its own entries, grouped by
``SECTIONS``.

This file imports nothing from mkdocs at its top, and nothing from the project: the tests read it too.
"""

from __future__ import annotations

import inspect
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from mkdocs.config.defaults import MkDocsConfig
    from mkdocs.structure.files import Files

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
#: The folder of the reference's pages, under ``docs/``.
FOLDER = "reference"
REFERENCE = ROOT / "docs" / FOLDER
#: The packages the reference documents.
PACKAGES = ("ld19", "behaviours")
#: The navigation's groups under "Reference", in order. A module goes under the last group that is it or holds it
#: (a new package of ``ld19`` not named here goes under ``ld19``); in a group, by name (its own page first).
SECTIONS = ("ld19", "ld19.io", "ld19.sim", "ld19.fleet", "ld19.testing", "ld19.apps", "behaviours")
#: The navigation's section that the pages go under.
NAV_SECTION = "Reference"


def public_modules(src: Path = SRC) -> list[str]:
    """The dotted names of the public modules of both packages (no ``_``-prefixed part), read from the files under
    ``src`` without importing them: each package, then its modules and packages as ``pkgutil.walk_packages`` finds
    them (a ``.py`` file, or a folder with an ``__init__.py``; by file name, depth first)."""
    names = []
    for package in PACKAGES:
        names.append(package)
        names.extend(_walk(src / package, package))
    return names


def _walk(folder: Path, package: str) -> list[str]:
    names = []
    for entry in sorted(folder.iterdir(), key=lambda p: p.name):
        name = inspect.getmodulename(entry.name)
        is_package = name is None and entry.is_dir() and "." not in entry.name and (entry / "__init__.py").exists()
        name = entry.name if is_package else name
        if name is None or name == "__init__" or "." in name or name.startswith("_"):
            continue
        names.append(f"{package}.{name}")
        if is_package:
            names.extend(_walk(entry, f"{package}.{name}"))
    return list(dict.fromkeys(names))  # a package and a module of one name: the package, once, as Python imports


def page_path(module: str) -> str:
    """The page of ``module``, relative to ``docs/``."""
    return f"{FOLDER}/{module}.md"


def generated_page(module: str) -> str:
    """The text of the page made for ``module`` when no hand-written page stands in its place."""
    return f"# `{module}`\n\n::: {module}\n"


def page(module: str) -> str:
    """The text ``module``'s page shows: its hand-written page's, or the one made for it."""
    path = REFERENCE / f"{module}.md"
    return path.read_text() if path.exists() else generated_page(module)


def section(module: str) -> str:
    """The group of ``SECTIONS`` that ``module`` goes under."""
    return [s for s in SECTIONS if module == s or module.startswith(f"{s}.")][-1]


def reference_nav(modules: list[str] | None = None) -> list[dict[str, list[dict[str, str]]]]:
    """The navigation's groups of module pages, as mkdocs.yml's ``nav`` writes them: ``[{group: [{module: page}]}]``."""
    modules = public_modules() if modules is None else modules
    groups: dict[str, list[str]] = {s: [] for s in SECTIONS}
    for module in modules:
        groups[section(module)].append(module)
    return [{s: [{m: page_path(m)} for m in sorted(members)]} for s, members in groups.items() if members]


def on_config(config: MkDocsConfig | dict[str, Any]) -> MkDocsConfig | dict[str, Any]:
    """Append the module pages to the navigation's "Reference" section."""
    sections = [item for item in config["nav"] or [] if isinstance(item, dict) and NAV_SECTION in item]
    if len(sections) != 1:
        raise ValueError(f"mkdocs.yml: the nav needs one {NAV_SECTION!r} section for the module pages")
    entries = sections[0][NAV_SECTION]
    entries = [entries] if isinstance(entries, str) else list(entries)
    own = [e for e in entries if not (isinstance(e, dict) and set(e) <= set(SECTIONS))]  # a config seen twice
    sections[0][NAV_SECTION] = own + reference_nav()
    return config


def on_files(files: Files, config: MkDocsConfig) -> Files:
    """Add the made page of every public module that has no hand-written one, among the folder's files in the
    order mkdocs reads a folder (its index, then by name), as if it were a file there: the pages render, and
    register their names for cross-references, in the same order."""
    from mkdocs.structure.files import File, Files

    made = [
        File.generated(config, page_path(m), content=generated_page(m))
        for m in public_modules()
        if files.get_file_from_path(page_path(m)) is None
    ]
    listed = list(files)
    folder = [f for f in listed if Path(f.src_uri).parent == Path(FOLDER)]
    at = listed.index(folder[0]) if folder else len(listed)
    rest = [f for f in listed if f not in folder]
    ordered = sorted(folder + made, key=lambda f: (Path(f.src_uri).stem != "index", Path(f.src_uri).name))
    return Files(rest[:at] + ordered + rest[at:])
