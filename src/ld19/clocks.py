"""The former name of :mod:`ld19.stamp_clocks` (the clocks a log's scans can be stamped on), kept importable:
``from ld19.clocks import BAG_CLOCKS`` still works; new code imports ``ld19.stamp_clocks``, where they are
documented."""

from __future__ import annotations

from .stamp_clocks import BAG_CLOCKS as BAG_CLOCKS
from .stamp_clocks import TABLE_CLOCKS as TABLE_CLOCKS
from .stamp_clocks import BagClock as BagClock
from .stamp_clocks import TableClock as TableClock

__all__: list[str] = []  # nothing is defined here: the names are listed (and documented) by ld19.stamp_clocks
