"""A user's property test against ld19.testing (run by CI: pytest examples/test_user_property.py)."""

import numpy as np
from hypothesis import given

from ld19.testing import scans


def too_close(scan, limit=0.3):  # the user's safety monitor: stop when any valid return is nearer than limit (m)
    return bool(np.any(scan.range[scan.valid] < limit))


@given(scans())
def test_too_close_agrees_with_the_nearest_valid_point(scan):
    nearest = np.nanmin(scan.range) if scan.valid.any() else np.inf
    assert too_close(scan) == (nearest < 0.3)
    assert not too_close(scan, limit=0.0)
