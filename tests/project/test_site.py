"""Every code block of the README and the site runs, in the context it declares (see ``site_blocks``).

Python blocks run as programs (or as a test module) in a fresh directory with a recorded capture and log, or
against the virtual LD19's pty. Each ``ld19 ...`` line of a shell block runs the command: in this process, as
``ld19.apps.cli.main``, so that a line does not pay the imports again; a command that runs until stopped in a
process of its own. Environment setup lines (``python3 -m venv``, ``pip install``, ``python -m build``,
``sudo``) are checked for well-formedness rather than run: each ``pip install`` names this checkout, a wheel of it
or a package the project depends on, with extras that exist, and the ``.venv/bin/ld19`` command such a line
installs parses (CI runs those lines as they are). ``compile`` blocks (a cloud cluster) and ``parse`` lines (a
bucket, a scheduler, worker processes, a run of many minutes) are compiled, or parsed by the command's parser,
not run.
"""

from __future__ import annotations

import argparse
import contextlib
import doctest
import importlib
import io
import os
import re
import shlex
import shutil
import signal
import socket
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from hypothesis import settings

from ld19.apps.cli import build_parser, main
from ld19.io.logs import LogWriter
from ld19.io.pty import PtyLidar
from ld19.sim import VirtualLD19, room
from support.site_blocks import LANGUAGES, PYTHON_CONTEXTS, ROOT, SHELL_CONTEXTS, Block, all_blocks

BLOCKS = all_blocks()
RUN = [b for b in BLOCKS if b.language != "text"]
TIMEOUT = 120  # s: generous; a block runs in a few seconds
FOREVER = ("emulate", "serve", "view")  # commands that run until stopped


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A directory with 3 s of the virtual LD19: ``capture.bin`` (raw bytes), ``run.ld19`` (a log of them), and
    both again in a fleet's layout, ``logs/robot-1/`` and ``logs/robot-2/``."""
    where = tmp_path_factory.mktemp("recording")
    data = VirtualLD19(room("default"), seed=1).advance(3.0)
    (where / "capture.bin").write_bytes(data)
    with LogWriter(where / "run.ld19") as log:
        for i in range(0, len(data), 4700):
            log.write(data[i : i + 4700], host_time=100.0 + i / 23040, wall_time=1.8e9 + i / 23040)
    for robot in ("robot-1", "robot-2"):
        (where / "logs" / robot).mkdir(parents=True)
        shutil.copy(where / "run.ld19", where / "logs" / robot / "0800.ld19")
    return where


@pytest.fixture()
def workdir(recording: Path, tmp_path: Path) -> Path:
    """A fresh working directory holding the recording."""
    shutil.copytree(recording, tmp_path, dirs_exist_ok=True)
    return tmp_path


def test_every_block_is_found_and_declares_a_known_language_and_context() -> None:
    assert any(b.page == "README.md" for b in BLOCKS) and any(b.page.startswith("docs/") for b in BLOCKS)
    wrong = [b.name for b in BLOCKS if b.language not in LANGUAGES]
    assert wrong == [], f"give these blocks a language of {LANGUAGES} (text: output, not run)"
    unknown = [
        b.name
        for b in RUN
        if b.context and b.context[0] not in (PYTHON_CONTEXTS if b.language == "python" else SHELL_CONTEXTS)
    ]
    assert unknown == []


def test_the_block_finder_reads_contexts() -> None:
    robot = [b for b in BLOCKS if b.page == "README.md" and "def main(port: str" in b.text]
    assert len(robot) == 2 and all(b.context[0] == "port" for b in robot)  # the blocking program and its asyncio twin


def _env() -> dict[str, str]:
    return {**os.environ, "BROWSER": "true", "PYTHONPATH": os.pathsep.join(sys.path)}


def _run(argv: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(argv, cwd=cwd, capture_output=True, text=True, timeout=TIMEOUT, env=_env())


def _python(block: Block, cwd: Path) -> None:
    context = block.context[0] if block.context else "files"
    if context == "compile":
        compile(block.text, block.name, "exec")
        return
    program = cwd / ("test_block.py" if context == "pytest" else "block.py")
    program.write_text(block.text)
    if context == "pytest":
        quick = "--hypothesis-profile=ld19-dev"  # the plugin's quick profile: 40 examples, no speed health checks
        run = _run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", quick, program.name], cwd)
    elif context == "port":
        with PtyLidar(VirtualLD19(room("default"))) as device:
            run = _run([sys.executable, program.name, device.path, *block.context[1:]], cwd)
    else:
        extra = [str(cwd / "ttyNONE")] if context == "no-port" else []
        run = _run([sys.executable, program.name, *extra], cwd)
    assert run.returncode == 0, f"{block.name}:\n{run.stdout[-2000:]}\n{run.stderr[-2000:]}"


def _in_process(args: list[str], cwd: Path) -> tuple[int, str]:
    """Run ``ld19 args`` in this process (imports paid once, not per line) in ``cwd``: ``(status, its output)``."""
    output = io.StringIO()
    before = Path.cwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(output), contextlib.redirect_stderr(output):
            try:
                status = main(args)
            except SystemExit as exc:  # the parser refused the line
                status = exc.code if isinstance(exc.code, int) else 2
    finally:
        os.chdir(before)
    return status, output.getvalue()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _until_ready(args: list[str], cwd: Path) -> None:
    if args[0] == "serve":
        args = [*args, "--port", str(_free_port())]
    elif args[0] == "view":
        args = [*args, "--http-port", str(_free_port())]
    argv = [sys.executable, "-m", "ld19", *args]
    with subprocess.Popen(argv, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env()) as p:
        stream = p.stdout if args[0] == "emulate" else p.stderr
        assert stream is not None
        first = stream.readline()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=TIMEOUT)
    assert first and p.returncode in (0, 130), f"{argv}: {first}{out}{err}"


def _glob(arg: str, cwd: Path) -> list[str]:
    """``arg`` expanded as a shell would: the matching paths in ``cwd``, or ``arg`` itself when none match."""
    if "*" not in arg or "://" in arg:
        return [arg]
    return sorted(str(p.relative_to(cwd)) for p in cwd.glob(arg)) or [arg]


SETUP = re.compile(
    r"^(sudo|python3? -m venv|(\S*/)?pip install|python3? -m build|python3? setup.py build_ext"
    r"|(\S*/)?python3? -m pytest)\b"
)


def _known_packages() -> tuple[set[str], set[str]]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    extras = project["optional-dependencies"]
    names = [*project["dependencies"], *(d for deps in extras.values() for d in deps)]
    return {re.split(r"[\[<>=~ ]", n)[0] for n in names} | {"build"}, set(extras)


def _well_formed(command: list[str]) -> None:
    packages, extras = _known_packages()
    if "install" in command and Path(command[0]).name == "pip":
        for target in (t for t in command[command.index("install") + 1 :] if not t.startswith("-")):
            name, _, extra = target.partition("[")
            wanted = set(extra.rstrip("]").split(",")) - {""}
            assert wanted <= extras, f"{target}: no such extra"
            local = name.startswith("./") and (ROOT / name / "pyproject.toml").is_file()  # a package of the tree's
            assert name == "." or local or name.endswith(".whl") or name in packages, f"{target}: not a dependency"
    elif Path(command[0]).name == "ld19":
        build_parser().parse_args(command[1:])


def _script_parser(path: str) -> argparse.ArgumentParser:
    """The ``build_parser()`` of the project's script at ``path`` (``tests/mutate.py``,
    ``benchmarks/behaviour_speed.py``): a line the site shows for a run that takes minutes to hours is parsed, not
    run. The script's folder is on the path while it is imported, as when it runs."""
    folder = str(ROOT / Path(path).parent)
    sys.path.insert(0, folder)
    try:
        module = importlib.import_module(Path(path).stem)
    finally:
        sys.path.remove(folder)
    parser: argparse.ArgumentParser = module.build_parser()
    return parser


def _environment(command: list[str]) -> list[str]:
    """The command after its leading ``NAME=value`` assignments, each checked: the variables the project reads."""
    while command and re.fullmatch(r"[A-Z_][A-Z0-9_]*=.*", command[0]):
        name, _, value = command.pop(0).partition("=")
        if name == "HYPOTHESIS_PROFILE":
            settings.get_profile(value)  # a profile tests/conftest.py registers, or hypothesis refuses it
        else:
            assert name == "LD19_PURE_PYTHON" and value in ("0", "1"), f"{name}={value}: not a setting ld19 reads"
    return command


def _pytest_options(args: list[str]) -> None:
    """A ``python -m pytest`` line's options, parsed by pytest with the project's plugins (a wrong option raises)."""
    from _pytest.config import _prepareconfig  # pytest parses and refuses options here without running anything

    _prepareconfig(list(args))._ensure_unconfigure()


def _shell(block: Block, cwd: Path) -> None:
    context = block.context[0] if block.context else "files"
    device = PtyLidar(VirtualLD19(room("default"))).start() if context == "port" else None
    try:
        for line in (raw.strip() for raw in block.text.splitlines()):
            if device is not None:
                line = line.replace("/dev/ttyUSB0", device.path)
            for part in (p.strip() for p in line.split("&&")):
                command = [e for a in shlex.split(part, comments=True) for e in _glob(a, cwd)]
                if not command:
                    continue
                if SETUP.match(part):
                    _well_formed(command)
                    continue
                if context == "parse":
                    command = _environment(command)
                script = context == "parse" and re.fullmatch(r"python3?", command[0])
                if script and command[1].startswith(("tests/", "benchmarks/")) and command[1].endswith(".py"):
                    _script_parser(command[1]).parse_args(command[2:])  # a project script's line: its options
                    continue
                if context == "parse" and command[:3] == ["python", "-m", "pytest"]:
                    _pytest_options(command[3:])
                    continue
                assert Path(command[0]).name == "ld19", f"{block.name}: {part!r} is neither an ld19 command nor setup"
                if context == "parse" or command[0] != "ld19":  # .venv/bin/ld19: the one a setup line installed
                    build_parser().parse_args(command[1:])
                elif command[1] in FOREVER:
                    _until_ready(command[1:], cwd)
                else:
                    status, output = _in_process(command[1:], cwd)
                    assert status == 0, f"{block.name}: {part}\n{output[-3000:]}"
    finally:
        if device is not None:
            device.stop()


@pytest.mark.parametrize("block", RUN, ids=[b.name for b in RUN])
def test_the_block_runs(block: Block, workdir: Path) -> None:
    if block.language == "python":
        _python(block, workdir)
    else:
        _shell(block, workdir)


def test_the_docstring_examples_the_reference_shows_run(workdir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The ``>>>`` examples of the public modules' docstrings, every one (none is skipped), in a working directory
    holding the recording (``capture.bin``, ``run.ld19``, ``logs/``); a port is the virtual LD19's pty."""
    from test_docs import public_modules

    monkeypatch.chdir(workdir)

    tests = {}
    for name in public_modules():
        try:
            module = importlib.import_module(name)
        except ImportError:  # an optional extra that is not installed
            continue
        tests.update({t.name: t for t in doctest.DocTestFinder().find(module, name) if t.examples})
    skipped = [t.name for t in tests.values() if any(e.options.get(doctest.SKIP) for e in t.examples)]
    assert skipped == [], "every example the reference shows must run: give these the context they need"
    results = [doctest.DocTestRunner(optionflags=doctest.ELLIPSIS).run(t) for t in tests.values()]
    assert sum(r.attempted for r in results) >= 5 and sum(r.failed for r in results) == 0
