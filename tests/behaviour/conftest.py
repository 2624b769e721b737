"""The behaviours' two implementations of their hot steps: the compiled kernels (``behaviours._kernels``, when
built) and their numpy twins. A test module that uses :func:`twin` runs once with each."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from behaviours import kernels
from support.twins import built

TWINS = ["numpy", "compiled"] if built() is not None else ["numpy"]


@pytest.fixture(params=TWINS)
def twin(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> Iterator[str]:
    """Run the test with the kernels (``"compiled"``) or with the numpy twins (``"numpy"``)."""
    monkeypatch.setattr(kernels, "KERNELS", built() if request.param == "compiled" else None)
    yield request.param
