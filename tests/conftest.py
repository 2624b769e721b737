"""Shared test configuration: hypothesis profiles (those of ld19.testing) and the decoder-backend fixture."""

from __future__ import annotations

import compileall
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import settings

import behaviours
import ld19
from ld19.testing import register_profiles

# "ci" (= "ld19-ci"): reproducible and thorough; "dev" (= "ld19-dev"): quick feedback while editing. Select with
# HYPOTHESIS_PROFILE=ci|dev (or --hypothesis-profile=ld19-ci|ld19-dev). The project tests with the very profiles
# its pytest plugin offers users; the short names are kept for existing scripts.
register_profiles()
settings.register_profile("ci", settings.get_profile("ld19-ci"))
settings.register_profile("dev", settings.get_profile("ld19-dev"))
# tests/mutate.py: the dev example count, derandomized and without a database, so a mutant's verdict is repeatable.
settings.register_profile("mutation", settings.get_profile("ld19-dev"), derandomize=True, database=None)
# The ci profile's examples with the seed chosen on the command line (`--hypothesis-seed=N`): derandomize would
# ignore it. docs/testing.md runs the property tests so under ten seeds.
settings.register_profile("ci-seeded", settings.get_profile("ld19-ci"), derandomize=False, database=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))


@pytest.fixture(params=ld19.BACKENDS)
def backend(request: pytest.FixtureRequest) -> str:
    """Each decoder backend built in this installation (CI requires both, see test_backends.py)."""
    return str(request.param)


class NoSkips:
    """With ``LD19_NO_SKIPS=1`` (set by .ci/run) a run in which any test was skipped or xfailed fails, each one named.

    A plugin object rather than conftest hooks, so that it sees every report (examples/ too, and collection skips).
    Green then means that every test ran and passed; the README's test command is unchanged and only lists skips.
    """

    def __init__(self) -> None:
        self.not_run: list[str] = []

    def _note(self, report: pytest.CollectReport | pytest.TestReport) -> None:
        if report.skipped:
            kind = "xfailed" if hasattr(report, "wasxfail") else "skipped"
            self.not_run.append(f"{kind}: {report.nodeid or report.fspath}")

    def pytest_collectreport(self, report: pytest.CollectReport) -> None:
        self._note(report)

    def pytest_runtest_logreport(self, report: pytest.TestReport) -> None:
        self._note(report)

    def pytest_sessionfinish(self, session: pytest.Session) -> None:
        if self.not_run and session.exitstatus == pytest.ExitCode.OK:
            session.exitstatus = pytest.ExitCode.TESTS_FAILED

    def pytest_terminal_summary(self, terminalreporter: pytest.TerminalReporter) -> None:
        if self.not_run:
            terminalreporter.section("LD19_NO_SKIPS=1: every test must run, so this run fails", red=True)
            for line in self.not_run:
                terminalreporter.line(line)


def pytest_xdist_auto_num_workers(config: pytest.Config) -> int | None:
    """``-n auto`` (the README's test command): two workers per core, unless PYTEST_XDIST_AUTO_NUM_WORKERS says.

    Much of the suite waits in real time (the virtual LD19 streams its pty at the real baud rate; servers and their
    clients), so one worker per core leaves the cores idle half the time: on 2 cores the suite took about 300 s
    with 2 workers and 173 s with 4. The tests are shared out by work stealing unless ``--dist`` says otherwise."""
    if config.option.dist == "no":
        # xdist's default ("load") hands each worker a queue of tests ahead; near the end one worker was left
        # running its queue of about 120 s alone while the others idled. Idle workers steal from busy ones here.
        config.option.dist = "worksteal"
    if os.environ.get("PYTEST_XDIST_AUTO_NUM_WORKERS"):
        return None  # xdist's own reading of the variable
    return 2 * (os.cpu_count() or 1)


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Tests marked ``slow`` start first, so that the parallel workers end together.

    xdist hands out tests in collection order; a long test collected late keeps one worker busy alone at the end
    (the suite's wall time is then that test's). The order of the others is unchanged."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)


def pytest_configure(config: pytest.Config) -> None:
    if os.environ.get("LD19_NO_SKIPS", "") not in ("", "0"):
        config.pluginmanager.register(NoSkips(), "ld19-no-skips")
    if not hasattr(config, "workerinput"):  # the run itself, or xdist's controller: once, not in every worker
        _compile_sources()
        if config.getoption("numprocesses", None):  # only workers running at once would each compile it
            config.stash[_WARM_UP] = _warm_numba_cache()


def pytest_unconfigure(config: pytest.Config) -> None:
    warm_up = config.stash.get(_WARM_UP, None)
    if warm_up is not None and warm_up.poll() is None:
        warm_up.kill()
    if warm_up is not None:
        warm_up.wait()


def _compile_sources() -> None:
    """Byte-compile the ld19 and behaviours packages where they are imported from (only what is out of date).

    With ``PYTHONDONTWRITEBYTECODE`` set (as on this project's machines) a checkout's editable install never gets
    bytecode, and each of the several hundred commands and programs the tests run in child processes compiled the
    modules it imports from source again (a few hundredths of a second of CPU each). pip compiles an installed
    package the same way when it installs it."""
    for package in (ld19, behaviours):
        compileall.compile_dir(Path(str(package.__file__)).parent, quiet=1)


_WARM_UP = pytest.StashKey["subprocess.Popen[bytes] | None"]()


def _warm_numba_cache() -> subprocess.Popen[bytes] | None:
    """Compile the virtual LD19's ray caster into numba's on-disk cache, in a process of its own while the workers
    start and collect. On a fresh clone every process that drives the virtual LD19 (the workers, and the commands
    and programs the tests start) would otherwise compile it itself, about 2 s each, until one had written the
    cache. A run in one process (a single file, a mutant's run) does without: its tests come one after another.
    Nothing is checked here: a test that needs the kernel loads or compiles it as before."""
    code = "from ld19.sim.raycast import warm_up; warm_up()"
    try:
        return subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    except OSError:
        return None
