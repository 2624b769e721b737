"""The ``ld19`` command (also ``python -m ld19``): the virtual LD19, a real sensor, its logs, and live views.

Its commands, by family (each module holds its commands' options and what they run):

- the virtual LD19 (:mod:`.simulated`): ``demo`` (one closed-loop run, a PNG), ``evaluate`` (the behaviours in
  many random rooms and named scenarios), ``emulate`` (the virtual sensor on a pseudo-terminal);
- a real sensor on a serial port (:mod:`.hardware`): ``scan`` (live status), ``record`` (a log), ``motor``
  (start, stop or set the rate of a sensor that takes commands);
- logs and captures (:mod:`.logs`): ``replay`` (summary), ``plot`` (a scan as a PNG), ``export`` (a ROS 2 bag),
  ``convert`` (Parquet, locally or on Dask);
- live scans (:mod:`.live`): ``serve`` (Foxglove over WebSocket), ``view`` (a radar page in a browser).

Every command has ``--help``; the options several commands share are defined once, in :mod:`.options`. Errors
from the lidar or from files are printed as one clear line and give exit status 2; ``Ctrl-C`` ends the
long-running ones cleanly (status 130 is not used: stopping is the normal end). Importing this package, and
``ld19 --help``, load no numpy: a command's options are added when that command is parsed (:mod:`.parser`) and
each command imports what it needs when it runs.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import Final

from ... import __version__
from .hardware import MOTOR, RECORD, SCAN
from .live import SERVE, VIEW
from .logs import CONVERT, EXPORT, PLOT, REPLAY
from .parser import Command, OneLineParser, add_commands
from .safety import run_guarded
from .simulated import DEMO, EMULATE, EVALUATE

__all__ = ["COMMANDS", "build_parser", "main"]

COMMANDS: Final[tuple[Command, ...]] = (
    DEMO,
    EVALUATE,
    SCAN,
    RECORD,
    REPLAY,
    PLOT,
    EMULATE,
    MOTOR,
    EXPORT,
    SERVE,
    VIEW,
    CONVERT,
)
"""The commands, in the order ``ld19 --help`` lists them."""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``ld19`` command."""
    summary = __doc__.split("\n")[0].replace("``", "") if __doc__ else None  # the docstring's first line, as text
    parser = OneLineParser(prog="ld19", description=summary)
    parser.add_argument("--version", action="version", version=f"ld19 {__version__}")
    add_commands(parser, COMMANDS)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``ld19`` command with ``argv`` (default: ``sys.argv[1:]``); returns the exit status (2: an error,
    told in one line on stderr; see :func:`ld19.apps.cli.safety.run_guarded`)."""
    args = build_parser().parse_args(argv)
    return run_guarded(args.func, args)
