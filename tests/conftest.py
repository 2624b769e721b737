"""Shared test configuration: hypothesis profiles (those of ld19.testing) and the decoder-backend fixture."""

from __future__ import annotations

import os

import pytest
from hypothesis import settings

import ld19
from ld19.testing import register_profiles

# "ci" (= "ld19-ci"): reproducible and thorough; "dev" (= "ld19-dev"): quick feedback while editing. Select with
# HYPOTHESIS_PROFILE=ci|dev (or --hypothesis-profile=ld19-ci|ld19-dev). The project tests with the very profiles
# its pytest plugin offers users; the short names are kept for existing scripts.
register_profiles()
settings.register_profile("ci", settings.get_profile("ld19-ci"))
settings.register_profile("dev", settings.get_profile("ld19-dev"))
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))


@pytest.fixture(params=ld19.BACKENDS)
def backend(request: pytest.FixtureRequest) -> str:
    """Each decoder backend built in this installation (CI requires both, see test_backends.py)."""
    return str(request.param)
