"""One call from a file to scans: :func:`read` takes an ld19 log or a raw capture and returns its complete scans.

>>> import ld19
>>> scans = ld19.read("run.ld19")
>>> stamp, ranges = scans[0].stamp, scans[0].range     # host time (s) of the first point, ranges (m)
>>> all(s.complete for s in scans)
True

An adapter (it opens the file): the bytes go through one :class:`ld19.Stream`, read by read exactly as they were
logged, so the scans are those a live ``Stream`` gave, stamped with the host times the log holds.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import LD19ValueError
from .logs import LogFormatError, log_model
from .salvage import GoodChunks

if TYPE_CHECKING:
    from ..protocol import Model
    from ..scan import Scan
    from ..scan_config import ScanConfig

__all__ = ["read"]


def read(
    path: str | Path, model: str | Model | None = None, *, config: ScanConfig | None = None, strict: bool = False
) -> list[Scan]:
    """The complete scans of the file at ``path``: an ld19 log (``ld19 record``'s format) or a raw capture.

    ``model``: the sensor (a name from ``ld19.MODELS``); ``None``: the model a log names, else ``"LD19"``.
    ``config``: the :class:`ld19.ScanConfig` of the scans (mounting in rad, masks, limits in m...). Each scan is the
    :class:`ld19.Scan` a :class:`ld19.Stream` gives: metres, radians (robot frame, REP-103), seconds; its ``stamp``
    and ``clock_offset`` are on the host clock (s) where the log holds host times (an ld19 log), on the device
    clock for a raw capture. Only complete revolutions are returned (unless ``config`` includes incomplete ones).

    A log cut short or damaged is read up to the damage with a warning saying where it stopped (``strict=True``:
    the :class:`ld19.LogFormatError` is raised instead). A file that holds no lidar packet at all is an
    :class:`ld19.LD19ValueError` naming the file.
    """
    from ..stream import Stream

    chunks = GoodChunks(path)
    stream = Stream(log_model(path) if model is None else model, config)
    out: list[Scan] = []
    for chunk in chunks:
        out += stream.feed(chunk.data, host_time=chunk.host_time)
    out += stream.flush()
    if stream.stats.packets == 0:
        damage = f" ({chunks.damage})" if chunks.damage is not None else ""
        raise LD19ValueError(
            f"{path} holds no {stream.model.name} lidar data: {stream.stats.bytes_fed} bytes, no valid packet{damage}"
        )
    if chunks.damage is not None:
        if strict:
            raise LogFormatError(str(chunks.damage)) from None
        warnings.warn(f"{chunks.damage}; read the {len(out)} scans before it", stacklevel=2)
    return out
