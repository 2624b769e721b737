"""The errors ld19 raises on purpose: one root, :class:`LD19Error`, and the standard base a caller expects.

Every error the library raises deliberately derives from :class:`LD19Error`, so ``except ld19.LD19Error`` catches
all of them, and each also keeps the built-in base it would have without ld19 (``ValueError`` for a bad value,
``TypeError`` for a wrong type, ``ImportError`` for a missing extra, ``RuntimeError`` for a device that fails, ...),
so existing ``except ValueError`` code keeps working. Every message names what was wrong and what to do.

The ``behaviours`` package imports nothing from ld19: its errors are the plain ``ValueError`` and ``TypeError``
(under the same rule).
"""

from __future__ import annotations

__all__ = [
    "BackendUnavailableError",
    "CommandNotSupportedError",
    "LD19Error",
    "LD19StateError",
    "LD19TimeoutError",
    "LD19TypeError",
    "LD19ValueError",
    "LidarDisconnectedError",
    "LidarError",
    "LogFormatError",
    "MissingExtraError",
    "NoDataError",
    "NoPacketsError",
    "OutputExistsError",
    "OutputIsDirectoryError",
    "OutputWriteError",
    "PortBusyError",
    "PortNotFoundError",
    "PortPermissionError",
]


class LD19Error(Exception):
    """The root of every error ld19 raises on purpose."""

    def __init__(self, *args: object) -> None:
        """``LD19Error(message)``: the message says what is wrong and what to do (``args`` as for any exception)."""
        super().__init__(*args)


class LD19ValueError(LD19Error, ValueError):
    """An argument or configuration field has the right type but a wrong value (the message names the field)."""


class LD19TypeError(LD19Error, TypeError):
    """An argument or configuration field has the wrong type (the message names the field and the type expected)."""


class LD19StateError(LD19Error, RuntimeError):
    """An object was used in a state that does not allow it (not started, started twice, closed)."""


class LD19TimeoutError(LD19Error, TimeoutError):
    """Something awaited did not happen within its deadline (the message names what was awaited)."""


class BackendUnavailableError(LD19Error, RuntimeError):
    """The C backend was asked for but is not built in this installation."""


class CommandNotSupportedError(LD19ValueError):
    """The model does not take commands (or not this one); the message lists the models that do."""


class MissingExtraError(LD19Error, ImportError):
    """An optional dependency is missing; the message names the ``pip install`` command that brings it."""


class LogFormatError(LD19ValueError):
    """A log file is damaged or not a log: the message names the file, the offset and what to do."""


class OutputExistsError(LD19Error, FileExistsError):
    """A file or directory to be written exists already and is never overwritten."""


class OutputIsDirectoryError(OutputExistsError, IsADirectoryError):
    """A file to be written is named by the path of an existing directory (give a file name instead)."""


class OutputWriteError(LD19Error, OSError):
    """Writing an output failed part-way (a full disk, an I/O error): the message says what the output keeps."""


class LidarError(LD19Error, RuntimeError):
    """Base class of the serial adapter's errors."""


class PortNotFoundError(LidarError):
    """The serial port does not exist."""


class PortPermissionError(LidarError):
    """The serial port exists but this user may not open it."""


class PortBusyError(LidarError):
    """The serial port is already opened (exclusively) by another reader."""


class NoDataError(LidarError):
    """The port opened but no byte arrived in time."""


class NoPacketsError(LidarError):
    """Bytes arrive but none form a valid packet (wrong baud rate, wrong model, or noise on the line)."""


class LidarDisconnectedError(LidarError):
    """The port went away and did not come back within the reconnect timeout."""
