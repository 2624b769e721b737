"""The ``ld19`` command's safety machinery: one place for errors, signals that stop cleanly, the output rule of
every writing command (an existing output refused without ``--force``; written under a temporary name and published
exclusively when whole, :func:`safe_output`; a recording written in place as it grows, :class:`GrowingOutput`),
logs read up to their first damage (numeric options: ``options.number``).

Kept apart from the commands so that they stay short; nothing here is public API.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING

from ...errors import OutputExistsError, OutputIsDirectoryError

if TYPE_CHECKING:
    from ...io.salvage import GoodChunks

__all__ = [
    "GrowingOutput",
    "damage_status",
    "refuse_existing",
    "remove",
    "run_guarded",
    "safe_output",
    "stop_on_signals",
    "stops_held",
]

_STOP_SIGNALS = ("SIGTERM", "SIGHUP")
EXIT_ERROR = 2  # ld19's own errors and OSErrors: one line on stderr
EXIT_PIPE = 141  # stdout closed by the reader (`ld19 replay log -v | head`): as a shell reports SIGPIPE
EXIT_STOPPED = 130  # Ctrl-C or a stop signal before a command could end cleanly by itself


@contextlib.contextmanager
def stop_on_signals() -> Iterator[None]:
    """SIGTERM and SIGHUP raise ``KeyboardInterrupt`` while inside, so every command stops on them exactly as on
    Ctrl-C (flushing, closing and printing its summary). Only in the main thread; elsewhere it does nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum: int, frame: FrameType | None) -> None:
        raise KeyboardInterrupt(signal.Signals(signum).name)

    previous = {}
    for name in _STOP_SIGNALS:
        if hasattr(signal, name):
            sig = getattr(signal, name)
            previous[sig] = signal.signal(sig, interrupt)
    hook = sys.unraisablehook
    sys.unraisablehook = _redeliver_stops(hook)
    try:
        yield
    finally:
        sys.unraisablehook = hook
        for sig, handler in previous.items():
            signal.signal(sig, handler)


@contextlib.contextmanager
def stops_held() -> Iterator[None]:
    """Ctrl-C, SIGTERM and SIGHUP noted but not acted on while inside, then delivered again as it ends (a stop that
    came meanwhile is the normal stop just after it). For loading the virtual LD19's compiled ray caster: a Ctrl-C
    that came while it loaded was seen to leave the process, after its clean stop, killed by the signal (exit status
    -2). The handlers are swapped, not the signal mask: a mask holds only the calling thread, and numpy's threads
    would take the signal instead. Only in the main thread; elsewhere it does nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    came: list[int] = []

    def note(signum: int, frame: FrameType | None) -> None:
        came.append(signum)

    stops = [signal.SIGINT, *(getattr(signal, name) for name in _STOP_SIGNALS if hasattr(signal, name))]
    previous = {sig: signal.signal(sig, note) for sig in stops if signal.getsignal(sig) is not None}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        for signum in dict.fromkeys(came):
            signal.raise_signal(signum)


def _redeliver_stops(hook: Callable[[sys.UnraisableHookArgs], object]) -> Callable[[sys.UnraisableHookArgs], None]:
    """An unraisable hook that delivers a stop signal again when its ``KeyboardInterrupt`` was raised inside a
    finalizer (``__del__``, a weakref callback: the garbage collector ran there when the signal came), where Python
    can only print and drop it and the command would go on as if never told to stop. Other reports go to ``hook``."""

    def unraisable(args: sys.UnraisableHookArgs) -> None:
        exc = args.exc_value
        name = exc.args[0] if isinstance(exc, KeyboardInterrupt) and exc.args else None
        if name not in _STOP_SIGNALS:
            hook(args)
            return
        # from another thread a moment later, once the finalizer has returned
        again = threading.Timer(0.05, signal.pthread_kill, (threading.main_thread().ident, getattr(signal, name)))
        again.daemon = True
        again.start()

    return unraisable


def partial_name(path: Path) -> Path:
    """The temporary name an output is written under until it is complete: hidden, in the same directory (so the
    final rename is atomic), with the same suffix (so writers that go by the suffix pick the same format)."""
    return path.with_name(f".{path.stem}.partial-{os.getpid()}{path.suffix}")


@contextlib.contextmanager
def safe_output(path: str | Path, *, force: bool = False, directory: bool = False) -> Iterator[Path]:
    """The output rule of every writing command: yield a temporary path to write ``path`` through (a new empty file,
    or with ``directory`` a name for the command to create its directory at); when the body succeeds, publish it
    under ``path`` exclusively (:func:`ld19.io.publish.publish`: of two writers to one name the second is refused,
    even if the other began later); when it fails, remove it. An existing ``path`` is refused at once
    (:class:`~ld19.errors.OutputExistsError` saying to pass ``--force``) unless ``force``."""
    from ...io.publish import publish

    target = refuse_existing(path, force=force, directory=directory)
    tmp = partial_name(target)
    try:  # fail now, naming the output, if it cannot be written there
        tmp.mkdir() if directory else open(tmp, "xb").close()
    except OSError as exc:
        raise type(exc)(exc.errno, f"cannot write {target}: {exc.strerror}") from None
    # a directory is made inside a hidden one, under its own name (a bag names its files after its directory)
    inner = tmp / target.name if directory else tmp
    try:
        yield inner
        publish(inner, target, replace=force)
    finally:
        remove(tmp)


class GrowingOutput:
    """An output worth having while it grows (``ld19 record``'s log), so it is written in place, not published at
    the end: at the user's path, created exclusively by its writer (``O_CREAT | O_EXCL``: a second writer is refused
    at once), and after ``kill -KILL`` whatever was flushed is there. Over an existing file with ``force`` it is
    written beside it (:func:`partial_name`) and moved over it by :meth:`settle` at its first flush of data, so the
    old file stays until the new one holds something; the open file goes on growing under the user's name."""

    def __init__(self, path: str | Path, *, force: bool = False) -> None:
        self.target = refuse_existing(path, force=force)
        self.replacing = os.path.lexists(self.target)  # only with force
        self.path = partial_name(self.target) if self.replacing else self.target  #: where the data is now

    def settle(self) -> None:
        """Move the new file over the old one (with ``force``); from then on it is at the user's path."""
        if self.replacing:
            os.replace(self.path, self.target)
            self.path, self.replacing = self.target, False

    def abandon(self) -> None:
        """Remove the new file before it replaced anything (the old file stays), or one this run created but never
        wrote data to."""
        remove(self.path)
        self.path = self.target


def refuse_existing(path: str | Path, *, force: bool = False, directory: bool = False) -> Path:
    """``path`` as a ``Path``, after refusing it when it exists and ``force`` is not given, or when a file is to be
    written (not a ``directory``) and ``path`` is a directory."""
    from ...io.publish import exists_message

    target = Path(path)
    if target.is_dir() and not directory:
        raise OutputIsDirectoryError(f"{target} is a directory: give a file name to write")
    if os.path.lexists(target) and not force:
        raise OutputExistsError(exists_message(target))
    return target


def remove(path: Path) -> None:
    """Remove a temporary output (a file or a directory) if it is there."""
    import shutil

    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        with contextlib.suppress(FileNotFoundError):
            path.unlink()


def damage_status(chunks: GoodChunks, strict: bool) -> int:
    """Report a damaged log on stderr (what was kept, where it stopped and why); the exit status: 2 only when
    ``strict`` and the log was damaged, else 0."""
    if chunks.damage is None:
        return 0
    print(
        f"ld19: {chunks.path}: read stopped at damage; the {chunks.records} good records before it were used "
        f"({chunks.damage}){'' if strict else '; --strict makes this an error'}",
        file=sys.stderr,
    )
    return EXIT_ERROR if strict else 0


def run_guarded(func: Callable[[argparse.Namespace], int], args: argparse.Namespace) -> int:
    """Run one command: ld19's own errors, a missing optional extra (the line names the pip command) and
    ``OSError`` become one line ``ld19: ...`` and exit status 2; a closed stdout ends quietly (status 141);
    anything else is a bug and keeps its traceback."""
    from ...io._extra import MissingExtraError
    from ...io.logs import LogFormatError
    from ...io.serial import LidarError

    try:
        with stop_on_signals():
            status = int(func(args))
            sys.stdout.flush()  # here, where a closed pipe is caught, not in the interpreter's exit
            return status
    except BrokenPipeError:
        # The reader went away (`| head`): say nothing more on stdout, and let Python's exit flush not fail again.
        with contextlib.suppress(OSError):
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_PIPE
    except KeyboardInterrupt:
        print("ld19: stopped", file=sys.stderr)
        return EXIT_STOPPED
    except (LidarError, LogFormatError, MissingExtraError, ValueError, OSError) as exc:
        print(f"ld19: {_one_line(exc)}", file=sys.stderr)
        return EXIT_ERROR


def _one_line(exc: BaseException) -> str:
    """An exception as one line; an ``OSError`` without a message of ours reads ``PATH: reason``."""
    if isinstance(exc, OSError) and exc.filename is not None and exc.strerror:
        names = f"{exc.filename} -> {exc.filename2}" if exc.filename2 is not None else f"{exc.filename}"
        return f"{names}: {exc.strerror}"
    if isinstance(exc, OSError) and exc.strerror and exc.errno is not None:
        return exc.strerror
    return " ".join(str(exc).split()) or type(exc).__name__
