"""How the ``ld19`` command's commands are declared: a :class:`Command` each, parsed by a :class:`CommandParser`.

A command's options are added the first time its parser is used (its arguments parsed, or its help or usage
formatted). The options read registries (model names, room names, behaviour names) whose modules import numpy,
so deferring them keeps ``import ld19.apps.cli`` and ``ld19 --help`` free of numpy: ``ld19 --help`` only needs
each command's name and one-line help.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, NoReturn

__all__ = ["Command", "CommandParser", "OneLineParser", "Options", "Run", "add_commands"]

#: Adds a command's options to its parser.
Options = Callable[[argparse.ArgumentParser], None]
#: Runs a command with its parsed arguments; returns the exit status.
Run = Callable[[argparse.Namespace], int]


@dataclass(frozen=True, slots=True)
class Command:
    """One ``ld19`` command: its ``name``, the one line ``ld19 --help`` shows (``help``), the longer text of its
    own ``--help`` (``description``, default: none), the function adding its options, and the one running it."""

    name: str
    help: str
    options: Options
    run: Run
    description: str | None = None


class OneLineParser(argparse.ArgumentParser):
    """An :class:`argparse.ArgumentParser` whose errors are one line on stderr and exit status 2, as every other
    error of the ``ld19`` command (the usage is one ``--help`` away)."""

    def error(self, message: str) -> NoReturn:
        """Print ``PROG: error: MESSAGE (see PROG --help)`` as one line and exit with status 2."""
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} --help)\n")


class CommandParser(OneLineParser):
    """An :class:`argparse.ArgumentParser` whose options are added by ``options(self)`` when it is first used."""

    def __init__(self, *args: Any, options: Options | None = None, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._options = options

    def _add_options(self) -> None:
        options, self._options = self._options, None
        if options is not None:
            options(self)

    def parse_known_args(  # type: ignore[override]
        self, args: Sequence[str] | None = None, namespace: argparse.Namespace | None = None
    ) -> tuple[argparse.Namespace, list[str]]:
        self._add_options()
        return super().parse_known_args(args, namespace)

    def format_usage(self) -> str:
        self._add_options()
        return super().format_usage()

    def format_help(self) -> str:
        self._add_options()
        return super().format_help()


def add_commands(parser: argparse.ArgumentParser, commands: Sequence[Command]) -> None:
    """Add ``commands`` to ``parser`` as its subcommands, in that order; the chosen one's ``run`` is ``args.func``."""
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=CommandParser)
    for command in commands:
        p = sub.add_parser(command.name, help=command.help, description=command.description, options=command.options)
        p.set_defaults(func=command.run)
