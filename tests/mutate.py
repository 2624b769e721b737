"""Mutation testing of the project: one AST mutation at a time, the relevant tests run against each mutant.

Run from the repository root (with the C extension built in place)::

    python tests/mutate.py                     # every group: pure backend, validation, behaviours
    python tests/mutate.py --group behaviours  # one group
    python tests/mutate.py --list              # count the mutants, run nothing

Each mutant is written into a private copy of ``src/`` and ``tests/`` (the checkout is never modified), its module's
test files (:data:`GROUPS`) run with ``pytest -x`` under the ``mutation`` hypothesis profile (the ``dev`` example
count, derandomized, no database: the same mutant gets the same verdict on every run), within a time limit per mutant
(five times the unmutated run, plus a minute). A mutant is killed when the tests fail (or cannot import it); it
survives when they pass; one that runs past the limit is counted apart (``--retry`` runs those and the survivors
again). The score and every survivor are printed, and ``--json`` writes every verdict.

The operators: comparisons flipped and moved by one (``<`` -> ``<=``, ``>=``,
``==`` -> ``!=``, ``is`` / ``in`` negated), arithmetic swapped (``+`` <-> ``-``, ``*`` <-> ``/``, ``//`` -> ``/``,
``%`` -> ``//``, ``<<`` <-> ``>>``, ``&`` <-> ``|``, ``^`` -> ``|``), integer and float constants +1 and -1,
``True`` <-> ``False``, ``not`` removed, ``and`` <-> ``or``. Docstrings, annotations and ``__all__`` are left alone.
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from dataclasses import asdict, dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

_SEED = (
    "tests/behaviour/test_behaviours_params.py",
    "tests/behaviour/test_pid.py",
    "tests/behaviour/test_behaviours.py",
)
_SEED_MORE = (
    "tests/behaviour/test_behaviours_edges.py",
    "tests/behaviour/test_behaviours_window.py",
    "tests/behaviour/test_behaviours_exactness.py",
)
_IMPROVED = (
    "tests/behaviour/test_behaviours_params.py",
    "tests/behaviour/test_improved.py",
    "tests/behaviour/test_improved_properties.py",
)

#: Each group: its modules, and for each module the test files run against its mutants (the most direct first, so
#: that ``-x`` stops early on most mutants). A module of ``src/behaviours/`` not named here runs every file named.
GROUPS: dict[str, dict[str, tuple[str, ...]]] = {
    "pure": {
        "src/ld19/_py/frames.py": ("tests/core/test_decoder.py", "tests/core/test_differential.py"),
        "src/ld19/_py/assemble.py": (
            "tests/core/test_stream.py",
            "tests/core/test_scan.py",
            "tests/core/test_scan_config.py",
        ),
        "src/ld19/_py/feed.py": ("tests/core/test_stream.py", "tests/core/test_scan.py"),
        "src/ld19/_py/near.py": ("tests/core/test_scan_config.py", "tests/core/test_scan.py"),
        "src/ld19/_py/bins.py": ("tests/core/test_laserscan_times.py", "tests/core/test_scan.py"),
        "src/ld19/_py/clock.py": ("tests/core/test_scan_timing.py", "tests/core/test_stream.py"),
        "src/ld19/_py/config.py": ("tests/core/test_core_config.py", "tests/core/test_stream.py"),
    },
    "validation": {
        "src/ld19/validation.py": ("tests/core/test_validation.py", "tests/core/test_scan_config.py"),
        "src/ld19/scan_config.py": ("tests/core/test_scan_config.py", "tests/core/test_validation.py"),
    },
    "behaviours": {
        str(path.relative_to(ROOT)): (
            _IMPROVED
            if "improved" in path.parts
            else (*_SEED, *_SEED_MORE, "tests/behaviour/test_behaviours_properties.py")
        )
        for path in sorted((ROOT / "src/behaviours").rglob("*.py"))
    },
}
#: The environment of each group's test runs: the pure backend's mutants are run with it as the default backend (as
#: ``.ci/run`` reruns the layers' tests), so that every test of the list exercises them, not only the differential ones.
ENVIRONMENT: dict[str, dict[str, str]] = {"pure": {"LD19_PURE_PYTHON": "1"}}
for _path in ("src/behaviours/checks.py", "src/behaviours/inputs.py", "src/behaviours/registry.py"):
    GROUPS["behaviours"][_path] = _SEED + _IMPROVED[1:] + _SEED_MORE  # shared by both families
# goto's own tests, and the tests that hold the numpy twins to the kernels (the others mostly run the kernels)
_GOTO = ("tests/behaviour/test_goto.py", "tests/behaviour/test_goto_properties.py")
_TWINS = ("tests/behaviour/test_kernels.py", "tests/behaviour/test_behaviours_fast.py")
GROUPS["behaviours"]["src/behaviours/goto.py"] = _GOTO + GROUPS["behaviours"]["src/behaviours/goto.py"]
GROUPS["behaviours"]["src/behaviours/improved/goto.py"] = _GOTO + _IMPROVED
for _path in ("src/behaviours/kernels.py", "src/behaviours/improved/geometry.py"):
    GROUPS["behaviours"][_path] = _TWINS + GROUPS["behaviours"][_path]


_FLIP: dict[type, tuple[type, ...]] = {
    ast.Lt: (ast.LtE, ast.GtE),
    ast.LtE: (ast.Lt, ast.Gt),
    ast.Gt: (ast.GtE, ast.LtE),
    ast.GtE: (ast.Gt, ast.Lt),
    ast.Eq: (ast.NotEq,),
    ast.NotEq: (ast.Eq,),
    ast.Is: (ast.IsNot,),
    ast.IsNot: (ast.Is,),
    ast.In: (ast.NotIn,),
    ast.NotIn: (ast.In,),
}
_SWAP: dict[type, tuple[type, ...]] = {
    ast.Add: (ast.Sub,),
    ast.Sub: (ast.Add,),
    ast.Mult: (ast.Div,),
    ast.Div: (ast.Mult,),
    ast.FloorDiv: (ast.Div,),
    ast.Mod: (ast.FloorDiv,),
    ast.LShift: (ast.RShift,),
    ast.RShift: (ast.LShift,),
    ast.BitAnd: (ast.BitOr,),
    ast.BitOr: (ast.BitAnd,),
    ast.BitXor: (ast.BitOr,),
}


@dataclass(frozen=True)
class Mutant:
    """One mutation: the file, the node's place in ``ast.walk`` order, which variant, and what it does."""

    path: str
    node: int
    variant: int
    line: int
    what: str


def _skipped_nodes(tree: ast.Module) -> set[int]:
    """The ids of nodes inside docstrings, annotations and ``__all__``: mutating them tests nothing."""
    skip: set[int] = set()

    def drop(node: ast.AST | None) -> None:
        if node is not None:
            skip.update(id(n) for n in ast.walk(node))

    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                drop(body[0])
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            drop(node.returns)
        elif isinstance(node, ast.arg):
            drop(node.annotation)
        elif isinstance(node, ast.AnnAssign):
            drop(node.annotation)
            if isinstance(node.target, ast.Name) and node.target.id == "__all__":
                drop(node.value)
        elif isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets):
            drop(node.value)
    return skip


def _variants(node: ast.AST) -> list[str]:
    """What each mutation of ``node`` does, in variant order (empty when it has none)."""
    if isinstance(node, ast.Compare):
        return [f"{type(op).__name__} -> {new.__name__}" for op in node.ops[:1] for new in _FLIP.get(type(op), ())]
    if isinstance(node, (ast.BinOp, ast.AugAssign)):
        return [f"{type(node.op).__name__} -> {new.__name__}" for new in _SWAP.get(type(node.op), ())]
    if isinstance(node, ast.BoolOp):
        return ["And -> Or" if isinstance(node.op, ast.And) else "Or -> And"]
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not):
        return ["not removed"]
    if isinstance(node, ast.Constant):
        if isinstance(node.value, bool):
            return [f"{node.value} -> {not node.value}"]
        if isinstance(node.value, (int, float)):
            return [f"{node.value!r} -> {node.value + 1!r}", f"{node.value!r} -> {node.value - 1!r}"]
    return []


def _apply(node: ast.AST, variant: int) -> ast.AST:
    """``node`` with mutation ``variant`` applied (in place where possible; the replacement node otherwise)."""
    if isinstance(node, ast.Compare):
        node.ops[0] = _FLIP[type(node.ops[0])][variant]()
    elif isinstance(node, (ast.BinOp, ast.AugAssign)):
        node.op = _SWAP[type(node.op)][variant]()
    elif isinstance(node, ast.BoolOp):
        node.op = ast.Or() if isinstance(node.op, ast.And) else ast.And()
    elif isinstance(node, ast.UnaryOp):
        return node.operand
    elif isinstance(node.value, bool):  # type: ignore[attr-defined]
        node.value = not node.value  # type: ignore[attr-defined]
    else:
        node.value = node.value + (1, -1)[variant]  # type: ignore[attr-defined]
    return node


def mutants(path: str) -> Iterator[Mutant]:
    """Every mutant of the file at ``path`` (relative to the repository root)."""
    tree = ast.parse((ROOT / path).read_text())
    skip = _skipped_nodes(tree)
    for index, node in enumerate(ast.walk(tree)):
        if id(node) in skip:
            continue
        for variant, what in enumerate(_variants(node)):
            yield Mutant(path, index, variant, getattr(node, "lineno", 0), what)


class _Replace(ast.NodeTransformer):
    def __init__(self, target: ast.AST, variant: int) -> None:
        self.target, self.variant = target, variant

    def visit(self, node: ast.AST) -> ast.AST:
        if node is self.target:
            return _apply(node, self.variant)
        return super().visit(node)


def mutated_source(mutant: Mutant, source: str | None = None) -> str:
    """The source of ``mutant.path`` (``source``, the run's copy of it, else the checkout's) with the one mutation
    applied."""
    tree = ast.parse((ROOT / mutant.path).read_text() if source is None else source)
    target = list(ast.walk(tree))[mutant.node]
    tree = ast.fix_missing_locations(_Replace(target, mutant.variant).visit(tree))
    return ast.unparse(tree)


def _pytest(work: Path, tests: tuple[str, ...], limit: float, group: str) -> tuple[str, float]:
    """Run ``tests`` in the copy ``work``: ``"passed"``, ``"failed"``, ``"error"`` or ``"timeout"``, and seconds."""
    env = dict(os.environ, PYTHONPATH=str(work / "src"), HYPOTHESIS_PROFILE="mutation", PYTHONDONTWRITEBYTECODE="1")
    env.update(ENVIRONMENT.get(group, {}))
    command = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests]
    start = time.monotonic()
    try:
        done = subprocess.run(command, cwd=work, env=env, capture_output=True, timeout=limit)
    except subprocess.TimeoutExpired:
        return "timeout", time.monotonic() - start
    verdict = {0: "passed", 1: "failed"}.get(done.returncode, "error")
    return verdict, time.monotonic() - start


def _copy(work: Path) -> None:
    """The parts of the checkout the tests need (the built extension included), without bytecode caches."""
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".hypothesis")
    for part in ("src", "tests"):
        shutil.copytree(ROOT / part, work / part, ignore=ignore)
    shutil.copy2(ROOT / "pyproject.toml", work / "pyproject.toml")


def run_group(name: str, work: Path, chosen: list[Mutant], log: bool) -> list[dict[str, object]]:
    """Run each mutant of ``chosen`` (of group ``name``) against its module's tests; one record per mutant."""
    limits: dict[str, float] = {}
    print(f"{name}: {len(chosen)} mutants", flush=True)
    results = []
    for number, mutant in enumerate(chosen, 1):
        tests = GROUPS[name][mutant.path]
        if tests not in limits:
            verdict, baseline = _pytest(work, tests, 3600, name)
            if verdict != "passed":
                raise SystemExit(f"{' '.join(tests)}: the tests do not pass unmutated ({verdict}); fix that first")
            limits[tests] = 5 * baseline + 60  # generous: a busy machine must not pass for a killing test
            print(f"  unmutated {baseline:.0f} s, limit {limits[tests]:.0f} s: {' '.join(tests)}", flush=True)
        target = work / mutant.path
        original = target.read_text()
        target.write_text(mutated_source(mutant, original))  # the copy's: the checkout may change meanwhile
        try:
            verdict, seconds = _pytest(work, tests, limits[tests], name)
        finally:
            target.write_text(original)
        results.append(dict(asdict(mutant), group=name, verdict=verdict, seconds=round(seconds, 1)))
        if log:
            line = f"{verdict:8} {seconds:6.1f}s {mutant.path}:{mutant.line} {mutant.what}"
            print(f"  [{number}/{len(chosen)}] {line}", flush=True)
    return results


def _source_line(path: str, line: int) -> str:
    return (ROOT / path).read_text().splitlines()[line - 1].strip() if line else ""


def report(results: list[dict[str, object]]) -> None:
    """Print the score per group and in all (timeouts counted apart), then each survivor and each timeout."""
    for group in [*GROUPS, "all"]:
        mine = [r for r in results if group in ("all", r["group"])]
        if mine:
            killed = sum(r["verdict"] in ("failed", "error") for r in mine)
            timeouts = sum(r["verdict"] == "timeout" for r in mine)
            print(f"{group:11} {killed}/{len(mine)} killed ({100 * killed / len(mine):.1f} %), {timeouts} timed out")
    for r in results:
        if r["verdict"] in ("passed", "timeout"):
            path, line = str(r["path"]), int(str(r["line"]))
            label = "SURVIVED" if r["verdict"] == "passed" else "TIMEOUT "
            print(f"{label} {path}:{line} {r['what']}: {_source_line(path, line)}")


def build_parser() -> argparse.ArgumentParser:
    """The command line of this script (the documentation's test parses the lines it shows with it)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--group", choices=sorted(GROUPS), action="append", help="a group to run (default: all)")
    parser.add_argument("--file", action="append", help="only the mutants of this file (path from the root)")
    parser.add_argument("--sample", type=int, help="a seeded random sample of this many mutants per group")
    parser.add_argument("--seed", type=int, default=0, help="the sample's seed (default 0)")
    parser.add_argument("--list", action="store_true", help="count the mutants and run none")
    parser.add_argument("--json", type=Path, help="write every mutant's verdict to this file")
    parser.add_argument("--retry", type=Path, help="run again the mutants that timed out or survived in this --json")
    parser.add_argument("--quiet", action="store_true", help="no line per mutant")
    return parser


def main() -> None:
    """Parse the options, run the chosen mutants, print the score and the survivors."""
    options = build_parser().parse_args()
    results: list[dict[str, object]] = []
    with tempfile.TemporaryDirectory(prefix="ld19-mutants-") as tmp:
        work = Path(tmp)
        _copy(work)
        for name in options.group or list(GROUPS):
            chosen = [m for path in GROUPS[name] if not options.file or path in options.file for m in mutants(path)]
            if options.retry:
                again = json.loads(options.retry.read_text())
                keys = {(r["path"], r["node"], r["variant"]) for r in again if r["verdict"] in ("passed", "timeout")}
                chosen = [m for m in chosen if astuple(m) in keys]
            elif options.sample is not None and options.sample < len(chosen):
                chosen = sorted(random.Random(options.seed).sample(chosen, options.sample), key=astuple)
            if options.list:
                print(f"{name}: {len(chosen)} mutants")
                continue
            results += run_group(name, work, chosen, not options.quiet)
    if options.json:
        options.json.write_text(json.dumps(results, indent=1) + "\n")
    report(results)


def astuple(mutant: Mutant) -> tuple[str, int, int]:
    """A mutant's place, for a stable order."""
    return mutant.path, mutant.node, mutant.variant


if __name__ == "__main__":
    main()
