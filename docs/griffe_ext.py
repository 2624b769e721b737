"""How the reference reads this project's docstrings (a griffe extension, named in mkdocs.yml).

- Sphinx roles (``:class:`Scan```, ``:func:`~ld19.stream.scans```) become inline code (the last part for ``~``);
- a constant documented by a ``#:`` comment above its assignment (or after it on its line), as Sphinx and
  ``tests/project/test_docs.py`` read them, gets that comment as its docstring.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import griffe

ROLE = re.compile(r":(?:py:)?(?:class|func|meth|attr|mod|data|exc|obj|const):`(~?)([^`]+)`")


def _role(match: re.Match[str]) -> str:
    target = match.group(2)
    return f"`{target.rsplit('.', 1)[-1] if match.group(1) else target}`"


def _comment(obj: griffe.Object) -> str | None:
    if obj.filepath is None or obj.lineno is None or isinstance(obj.filepath, list):
        return None
    lines = Path(obj.filepath).read_text().splitlines()
    above, line = [], obj.lineno - 2
    while line >= 0 and lines[line].strip().startswith("#:"):
        above.insert(0, lines[line].strip()[2:].strip())
        line -= 1
    if above:
        return " ".join(above)
    own = lines[obj.lineno - 1]
    return own.split("#:", 1)[1].strip() if "#:" in own else None


class ProjectDocstrings(griffe.Extension):
    """Sphinx roles as code, ``#:`` comments as the docstrings of constants."""

    def on_instance(self, *, obj: griffe.Object, **kwargs: Any) -> None:
        """Rewrite ``obj``'s docstring once it is loaded."""
        if obj.docstring is None and obj.is_attribute:
            text = _comment(obj)
            if text:
                obj.docstring = griffe.Docstring(text, parent=obj)
        if obj.docstring is not None:
            obj.docstring.value = ROLE.sub(_role, obj.docstring.value)
