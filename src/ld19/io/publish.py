"""Publishing a finished output under its final name exclusively: of two writers to one name, the second is refused.

A plain ``os.replace(tmp, final)`` after checking that ``final`` does not exist leaves a window in which another
writer's file is silently replaced. :func:`publish` closes it: a file is published with ``os.link(tmp, final)``,
which fails when ``final`` exists (then ``tmp`` is unlinked); a directory by creating ``final`` empty with
``os.mkdir`` (which fails when it exists) and renaming ``tmp`` onto that empty directory, which the kernel does
atomically. Only ``replace=True`` (``--force``) replaces what is there.
"""

from __future__ import annotations

import contextlib
import errno
import os
import shutil
import uuid
from pathlib import Path

from ..errors import OutputExistsError

__all__ = ["exists_message", "publish"]

# link(2) is not offered everywhere (FAT, some network and FUSE file systems): then create final exclusively
_NO_LINKS = {errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV, errno.EMLINK, errno.ENOSYS}


def exists_message(final: str | Path) -> str:
    """The one line that refuses an existing output (the same words for every writing command)."""
    return f"{final} exists already: pass --force to overwrite it, or pick another name"


def publish(tmp: str | Path, final: str | Path, *, replace: bool = False) -> None:
    """Move the complete output ``tmp`` (a file or a directory, in ``final``'s directory) to ``final``.

    Without ``replace`` an existing ``final`` is never touched: :class:`~ld19.errors.OutputExistsError` is raised,
    even when ``final`` appeared after the writing began, and ``tmp`` is left for the caller to remove. With
    ``replace`` a file replaces ``final`` atomically (``os.replace``); a directory replaces it after the old one is
    moved aside, so ``final`` is missing only between two renames.
    """
    tmp, final = Path(tmp), Path(final)
    if tmp.is_dir() and not tmp.is_symlink():
        _publish_dir(tmp, final, replace)
    elif replace:
        os.replace(tmp, final)
    else:
        _publish_file(tmp, final)


def _publish_file(tmp: Path, final: Path) -> None:
    try:
        os.link(tmp, final)
    except FileExistsError:
        raise OutputExistsError(exists_message(final)) from None
    except OSError as exc:
        if exc.errno not in _NO_LINKS:
            raise
        try:
            os.close(os.open(final, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644))  # the name is ours from here
        except FileExistsError:
            raise OutputExistsError(exists_message(final)) from None
        os.replace(tmp, final)
        return
    os.unlink(tmp)


def _publish_dir(tmp: Path, final: Path, replace: bool) -> None:
    if replace and (final.is_symlink() or final.exists()):
        aside = final.with_name(f".{final.name}.old-{uuid.uuid4().hex[:8]}")
        os.rename(final, aside)
        try:
            os.rename(tmp, final)
        except BaseException:
            os.rename(aside, final)  # put the old output back: nothing is lost when the move fails
            raise
        if aside.is_dir() and not aside.is_symlink():
            shutil.rmtree(aside)
        else:
            aside.unlink()
        return
    try:
        os.mkdir(final)  # exclusive: fails when final exists, whoever made it
    except FileExistsError:
        raise OutputExistsError(exists_message(final)) from None
    try:
        os.rename(tmp, final)  # onto our own empty directory: atomic
    except BaseException:
        with contextlib.suppress(OSError):
            os.rmdir(final)
        raise
