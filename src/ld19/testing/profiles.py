"""Hypothesis settings profiles for lidar property tests: ``"ld19-ci"`` (thorough, reproducible) and ``"ld19-dev"``.

``register_profiles()`` is idempotent; importing :mod:`ld19.testing` and the pytest plugin both call it. Load one
with ``pytest --hypothesis-profile=ld19-ci`` or ``hypothesis.settings.load_profile("ld19-ci")``.
"""

from __future__ import annotations

from typing import Final

from ._hypothesis import hypothesis

__all__ = ["CI", "DEV", "PROFILES", "register_profiles"]

#: The thorough, reproducible profile's name (200 examples, twice hypothesis' default; derandomized).
CI: Final = "ld19-ci"
#: The quick profile's name for local runs (40 examples).
DEV: Final = "ld19-dev"
#: Both profiles' names.
PROFILES: Final = (CI, DEV)

# Strategies of whole streams and revolutions are large and slow to generate by hypothesis' standards.
_QUIET: Final = (
    hypothesis.HealthCheck.too_slow,
    hypothesis.HealthCheck.data_too_large,
    hypothesis.HealthCheck.function_scoped_fixture,
)


def register_profiles() -> None:
    """Register ``"ld19-ci"`` (200 examples, derandomized, no deadline, blob printed) and ``"ld19-dev"`` (40)."""
    hypothesis.settings.register_profile(
        CI, derandomize=True, deadline=None, max_examples=200, print_blob=True, suppress_health_check=_QUIET
    )
    hypothesis.settings.register_profile(DEV, deadline=None, max_examples=40, suppress_health_check=_QUIET)
