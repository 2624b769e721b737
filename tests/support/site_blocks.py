"""The fenced code blocks of README.md and docs/**/*.md, and the context each declares to run in.

A block's context is an HTML comment on the lines right before it (other comments, such as the README's markers,
may stand between): ``<!-- run: CONTEXT ARGS -->``. Python blocks (```` ```python ````):

- ``files`` (the default): run as a program in a fresh directory holding ``capture.bin`` (a raw capture of the
  virtual LD19) and ``run.ld19`` (an ``ld19 record`` log of it);
- ``port ARGS``: the same, with ``sys.argv[1:]`` the path of a virtual LD19's pty and then ``ARGS``;
- ``no-port``: the same, with ``sys.argv[1]`` a serial port that does not exist;
- ``pytest``: written as a test module in that directory and run by pytest;
- ``compile``: compiled, not run (for a program that needs a cluster of machines: say so next to it).

Shell blocks (```` ```sh ````): each line is one command, run in order in one such directory; with ``port``,
``/dev/ttyUSB0`` names the virtual LD19's pty. An ``ld19 ...`` line runs (as ``python -m ld19 ...``); a command
that runs until stopped (``emulate``, ``serve``, ``view``) runs until it prints its first line, then gets Ctrl-C
and must stop cleanly (``serve`` and ``view`` on free ports, the browser of ``--open`` replaced by ``true``).
With ``parse``, an ``ld19`` line is parsed by the command's own parser, not run (a cluster, a bucket, or a run
of many minutes). Environment setup lines (``python3 -m venv``, ``pip install``, ``python -m build``, ``sudo``) are
checked for well-formedness only: they change the machine. ``text`` blocks are output or pictures: not run.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
#: The languages a block may declare; every other block is refused, so none goes unrun by accident.
LANGUAGES = ("python", "sh", "text")
#: The contexts a python block may declare.
PYTHON_CONTEXTS = ("files", "port", "no-port", "pytest", "compile")
#: The contexts a shell block may declare.
SHELL_CONTEXTS = ("files", "port", "parse")

FENCE = re.compile(r"^```(\S*)\s*$")
COMMENT = re.compile(r"^<!--\s*(.*?)\s*-->\s*$")


@dataclass(frozen=True)
class Block:
    """One fenced block: where it is, its language, its context words and its text."""

    page: str
    line: int
    language: str
    context: tuple[str, ...]
    text: str

    @property
    def name(self) -> str:
        """``page:line``, as a test id."""
        return f"{self.page}:{self.line}"


def pages() -> list[Path]:
    """README.md and every Markdown page of the site."""
    return [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def _context(lines: list[str], fence: int) -> tuple[str, ...]:
    line = fence - 1
    while line >= 0 and (lines[line].strip() == "" or COMMENT.match(lines[line].strip())):
        match = COMMENT.match(lines[line].strip())
        if match and match.group(1).startswith("run:"):
            return tuple(match.group(1)[4:].split())
        line -= 1
    return ()


SNIPPET = re.compile(r'^--8<-- "([^":]+)(?::([\w-]+))?"\s*$')


def _expanded(path: Path) -> list[str]:
    """The page's lines with its ``--8<--`` includes of other files spliced in, as the site shows them. Includes of
    the README are not: its blocks run as the README's."""
    lines = []
    for line in path.read_text().splitlines():
        match = SNIPPET.match(line)
        if match is None or match.group(1) == "README.md":
            lines.append(line)
            continue
        included = (ROOT / match.group(1)).read_text().splitlines()
        if match.group(2):
            name = match.group(2)
            start = next(i for i, x in enumerate(included) if f"--8<-- [start:{name}]" in x)
            end = next(i for i, x in enumerate(included) if f"--8<-- [end:{name}]" in x)
            included = included[start + 1 : end]
        lines.extend(included)
    return lines


def blocks(path: Path) -> list[Block]:
    """The fenced blocks of one page (with what it includes), in order."""
    lines = _expanded(path)
    found, start, language = [], -1, ""
    for i, line in enumerate(lines):
        match = FENCE.match(line)
        if not match:
            continue
        if start < 0:
            start, language = i, match.group(1)
        else:
            text = "\n".join(lines[start + 1 : i]) + "\n"
            page = str(path.relative_to(ROOT))
            found.append(Block(page, start + 1, language, _context(lines, start), text))
            start = -1
    assert start < 0, f"{path}: a code block opened on line {start + 1} is never closed"
    return found


def all_blocks() -> list[Block]:
    """Every fenced block of the README and the site."""
    return [block for page in pages() for block in blocks(page)]
