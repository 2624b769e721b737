"""The reference's source side, without building the site: a page per public module, each in the navigation, and
the lazy packages' pages list every name. The pages are made when the site is built, by ``docs/reference_pages.py``
(a hook named in mkdocs.yml), except the hand-written ones in ``docs/reference/``. (CI builds the site and checks
each name's anchor in the built HTML with ``tests/reference_names.py``; the suite does not need the ``docs``
extra.)"""

from __future__ import annotations

import pkgutil
import re
from pathlib import Path

from test_docs import public_modules, reference_pages

import ld19
import ld19.testing
from reference_names import anchor, anchors

DOCS = Path(__file__).resolve().parents[2] / "docs"
MKDOCS = (DOCS.parent / "mkdocs.yml").read_text()


def _nav_pages(nav: list[object]) -> list[str]:
    """The pages a navigation (mkdocs.yml's ``nav`` form) names, in order."""
    pages: list[str] = []
    for item in nav:
        if isinstance(item, str):
            pages.append(item)
        elif isinstance(item, dict):
            for value in item.values():
                pages.extend([value] if isinstance(value, str) else _nav_pages(value))
    return pages


def test_the_public_modules_are_those_python_finds() -> None:
    """Read from the files, they are the modules ``pkgutil.walk_packages`` finds by importing the packages."""
    found = []
    for package in reference_pages.PACKAGES:
        walked = pkgutil.walk_packages([str(reference_pages.SRC / package)], f"{package}.")
        found += [package, *(i.name for i in walked if not any(p.startswith("_") for p in i.name.split(".")))]
    assert public_modules() == found


def test_the_docs_build_makes_the_reference_pages() -> None:
    assert re.search(r"^hooks:\n  - docs/reference_pages\.py$", MKDOCS, re.M), "mkdocs.yml: name the hook"
    assert re.search(r"^  - Reference:\n      - reference/index\.md\n", MKDOCS, re.M)


def test_every_public_module_has_a_reference_page_in_the_navigation() -> None:
    lacking = [m for m in public_modules() if f"::: {m}\n" not in reference_pages.page(m)]
    assert lacking == [], "docs/reference/<module>.md must show its module ('::: <module>'): " + ", ".join(lacking)
    config = reference_pages.on_config({"nav": [{"Home": "index.md"}, {"Reference": ["reference/index.md"]}]})
    reference = _nav_pages(config["nav"][1]["Reference"])
    assert reference == ["reference/index.md"] + [reference_pages.page_path(m) for m in _nav_order()]
    assert sorted(reference[1:]) == sorted(f"reference/{m}.md" for m in public_modules())
    reference_pages.on_config(config)  # once more (a config seen twice): the same navigation
    assert _nav_pages(config["nav"][1]["Reference"]) == reference


def _nav_order() -> list[str]:
    """The public modules in the navigation's order: by group of ``SECTIONS``, by name in each."""
    by_group = sorted(public_modules(), key=lambda m: (reference_pages.SECTIONS.index(reference_pages.section(m)), m))
    assert by_group[0] == "ld19" and by_group[-1].startswith("behaviours.")
    return by_group


def test_the_navigation_groups_the_modules_by_package() -> None:
    groups = {k: [m for e in v for m in e] for g in reference_pages.reference_nav() for k, v in g.items()}
    assert list(groups) == list(reference_pages.SECTIONS)
    assert groups["ld19.io"][:2] == ["ld19.io", "ld19.io.foxglove"] and "ld19.io.serial" in groups["ld19.io"]
    assert "ld19.aio" in groups["ld19"] and "ld19.apps.cli.parser" in groups["ld19.apps"]
    assert "behaviours.improved.track" in groups["behaviours"]
    assert all(members[0] == group for group, members in groups.items()), "a group's own page comes first"


def test_a_new_module_gets_its_page_with_no_docs_edit(tmp_path: Path) -> None:
    """A module added under src/ is in the navigation, under its package's group, with a made page."""
    for package, module in (("behaviours", "goto"), ("ld19/io", "radio"), ("ld19/io/_private", "hidden")):
        (tmp_path / package).mkdir(parents=True, exist_ok=True)
        (tmp_path / package / "__init__.py").write_text("")
        (tmp_path / package / f"{module}.py").write_text("")
    modules = reference_pages.public_modules(tmp_path)
    assert modules == ["ld19", "ld19.io", "ld19.io.radio", "behaviours", "behaviours.goto"]
    groups = {k: v for g in reference_pages.reference_nav(modules) for k, v in g.items()}
    assert groups["behaviours"] == [
        {"behaviours": "reference/behaviours.md"},
        {"behaviours.goto": "reference/behaviours.goto.md"},
    ]
    assert {"ld19.io.radio": "reference/ld19.io.radio.md"} in groups["ld19.io"]
    assert reference_pages.generated_page("behaviours.goto") == "# `behaviours.goto`\n\n::: behaviours.goto\n"


def test_no_reference_page_without_its_module() -> None:
    written = {p.stem for p in (DOCS / "reference").glob("*.md")} - {"index"}
    assert written <= set(public_modules()), "a reference page without its public module"
    plain = sorted(m for m in written if _page(m) == reference_pages.generated_page(m))
    assert plain == [], "the build makes these pages as they are: delete them from docs/reference/"


def _page(module: str) -> str:
    path = DOCS / "reference" / f"{module}.md"
    return path.read_text() if path.exists() else ""


def test_the_lazy_packages_pages_link_every_name_to_its_entry() -> None:
    for package in (ld19, ld19.testing):
        links = re.findall(r"\[`([\w.]+)`\]\[([\w.]+)\]", _page(package.__name__))
        expected = [(f"{package.__name__}.{n}", anchor(package.__name__, n)) for n in package.__all__]
        assert sorted(links) == sorted(expected), f"docs/reference/{package.__name__}.md: relist its names"


def test_every_public_name_has_an_anchor_under_its_defining_module() -> None:
    found = anchors()
    assert found["ld19.Stream"] == "ld19.stream.Stream"
    assert found["behaviours.improved.FollowState"].startswith("behaviours.improved.track.")
    unpaged = sorted({a for a in found.values() if not any(a.startswith(f"{m}.") for m in public_modules())})
    assert unpaged == [], "documented in no public module's page: " + ", ".join(unpaged)
