"""``python -m ld19``: the same as the ``ld19`` command."""

import sys

from .apps.cli import main

sys.exit(main())
