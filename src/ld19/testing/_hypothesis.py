"""The one place that imports hypothesis, turning its absence into a :class:`~ld19.errors.MissingExtraError` (an
ImportError) that says what to install."""

from __future__ import annotations

from ..errors import MissingExtraError

try:
    import hypothesis
    from hypothesis import strategies
except ImportError as exc:  # pragma: no cover - hypothesis comes with the test extra
    raise MissingExtraError(
        "ld19.testing needs hypothesis: pip install hypothesis (or, in an ld19 checkout, pip install '.[test]')"
    ) from exc

__all__ = ["hypothesis", "strategies"]
