"""The error raised when an optional extra of ld19 is needed but not installed."""

from __future__ import annotations

from ..errors import MissingExtraError

__all__ = ["MissingExtraError", "missing"]


def missing(package: str, feature: str, extra: str = "ros") -> MissingExtraError:
    """The error for ``feature`` needing ``package`` of the ``extra`` extra (raise it ``from`` the ImportError)."""
    return MissingExtraError(
        f"{feature} needs the optional package {package!r}, which is not installed: pip install {package} "
        f"(or all of ld19's {extra!r} extra, in an ld19 checkout: pip install '.[{extra}]')"
    )
