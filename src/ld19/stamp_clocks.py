"""The clocks a log's scans can be stamped on (stamp clocks), by exporter: pure data with no import, so the CLI
offers them.

``BAG_CLOCKS`` (``ld19.io.ros.export_log``): ``wall``, the Unix-epoch time of the recording (s); ``monotonic``, the
recording host's ``time.monotonic`` (s); ``sensor``, the sensor's own millisecond clock (s) from a start time.

``TABLE_CLOCKS`` (``ld19.fleet``): ``auto``, the host times of an ld19 log, the sensor's clock for a raw capture
(which has no host times); ``host``, host times only (a raw capture is an error); ``sensor``, the sensor's own clock
even where host times exist (seconds of its millisecond clock, unwrapped from the first packet's timestamp).
"""

from __future__ import annotations

from typing import Final, Literal, get_args

__all__ = ["BAG_CLOCKS", "TABLE_CLOCKS", "BagClock", "TableClock"]

#: A bag export's clock (times in s; see the module docstring).
BagClock = Literal["wall", "monotonic", "sensor"]
#: The bag export's clock names.
BAG_CLOCKS: Final[tuple[BagClock, ...]] = get_args(BagClock)
#: A Parquet table's clock (times in s; see the module docstring).
TableClock = Literal["auto", "host", "sensor"]
#: The table clock names.
TABLE_CLOCKS: Final[tuple[TableClock, ...]] = get_args(TableClock)
