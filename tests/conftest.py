"""Shared test configuration: hypothesis profiles and the decoder-backend fixture."""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, settings

import ld19

# "ci": reproducible and thorough; "dev": quick feedback while editing. Select with HYPOTHESIS_PROFILE.
settings.register_profile(
    "ci",
    derandomize=True,
    deadline=None,
    max_examples=300,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.function_scoped_fixture],
)
settings.register_profile(
    "dev",
    deadline=None,
    max_examples=40,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.function_scoped_fixture],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))


@pytest.fixture(params=ld19.BACKENDS)
def backend(request: pytest.FixtureRequest) -> str:
    """Each decoder backend built in this installation (CI requires both, see test_backends.py)."""
    return str(request.param)
