"""The adapters at the edge: the only ld19 code that touches files and hardware."""

from .logs import Chunk, LogFormatError, LogWriter, log_model, read_log, read_log_bytes, read_log_model
from .reader import read

__all__ = ["Chunk", "LogFormatError", "LogWriter", "log_model", "read", "read_log", "read_log_bytes", "read_log_model"]
