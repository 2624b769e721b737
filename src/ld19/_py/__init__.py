"""The pure-Python backend, the reference: every rule of the C backend written once in Python, one module per C
file of ``_c/`` and the binding's call (``_bind/``).

- ``frames.py``: the resynchronising frame scanner and the decoder core (``_c/frames.c``);
- ``assemble.py``: scan assembly, point geometry and flags (``_c/assemble.c``);
- ``near.py``: the vendor's near filter (``_c/near.c``); ``bins.py``: fixed bins (``_c/bins.c``);
  ``clock.py``: the host clock (``_c/clock.c``);
- ``feed.py``: the stream core, one call's pass (``_bind/stream.c``, ``_bind/feed.c``); ``config.py``:
  ``CoreConfig``, what both stream cores are configured with (``_bind/config.c``).
"""
