"""The reference's source side, without building the site: a page per public module, each in the navigation, and
the lazy packages' pages list every name. (CI builds the site and checks each name's anchor in the built HTML with
``tests/reference_names.py``; the suite does not need the ``docs`` extra.)"""

from __future__ import annotations

import re
from pathlib import Path

from test_docs import public_modules

import ld19
import ld19.testing
from reference_names import anchor, anchors

DOCS = Path(__file__).resolve().parents[2] / "docs"
MKDOCS = (DOCS.parent / "mkdocs.yml").read_text()


def test_every_public_module_has_a_reference_page_in_the_navigation() -> None:
    lacking = [m for m in public_modules() if f"::: {m}\n" not in _page(m)]
    assert lacking == [], "add docs/reference/<module>.md with '::: <module>' for: " + ", ".join(lacking)
    unlisted = [m for m in public_modules() if f"reference/{m}.md" not in MKDOCS]
    assert unlisted == [], "list these pages in mkdocs.yml's nav: " + ", ".join(unlisted)
    pages = {p.stem for p in (DOCS / "reference").glob("*.md")} - {"index"}
    assert pages == set(public_modules()), "a reference page without its public module"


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
